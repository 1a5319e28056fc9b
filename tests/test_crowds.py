"""Walking among walkers (issue 17): the crowd suite's fast subset on the default walking and
with ``avoid="orca"``, crowd commands with bad moves, the watchdog's blocker, side and back
steps. The suite's measures themselves: tests/test_crowd_suite.py."""

import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from bas.defaults import default_world
from bas.errors import SkillError
from bas.skills.walking import walk_crowd
from bas.skills.walking._fsm import _WalkTo

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"
_spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
cs = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_suite", cs)  # its dataclasses look their module up
_spec.loader.exec_module(cs)


# -- the fast subset of the suite: a circle swap of 4 (circle_8 and lane_10: the slow tier) --


@pytest.fixture(scope="module")
def circle_4():
    sc = cs.scenario("circle_4")
    return sc, cs.run(sc)


@pytest.fixture(scope="module")
def alone_4():
    return cs.alone_frames(cs.scenario("circle_4"))


def test_circle_swap_of_4_all_arrive_apart_without_skating(circle_4, alone_4):
    sc, r = circle_4
    res = cs.measure(sc, crowd=r, alone=alone_4)
    assert res["arrived"] == 4, res["failed"]
    assert res["min_body_gap_m"] >= 0.0
    assert res["foot_skate_frames"] == 0
    # measured 1.85 (goal 1.5): a bound against regressions
    assert np.percentile(res["ratios"], 90) <= 2.5


def test_in_a_circle_of_4_a_walker_never_ends_farther_from_its_goal_than_it_started(circle_4):
    sc, r = circle_4
    start = np.array([w[1] for w in sc.walkers])
    for k, n in enumerate(r.names):
        if r.done[n].ok:
            assert np.hypot(*(r.body[-1, k] - r.goals[k])) <= np.hypot(*(start[k] - r.goals[k]))


def test_the_same_crowd_gives_the_same_track_to_the_bit(circle_4):
    sc, r = circle_4
    again = cs.run(sc)
    assert again.body.tobytes() == r.body.tobytes()
    assert again.ankle.tobytes() == r.ankle.tobytes()
    assert again.toe.tobytes() == r.toe.tobytes()


@pytest.fixture(scope="module")
def circle_8():
    sc = cs.scenario("circle_8")
    return sc, cs.run(sc)


@pytest.fixture(scope="module")
def alone_8():
    return cs.alone_frames(cs.scenario("circle_8"))


@pytest.mark.slow
def test_circle_swap_of_8_all_arrive_apart_without_skating(circle_8, alone_8):
    sc, r = circle_8
    res = cs.measure(sc, crowd=r, alone=alone_8)
    assert res["arrived"] == 8, res["failed"]
    assert res["min_body_gap_m"] >= 0.0
    assert res["foot_skate_frames"] == 0
    # measured 3.45 (goal 1.5, not met: docs/walking.md, "Crowds"); a bound against regressions
    assert np.percentile(res["ratios"], 90) <= 4.0


@pytest.mark.slow
def test_a_walker_never_ends_farther_from_its_goal_than_it_started_unless_it_failed(circle_8):
    sc, r = circle_8
    start = np.array([w[1] for w in sc.walkers])
    for k, n in enumerate(r.names):
        if r.done[n].ok:
            assert np.hypot(*(r.body[-1, k] - r.goals[k])) <= np.hypot(*(start[k] - r.goals[k]))


@pytest.mark.slow
def test_the_same_crowd_of_8_gives_the_same_track_to_the_bit(circle_8):
    sc, r = circle_8
    again = cs.run(sc)
    assert again.body.tobytes() == r.body.tobytes()
    assert again.ankle.tobytes() == r.ankle.tobytes()


@pytest.fixture(scope="module")
def lane_10():
    sc = cs.scenario("lane_10")
    return sc, cs.run(sc)


@pytest.mark.slow
def test_lane_swap_of_2x10(lane_10):
    sc, r = lane_10
    ok = cs.arrived(r)
    assert ok.all(), {n: c.reason for n, c in r.done.items() if not c.ok}
    assert cs.foot_skate_frames(r.ankle, r.toe) == 0
    start = np.array([w[1] for w in sc.walkers])
    assert (np.hypot(*(r.body[-1] - r.goals).T) <= np.hypot(*(start - r.goals).T)).all()


@pytest.mark.slow
def test_lane_swap_of_2x10_keeps_the_bodies_apart(lane_10):
    # the human swing's closing of the feet carries the body ~0.2 m: two walkers that met
    # head-on closed theirs into each other (-0.088 m), and then a turn in place judged "no
    # deeper in" from the rest point instead of where the body stood (-0.076 m)
    sc, r = lane_10
    assert cs.min_body_gap(r.body, r.radii) >= 0.0


