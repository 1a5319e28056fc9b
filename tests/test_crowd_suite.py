"""The crowd suite's measures (tools/crowd_suite.py), against hand-computed tracks."""

import dataclasses
import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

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


def _run(body, goals, reasons):
    from bas.motion import Completion

    names = [f"w{k}" for k in range(body.shape[1])]
    done = {
        n: Completion(k, n, "walk_to", body.shape[0], ok=not why, reason=why)
        for k, (n, why) in enumerate(zip(names, reasons))
    }
    z = np.zeros(body.shape[:2] + (2, 3))
    return cs.Run(names, np.array(goals, float), np.full(len(names), 0.3), done, body, z, z, 4, 0)


def test_a_failure_naming_a_blocker_in_its_way_checks_out_and_one_elsewhere_does_not():
    sc = cs.Scenario("t", [], [("crate", "box", (1.0, 1.0, 1.0), (0.0, -1.5), 0.0)])
    body = np.zeros((4, 3, 2))
    body[:, 1] = [1.2, 0.0]  # w1 stands 1.2 m ahead of w0, on its way to (5, 0)
    body[:, 2] = [0.0, 3.0]  # w2 stands 3 m to its side
    why = "walk_to '5,0': no progress from (0.00, 0.00) in 49 swings, blocked by 'w1'"
    ok = _run(body, [(5.0, 0.0), (1.2, 0.0), (0.0, 3.0)], [why, "", ""])
    assert cs.reason_problems(sc, ok) == []
    wrong = _run(body, [(5.0, 0.0), (1.2, 0.0), (0.0, 3.0)], [why.replace("w1", "w2"), "", ""])
    assert cs.reason_problems(sc, wrong) == [
        "w0: names 'w2', 2.40 m away",
        "w0: blocked by 'w2', 2.40 m off its way",
    ]
    # the position it names must be where it stood; a prop it names must be near
    moved = why.replace("(0.00, 0.00)", "(2.00, 0.00)")
    assert cs.reason_problems(sc, _run(body, ok.goals, [moved, "", ""])) == [
        "w0: says it stood at (2.00, 0.00), stood at [0. 0.]"
    ]
    near = "the start (0.0, 0.0) is inside obstacles 'crate'"
    assert cs.reason_problems(sc, _run(body, ok.goals, [near, "", ""])) == []
    body[:, 0] = [0.0, 3.0 - 0.6]  # now by w2, far from the crate
    body[:, 2] = [0.0, 3.0]
    got = cs.reason_problems(sc, _run(body, ok.goals, [near, "", ""]))
    assert got == ["w0: names prop 'crate', which is not near"]


def test_a_goal_said_to_be_enclosed_checks_those_round_the_goal_not_round_the_walker():
    sc = cs.Scenario("t", [], [])
    body = np.zeros((4, 3, 2))
    body[:, 1] = [5.0, 0.9]  # w1 and w2 stand by w0's goal (5, 0), 5 m from w0
    body[:, 2] = [5.0, -0.9]
    why = "no path exists: the goal (5.000, 0.000) is enclosed by 'w1', 'w2'; gave up waiting"
    goals = [(5.0, 0.0), (5.0, 0.9), (5.0, -0.9)]
    assert cs.reason_problems(sc, _run(body, goals, [why, "", ""])) == []
    body[:, 2] = [5.0, -3.0]  # w2 is 3 m from that goal: it encloses nothing there
    assert cs.reason_problems(sc, _run(body, goals, [why, "", ""])) == [
        "w0: names 'w2', 2.40 m from (5.00, 0.00)"
    ]


def test_the_occupant_of_a_goal_is_looked_for_on_the_goal_however_far_the_walker_is():
    sc = cs.Scenario("t", [], [])
    body = np.zeros((4, 2, 2))
    body[:, 1] = [3.0, 0.0]  # w1 stands on w0's goal, 2.4 m (gap) from w0
    why = "walk_to '3,0': the goal is occupied by 'w1'; gave up after waiting 48 times"
    assert cs.reason_problems(sc, _run(body, [(3.0, 0.0), (3.0, 0.0)], [why, ""])) == []
    body[:, 1] = [3.0, 2.0]  # w1 is 2 m off that goal
    assert cs.reason_problems(sc, _run(body, [(3.0, 0.0), (3.0, 2.0)], [why, ""])) == [
        "w0: its goal was not occupied by 'w1'"
    ]


def test_a_blocker_on_the_way_to_a_waypoint_checks_out_against_that_way_not_the_goal():
    # w0 at the origin walks to (5, 0) round a wall: its way on is to the waypoint (0, 2.5);
    # w1 stands 1.5 m up that way, 0.3 m to its side (the circles overlap the way), and 1.5 m
    # off the straight way to the goal (0.9 m between the circles there)
    sc = cs.Scenario("t", [], [])
    body = np.zeros((4, 2, 2))
    body[:, 1] = [0.3, 1.5]
    why = (
        "walk_to '5,0': no progress from (0.00, 0.00) in 17 swings, "
        "blocked by 'w1' on its way to (0.00, 2.50)"
    )
    goals = [(5.0, 0.0), (0.3, 1.5)]
    assert cs.reason_problems(sc, _run(body, goals, [why, ""])) == []
    # the same blocker, said to be on the way to a point behind the walker from it: nearest
    # the walker, 1.53 m from it (0.93 m between the circles)
    away = why.replace("(0.00, 2.50)", "(0.00, -2.50)")
    assert cs.reason_problems(sc, _run(body, goals, [away, ""])) == [
        "w0: blocked by 'w1', 0.93 m off its way"
    ]
    # a reason naming no way is measured towards the goal (2 m of it): w1 is off that way
    bare = why.split(" on its way")[0]
    assert cs.reason_problems(sc, _run(body, goals, [bare, ""])) == [
        "w0: blocked by 'w1', 0.90 m off its way"
    ]


def test_the_frame_a_walk_failed_at_is_the_one_its_reason_is_checked_on():
    # w0 walks on +x at 0.1 m a frame and fails at frame 3, where it stands at (0.3, 0)
    sc = cs.Scenario("t", [], [])
    body = np.zeros((5, 2, 2))
    body[:, 0, 0] = np.arange(5) * 0.1
    body[:, 1] = [3.0, 3.0]
    why = "walk_to '5,0': no progress from (0.30, 0.00) in 17 swings"
    r = _run(body, [(5.0, 0.0), (3.0, 3.0)], [why, ""])
    r.done["w0"] = dataclasses.replace(r.done["w0"], frame=3)
    assert cs.reason_problems(sc, r) == []
    r.done["w0"] = dataclasses.replace(r.done["w0"], frame=2)
    assert cs.reason_problems(sc, r) == ["w0: says it stood at (0.30, 0.00), stood at [0.2 0. ]"]
