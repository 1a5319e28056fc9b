"""The walker's swing prediction in batches (issue 17): the batched interpolation and plans
against numpy's scalar path and one swing at a time, to the bit."""

import numpy as np
import pytest

from bas.skills.walking._phases import (
    HumanSwing,
    _ramps,
    frames_of,
    interp_rows,
    plan_batch,
    plan_swing,
)


def test_interp_rows_is_numpys_interp_row_by_row_to_the_bit():
    rng = np.random.default_rng(17)
    for trial in range(400):
        n = int(rng.integers(2, 30))
        m = int(rng.integers(2, 6))
        xp = np.sort(rng.choice(n, size=m, replace=True))  # repeated keys too
        fp = rng.normal(size=(3, m)) * 10.0 ** rng.uniform(-3, 3)
        # frames before the first key, between keys, on keys and past the last; fractions
        x = np.arange(-1, n + 3, dtype=float) if trial % 2 else np.linspace(-1.0, n + 1.0, 17)
        want = np.stack([np.interp(x, xp, row) for row in fp])
        assert np.array_equal(interp_rows(x, xp, fp), want)


def test_ramps_together_are_each_ramp_alone_by_numpy_to_the_bit():
    rng = np.random.default_rng(22)
    n, k = 15, 4
    ramps = [
        [(0, 1.5), (7, rng.normal(size=k)), (13, -2.0)],
        [(0, rng.normal(size=k)), (5, 0.25)],
        [(0, 0.0), (3, 0.0), (3, rng.normal(size=k)), (10, 4.0), (15, rng.normal(size=k))],
        [(13, rng.normal(size=k)), (15, 0.0)],  # the first key after frame 0
    ]
    got = _ramps(n, k, ramps)
    assert got.shape == (k, len(ramps), n + 1)
    for r, keys in enumerate(ramps):
        xp = [f for f, _ in keys]
        for row in range(k):
            fp = [float(np.broadcast_to(v, (k,))[row]) for _, v in keys]
            assert np.array_equal(got[row, r], np.interp(np.arange(n + 1), xp, fp))


def _mid_walk(world):
    a = world.create_actor("a", position=(0.5, 1.0), facing_deg=-90)
    standing = a.angles.copy()
    world.run_skill("a", "walk_right_swing", 1.0, 0.0, 0.0)
    for _ in world.run(15):
        pass
    return a, standing, a.angles.copy()


@pytest.mark.parametrize("stage", [3, 5, 7])
def test_a_batch_of_swings_plans_each_as_alone_to_the_bit(world, stage):
    """K swings planned in one array computation: each the plan of that swing alone (K = 1),
    bit for bit, from standing (the first step's level foot) and mid-walk, with strides short
    enough that the ankle's strike is solved again for some of them and not for others."""
    a, standing, walking = _mid_walk(world)
    params = [(1.0, 0.0), (0.3, 20.0), (0.45, -35.0), (0.8, 10.0), (1.3, 0.0), (0.35, 70.0)]
    for side, angles in (("r", standing), ("l", walking)):
        swings = [HumanSwing(side, f, t) for f, t in params]
        together, ho, ic = plan_batch(a.figure, angles, swings, stage, solve_trailing=False)
        n, ho1, ic1 = frames_of(stage)
        assert together.shape == (len(swings), n + 1) + angles.shape
        assert (ho, ic) == (ho1, ic1)
        for k, sw in enumerate(swings):
            alone, _, _ = plan_batch(a.figure, angles, [sw], stage, solve_trailing=False)
            assert np.array_equal(together[k], alone[0])
        # the swings differ (a batch does not hand one plan to all)
        assert len({together[k].tobytes() for k in range(len(swings))}) == len(swings)


def test_the_made_swing_is_the_predicted_one_up_to_heel_strike(world):
    """``plan_swing`` (the swing made, with the trailing leg's solve) and the prediction's
    batch agree on every frame up to heel strike, and after it on every DOF but the trailing
    leg's, which keeps its toe where it is at heel strike to 1e-12 m."""
    from bas.geometry import rigid_inverses
    from bas.skills.walking._chains import chain_poses
    from bas.skills.walking._phases import _Legs

    a, _, walking = _mid_walk(world)
    sw = HumanSwing("l", 0.8, 10.0)
    made = plan_swing(a.figure, walking, sw, 5)
    batch, _, ic = plan_batch(a.figure, walking, [sw, HumanSwing("l", 0.4, 0.0)], 5, False)
    assert np.array_equal(made.angles[: ic + 1], batch[0, : ic + 1])
    lg = _Legs(a.figure)
    heel_c, toe_c = lg.chain["l"]["heel"], lg.chain["r"]["toe"]
    at_ic = rigid_inverses(chain_poses(a.figure, heel_c, made.angles[ic])) @ chain_poses(
        a.figure, toe_c, made.angles[ic]
    )
    for k in range(ic + 1, len(made.angles)):
        toe_k = rigid_inverses(chain_poses(a.figure, heel_c, made.angles[k])) @ chain_poses(
            a.figure, toe_c, made.angles[k]
        )
        assert np.abs(toe_k - at_ic).max() < 1e-12


def test_local_poses_of_limbs_of_one_rotation_order_are_the_traversals(human):
    """The limbs of one rotation order (a leg's, or the body alone, posed without selecting
    among the figure's orders) get exactly the poses the whole-figure batch gives them."""
    from bas.skeleton import local_poses

    assert len({human.orders[i].tobytes() for i in range(len(human.names))}) > 1
    rng = np.random.default_rng(5)
    ang = rng.uniform(-60.0, 60.0, size=(len(human.names), 3))
    whole = local_poses(human, ang)
    leg = human.chain("r_foot")[2:]  # hip to foot: one order (the toe's is ZYX)
    assert len({human.orders[i].tobytes() for i in leg}) == 1
    for limbs in (leg, [human.root] * 3, leg + [human.root]):
        got = local_poses(human, ang[limbs], np.array(limbs))
        assert np.array_equal(got, whole[limbs])


