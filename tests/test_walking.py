"""walk_to's path following (seed 4.4) with walking (4.3.8.1) and the arm swing (4.3.9): through
a cluttered room, to props and actors, the pace, sharp turns, blocked and near goals, arrival
facing and near, walkers following, crossing and letting pass, and the crossing scene of
scenes/crossing_sketch.md built through the World API. The single swings are in
tests/test_walking_swings.py.

Everything is read from the pose track (helpers in tests/walking_checks.py), never from
private attributes.
"""

import math

import numpy as np
import pytest
from walking_checks import (
    RADIUS,
    _body_xz,
    _check_clear_of_props,
    _check_feet,
    _heading,
    _limb,
    _sole,
    _swing_turns,
    _world_after,
)

from bas.defaults import default_world
from bas.motion import SkillError
from bas.planning import Rect
from bas.skills.walking import STAND_GAP_M
from bas.skills.walking._gait import DEFAULT_SPEED_MPS, walking_speed_mps


@pytest.fixture
def room(world):
    """A cluttered room: tables and chairs (circles), a counter and a tilted box (rects)."""
    c = world.cast
    c.create_prop("counter", "counter", (3.0, 1.1, 0.6), position=(4.0, 2.0))
    c.create_prop("t1", "table", (0.9, 0.75, 0.9), position=(2.0, -0.5))
    c.create_prop("t2", "table", (0.9, 0.75, 0.9), position=(5.0, -1.0))
    c.create_prop("c1", "chair", (0.45, 0.9, 0.45), position=(2.8, -0.5))
    c.create_prop("box", "box", (0.8, 0.6, 0.5), position=(3.5, 0.4), facing_deg=30)
    return world


# ---------------------------------------------------------------------------------------------
# walk_to


def test_walk_to_a_point_through_a_cluttered_room(room):
    room.create_actor("ann", position=(0.0, 0.0))
    arrays, done = _world_after(room, [("ann", "walk_to", "7,0.5")])
    assert done["ann"].ok
    assert np.hypot(*(_body_xz(arrays, "ann")[-1] - (7.0, 0.5))) < 0.15
    _check_feet(arrays, "ann")
    _check_clear_of_props(room, arrays, "ann")
    end, fixed = arrays["actor/ann/world"][-1], arrays["actor/ann/fixed"][-1]
    feet = [_limb(arrays, "ann", f"{s}_{p}") for s in "lr" for p in ("foot", "heel", "toe")]
    assert fixed.sum() == 1 and fixed[feet].any()  # one foot fixed, the body upright,
    assert np.allclose(end[0, :3, 1], [0, 1, 0], atol=1e-9)  # the feet flat on the floor
    for side in "lr":
        assert np.abs(_sole(arrays, "ann", side)[-1, 1:, 1]).max() < 1e-9
    ankles = end[feet[0], :3, 3] - end[feet[3], :3, 3]  # l_foot and r_foot: the hips apart
    assert np.hypot(*ankles[[0, 2]]) == pytest.approx(0.11)
    path = room.cast.actor("ann").planned_path
    assert path[0] == pytest.approx((0.0, 0.0)) and path[-1] == pytest.approx((7.0, 0.5))
    assert len(path) >= 3  # it had to go round something


def test_walk_to_a_prop_stops_in_front_of_it_facing_it(room):
    room.create_actor("ann", position=(0.0, 0.0))
    arrays, done = _world_after(room, [("ann", "walk_to", "t1")])
    assert done["ann"].ok
    end = _body_xz(arrays, "ann")[-1]
    table = np.array([2.0, -0.5])
    table_r = 0.5 * math.hypot(0.9, 0.9)
    assert np.hypot(*(end - table)) == pytest.approx(table_r + RADIUS + STAND_GAP_M, abs=0.1)
    to_table = table - end
    facing = math.degrees(math.atan2(-to_table[1], to_table[0]))
    assert abs(((_heading(arrays, "ann") - facing + 180) % 360) - 180) < 5.0
    _check_clear_of_props(room, arrays, "ann")
    # a rect: in front of the counter's nearest side
    arrays, done = _world_after(room, [("ann", "walk_to", "counter")])
    assert done["ann"].ok
    x, z = _body_xz(arrays, "ann")[-1]
    stand = RADIUS + STAND_GAP_M  # from the side
    assert 2.4 <= x <= 5.6 and 1.7 - stand - 0.1 <= z <= 1.7 - stand + 0.1
    assert abs(((_heading(arrays, "ann") - (-90.0) + 180) % 360) - 180) < 5.0  # faces +z


