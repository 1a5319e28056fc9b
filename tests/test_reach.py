"""Goal-directed reach (seed 4.3.6) and holding (4.3.7): the analytic solver, then the skills
read back from the pose track."""

import numpy as np
import pytest

from bas.export.track import PoseTrack
from bas.reach import (
    ArmChain,
    UnreachableGoal,
    arm_dofs,
    arm_forward,
    solve_reach,
    solve_reach_batch,
)
from bas.skeleton import SkeletonPool

SEED = 20240611


# -- the solver ------------------------------------------------------------------------------
def _random_arm_goals(fig, side, n, rng):
    """Goals made by the figure's own forward kinematics (SkeletonPool) of random arm
    configurations within the limits, with a random torso and body too so the shoulder frame
    is not the world's; reachable by construction."""
    ch = ArmChain.from_figure(fig, side)
    pool = SkeletonPool(fig)
    for _i in range(n):
        pool.add(np.eye(4))
    lim = ch.limits
    q = rng.uniform(lim[:, 0], lim[:, 1], size=(n, 6))
    for name in ("torso", "body"):
        k = fig.limb_index(name)
        lo = np.maximum(fig.limits[k, :, 0], -40.0)
        hi = np.minimum(fig.limits[k, :, 1], 40.0)
        pool.angles[:, k] = rng.uniform(lo, hi, size=(n, 3)) * fig.has_dof[k]
    _set_arm(pool, ch, q)
    pool.solve()
    return pool, ch, pool.tip[:, ch.limbs[2]].copy(), q


def _set_arm(pool, ch, q):
    arm, bic, hand = ch.limbs
    pool.angles[:, arm] = q[:, :3]
    pool.angles[:, bic, 2] = q[:, 3]
    pool.angles[:, hand, 0] = q[:, 4]
    pool.angles[:, hand, 2] = q[:, 5]


@pytest.mark.parametrize("side", ["r", "l"])
def test_fk_of_ik_reaches_1000_random_goals_within_limits(human, side):
    rng = np.random.default_rng(SEED)
    pool, ch, goals, _ = _random_arm_goals(human, side, 1000, rng)
    rest = pool.angles.copy()
    rest[:, list(ch.limbs)] = 0.0  # start from a hanging arm
    b = solve_reach_batch(human, pool.limb2world[:, ch.parent], goals, side, rest)
    assert b.ok.all(), [r for r in b.reason if r][:3]
    # Check with the figure's forward kinematics, not the solver's own.
    _set_arm(pool, ch, b.angles)
    pool.solve()
    err = np.linalg.norm(pool.tip[:, ch.limbs[2]] - goals, axis=1)
    assert np.mean(err <= 1e-3) >= 0.99
    assert err.max() <= 5e-3
    np.testing.assert_allclose(err, b.tip_error_m, atol=1e-9)
    lim = ch.limits
    assert (b.angles >= lim[:, 0]).all() and (b.angles <= lim[:, 1]).all()


def test_batch_matches_scalar(human):
    rng = np.random.default_rng(SEED + 1)
    pool, ch, goals, _ = _random_arm_goals(human, "r", 40, rng)
    b = solve_reach_batch(human, pool.limb2world[:, ch.parent], goals, "r")
    for i in range(len(goals)):
        s = solve_reach(human, pool.limb2world[i, ch.parent], goals[i], "r")
        assert s.ok == b.ok[i]
        np.testing.assert_allclose(s.vector("r"), b.angles[i], atol=1e-9)


def test_hand_worked_reach_straight_ahead(human):
    # The fully stretched arm pointing forward (+x) at shoulder height: arm Z = 90, the rest 0.
    ch = ArmChain.from_figure(human, "r")
    shoulder = np.eye(4)
    shoulder[:3, 3] = (0.0, 1.5, 0.18)
    joint = shoulder[:3, 3] + ch.joint_offset
    sol = solve_reach(human, shoulder, joint + (0.75, 0.0, 0.0), "r")
    assert sol.ok and sol.tip_error_m < 1e-12
    np.testing.assert_allclose(sol.vector("r"), [0, 0, 90, 0, 0, 0], atol=1e-9)
    # a quarter turn to the right side (+z): arm Y = -90 about the hanging arm's axis
    sol = solve_reach(human, shoulder, joint + (0.0, 0.0, 0.75), "r")
    # (at full stretch the elbow's arccos turns rounding into ~1e-6 degrees)
    np.testing.assert_allclose(sol.vector("r"), [0, -90, 90, 0, 0, 0], atol=1e-5)