def test_the_strike_solved_again_for_a_new_ankle_is_the_whole_solve_to_the_bit(world):
    """The heel-strike flexion solved again after the swing ankle changed (a short stride's
    foot reaching forward toes up) re-poses only the foot and the heel, from the parts of the
    first solve: the same numbers as solving the whole chains afresh. Parts of other poses
    (stale) give other flexions, which this would see."""
    from bas.skills.walking._phases import _heel_strike_flexions, legs_of

    a, standing, walking = _mid_walk(world)
    lg = legs_of(a.figure)
    rng = np.random.default_rng(19)
    fi, fj = lg.col("l_foot", "Z")
    for base in (standing, walking):
        poses = np.repeat(base[None], 12, axis=0)
        poses[:, lg.ix["l_femur"], 2] += rng.uniform(-10, 30, 12)
        guess = rng.uniform(0, 30, 12)
        _, parts = _heel_strike_flexions(a.figure, lg, poses, "l", guess)
        again = poses.copy()
        again[:, fi, fj] = rng.uniform(0, 25, 12)  # the ankle solved again
        want, _ = _heel_strike_flexions(a.figure, lg, again, "l", guess)
        got, _ = _heel_strike_flexions(a.figure, lg, again, "l", guess, parts)
        assert np.array_equal(got, want)
        rows = np.array([1, 4, 7])
        sub = tuple(x[rows] for x in parts)
        got, _ = _heel_strike_flexions(a.figure, lg, again[rows], "l", guess[rows], sub)
        assert np.array_equal(got, want[rows])
        other = poses.copy()
        other[:, lg.ix["r_femur"], 2] += 5.0  # the support leg moved: these parts are stale
        _, stale = _heel_strike_flexions(a.figure, lg, other, "l", guess)
        got, _ = _heel_strike_flexions(a.figure, lg, again, "l", guess, stale)
        assert not np.array_equal(got, want)


def test_least_gaps_reading_the_near_rows_only_is_the_least_over_all_rows():
    """The swing check's room from the others (_choice.least_gaps) reads only the rows that
    can be the least somewhere: it must be the least over every row, to the bit, where many
    rows are far, where rows tie, and where the props are nearer than anyone."""
    from bas.skills.walking._choice import _ROOM_FIRST, _gaps, least_gaps

    rng = np.random.default_rng(22)
    skipped = 0
    for trial in range(400):
        r = int(rng.integers(1, 4 * _ROOM_FIRST))
        u, n = int(rng.integers(1, 12)), int(rng.integers(1, 60))
        spread = float(rng.choice([0.5, 3.0, 20.0]))
        there = rng.uniform(-spread, spread, (r, u, 2)).cumsum(axis=1) * 0.2
        if trial % 5 == 0 and r > 1:
            there[1] = there[0]  # a tie between two rows
        gap = rng.uniform(0.3, 0.8, r)
        points = rng.uniform(-1.5, 1.5, (n, 2))
        inv = rng.integers(0, u, n)
        out = rng.uniform(-0.5, 5.0, n) if trial % 3 else np.full(n, np.inf)
        lo, hi = there.min(axis=1), there.max(axis=1)
        want = np.minimum(out, _gaps(points, there, gap, inv))
        assert least_gaps(out, points, inv, there, gap, lo, hi).tobytes() == want.tobytes()
        far = np.hypot(*np.maximum(np.maximum(lo - points.max(0), points.min(0) - hi), 0).T)
        skipped += int((far - gap > want.max()).sum())
    assert skipped > 100  # far rows left out in many trials: the shortcut is exercised


def test_each_legs_predictions_are_kept_while_the_pose_holds(world, monkeypatch):
    """With both feet down a decision tries both legs, then predicts the chosen swing again to
    publish it: that one costs no prediction, whichever leg was tried last, and gives the
    first prediction's numbers. Once the pose changes, the leg's candidates are predicted
    again (the memo is the pose's, not the candidate's)."""
    from types import SimpleNamespace

    from bas.skills.walking._kinematics import _Kinematics
    from bas.skills.walking._walker import _Walker

    a = world.create_actor("a", position=(0.0, 0.0), facing_deg=20.0)
    body = _Walker(SimpleNamespace(world=world, actor=a, fps=world.fps), 0, 1.0, 300)
    calls = []
    track_of = _Kinematics.swing_track

    def counted(self, *args):
        calls.append(args[0])
        return track_of(self, *args)

    monkeypatch.setattr(_Kinematics, "swing_track", counted)
    cands = [(0.0, 10.0), (0.2, 10.0), (0.8, 10.0), (0.8, 0.0)]
    want_r = body.simulate("r", cands)
    want_l = body.simulate("l", cands)
    assert calls == ["l", "r"]  # the support legs
    got = body.simulate("r", [cands[2]])
    assert calls == ["l", "r"]
    assert np.array_equal(got[0][0], want_r[0][2]) and np.array_equal(got[1][0], want_r[1][2])
    assert not np.array_equal(want_r[0], want_l[0])  # the legs' own predictions
    body.simulate("l", cands[:1])
    assert calls == ["l", "r"]
    a.angles[a.figure.index["l_femur"], 2] += 1.0  # the pose moved (in the pool's angles)
    body.simulate("r", [cands[2]])
    assert calls == ["l", "r", "l"]
