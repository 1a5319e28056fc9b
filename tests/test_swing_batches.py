"""The swings' batched work (issue 17): ``SkillContext.bends`` against that many ``bend``
calls, and the predictions' memo shared across walkers against the prediction made afresh."""

import numpy as np
import pytest

from bas.claims import Claim, whole_figure
from bas.errors import SkillError
from bas.motion import Process
from bas.procedural import SkillContext


def _context(world, name="a", claim=None):
    a = world.create_actor(name)
    proc = Process(1, "test", name, 0)
    a.motion.processes[1] = proc
    a.motion.claims.grant(1, "test", claim or whole_figure(a.figure))
    return a, proc, SkillContext(world, a, proc, 3)


def _moves(actor):
    """Every bend scheduled, in order: a "bends" move as its bends one after the other."""
    out = []
    for m in actor.motion.moves:
        if m.kind == "bends":
            for li, ai, t in zip(*(x.tolist() for x in m.dofs)):
                out.append(
                    (m.start, "bend", m.process, li, ai, np.float64(t).tobytes(), m.duration)
                )
        else:
            t = np.float64(m.target).tobytes()
            out.append((m.start, m.kind, m.process, m.limb, m.axis, t, m.duration))
    return out


DOFS = [("r_femur", "Z"), ("r_tibia", "z"), ("l_foot", "X"), ("body", "Y"), ("r_toe", "Z")]


def test_bends_are_that_many_bends_to_the_bit(world):
    """The same moves (start, DOF, clamped target to the bit, duration, in order), the same
    warnings for the clamped ones, the same end of the process; a signed zero stays as
    bend's scalar clamp leaves it."""
    a1, p1, c1 = _context(world, "a")
    a2, p2, c2 = _context(world, "b")
    fig = a1.figure
    lo_toe = fig.limits[fig.index["r_toe"], 2, 0]
    values = [-300.0, -0.0, 0.1 + 0.2, 12.5, float(lo_toe) - 1e-9]
    for c in (c1, c2):
        c.start(2)
    for (limb, axis), v in zip(DOFS, values):
        c1.bend(limb, axis, v, 4)
    c2.bends(DOFS, values, 4)
    assert _moves(a1) and _moves(a1) == _moves(a2)
    assert p1.warnings == p2.warnings and len(p1.warnings) == 2
    assert p1.last_move_end == p2.last_move_end == 3 + 2 + 4
    (one,) = a2.motion.moves  # one move holds them all
    assert one.kind == "bends" and len(one.dofs[0]) == len(DOFS)
    knee = one.dofs[2][DOFS.index(("r_tibia", "z"))]
    assert knee == 0.0 and np.signbit(knee)  # at the knee's limit 0, as bend's -0.0
    # a DOF named twice: bend moves, one each, the later one replacing the earlier
    c2.bends([("r_femur", "Z"), ("r_femur", "Z")], [1.0, 2.0], 1)
    assert [m.kind for m in a2.motion.moves].count("bend") == 2


def test_a_gesture_taken_over_drops_its_dof_from_a_bends_move(world):
    a, _, ctx = _context(world)
    fig = a.figure
    ctx.bends(DOFS[:3], [1.0, 2.0, 3.0], 2)
    a.motion.drop_moves(1, fig.index["r_tibia"], 2)
    assert [(m[3], m[4]) for m in _moves(a)] == [
        (fig.index["r_femur"], 2),
        (fig.index["l_foot"], 0),
    ]
    a.motion.drop_moves(1, fig.index["r_femur"], 2)
    a.motion.drop_moves(1, fig.index["l_foot"], 0)
    assert a.motion.moves == []


def test_pool_bends_are_that_many_pool_bends_to_the_bit(human):
    """``SkeletonPool.bends`` against one ``bend`` per DOF, from DOFs at rest, bending
    half-way, at the end of their bend and past it, of zero duration, with random numbers."""
    from bas.skeleton import SkeletonPool

    rng = np.random.default_rng(17)
    for _ in range(60):
        pools = [SkeletonPool(human), SkeletonPool(human)]
        for p in pools:
            p.add(np.eye(4))
        state = rng.normal(size=(len(human.names), 3)) * 40.0
        for p in pools:
            p.angles[0] = state
        limbs, axes = np.divmod(rng.permutation(len(human.names) * 3)[:20], 3)
        for li, ai in zip(limbs[:12].tolist(), axes[:12].tolist()):  # bends running before
            t0 = int(rng.integers(0, 10))
            target, duration = float(rng.normal() * 50.0), int(rng.integers(0, 6))
            for p in pools:
                p.bend(0, li, ai, target, t0, duration)
        start, duration = int(rng.integers(0, 14)), int(rng.integers(0, 4))
        targets = rng.normal(size=len(limbs)) * 60.0
        for li, ai, t in zip(limbs.tolist(), axes.tolist(), targets.tolist()):
            pools[0].bend(0, li, ai, t, start, duration)
        pools[1].bends(0, limbs, axes, targets, start, duration)
        for name in ("bend_from", "bend_to", "bend_t0", "bend_t1", "bending", "angles"):
            assert getattr(pools[0], name).tobytes() == getattr(pools[1], name).tobytes(), name