def test_beyond_the_stretched_arm_is_refused(human):
    ch = ArmChain.from_figure(human, "r")
    shoulder = np.eye(4)
    joint = shoulder[:3, 3] + ch.joint_offset
    sol = solve_reach(human, shoulder, joint + (0.0, -0.4, 0.65), "r")  # 0.763 m > 0.75 m
    assert not sol.ok and sol.angles == {}
    assert "beyond the fully stretched arm (0.750 m)" in sol.reason
    with pytest.raises(UnreachableGoal, match="unreachable"):
        sol.require()


def test_goal_behind_the_back_breaks_the_limits_and_says_which(human):
    ch = ArmChain.from_figure(human, "r")
    joint = ch.joint_offset
    sol = solve_reach(human, np.eye(4), joint + (-0.6, 0.0, 0.0), "r")
    assert not sol.ok
    assert "within the joint limits" in sol.reason and "deg, outside [" in sol.reason


def test_open_wing_is_kept_then_closed(human):
    # A goal the hanging arm (X = 0) reaches: with the arm already abducted 30 deg the wing is
    # kept; with 80 deg it is closed to the 45 deg heuristic.
    ch = ArmChain.from_figure(human, "r")
    goal = ch.joint_offset + (0.35, -0.35, 0.15)
    for x, expect in ((-30.0, -30.0), (-80.0, -45.0)):
        cur = {("r_arm", "X"): x}
        sol = solve_reach(human, np.eye(4), goal, "r", cur)
        assert sol.ok and sol.angles[("r_arm", "X")] == pytest.approx(expect)


def test_tool_point_and_alignment(human):
    # Put a point 10 cm beside the hand's tip on the goal, with the hand's X axis turned up.
    ch = ArmChain.from_figure(human, "r")
    goal = ch.joint_offset + (0.45, -0.3, 0.1)
    tool = ch.hand_tip + (0.0, 0.0, 0.1)
    sol = solve_reach(human, np.eye(4), goal, "r", tool=tool, align=((1, 0, 0), (0, 1, 0)))
    assert sol.ok and sol.tip_error_m < 1e-9
    fk = arm_forward(ch, np.eye(4), sol.vector("r"), tool)
    np.testing.assert_allclose(fk["tip"], goal, atol=1e-9)
    assert sol.align_error_deg < 1.0
    assert np.degrees(np.arccos(fk["hand"][1, 0])) == pytest.approx(sol.align_error_deg, abs=1e-6)


@pytest.mark.parametrize("side", ["r", "l"])
def test_the_aligned_start_is_the_best_aligned_grid_configuration(human, side):
    # solve_reach(align=...) starts from the grid configuration whose hand axis is nearest
    # the world axis (+0.02 per degree of wing change): the same choice as the misalignment
    # of every feasible configuration measured by the arm's forward kinematics.
    from bas.reach._align import _best_aligned
    from bas.reach._chain import _joint2world
    from bas.reach._solve import _HAND_GRIDS, _X_STEP_DEG, _candidates, _x_candidates

    rng = np.random.default_rng(SEED + 7)
    pool, ch, goals, _ = _random_arm_goals(human, side, 4, rng)
    shoulder = human.limb_index(f"{side}_shoulder")
    for i, goal in enumerate(goals):
        p2w = pool.limb2world[i, shoulder]
        axis_hand, axis_world = rng.normal(size=3), rng.normal(size=3)
        start = np.array([10.0, 0.0, 0.0, 0.0, 5.0, -5.0])
        got = _best_aligned(ch, p2w, goal, None, axis_hand, axis_world, start)
        j2w = _joint2world(ch, p2w)
        g = (j2w[:3, :3].T @ (goal - j2w[:3, 3]))[None]
        xs = _x_candidates(ch, start[:1], _X_STEP_DEG)
        hands = np.concatenate([start[None, 4:6], np.zeros((1, 2)), _HAND_GRIDS[-1]])[None]
        ang, excess, _ = _candidates(ch, g, xs, hands, ch.hand_tip)
        ang = ang.reshape(-1, 6)[excess.reshape(-1) <= 1e-7]
        fk = arm_forward(ch, p2w, ang)
        a = fk["hand"][:, :3, :3] @ (axis_hand / np.linalg.norm(axis_hand))
        cos = np.clip(a @ (axis_world / np.linalg.norm(axis_world)), -1.0, 1.0)
        cost = np.degrees(np.arccos(cos)) + 0.02 * np.abs(ang[:, 0] - start[0])
        mine = np.flatnonzero(np.all(ang == got, axis=1))
        assert mine.size, "the choice is one of the feasible grid configurations"
        fk_cost = cost[mine[0]]
        assert fk_cost == pytest.approx(cost.min(), abs=1e-9)
        np.testing.assert_allclose(fk["tip"][mine[0]], goal, atol=1e-9)