def test_walking_speed_at_25_fps(world):
    world.create_actor("a", position=(0.0, 0.0))
    arrays, done = _world_after(world, [("a", "walk_to", "9,0")])
    assert done["a"].ok
    x = _body_xz(arrays, "a")[:, 0]
    steady = slice(30, len(x) - 30)  # leave out starting and stopping
    speed = (x[steady][-1] - x[steady][0]) / ((len(x[steady]) - 1) / 25.0)
    # the default walk is a normal adult's: 1.2 m/s (a stride of 1.125 at 100 steps a minute)
    assert DEFAULT_SPEED_MPS == 1.2
    assert speed == pytest.approx(1.2, rel=0.05)
    # the body height goes up and down once a step, by a human 3-5 cm (issue 19; the compass
    # gait's was 6.8 cm): its minima are at heel strike, its maxima at mid-stance
    y = arrays["actor/a/world"][steady, 0, 1, 3]
    assert 0.03 < y.max() - y.min() < 0.05
    # a stage alone walks full strides at it, the seed's way: 0.644 m in 15 frames
    world.create_actor("b", position=(0.0, 2.0))
    arrays, done = _world_after(world, [("b", "walk_to", "9,2", 5)])  # stage 5
    assert done["b"].ok
    xb = _body_xz(arrays, "b")[:, 0]
    steady = slice(30, len(xb) - 30)
    speed_b = (xb[steady][-1] - xb[steady][0]) / ((len(xb[steady]) - 1) / 25.0)
    assert speed_b == pytest.approx(walking_speed_mps(25, 1.0, 5), rel=0.05)


@pytest.mark.parametrize("goal,quarter_turns", [("0,-3", 1), ("-3,0", 2)])
def test_sharp_changes_of_direction_take_several_clamped_swings(world, goal, quarter_turns):
    world.create_actor("a", position=(0.0, 0.0))  # facing +x; -z is its left
    arrays, done = _world_after(world, [("a", "walk_to", goal)])
    assert done["a"].ok
    turns = _swing_turns(arrays, "a")
    assert max(abs(t) for t in turns) <= 70.0 + 1e-6
    assert sum(abs(t) > 1.0 for t in turns) >= 2
    assert abs(sum(turns)) == pytest.approx(90.0 * quarter_turns, abs=6.0)
    g = np.array([float(v) for v in goal.split(",")])
    assert np.hypot(*(_body_xz(arrays, "a")[-1] - g)) < 0.15


def test_blocked_goal_fails_with_the_reason_in_bounded_time(world):
    world.cast.create_prop("t", "table", (1.0, 0.75, 1.0), position=(3.0, 0.0))
    world.create_actor("a")
    _, done = _world_after(world, [("a", "walk_to", "3.1,0")], max_frames=10)
    assert not done["a"].ok and "inside obstacle 't'" in done["a"].reason
    # a goal walled in by boxes: no path
    for k, (x, z, ang) in enumerate([(6, -1, 0), (6, 1, 0), (5, 0, 90), (7, 0, 90)]):
        world.cast.create_prop(f"w{k}", "box", (2.6, 1.0, 0.2), position=(x, z), facing_deg=ang)
    _, done = _world_after(world, [("a", "walk_to", "6,0")], max_frames=10)
    assert not done["a"].ok and "no path" in done["a"].reason
    with pytest.raises(SkillError, match="did you mean t"):
        world.run_skill("a", "walk_to", "tt")


