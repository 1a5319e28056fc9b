"""Walking (seed 4.3.8.1), arm swing (4.3.9) and walk_to's path following (4.4).

Everything is read from the pose track (``bas.export.track.PoseTrack`` arrays), never from
private attributes.
"""

import math
from itertools import pairwise

import numpy as np
import pytest

from bas.defaults import default_world
from bas.export.track import PoseTrack
from bas.geometry import yaw_deg_of
from bas.motion import SkillError
from bas.planning import Circle, Rect
from bas.skills.walking import (
    MAX_STRIDE_DEG,
    STAND_GAP_M,
    default_stage,
    step_length_m,
    swing_targets,
)
from bas.skills.walking._gait import (
    compass_targets,
    walking_speed_mps,
)

RADIUS = 0.3  # the human figure's bounding circle


# ---------------------------------------------------------------------------------------------
# helpers


def _run(world, commands, max_frames):
    """Issue ``(actor, skill, *args)`` commands now and step until all of them have ended.

    Returns the pose-track arrays and the completions, by actor."""
    got = []
    world.listeners.append(got.append)
    procs = {world.run_skill(a, skill, *args).process for a, skill, *args in commands}
    track = PoseTrack(world.fps)
    for _ in range(max_frames):
        if procs <= {c.process for c in got}:
            break
        track.add(world.step())
    world.listeners.remove(got.append)
    return track.arrays(), {c.actor: c for c in got if c.process in procs}


def _world_after(world, commands, max_frames=2000):
    arrays, done = _run(world, commands, max_frames)
    assert set(done) == {c[0] for c in commands}, f"still running after {max_frames} frames"
    return arrays, done


def _limb(arrays, actor, limb):
    return list(arrays[f"actor/{actor}/limbs"]).index(limb)


def _body_xz(arrays, actor):
    return arrays[f"actor/{actor}/world"][:, 0, :3, 3][:, [0, 2]]


def _heading(arrays, actor, frame=-1):
    return yaw_deg_of(arrays[f"actor/{actor}/world"][frame, 0])


def _sole(arrays, actor, side):
    """The sole points of a foot: origins and tips of its foot, heel and toe limbs, (F, P, 3)."""
    world, tip = arrays[f"actor/{actor}/world"], arrays[f"actor/{actor}/tip"]
    limbs = [_limb(arrays, actor, f"{side}_{p}") for p in ("foot", "heel", "toe")]
    return np.concatenate([world[:, limbs][..., :3, 3], tip[:, limbs]], axis=1)


def _check_feet(arrays, actor, slide_m=1e-9, below_m=1e-3):
    """While a limb of a foot (foot, heel, toe) is fixed, its joint and tip move at most
    ``slide_m`` from where they were when the fix began; no sole point is more than
    ``below_m`` under the floor."""
    world, tip, fixed = (arrays[f"actor/{actor}/{k}"] for k in ("world", "tip", "fixed"))
    for side in "lr":
        for part in ("foot", "heel", "toe"):
            i = _limb(arrays, actor, f"{side}_{part}")
            f = fixed[:, i].astype(int)
            starts = np.flatnonzero(np.diff(np.concatenate([[0], f])) == 1)
            ends = np.flatnonzero(np.diff(np.concatenate([f, [0]])) == -1) + 1
            for a, b in zip(starts, ends):
                for p in (world[a:b, i, :3, 3], tip[a:b, i]):
                    assert np.abs(p - p[0]).max() <= slide_m, f"{side}_{part} slid while fixed"
        assert _sole(arrays, actor, side)[..., 1].min() >= -below_m


def _obstacles(world):
    """The props in the way, as the tests see them (independently of the walking code)."""
    out = []
    for p in world.cast.props.values():
        if not p.obstacle:
            continue
        c = (p.prop2world[0, 3], p.prop2world[2, 3])
        if p.shape == "rect":
            out.append(Rect(c, (p.size[0] / 2, p.size[2] / 2), yaw_deg_of(p.prop2world)))
        else:
            out.append(Circle(c, 0.5 * math.hypot(p.size[0], p.size[2])))
    return out