def test_dofs_order():
    assert arm_dofs("left")[3] == ("l_biceps", "Z")


# -- the skills, read from the pose track ----------------------------------------------------
def _bar(world):
    c = world.cast
    c.create_prop("table", "table", (0.8, 0.75, 0.8), position=(0.9, 0.2))
    c.create_prop("glass", "glass", (0.07, 0.12, 0.07), position=(0.62, 0.25), height=0.75)
    c.create_prop("counter", "counter", (0.6, 1.0, 2.0), position=(0.2, -2.2))
    return c


class _Run:
    def __init__(self, world):
        self.world = world
        self.track = PoseTrack(world.fps)
        self.done = []
        world.listeners.append(self.done.append)

    def until(self, inv, limit=1500):
        for s in self.world.run(limit):
            self.track.add(s)
            if any(c.process == inv.process for c in self.done):
                break
        return next(c for c in self.done if c.process == inv.process)

    def idle(self, frames):
        for s in self.world.run(frames):
            self.track.add(s)


def _centre(world_m, size):
    return (world_m @ np.array([0.0, size[1] / 2.0, 0.0, 1.0]))[:3]


def test_pick_up_carry_and_put_down_on_a_counter(world):
    c = _bar(world)
    world.create_actor("ann", position=(0.0, 0.0))
    run = _Run(world)
    got = run.until(world.run_skill("ann", "pick_up", "glass", frames=15))
    assert got.ok, got.reason
    assert world.cast.actors["ann"].holding == {"r_hand": "glass"}
    got = run.until(world.run_skill("ann", "put_down", "glass", "counter"))
    assert got.ok, got.reason
    run.idle(10)
    tr = run.track.arrays()
    held = tr["prop/glass/held_by"]
    frames = np.flatnonzero(held != "")
    assert set(held[frames]) == {"ann/r_hand"}
    g0, g1 = frames[0], frames[-1]
    assert np.all(held[g0 : g1 + 1] == "ann/r_hand")  # one grasp, one release
    limbs = list(tr["actor/ann/limbs"])
    h = limbs.index("r_hand")
    hand = tr["actor/ann/world"][:, h]
    glass = tr["prop/glass/world"]
    # at the grasp frame the hand's tip is at the glass
    assert np.linalg.norm(tr["actor/ann/tip"][g0, h] - _centre(glass[g0], (0, 0.12, 0))) < 0.02
    # held: the glass keeps its pose relative to the hand (equation 4), though the hand moved
    rel = np.linalg.inv(hand[g0 : g1 + 1]) @ glass[g0 : g1 + 1]
    np.testing.assert_allclose(rel, np.broadcast_to(rel[0], rel.shape), atol=1e-9)
    assert np.ptp(hand[g0 : g1 + 1, :3, 3], axis=0).max() > 0.5  # it was carried somewhere
    # before the grasp the glass stood still on the table
    np.testing.assert_allclose(glass[:g0], np.broadcast_to(glass[0], glass[:g0].shape), atol=0)
    # released: it rests on the counter's top, inside its footprint, upright, and stays
    after = glass[g1 + 1 :]
    assert len(after) >= 10 and set(held[g1 + 1 :]) == {""}
    np.testing.assert_allclose(after, np.broadcast_to(after[0], after.shape), atol=0)
    counter = c.props["counter"]
    assert after[0][1, 3] == pytest.approx(counter.top_height, abs=1e-6)
    local = np.linalg.inv(counter.prop2world) @ after[0][:, 3]
    assert abs(local[0]) <= 0.3 - 0.035 and abs(local[2]) <= 1.0 - 0.035
    assert np.degrees(np.arccos(after[0][1, 1])) < 5.0


def test_put_on_a_table_rests_at_the_top(world):
    c = _bar(world)
    world.create_actor("ann", position=(0.0, 0.0))
    run = _Run(world)
    assert run.until(world.run_skill("ann", "pick_up", "glass")).ok
    assert run.until(world.run_skill("ann", "put_down", "glass", "table")).ok
    g = c.props["glass"]
    assert g.held_by is None and world.cast.actors["ann"].holding == {}
    assert g.prop2world[1, 3] == pytest.approx(c.props["table"].top_height, abs=1e-6)
    u, w = (np.linalg.inv(c.props["table"].prop2world) @ g.prop2world[:, 3])[[0, 2]]
    assert np.hypot(u, w) <= 0.4