def test_a_goal_close_to_an_obstacle_is_reachable(world):
    """The path keeps a margin from the obstacles, but the body only has to fit at the goal."""
    world.cast.create_prop("t", "table", (1.0, 0.75, 1.0), position=(3.0, 0.0))
    world.create_actor("a", position=(0.0, 0.5))
    goal = (3.0, -(math.sqrt(0.5) + RADIUS + 0.02))  # 2 cm from the table grown by the radius
    arrays, done = _world_after(world, [("a", "walk_to", f"{goal[0]},{goal[1]}")])
    assert done["a"].ok
    assert np.hypot(*(_body_xz(arrays, "a")[-1] - goal)) < 0.15
    _check_clear_of_props(world, arrays, "a")


def test_arm_swing_is_a_gesture_off_for_a_holding_hand(world):
    world.cast.create_prop("glass", "glass", (0.08, 0.15, 0.08), position=(0.0, 0.0))
    world.create_actor("a", position=(0.0, 0.0))
    world.create_actor("b", position=(0.0, 3.0))
    world.cast.grasp("a", "r_hand", "glass")
    world.cast.actor("b").gestures["l_arm_swing"] = False
    arrays, done = _world_after(world, [("a", "walk_to", "4,0"), ("b", "walk_to", "4,3")])
    assert done["a"].ok and done["b"].ok
    span = {
        (n, arm): np.ptp(arrays[f"actor/{n}/angles"][:, _limb(arrays, n, arm), 2])
        for n in "ab"
        for arm in ("l_arm", "r_arm")
    }
    assert span[("a", "l_arm")] > 30.0 and span[("b", "r_arm")] > 30.0  # +-20 at full stride
    assert span[("a", "r_arm")] == 0.0 and span[("b", "l_arm")] == 0.0
    # the arms swing opposite to the legs: the left arm forward with the right leg
    ang = arrays["actor/b/angles"]
    r_leg, r_arm = ang[:, _limb(arrays, "b", "r_femur"), 2], ang[:, _limb(arrays, "b", "r_arm"), 2]
    heel = arrays["actor/b/world"][:, _limb(arrays, "b", "r_heel"), 1, 3]
    strikes = np.flatnonzero((heel[1:] < 1e-9) & (heel[:-1] > 1e-6)) + 1  # right heel strikes
    strikes = strikes[r_leg[strikes] > 10.0]  # of a stride (not the feet closing at the end)
    assert len(strikes) >= 2 and np.median(r_arm[strikes]) < -15.0


def test_two_actors_crossing_paths_do_not_collide(world):
    world.create_actor("ann", position=(0.0, 0.0), facing_deg=0)
    world.create_actor("bob", position=(6.0, 0.0), facing_deg=180)
    world.create_actor("cid", position=(3.0, -3.0), facing_deg=-90)
    arrays, done = _world_after(
        world, [("ann", "walk_to", "6,0"), ("bob", "walk_to", "0,0"), ("cid", "walk_to", "3,3")]
    )
    assert all(c.ok for c in done.values())
    names = ["ann", "bob", "cid"]
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            gap = np.hypot(*(_body_xz(arrays, a) - _body_xz(arrays, b)).T)
            assert gap.min() >= 2 * RADIUS, f"{a} and {b} collided"
    for n, g in zip(names, [(6, 0), (0, 0), (3, 3)]):
        assert np.hypot(*(_body_xz(arrays, n)[-1] - g)) < 0.15
        _check_feet(arrays, n)