def _check_clear_of_props(world, arrays, actor, substeps=4):
    """The body's floor trajectory, every frame and ``substeps`` points between frames, never
    enters an obstacle grown by the walker's radius."""
    grown = [o.grown(RADIUS) for o in _obstacles(world)]
    p = _body_xz(arrays, actor)
    u = np.linspace(0.0, 1.0, substeps, endpoint=False)
    dense = (p[:-1, None] + u[None, :, None] * np.diff(p, axis=0)[:, None]).reshape(-1, 2)
    dense = np.vstack([dense, p[-1:]])
    for q in dense:
        for o in grown:
            assert not o.contains(q), f"{actor} entered {o} at {q}"


def _swing_turns(arrays, actor):
    """The heading change of each swing: the fixed foot changes at every weight transfer."""
    fixed = arrays[f"actor/{actor}/fixed"]
    on = [
        fixed[:, [_limb(arrays, actor, f"{s}_{p}") for p in ("foot", "heel", "toe")]].any(axis=1)
        for s in "lr"
    ]
    which = np.where(on[0], 0, np.where(on[1], 1, -1))
    switches = [k for k in range(1, len(which)) if which[k] != which[k - 1] and which[k] >= 0]
    marks = [0] + switches + [len(which) - 1]
    heads = [_heading(arrays, actor, k) for k in marks]
    return [((b - a + 180) % 360) - 180 for a, b in pairwise(heads)]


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
# the swings


def _swings(world, actor, swings, stage):
    def chain(k):
        def step(ctx):
            if k == len(swings):
                ctx.run("walk_stop", stage)
                ctx.save_callback(stage)
                return
            name, *args = swings[k]
            ctx.run(name, *args, stage)
            ctx.save_callback(3 * stage, then=chain(k + 1))

        return step

    world.library.register("test_swings", chain(0))
    return _world_after(world, [(actor, "test_swings")])


@pytest.mark.parametrize("stage", [3, 5])
@pytest.mark.parametrize(
    "swings",
    [
        [("walk_right_swing", 1.0, 0.0, 0.0), ("walk_left_swing", 1.0, 0.0, 0.0)] * 2,
        [
            ("walk_right_swing", 0.6, 0.0, 50.0),
            ("walk_left_swing", 1.0, 0.0, -30.0),
            ("walk_right_swing", -0.7, 0.0, 0.0),
            ("walk_left_swing", 0.0, 0.0, 70.0),
        ],
        [
            ("walk_right_swing", 0.0, 1.0, 0.0),
            ("walk_left_swing", 0.5, 0.5, 0.0),
            ("walk_right_swing", 0.3, 0.0, -70.0),
        ],
    ],
    ids=["straight", "turns-and-back", "sideways"],
)
def test_swings_hold_the_fixed_foot_and_keep_feet_on_the_floor(world, swings, stage):
    world.create_actor("a", position=(1.0, -2.0), facing_deg=20)
    arrays, done = _swings(world, "a", swings, stage)
    assert done["a"].ok
    _check_feet(arrays, "a")
    w, tip, fixed = (arrays[f"actor/a/{k}"] for k in ("world", "tip", "fixed"))
    for side in "lr":  # the swing foot clears the floor between its contacts
        height = _sole(arrays, "a", side)[..., 1].min(axis=1)
        up = height > 1e-6
        runs = np.split(np.arange(len(up)), np.flatnonzero(np.diff(up.astype(int))) + 1)
        for run in runs:
            if up[run[0]] and len(run) > 2:
                assert height[run].max() > 0.03
    # at the end: feet together and flat on the floor, body upright, one foot limb fixed
    end = w[-1]
    assert fixed[-1].sum() == 1
    assert np.allclose(end[0, :3, 1], [0, 1, 0], atol=1e-9)
    for side in "lr":
        assert np.abs(_sole(arrays, "a", side)[-1, 1:, 1]).max() < 1e-9  # heel, ball, toe
    li, ri = _limb(arrays, "a", "l_foot"), _limb(arrays, "a", "r_foot")
    assert np.hypot(*(end[li, :3, 3] - end[ri, :3, 3])[[0, 2]]) == pytest.approx(0.11, abs=1e-9)