# -- crowd commands ---------------------------------------------------------------------------


def _world():
    w = default_world(25)
    w.cast.create_prop("crate", "box", (1.0, 0.8, 1.0), position=(4.0, 3.0))
    for i in range(4):
        w.create_actor(f"p{i}", position=(0.0, 1.5 * i))
    got = []
    w.listeners.append(got.append)
    return w, got


def _finish(w, got, walks, frames=600):
    """Step until ``walks`` walks have ended (at most ``frames`` frames): nothing moves after."""
    for _ in range(frames):
        w.step()
        if len(got) >= walks:
            break
    return {c.actor: c for c in got}


def test_a_crowd_command_naming_an_actor_twice_fails_that_walker_and_the_others_go_on():
    w, got = _world()
    moves = walk_crowd(w, [("p0", "4,0"), ("p1", "4,1.5"), ("p0", "5,0"), ("p2", "4,4.5")])
    assert [m.invocation is None for m in moves] == [True, False, True, False]
    assert "'p0' is named by moves 1, 3" in moves[0].reason
    done = _finish(w, got, 2)
    assert set(done) == {"p1", "p2"} and all(c.ok for c in done.values())
    assert np.hypot(*(w.cast.actors["p1"].position() - [4.0, 1.5])) < 0.1
    assert np.hypot(*(w.cast.actors["p0"].position() - [0.0, 0.0])) < 1e-9  # p0 stood


def test_a_crowd_command_with_a_goal_inside_a_prop_fails_that_walker_and_the_others_go_on():
    w, got = _world()
    moves = walk_crowd(w, [("p0", "4,0"), ("p1", "4,3"), ("p2", "4,4.5"), ("p3", "nowhere")])
    assert moves[3].invocation is None and "nowhere" in moves[3].reason
    done = _finish(w, got, 3)
    assert not done["p1"].ok and "inside obstacle 'crate'" in done["p1"].reason
    assert done["p0"].ok and done["p2"].ok


def test_an_unknown_avoid_mode_is_refused_with_the_modes():
    w, _ = _world()
    with pytest.raises(SkillError, match="avoid must be one of plan, orca.*did you mean orca"):
        w.run_skill("p0", "walk_to", "4,0", avoid="orcaa")
        w.step()


# -- the watchdog names who blocks --------------------------------------------------------------


class _Probe:
    """Just what _WalkTo.in_the_way reads: a world, a name, a body radius."""

    def __init__(self, world, name):
        self.world, self.name = world, name
        self.body = type("B", (), {"radius": world.cast.actors[name].radius})()


def test_the_actor_named_as_blocking_is_the_one_nearest_the_way():
    w = default_world(25)
    w.create_actor("me", position=(0.0, 0.0))
    w.create_actor("side", position=(2.0, 0.95))  # 0.95 m off the way: 0.35 m between circles
    w.create_actor("ahead", position=(3.0, 0.7))  # 0.7 m off: 0.1 m between circles
    w.create_actor("behind", position=(-0.5, 0.0))  # beyond the start: 0.5 m off, -0.1
    w.create_actor("far", position=(2.0, 3.0))
    probe = _Probe(w, "me")
    way = (np.zeros(2), np.array([4.0, 0.0]))
    assert _WalkTo.in_the_way(probe, *way) == "behind"
    w.destroy_actor("behind")
    assert _WalkTo.in_the_way(probe, *way) == "ahead"
    w.destroy_actor("ahead")
    assert _WalkTo.in_the_way(probe, *way) == "side"
    w.destroy_actor("side")
    assert _WalkTo.in_the_way(probe, *way) is None  # 'far' is 2.4 m from the way


@pytest.mark.parametrize("avoid", ["", "orca"])
def test_a_blocker_named_on_the_way_to_a_waypoint_is_on_that_way(avoid, monkeypatch):
    # 'a' walks to (3, 0) round a wall (x = 1.5, z -4..2): its first waypoint is about
    # (1.0, 2.3); 'b' stands beside that leg, 1.4 m off the straight way to the goal. With a
    # bound of 1 s the walk fails by it at its next decision and names 'b', in its way to the
    # waypoint (plan) or to the point 0.9 m along it (ORCA), and that point: the suite's
    # check finds 'b' on that way (measured towards the goal it would not be: the reason
    # once named no way and read as not true)
    from bas.skills.walking import _passing

    monkeypatch.setattr(_passing, "_BOUND_FACTOR", 0.0)
    monkeypatch.setattr(_passing, "_BOUND_SLACK_S", 1.0)
    wall = ("wall", "box", (0.3, 1.0, 6.0), (1.5, -1.0), 0.0)
    walkers = [cs._walker("a", (0.0, 0.0), (3.0, 0.0)), ("b", (0.1, 2.1), 0.0, (0.1, 2.1))]
    sc = cs.Scenario("t", walkers, [wall], clock=200)
    r = cs.run(sc, avoid=avoid)
    c = r.done["a"]
    assert not c.ok and "longer than its bound" in c.reason
    assert "blocked by 'b' on its way to (" in c.reason
    assert cs.reason_problems(sc, r) == []
    bare = dataclasses.replace(c, reason=c.reason.split(" on its way to")[0])
    r.done["a"] = bare
    assert "a: blocked by 'b'" in [p.split(",")[0] for p in cs.reason_problems(sc, r)]