def test_walk_to_another_actor_and_turn_to_and_step(world):
    world.create_actor("ann", position=(0.0, 0.0))
    world.create_actor("bob", position=(3.0, 2.0))
    arrays, done = _world_after(world, [("ann", "walk_to", "bob")])
    assert done["ann"].ok
    end = _body_xz(arrays, "ann")[-1]
    assert np.hypot(*(end - (3.0, 2.0))) == pytest.approx(2 * RADIUS + STAND_GAP_M, abs=0.1)
    # turn in place to face the origin, in steps of at most 45 degrees
    arrays, done = _world_after(world, [("ann", "turn_to", "0,0")])
    turns = _swing_turns(arrays, "ann")
    assert max(abs(t) for t in turns) <= 45.0 + 1e-6
    p = _body_xz(arrays, "ann")
    assert np.hypot(*(p[-1] - p[0])) < 0.15
    to0 = -p[-1]
    assert (
        abs(
            ((_heading(arrays, "ann") - math.degrees(math.atan2(-to0[1], to0[0])) + 180) % 360)
            - 180
        )
        < 5.0
    )
    # single steps, in the actor's own frame
    h = math.radians(_heading(arrays, "ann"))
    fwd, right = np.array([math.cos(h), -math.sin(h)]), np.array([math.sin(h), math.cos(h)])
    for direction, along in [("forward", fwd), ("back", -fwd), ("right", right), ("left", -right)]:
        arrays, done = _world_after(world, [("ann", "step", direction, 0.5)])
        moved = _body_xz(arrays, "ann")[-1] - _body_xz(arrays, "ann")[0]
        assert (
            done["ann"].ok
            and moved @ along > 0.15
            and abs(moved @ along) > 4 * abs(moved @ np.array([-along[1], along[0]]))
        )
        _check_feet(arrays, "ann")


def test_walk_to_a_point_facing_something_arrives_facing_it(world):
    # the goal lies to the side of the way there: the last stretch runs straight at the face
    # target, so the walk ends facing it without a turn in place
    world.create_actor("ann", position=(0.0, 0.0))
    arrays, done = _world_after(world, [("ann", "walk_to", "3,1", 0, 1.0, 300, "3,3")])
    assert done["ann"].ok
    assert np.hypot(*(_body_xz(arrays, "ann")[-1] - (3.0, 1.0))) < 0.1
    assert abs(((_heading(arrays, "ann") - (-90.0)) + 180) % 360 - 180) <= 4.0  # faces +z
    path = np.array(world.cast.actor("ann").planned_path)
    last = path[-1] - path[-2]
    assert np.degrees(np.arctan2(abs(last[0]), last[1])) < 1.0  # straight at (3, 3)
    # the last swings before closing the feet are no turns in place
    assert all(abs(t) < 30.0 for t in _swing_turns(arrays, "ann")[-2:])
    _check_feet(arrays, "ann")
    # near: a walk that need only get roughly there ends within it, a swing sooner than one
    # that must land on the goal (within ARRIVE_M)
    # (at stage 5, full strides, two swings from standing put the rest point 1.274 m on: 0.326
    # m short)
    for near, frames, (lo, hi) in ((0.0, 50, (0.0, 0.06)), (0.35, 35, (0.06, 0.35))):
        w = default_world(25)
        w.create_actor("ann", position=(0.0, 0.0))
        arrays, done = _world_after(w, [("ann", "walk_to", "1.6,0", 5, 1.0, 300, "", near)])
        assert done["ann"].ok and done["ann"].frame == frames, (near, done["ann"].frame)
        assert lo <= np.hypot(*(_body_xz(arrays, "ann")[-1] - (1.6, 0.0))) < hi


def test_a_walker_follows_one_walking_ahead_without_a_detour(world):
    # bob starts behind ann, both going the same way: he follows, without planning round her.
    # He sets off just after her first swing (a first step from standing moves the body 0.48 m
    # in its swing, three quarters of a steady one: too slow to read as leading)
    world.create_actor("ann", position=(0.0, 0.0))
    world.create_actor("bob", position=(-1.3, 0.0))
    world.run_skill("ann", "walk_to", "8,0.5")
    for _ in world.run(16):
        pass
    arrays, done = _world_after(world, [("bob", "walk_to", "7,0")])
    assert done["bob"].ok
    gap = np.hypot(*(_body_xz(arrays, "ann") - _body_xz(arrays, "bob")).T)
    assert gap.min() >= 2 * RADIUS
    assert np.abs(_body_xz(arrays, "bob")[:, 1]).max() < 0.3  # no way round her
    assert np.hypot(*(_body_xz(arrays, "bob")[-1] - (7.0, 0.0))) < 0.15


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(near=float("nan")), "near must be a distance in metres >= 0"),
        (dict(near=-1.0), "near must be a distance in metres >= 0"),
        (dict(face_tol=float("inf")), "face_tol must be an angle in degrees >= 0"),
        (dict(face="tabel"), "walk_to face 'tabel'"),
    ],
)
def test_walk_to_refuses_bad_arrival_parameters(world, kwargs, match):
    world.create_actor("ann", position=(0.0, 0.0))
    with pytest.raises(SkillError, match=match):
        world.run_skill("ann", "walk_to", "3,0", **kwargs)