@pytest.mark.parametrize(
    "dofs, message",
    [
        ([("r_femur", "Z"), ("nose", "X")], "nose"),
        ([("r_femur", "Z"), ("r_tibia", "X")], "has no X DOF"),
        ([("r_femur", "W")], "unknown axis"),
    ],
)
def test_bends_refuse_what_bend_refuses_and_schedule_nothing(world, dofs, message):
    a, _, ctx = _context(world)
    with pytest.raises(SkillError, match=message):
        ctx.bends(dofs, [1.0] * len(dofs), 1)
    assert a.motion.moves == []


def test_bends_refuse_a_dof_outside_the_claim_and_a_negative_duration(world):
    a, _, ctx = _context(world, claim=Claim.of([("r_femur", "Z")]))
    with pytest.raises(SkillError, match="outside its claim"):
        ctx.bends([("r_femur", "Z"), ("r_tibia", "Z")], [1.0, 2.0], 1)
    with pytest.raises(SkillError, match="duration must be >= 0"):
        ctx.bends([("r_femur", "Z")], [1.0], -1)
    assert a.motion.moves == []
    ctx.bends([], [], 1)  # nothing to bend
    assert a.motion.moves == []


def test_bends_want_one_angle_for_each_dof_and_take_lists_and_arrays(world):
    a, _, ctx = _context(world)
    for dofs, angles in (([("r_femur", "Z"), ("r_tibia", "Z")], [10.0]), (DOFS[:1], [1.0, 2.0])):
        with pytest.raises(SkillError, match=r"bends: \d DOF\(s\) but \d angle\(s\)"):
            ctx.bends(dofs, angles, 2)
    assert a.motion.moves == []
    b, _, listed = _context(world, "b")
    c, _, arrays = _context(world, "c")
    listed.bends([["r_femur", "Z"], ["r_tibia", "Z"]], [10.0, -20.0], 2)
    arrays.bends(np.array([["r_femur", "Z"], ["r_tibia", "Z"]]), np.array([10.0, -20.0]), 2)
    assert _moves(b) == _moves(c) and len(_moves(b)) == 2


def _walking_pose(world):
    """An actor mid-walk (the left foot fixed, rolling flat after a swing with human phases)."""
    a = world.create_actor("w", position=(0.5, 1.0), facing_deg=-90)
    world.run_skill("w", "walk_right_swing", 1.0, 0.0, 0.0)
    for _ in world.run(15):
        pass
    return a


def _candidates(side, twist):
    from bas.skills.walking._gait import swing_targets

    human = [swing_targets(side, f, 0.0, t, twist) for f, t in ((0.9, 0.0), (0.5, 12.0))]
    ball = [swing_targets(side, 0.0, 0.0, t, twist) for t in (30.0, -45.0)]
    compass = [swing_targets(side, f, 0.0, t, twist) for f, t in ((0.2, 5.0), (-0.3, 0.0))]
    return human, ball, compass


@pytest.mark.parametrize("walking", [False, True])
def test_a_prediction_from_the_shared_memo_is_the_prediction_made_afresh(world, walking):
    """Two walkers in the same pose but standing elsewhere: the second's prediction, which
    takes the pose-only parts from the first's (:data:`_kinematics._SHARED`), is to the bit
    what it is with the memo emptied first; for swings with human phases, turns on the ball
    and compass swings (from standing and, rolling flat, mid-walk)."""
    from bas.geometry import yaw_deg_of
    from bas.skills.walking import _kinematics
    from bas.skills.walking._gait import _wrap

    a = _walking_pose(world) if walking else world.create_actor("w")
    side = "l" if walking else "r"
    s = "r" if side == "l" else "l"
    kin = _kinematics._Kinematics(a.figure, 5)
    s2w = a.limb2world(f"{s}_foot")
    twist = _wrap(yaw_deg_of(s2w) - a.heading_deg())
    moved = s2w.copy()
    moved[:3, 3] += (3.25, 0.0, -1.5)  # another walker, the same pose, elsewhere
    for targets in _candidates(side, twist):
        _kinematics._SHARED.clear()
        first = kin.swing_track(s, s2w, a.angles.copy(), targets, 4)
        kept = dict(_kinematics._SHARED._values)
        assert len(kept) == 1
        hit = kin.swing_track(s, moved, a.angles.copy(), targets, 4)
        assert _kinematics._SHARED._values == kept  # taken from the memo
        _kinematics._SHARED.clear()
        fresh = kin.swing_track(s, moved, a.angles.copy(), targets, 4)
        for x, y in zip(hit, fresh):
            assert x.tobytes() == y.tobytes()
        assert not np.array_equal(first[1], hit[1])  # it does stand elsewhere