# -- ORCA (avoid="orca"): the velocity a swing realises ---------------------------------------


@pytest.fixture(scope="module")
def orca_circle_4():
    sc = cs.scenario("circle_4")
    return sc, cs.run(sc, avoid="orca")


def test_orca_circle_swap_of_4_all_arrive_apart_without_skating(orca_circle_4, alone_4):
    sc, r = orca_circle_4
    res = cs.measure(sc, crowd=r, alone=alone_4)
    assert res["arrived"] == 4, res["failed"]
    assert res["min_body_gap_m"] >= 0.0
    assert res["foot_skate_frames"] == 0
    assert res["false_reasons"] == []
    # measured 1.39 (default walking 1.85; goal 1.5): a bound against regressions
    assert np.percentile(res["ratios"], 90) <= 2.0
    assert (np.hypot(*(r.body[-1] - r.goals).T) < cs.ARRIVED_M).all()
    start = np.array([w[1] for w in sc.walkers])
    assert (np.hypot(*(r.body[-1] - r.goals).T) <= np.hypot(*(start - r.goals).T)).all()


def test_orca_the_same_crowd_gives_the_same_track_to_the_bit(orca_circle_4):
    sc, r = orca_circle_4
    again = cs.run(sc, avoid="orca")
    assert again.body.tobytes() == r.body.tobytes()
    assert again.ankle.tobytes() == r.ankle.tobytes()
    assert again.toe.tobytes() == r.toe.tobytes()


@pytest.fixture(scope="module")
def orca_circle_8():
    sc = cs.scenario("circle_8")
    return sc, cs.run(sc, avoid="orca")


@pytest.mark.slow
def test_orca_circle_swap_of_8_all_arrive_apart_without_skating(orca_circle_8, alone_8):
    sc, r = orca_circle_8
    res = cs.measure(sc, crowd=r, alone=alone_8)
    assert res["arrived"] == 8, res["failed"]
    assert res["min_body_gap_m"] >= 0.0
    assert res["foot_skate_frames"] == 0
    assert res["false_reasons"] == []
    # measured 2.22 (default walking 3.45; goal 1.5, not met: docs/walking.md, "Crowds"): a
    # bound against regressions
    assert np.percentile(res["ratios"], 90) <= 3.0
    assert (np.hypot(*(r.body[-1] - r.goals).T) < cs.ARRIVED_M).all()


@pytest.mark.slow
def test_orca_a_walker_never_ends_farther_from_its_goal_than_it_started(orca_circle_8):
    sc, r = orca_circle_8
    start = np.array([w[1] for w in sc.walkers])
    for k, n in enumerate(r.names):
        if r.done[n].ok:
            assert np.hypot(*(r.body[-1, k] - r.goals[k])) <= np.hypot(*(start[k] - r.goals[k]))


@pytest.mark.slow
def test_orca_the_same_crowd_of_8_gives_the_same_track_to_the_bit(orca_circle_8):
    sc, r = orca_circle_8
    again = cs.run(sc, avoid="orca")
    assert again.body.tobytes() == r.body.tobytes()
    assert again.ankle.tobytes() == r.ankle.tobytes()
    assert again.toe.tobytes() == r.toe.tobytes()


@pytest.fixture(scope="module")
def orca_lane_10():
    sc = cs.scenario("lane_10")
    return sc, cs.run(sc, avoid="orca")


@pytest.mark.slow
def test_orca_lane_swap_of_2x10_keeps_bodies_apart_feet_still_and_reasons_true(orca_lane_10):
    sc, r = orca_lane_10
    assert cs.min_body_gap(r.body, r.radii) >= 0.0
    assert cs.foot_skate_frames(r.ankle, r.toe) == 0
    assert cs.reason_problems(sc, r) == []
    start = np.array([w[1] for w in sc.walkers])
    for k, n in enumerate(r.names):
        if n in r.done and r.done[n].ok:
            assert np.hypot(*(r.body[-1, k] - r.goals[k])) <= np.hypot(*(start[k] - r.goals[k]))