def test_walk_to_facing_a_point_at_its_goal_fails_clearly(world):
    # there is no way to face a point under one's own feet: say so rather than spin there
    world.create_actor("ann", position=(0.0, 0.0))
    _, done = _world_after(world, [("ann", "walk_to", "3,0", 0, 1.0, 300, "3,0.1")])
    assert not done["ann"].ok and "is at the goal" in done["ann"].reason
    assert np.hypot(*world.cast.actor("ann").position()) < 0.01  # it did not set off


def test_a_follower_making_for_the_leaders_spot_does_not_push_it_past_its_goal(world):
    # bob walks behind ann to a spot just short of hers, then to hers: ann still stops on her
    # goal as if alone (no overshoot); bob, the later one, stops behind her or waits for the
    # spot (and gives up) rather than push her on
    alone = default_world(25)
    alone.create_actor("ann", position=(0.0, 0.0))
    arrays, done = _world_after(alone, [("ann", "walk_to", "5,0")])
    frames_alone = done["ann"].frame
    for bob_goal in ("4,0", "4.6,0"):
        w = default_world(25)
        w.create_actor("ann", position=(0.0, 0.0))
        w.create_actor("bob", position=(-1.3, 0.0))
        arrays, done = _world_after(w, [("ann", "walk_to", "5,0"), ("bob", "walk_to", bob_goal)])
        ann = _body_xz(arrays, "ann")
        assert done["ann"].ok and done["ann"].frame == frames_alone, bob_goal
        assert ann[:, 0].max() < 5.0 + 0.05, bob_goal
        gap = np.hypot(*(ann - _body_xz(arrays, "bob")).T)
        assert gap.min() >= 2 * RADIUS, bob_goal
    assert not done["bob"].ok and "occupied by 'ann'" in done["bob"].reason


def test_the_sweep_of_a_walker_runs_from_it_to_its_goal_not_past(world):
    # bob stands at the origin walking +x, 1.5 m over the sweep's horizon, to a goal 0.6 m on:
    # the rectangle kept out of others' paths covers him and his way to the goal, no further
    from bas.skills.walking._walker import _SWEEP_SWINGS, _Walker

    bob = world.create_actor("bob", position=(0.0, 0.0))
    bob.planned_path = [(0.6, 0.0)]
    w = _Walker.__new__(_Walker)  # only what actor_obstacle reads
    w.world, w.stage, w.looks, w._decision = world, 8, 0, (None, {})
    w.velocity = {"bob": np.array([1.5 / (_SWEEP_SWINGS * 3 * w.stage), 0.0])}
    sweep = w.actor_obstacle("bob")
    assert isinstance(sweep, Rect)
    np.testing.assert_allclose(sweep.center, (0.3, 0.0), atol=1e-12)
    np.testing.assert_allclose(sweep.half_size, (0.3 + bob.radius, bob.radius), atol=1e-12)
    # made once a decision: a new plan of his (a new list) or a new look is seen at once
    assert w.actor_obstacle("bob") is sweep
    bob.planned_path = [(0.4, 0.0)]
    np.testing.assert_allclose(w.actor_obstacle("bob").center, (0.2, 0.0), atol=1e-12)
    w.velocity, w.looks = {"bob": np.zeros(2)}, 1  # the next look: he stands
    assert not isinstance(w.actor_obstacle("bob"), Rect)