def test_the_swing_made_from_its_predicted_plan_is_the_plan_alone_to_the_bit(world):
    """``plan_swing`` of a swing the walker predicted (its row of the prediction's batch, the
    trailing leg solved on a copy) and of the same swing made again from the same pose (the
    memo of swings made) is to the bit the plan of that swing alone with the trailing solve;
    the prediction's batch is not written to."""
    from bas.skills.walking import _phases
    from bas.skills.walking._phases import HumanSwing, plan_batch, plan_swing

    a = _walking_pose(world)
    angles = a.angles.copy()
    swings = [HumanSwing("l", 0.8, 10.0), HumanSwing("l", 0.45, -5.0)]
    _phases._PREDICTED.clear()
    _phases._MADE.clear()
    alone, _, ic = plan_batch(a.figure, angles, [swings[0]], 5, solve_trailing=True)
    batch, _, _ = plan_batch(a.figure, angles, swings, 5, solve_trailing=False)
    before = batch.copy()
    made = plan_swing(a.figure, angles, swings[0], 5)
    assert made.angles.tobytes() == alone[0].tobytes()
    assert not np.array_equal(made.angles[ic + 1 :], batch[0, ic + 1 :])  # the solve ran
    assert batch.tobytes() == before.tobytes()
    again = plan_swing(a.figure, angles, swings[0], 5)
    assert again.angles.tobytes() == alone[0].tobytes()
    assert plan_swing(a.figure, angles, swings[1], 5).angles.tobytes() == (
        plan_batch(a.figure, angles, [swings[1]], 5)[0][0].tobytes()
    )


def test_a_ball_turn_made_from_its_predicted_row_is_the_turn_planned_alone(world):
    """``planned_ball_turn`` after a prediction's batch takes that batch's row (read-only, not
    planned again), to the bit the turn planned alone; a turn not predicted is planned."""
    from bas.skills.walking import _ballturn
    from bas.skills.walking._ballturn import plan_ball_turns, planned_ball_turn
    from bas.skills.walking._gait import BallTurn

    a = _walking_pose(world)
    angles = a.angles.copy()
    turns = [BallTurn("l", 40.0), BallTurn("l", -25.0), BallTurn("l", 65.0)]
    _ballturn._PLANNED.clear()
    alone = plan_ball_turns(a.figure, angles, [turns[1]], 5)[0].copy()
    batch = plan_ball_turns(a.figure, angles, turns, 5)
    got = planned_ball_turn(a.figure, angles, turns[1], 5)
    assert got.base is batch or got.base is batch.base  # the prediction's row
    assert got.tobytes() == alone.tobytes() and not got.flags.writeable
    _ballturn._PLANNED.clear()
    fresh = planned_ball_turn(a.figure, angles, BallTurn("l", -25.0), 5)
    assert fresh.tobytes() == alone.tobytes()


def test_the_memo_forgets_its_oldest_groups_whole():
    from bas.skills.walking._memo import Memo

    m = Memo(2)
    m.put_all(["a", "b"], [1, 2])
    m.put("c", 3)
    assert (m.get("a"), m.get("b"), m.get("c")) == (1, 2, 3)
    m.put("d", 4)  # the first group goes, both its keys
    assert (m.get("a"), m.get("b"), m.get("c"), m.get("d")) == (None, None, 3, 4)
    m.clear()
    assert m.get("c") is None


def test_the_memo_makes_the_arrays_it_keeps_read_only():
    from bas.skills.walking._memo import Memo

    m = Memo(4)
    value = (np.zeros(2), [np.ones((2, 2)), (np.arange(3.0), 5)], "name")
    m.put("k", value)
    for a in (value[0], value[1][0], value[1][1][0]):
        with pytest.raises(ValueError, match="read-only"):
            a[0] = 1.0
