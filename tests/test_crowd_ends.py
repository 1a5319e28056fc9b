"""The crowd suite names make-way failures (tools/crowd_ends.py): an arrived walker asked to
step aside whose make_way failed, or that ended off its goal, was seen only by where its body
ended, with no reason (issue 17, "every walker arrives or its walk fails with a reason")."""

import importlib.util
import sys
from pathlib import Path

import numpy as np

from bas.motion import Completion

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"
_spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
cs = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_suite", cs)  # its dataclasses look their module up
_spec.loader.exec_module(cs)
ends = cs._tool("crowd_ends")


def _run(end, goals, make_way, own_ok=(True, True, True)):
    names = [f"w{k}" for k in range(len(goals))]
    done = {n: Completion(k, n, "walk_to", 90, ok=ok) for k, n, ok in zip(range(3), names, own_ok)}
    body = np.array([end], float)  # (1, N, 2): the last frame
    z = np.zeros(body.shape[:2] + (2, 3))
    r = cs.Run(names, np.array(goals, float), np.full(3, 0.3), done, body, z, z, 1, 0.0)
    r.make_way = make_way
    return r


GOALS = [(0.0, 0.0), (1.0, 0.0), (2.0, 0.0)]


def test_a_make_way_that_failed_is_named_with_its_reason():
    why = "walk_to '1.0000,0.0000': the goal is occupied by 'w0'; gave up after waiting 16 times"
    mw = [
        Completion(7, "w1", "make_way", 300, ok=False, reason=why),
        Completion(8, "w2", "make_way", 310, ok=True),
    ]
    r = _run(GOALS, GOALS, mw)  # every body ends on its goal: the arrival alone sees nothing
    assert cs.arrived(r).all()
    assert ends.make_way_failures(r, cs.ARRIVED_M) == [f"w1 failed to make way (frame 300): {why}"]


def test_one_that_made_way_and_ended_off_its_goal_is_named_and_one_on_it_is_not():
    mw = [Completion(7, "w1", "make_way", 300), Completion(8, "w2", "make_way", 310)]
    r = _run([(0.0, 0.0), (1.25, 0.0), (2.05, 0.0)], GOALS, mw)
    assert ends.make_way_failures(r, cs.ARRIVED_M) == [
        "w1 made way (frame 300) and ended 0.250 m off its goal"
    ]
    # off its goal because its own walk failed: that is the walk's failure, not make_way's
    r = _run([(0.0, 0.0), (1.25, 0.0), (2.0, 0.0)], GOALS, mw, own_ok=(True, False, True))
    assert ends.make_way_failures(r, cs.ARRIVED_M) == []
    # nobody asked to make way: nothing, however the bodies ended
    assert ends.make_way_failures(_run([(5.0, 5.0)] * 3, GOALS, []), cs.ARRIVED_M) == []


def test_the_suite_prints_them_under_the_scenario_and_counts_them_over_variants():
    res = {"failed": {}, "false_reasons": [], "out_of_clock": [], "make_way_failed": ["w1 x"]}
    assert cs.problem_lines(res) == ["  make way: w1 x"]
    cv = cs._tool("crowd_variants")
    base = {"walkers": 3, "arrived": 3, "failed": {}, "out_of_clock": [], "min_body_gap_m": 0.1}
    line = cv._line("t@1", dict(base, ratios=[1.0], make_way_failed=["w1 x", "w2 y"]))
    assert "(0 failed, 0 out of clock, 2 make-way failed)" in line
    assert "make-way" not in cv._line("t@1", dict(base, ratios=[1.0], make_way_failed=[]))
    fig = cv.figures({"t": {1: dict(base, ratios=[1.0], make_way_failed=["w1 x"])}})
    assert cv.summary(fig)[1].endswith("make-way failures 1")