def test_lean_when_just_beyond_the_arm(world):
    world.create_actor("ann", position=(0.0, 0.0))
    run = _Run(world)
    goal = np.array([0.8, 1.3, 0.36])  # 0.82 m from the right shoulder joint, the arm 0.75 m
    inv = world.run_skill("ann", "reach", "0.8,1.3,0.36", frames=10)
    assert run.until(inv).ok
    a = world.cast.actors["ann"]
    assert a.angles[a.figure.limb_index("torso"), 2] < -5.0  # leaned forward
    assert np.hypot(*a.position()) < 1e-9  # without a step
    assert np.linalg.norm(a.tip("r_hand") - goal) < 1e-6


def test_turn_then_reach_a_goal_behind(world):
    world.create_actor("ann", position=(0.0, 0.0), facing_deg=180.0)  # faces -x
    run = _Run(world)
    got = run.until(world.run_skill("ann", "reach", "0.45,1.1,0.2"))
    assert got.ok, got.reason
    a = world.cast.actors["ann"]
    assert abs(a.heading_deg()) < 30.0
    assert np.linalg.norm(a.tip("r_hand") - (0.45, 1.1, 0.2)) < 1e-6


def test_walk_when_far_and_the_arm_does_not_swing_while_carrying(world):
    c = _bar(world)
    c.props["table"].prop2world[[0, 2], 3] = (3.0, 1.0)
    c.props["glass"].prop2world[[0, 2], 3] = (2.7, 1.0)
    world.create_actor("ann", position=(0.0, 0.0))
    run = _Run(world)
    assert run.until(world.run_skill("ann", "pick_up", "glass")).ok
    a = world.cast.actors["ann"]
    assert np.hypot(*(a.position() - (0.0, 0.0))) > 1.5  # it walked
    start = len(run.track.frames)
    got = run.until(world.run_skill("ann", "walk_to", "0,0"))
    assert got.ok, got.reason
    tr = run.track.arrays()
    limbs = list(tr["actor/ann/limbs"])
    ang = tr["actor/ann/angles"][start:]
    arm = limbs.index("r_arm")
    np.testing.assert_allclose(ang[:, arm], np.broadcast_to(ang[0, arm], ang[:, arm].shape))
    assert np.ptp(ang[:, limbs.index("l_arm"), 2]) > 5.0  # the free arm swings


def test_unreachable_goal_fails_with_a_reason(world):
    world.cast.create_prop("cup", "glass", (0.07, 0.1, 0.07), position=(0.5, 0.0))  # floor
    world.create_actor("ann", position=(0.0, 0.0))
    run = _Run(world)
    got = run.until(world.run_skill("ann", "pick_up", "cup"))
    assert not got.ok
    assert "unreachable" in got.reason and "leaning 50 deg" in got.reason
    assert world.cast.props["cup"].held_by is None


def test_give_hands_over_and_the_receiver_reaches_too(world):
    _bar(world)
    world.create_actor("ann", position=(0.0, 0.0))
    world.create_actor("bob", position=(0.0, -2.0), facing_deg=-90.0)
    run = _Run(world)
    assert run.until(world.run_skill("ann", "pick_up", "glass")).ok
    got = run.until(world.run_skill("ann", "give", "glass", "bob"))
    assert got.ok, got.reason
    run.idle(30)
    assert world.cast.actors["bob"].holding == {"r_hand": "glass"}
    assert world.cast.actors["ann"].holding == {}
    tr = run.track.arrays()
    held = tr["prop/glass/held_by"]
    k = int(np.flatnonzero(held == "bob/r_hand")[0])
    assert held[k - 1] == "ann/r_hand"  # straight from hand to hand
    limbs = list(tr["actor/bob/limbs"])
    h = limbs.index("r_hand")
    bob_hand = tr["actor/bob/world"][k:, h]
    glass = tr["prop/glass/world"][k:]
    # at the hand-over both hands are at the glass
    centre = _centre(glass[0], (0, 0.12, 0))
    assert np.linalg.norm(tr["actor/bob/tip"][k, h] - centre) < 0.02
    rel = np.linalg.inv(bob_hand) @ glass
    np.testing.assert_allclose(rel, np.broadcast_to(rel[0], rel.shape), atol=1e-9)
    # bob moved his arm (reached, then carried) while holding
    assert np.ptp(tr["actor/bob/angles"][:, limbs.index("r_arm"), 2]) > 10.0