@pytest.mark.parametrize("fraction", [0.25, 0.2, -0.6])
def test_compass_step_length_is_two_leg_lengths_times_sine_of_half_the_angle(world, fraction):
    world.create_actor("a", facing_deg=-90)  # facing +z
    arrays, _ = _swings(world, "a", [("walk_right_swing", fraction, 0.0, 0.0)], 4)
    moved = _body_xz(arrays, "a")[-1] - _body_xz(arrays, "a")[0]
    leg = 0.45 + 0.41  # femur + tibia, hip to ankle
    expected = 2 * leg * math.sin(math.radians(fraction * MAX_STRIDE_DEG / 2))
    assert expected == pytest.approx(step_length_m(fraction))
    assert moved == pytest.approx([0.0, expected], abs=1e-9)


@pytest.mark.parametrize("fraction,stage", [(1.0, 5), (0.5, 4), (0.3, 3)])
def test_a_human_swing_lands_on_its_heel_where_the_walker_predicts(world, fraction, stage):
    """The swing's heel strikes the floor at the planned frame, exactly; the walker's
    prediction of where the body comes to rest (forward kinematics of the planned frames with
    their fixes) is the simulation's to 1e-9 m; a full stride is a human step long."""
    from bas.skills.walking._kinematics import _Kinematics
    from bas.skills.walking._phases import frames_of

    a = world.create_actor("a", position=(0.5, 1.0), facing_deg=-90)  # facing +z
    kin = _Kinematics(a.figure, stage)
    targets = [swing_targets("r", fraction, 0.0, 0.0)]
    rest, _ = kin.swing_track("l", a.limb2world("l_foot"), a.angles.copy(), targets, 4)
    arrays, _ = _swings(world, "a", [("walk_right_swing", fraction, 0.0, 0.0)], stage)
    n, _, ic = frames_of(stage)
    heel = arrays["actor/a/world"][:, _limb(arrays, "a", "r_heel"), 1, 3]
    assert abs(heel[ic]) < 1e-12 and heel[1:ic].min() > 0.0
    assert _body_xz(arrays, "a")[-1] == pytest.approx(rest[0], abs=1e-9)
    moved = _body_xz(arrays, "a")[-1] - _body_xz(arrays, "a")[0]
    assert abs(moved[0]) < 1e-3  # the pelvis turns the hips: 0.11 (1 - cos 4 deg) aside
    if fraction == 1.0:  # a first step from standing (0.750 m measured; steady ones 0.637 m)
        assert 0.65 < moved[1] < 0.80


def test_turn_is_clamped_to_70_degrees_with_a_warning(world):
    world.create_actor("a")
    inv = world.run_skill("a", "walk_left_swing", 0.5, 0.0, -100.0)
    assert any("turn -100 clamped to -70" in w for w in inv.warnings)
    t = PoseTrack(world.fps)
    for s in world.run(inv.duration + 1):
        t.add(s)
    assert _heading(t.arrays(), "a") == pytest.approx(-70.0, abs=1e-6)