@pytest.mark.slow
def test_orca_lane_swap_of_2x10_every_walker_arrives_or_fails_by_its_bound(orca_lane_10):
    # ORCA's lane swap is chaotic (17/20 arrived by the old 60 s clock: b3, b4, b6 jammed
    # mid-crossing, walking on): now each walk ends by its own bound (walk_time_bound_s) and
    # the suite's clock runs past the bounds, so nobody is left walking at the end; a walker
    # that did not arrive failed, with a reason that checks true (the test above)
    sc, r = orca_lane_10
    assert set(r.done) == set(r.names) and r.busy == []  # every walk ended before the clock
    ok = cs.arrived(r)
    for k, n in enumerate(r.names):
        if not ok[k]:
            assert not r.done[n].ok, (n, r.done[n].reason)
    # measured 19/20 (b6 failed by its bound, 87.6 s, blocked by 'a9'): a bound against
    # regressions
    assert ok.sum() >= 18, {n: r.done[n].reason for n in r.names if not r.done[n].ok}


def _chooser(world, actor):
    from types import SimpleNamespace

    from bas.skills.walking._choice import _SwingChooser
    from bas.skills.walking._walker import _Walker

    ctx = SimpleNamespace(world=world, actor=actor, fps=world.fps)
    return _SwingChooser(_Walker(ctx, 0, 1.0, 300))


@pytest.mark.parametrize(
    "velocity, kind",
    [
        ((1.1, 0.0), "forward"),  # straight on (heading 0 faces +x)
        ((-0.4, 0.0), "back"),  # back, still facing the way: a step back, no turn
        ((0.0, 0.6), "right"),  # to the right ((dx, dz) -> right is (-dz, dx): +z)
        ((0.0, -0.6), "left"),
    ],
)
def test_the_swing_realising_a_velocity_lands_where_it_leads(velocity, kind):
    w = default_world(25)
    a = w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    ch = _chooser(w, a)
    v = np.array(velocity)
    pick = ch.realise(v, np.zeros(2), 0.0, np.array([1.0, 0.0]))
    assert pick is not None
    if kind == "forward":
        assert pick.forward > 0.5 and abs(pick.turn) < 1.0 and pick.sideways == 0.0
    elif kind == "back":
        assert pick.forward < 0.0 and pick.turn == 0.0 and pick.sideways == 0.0
    else:  # a side step, with the leg on that side
        assert pick.sideways > 0.0 and pick.turn == 0.0
        assert pick.side == ("r" if kind == "right" else "l")
    # its exact prediction lands within 5 cm of where the velocity leads in one swing's time
    rest, _ = ch.body.simulate(pick.side, [(pick.forward, pick.turn, pick.sideways)])
    want = v * 3 * ch.body.stage / w.fps
    assert np.hypot(*(rest[0] - want)) < 0.05, (pick, rest[0], want)


@pytest.mark.parametrize(
    "swing", [("r", 0.0, 0.0, 0.9), ("l", 0.3, 0.0, 0.6), ("r", -0.5, 0.0, 0.0)]
)
def test_the_prediction_of_a_side_or_back_step_is_the_step_made(swing):
    side, forward, turn, sideways = swing
    w = default_world(25)
    a = w.create_actor("a", position=(0.0, 0.0), facing_deg=30.0)
    ch = _chooser(w, a)
    _, track = ch.body.simulate(side, [(forward, turn, sideways)])
    name = "walk_right_swing" if side == "r" else "walk_left_swing"
    w.run_skill("a", name, forward, sideways, turn)
    made = []
    stage = ch.body.stage
    for _ in range(3 * stage + 1):
        s = w.step()
        made.append(s.actors["a"].limb2world[list(s.actors["a"].parents).index(-1)][[0, 2], 3])
    made = np.array(made)
    n = track.shape[1] // 3  # samples a stage: frames stage/n, 2 stage/n, ... 3 stage ahead
    for k in (1, 2, 3):  # at the end of each stage
        np.testing.assert_allclose(made[k * stage], track[0, k * n - 1], atol=1e-9)
    assert np.hypot(*made[-1]) > 0.1  # it went somewhere


@pytest.mark.slow
def test_orca_circle_swap_of_32_failure_reasons_are_true():
    # ORCA's watchdog named the neighbour that constrained the velocity most: in this swap it
    # stood 1.06 m from w17 and 0.86 m off its way ("blocked by 'w8'", two NOT TRUE lines);
    # it names the actor in its way within 0.9 m ahead now
    # (with the gait's landing roll, issue 19, all 32 arrive: the run must stay that good or
    # fail only with true reasons; ORCA lane_25's failures still name some blockers off the
    # straight way to the goal, docs/walking.md "Crowds")
    sc = cs.scenario("circle_32")
    r = cs.run(sc, avoid="orca")
    assert all(r.done.get(n) is not None for n in r.names) and not r.busy
    assert cs.reason_problems(sc, r) == []
    assert int(cs.arrived(r).sum()) >= 30