def test_a_walker_lets_one_walking_across_pass_rather_than_go_far_round(world):
    # ann is about to cross right in front of bob: going round the area she sweeps would be a
    # long detour, so bob stands for a swing (his very first plan waits) and then goes
    # straight on behind her (she starts 0.5 m off his line: her first step from standing,
    # 0.48 m, sweeps less than the compass gait's 0.59 m did from 0.6 m)
    world.create_actor("ann", position=(2.0, -0.5), facing_deg=-90)
    world.create_actor("bob", position=(1.0, 0.0))
    arrays, done = _world_after(world, [("ann", "walk_to", "2,4"), ("bob", "walk_to", "5,0")])
    assert done["ann"].ok and done["bob"].ok
    bob = _body_xz(arrays, "bob")
    assert np.hypot(*(bob[:15] - bob[0]).T).max() < 0.05  # stood first
    assert np.abs(bob[:, 1]).max() < 0.3  # no way round her
    assert np.hypot(*(bob[-1] - (5.0, 0.0))) < 0.15
    gap = np.hypot(*(_body_xz(arrays, "ann") - bob).T)
    assert gap.min() >= 2 * RADIUS


# ---------------------------------------------------------------------------------------------
# the scene of scenes/crossing_sketch.md, built through the World API


def _bar(world):
    c = world.cast
    c.create_prop("counter", "counter", (3.0, 1.1, 0.6), position=(5.0, 1.0))
    c.create_prop("glass", "glass", (0.08, 0.15, 0.08), position=(4.4, 1.0), height=1.1)
    c.create_prop("t1", "table", (0.9, 0.75, 0.9), position=(2.5, 4.0))
    c.create_prop("t2", "table", (0.9, 0.75, 0.9), position=(5.0, 4.6))
    c.create_prop("t3", "table", (0.9, 0.75, 0.9), position=(7.5, 4.0))
    c.create_prop("c1", "chair", (0.45, 0.9, 0.45), position=(2.5, 4.9))
    c.create_prop("c2", "chair", (0.45, 0.9, 0.45), position=(4.1, 4.6))
    c.create_prop("c3", "chair", (0.45, 0.9, 0.45), position=(7.5, 3.1))
    c.create_prop("crate", "box", (0.8, 0.6, 0.5), position=(8.6, 6.6), facing_deg=30)
    world.decor.add_area("entrance", (0.0, 6.5, 1.5, 8.0), (0.3, 0.6, 0.3))
    world.decor.add_area("bar", (3.0, 0.0, 7.0, 2.2), (0.6, 0.3, 0.3))
    return [
        ("ann", (1.0, 7.2), 0.0, "counter"),
        ("bob", (9.0, 2.5), 180.0, "entrance"),
        ("cid", (1.0, 2.0), -30.0, "9.0,7.6"),
        ("dee", (9.2, 7.6), 150.0, "t1"),
    ]


def test_crossing_scene_every_actor_reaches_its_goal(world):
    cast = _bar(world)
    for name, pos, facing, _ in cast:
        world.create_actor(name, position=pos, facing_deg=facing)
    arrays, done = _world_after(world, [(n, "walk_to", g) for n, _, _, g in cast])
    assert all(c.ok for c in done.values()), {n: c.reason for n, c in done.items()}
    names = [n for n, *_ in cast]
    for n in names:
        _check_feet(arrays, n)
        _check_clear_of_props(world, arrays, n)
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            assert np.hypot(*(_body_xz(arrays, a) - _body_xz(arrays, b)).T).min() >= 2 * RADIUS
    assert np.hypot(*(_body_xz(arrays, "bob")[-1] - (0.75, 7.25))) < 0.15  # the area's centre
    assert np.hypot(*(_body_xz(arrays, "cid")[-1] - (9.0, 7.6))) < 0.15
    x, z = _body_xz(arrays, "ann")[-1]  # in front of the counter, on the room's side
    stand = RADIUS + STAND_GAP_M
    assert 3.4 <= x <= 6.6 and 1.3 + stand - 0.1 <= z <= 1.3 + stand + 0.1
    assert np.hypot(*(_body_xz(arrays, "dee")[-1] - (2.5, 4.0))) == pytest.approx(
        0.5 * math.hypot(0.9, 0.9) + RADIUS + STAND_GAP_M, abs=0.1
    )