def test_human_candidates_predicted_in_one_batch_are_each_predicted_alone_to_the_bit(world):
    """The walker predicts a round of candidate human swings in one batch (their plans'
    heel strikes and their frames' forward kinematics): the same plans and the same tracks,
    bit for bit, as one candidate at a time, mid-walk and from standing."""
    from bas.skills.walking._kinematics import _Kinematics
    from bas.skills.walking._phases import HumanSwing, plan_swing, plan_swings

    a = world.create_actor("a", position=(0.5, 1.0), facing_deg=-90)
    kin = _Kinematics(a.figure, 5)
    cands = [(1.0, 0.0), (0.6, 20.0), (0.3, -35.0), (0.8, 10.0)]
    poses = [("l", a.limb2world("l_foot").copy(), a.angles.copy())]  # from standing
    world.run_skill("a", "walk_right_swing", 1.0, 0.0, 0.0)
    for _ in world.run(15):
        pass
    # on the right foot, the left one on its toes behind
    poses.append(("r", a.limb2world("r_foot").copy(), a.angles.copy()))
    for support, s2w, angles in poses:
        swing = "r" if support == "l" else "l"
        swings = [HumanSwing(swing, f, t) for f, t in cands]
        together = plan_swings(a.figure, angles, swings, 5, solve_trailing=False)
        for sw, plan in zip(swings, together):
            alone = plan_swing(a.figure, angles, sw, 5, solve_trailing=False)
            assert np.array_equal(plan.angles, alone.angles)
        targets = [swing_targets(swing, f, 0.0, t) for f, t in cands]
        assert all(isinstance(t, HumanSwing) for t in targets)
        rest, track = kin.swing_track(support, s2w, angles, targets, 4)
        for k, tg in enumerate(targets):
            r1, t1 = kin.swing_track(support, s2w, angles, [tg], 4)
            assert np.array_equal(rest[k], r1[0]) and np.array_equal(track[k], t1[0])


def test_default_stage_gives_a_human_pace():
    assert default_stage(25) == 5 and default_stage(50) == 10
    assert 1.0 <= walking_speed_mps(25) <= 1.6
    assert 1.0 <= walking_speed_mps(25, stage=4) <= 1.6
    k2 = compass_targets("r", 1.0, 0.0, 0.0)[1]  # the compass gait at heel strike
    assert k2[("r_femur", "Z")] == -k2[("l_femur", "Z")] == MAX_STRIDE_DEG / 2
    assert k2[("r_foot", "Z")] == -(k2[("r_femur", "Z")] + k2[("r_tibia", "Z")])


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
    assert 1.0 <= speed <= 1.6
    assert speed == pytest.approx(walking_speed_mps(25), rel=0.05)
    # the body height goes up and down once a step, by a human 3-5 cm (issue 19; the compass
    # gait's was 6.8 cm): its minima are at heel strike, its maxima at mid-stance
    y = arrays["actor/a/world"][steady, 0, 1, 3]
    assert 0.03 < y.max() - y.min() < 0.05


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
    # (two steady swings from standing put the rest point 1.274 m on: 0.326 m short)
    for near, frames, (lo, hi) in ((0.0, 50, (0.0, 0.06)), (0.35, 35, (0.06, 0.35))):
        w = default_world(25)
        w.create_actor("ann", position=(0.0, 0.0))
        arrays, done = _world_after(w, [("ann", "walk_to", "1.6,0", 0, 1.0, 300, "", near)])
        assert done["ann"].ok and done["ann"].frame == frames, (near, done["ann"].frame)
        assert lo <= np.hypot(*(_body_xz(arrays, "ann")[-1] - (1.6, 0.0))) < hi


def test_a_walker_follows_one_walking_ahead_without_a_detour(world):
    # bob starts behind ann, both going the same way: he follows, without planning round her.
    # He sets off just after her first swing (a first step from standing moves the body 0.51 m
    # in its swing, four fifths of a steady one: too slow to read as leading)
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
    w.world, w.stage = world, 8
    w.velocity = {"bob": np.array([1.5 / (_SWEEP_SWINGS * 3 * w.stage), 0.0])}
    sweep = w.actor_obstacle("bob")
    assert isinstance(sweep, Rect)
    np.testing.assert_allclose(sweep.center, (0.3, 0.0), atol=1e-12)
    np.testing.assert_allclose(sweep.half_size, (0.3 + bob.radius, bob.radius), atol=1e-12)


def test_a_walker_lets_one_walking_across_pass_rather_than_go_far_round(world):
    # ann is about to cross right in front of bob: going round the area she sweeps would be a
    # long detour, so bob stands for a swing (his very first plan waits) and then goes
    # straight on behind her (she starts 0.5 m off his line: her first step from standing,
    # 0.51 m, sweeps less than the compass gait's 0.59 m did from 0.6 m)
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