def test_bad_parameters_are_skill_errors(world):
    from bas.motion import SkillError

    _bar(world)
    world.create_actor("ann")
    with pytest.raises(SkillError, match="did you mean glass"):
        world.run_skill("ann", "pick_up", "glas")
    with pytest.raises(SkillError, match="does not hold"):
        world.run_skill("ann", "put_down", "glass", "table")
    with pytest.raises(SkillError, match="arm must be"):
        world.run_skill("ann", "reach", "glass", "middle")


def _spy_skills(world):
    """The names of every skill run on the world from now on, sub-skills included."""
    calls = []
    run_skill = world.run_skill

    def spy(actor, skill, *args, **kwargs):
        calls.append(skill)
        return run_skill(actor, skill, *args, **kwargs)

    world.run_skill = spy
    return calls


def test_far_goal_behind_is_walked_to_at_once_arriving_facing_it(world):
    # a glass on a counter 4 m behind the actor: no turn in place first, none at the counter
    c = world.cast
    c.create_prop("counter", "counter", (3.0, 1.05, 0.6), position=(-4.0, 0.0), facing_deg=90)
    c.create_prop("glass", "glass", (0.07, 0.12, 0.07), position=(-3.85, 0.5), height=1.05)
    world.create_actor("ann", position=(0.0, 0.0))  # faces +x, away from the counter
    run = _Run(world)
    calls = _spy_skills(world)
    glass = c.props["glass"].position.copy()
    got = run.until(world.run_skill("ann", "pick_up", "glass"))
    assert got.ok, got.reason
    assert "walk_to" in calls and "turn_to" not in calls
    a = world.cast.actors["ann"]
    assert a.holding == {"r_hand": "glass"}
    to_glass = glass - a.position()
    facing = np.degrees(np.arctan2(-to_glass[1], to_glass[0]))
    assert abs((a.heading_deg() - facing + 180) % 360 - 180) <= 20.0


def test_stand_point_keeps_clear_of_chairs_and_of_other_actors(world):
    c = world.cast
    c.create_prop("table", "table", (0.9, 0.75, 0.9), position=(2.0, 0.0))
    # a chair at the table right where the place nearest the counter would be
    c.create_prop("chair", "chair", (0.45, 0.9, 0.45), position=(1.5, -0.65))
    c.create_prop("counter", "counter", (3.0, 1.05, 0.6), position=(0.0, -3.0))
    c.create_prop("glass", "glass", (0.07, 0.12, 0.07), position=(0.0, -2.85), height=1.05)
    world.create_actor("bob", position=(-0.45, -2.3), facing_deg=90)  # beside the glass
    world.create_actor("ann", position=(0.0, 0.0))
    run = _Run(world)
    got = run.until(world.run_skill("ann", "pick_up", "glass"))
    assert got.ok, got.reason
    ann, bob = world.cast.actors["ann"], world.cast.actors["bob"]
    assert np.hypot(*(ann.position() - bob.position())) > ann.radius + bob.radius
    got = run.until(world.run_skill("ann", "put_down", "glass", "table"))
    assert got.ok, got.reason  # the place in front of the table is not inside the chair
    chair = c.props["chair"]
    assert np.hypot(*(ann.position() - chair.position)) > chair.radius + ann.radius
    assert c.props["glass"].prop2world[1, 3] == pytest.approx(c.props["table"].top_height)


def test_the_lean_before_walking_stops_at_the_torsos_limit(world):
    # a torso already 5 degrees short of its forward limit gains only those 5 degrees of
    # reach by leaning: a goal 1 cm beyond that is walked to, not leaned for
    from bas.skills.approach import _beyond_lean, parent_pose_leaning

    a = world.create_actor("ann", position=(0.0, 0.0))
    fig = a.figure
    ti = fig.limb_index("torso")
    lo = float(fig.limits[ti, 2, 0])
    a.pool.angles[a.row, ti, 2] = lo + 5.0
    a.pool.solve()
    chain = ArmChain.from_figure(fig, "r")
    joint = (a.limb2world(fig.names[chain.parent]) @ np.append(chain.joint_offset, 1.0))[:3]
    leaned = parent_pose_leaning(a, chain, "torso", [lo])[0]
    gain = float(np.linalg.norm((leaned @ np.append(chain.joint_offset, 1.0))[:3] - joint))
    far = chain.stretched_length(None) + gain + 0.01
    assert _beyond_lean(a, chain, joint, joint + np.array([far, 0.0, 0.0]), None)
    assert not _beyond_lean(a, chain, joint, joint + np.array([far - 0.02, 0.0, 0.0]), None)
