"""Walking among walkers: the crowd suite's measures, its fast subset, and crowd commands."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from bas.defaults import default_world
from bas.skills.walking import walk_crowd

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"
_spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
cs = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_suite", cs)  # its dataclasses look their module up
_spec.loader.exec_module(cs)


# -- the measures, against hand-computed tracks -----------------------------------------------


def test_min_body_gap_is_the_least_distance_between_bounding_circles():
    body = np.zeros((3, 3, 2))
    body[:, 1] = [[2.0, 0.0], [1.0, 0.0], [3.0, 0.0]]  # 1 m from the first at frame 1
    body[:, 2] = [[0.0, 5.0], [0.0, 5.0], [0.0, 0.5]]  # 0.5 m from it at frame 2
    assert cs.min_body_gap(body, np.array([0.3, 0.3, 0.1])) == pytest.approx(0.5 - 0.4)
    assert cs.min_body_gap(body[:2], np.array([0.3, 0.3, 0.1])) == pytest.approx(1.0 - 0.6)


def test_foot_skate_counts_only_a_foot_on_the_floor_that_moves():
    f, n = 5, 2
    ankle = np.zeros((f, n, 2, 3))
    toe = np.zeros((f, n, 2, 3))
    toe[..., 0] = 0.2
    assert cs.foot_skate_frames(ankle, toe) == 0  # feet planted
    lifted = ankle.copy()
    lifted[:, 0, 1, 1] = 0.05  # actor 0's left foot is in the air ...
    lifted[:, 0, 1, 0] = np.arange(f) * 0.1  # ... and swings forward: no skate
    toe2 = toe.copy()
    toe2[:, 0, 1, 1] = 0.05
    assert cs.foot_skate_frames(lifted, toe2) == 0
    slide = ankle.copy()
    slide[3:, 1, 0, 2] = 0.01  # actor 1's right foot slides 1 cm on the floor at frame 3
    assert cs.foot_skate_frames(slide, toe) == 1
    toe3 = toe.copy()
    toe3[2:, 0, 0, 0] = 0.21  # actor 0's right foot turns about its heel at frame 2
    assert cs.foot_skate_frames(ankle, toe3) == 1


# -- the fast subset of the suite ---------------------------------------------------------------


@pytest.fixture(scope="module")
def circle_8():
    sc = cs.scenario("circle_8")
    return sc, cs.run(sc)


def test_circle_swap_of_8_all_arrive_apart_without_skating(circle_8):
    sc, r = circle_8
    res = cs.measure(sc, crowd=r)
    assert res["arrived"] == 8, res["failed"]
    assert res["min_body_gap_m"] >= 0.0
    assert res["foot_skate_frames"] == 0
    # measured 2.74 (goal 1.5, not met: docs/walking.md, "Crowds"); a bound against regressions
    assert np.percentile(res["ratios"], 90) <= 3.0


def test_a_walker_never_ends_farther_from_its_goal_than_it_started_unless_it_failed(circle_8):
    sc, r = circle_8
    start = np.array([w[1] for w in sc.walkers])
    for k, n in enumerate(r.names):
        if r.done[n].ok:
            assert np.hypot(*(r.body[-1, k] - r.goals[k])) <= np.hypot(*(start[k] - r.goals[k]))


def test_the_same_crowd_gives_the_same_track_to_the_bit(circle_8):
    sc, r = circle_8
    again = cs.run(sc)
    assert again.body.tobytes() == r.body.tobytes()
    assert again.ankle.tobytes() == r.ankle.tobytes()


@pytest.mark.slow
def test_lane_swap_of_2x10():
    sc = cs.scenario("lane_10")
    r = cs.run(sc)
    ok = cs.arrived(r)
    assert ok.all(), {n: c.reason for n, c in r.done.items() if not c.ok}
    assert cs.min_body_gap(r.body, r.radii) >= 0.0
    assert cs.foot_skate_frames(r.ankle, r.toe) == 0
    start = np.array([w[1] for w in sc.walkers])
    assert (np.hypot(*(r.body[-1] - r.goals).T) <= np.hypot(*(start - r.goals).T)).all()


# -- crowd commands ---------------------------------------------------------------------------


def _world():
    w = default_world(25)
    w.cast.create_prop("crate", "box", (1.0, 0.8, 1.0), position=(4.0, 3.0))
    for i in range(4):
        w.create_actor(f"p{i}", position=(0.0, 1.5 * i))
    got = []
    w.listeners.append(got.append)
    return w, got


def _finish(w, got, frames=600):
    for _ in range(frames):
        w.step()
    return {c.actor: c for c in got}


def test_a_crowd_command_naming_an_actor_twice_fails_that_walker_and_the_others_go_on():
    w, got = _world()
    moves = walk_crowd(w, [("p0", "4,0"), ("p1", "4,1.5"), ("p0", "5,0"), ("p2", "4,4.5")])
    assert [m.invocation is None for m in moves] == [True, False, True, False]
    assert "'p0' is named by moves 1, 3" in moves[0].reason
    done = _finish(w, got)
    assert set(done) == {"p1", "p2"} and all(c.ok for c in done.values())
    assert np.hypot(*(w.cast.actors["p1"].position() - [4.0, 1.5])) < 0.1
    assert np.hypot(*(w.cast.actors["p0"].position() - [0.0, 0.0])) < 1e-9  # p0 stood


def test_a_crowd_command_with_a_goal_inside_a_prop_fails_that_walker_and_the_others_go_on():
    w, got = _world()
    moves = walk_crowd(w, [("p0", "4,0"), ("p1", "4,3"), ("p2", "4,4.5"), ("p3", "nowhere")])
    assert moves[3].invocation is None and "nowhere" in moves[3].reason
    done = _finish(w, got)
    assert not done["p1"].ok and "inside obstacle 'crate'" in done["p1"].reason
    assert done["p0"].ok and done["p2"].ok
