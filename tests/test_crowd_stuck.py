"""The watchdogs of a walk among walkers (walking._watchdog; issue 17, "no deadlock, no walking
away"): a walk that has come no nearer its goal for 64 decisions asks an arrived walker on its
way to make way before it fails (circle_32@4's w25 failed "no nearer to the goal ... blocked by
'w17'", standing outside a ring of walkers on their places, w17 on its way back in), and a
walker nearer its goal than ever is not failed for no progress, whatever its path measure says
(circle_32@5's w14 failed "no progress ... in 19 swings" walking round the crowd towards its
goal, its progress measured against a shorter plan it had dropped)."""

import numpy as np

from bas.defaults import default_world
from bas.skills.walking import walk_crowd
from bas.skills.walking._places import walks_of

ARRIVED_M = 0.1  # the crowd suite's arrival (tools/crowd_suite.py)


def _until_done(w, got, procs, frames=1500):
    for _ in range(frames):
        w.step()
        if procs <= {c.process for c in got} and all(
            a.motion.is_idle() for a in w.cast.actors.values()
        ):
            break
    return {c.process: c for c in got}


def test_a_walk_stuck_asks_the_arrived_walker_on_its_way_to_make_way_before_failing():
    w = default_world(25)
    w.create_actor("a", position=(1.5, 2.5), facing_deg=-90.0)
    got = []
    w.listeners.append(got.append)
    first = walk_crowd(w, [("a", "1.5000,0.0000")])[0].invocation.process
    done = _until_done(w, got, {first})
    assert done[first].ok, done[first].reason
    home = w.cast.actors["a"].position().copy()
    # 'late' walks to (3.5, 0) past 'a', which arrived on its way (farther than 2 m from the
    # goal, where it would not ask): as if it had come no nearer in 64 decisions already
    w.create_actor("late", position=(0.0, 0.0), facing_deg=0.0)
    late = walk_crowd(w, [("late", "3.5000,0.0000")])[0].invocation.process
    walk = walks_of(w)["late"]
    walk.best_dist, walk.far_decisions = 0.0, 64  # the next decision is stuck
    moved = 0.0
    for _ in range(1500):
        w.step()
        moved = max(moved, float(np.hypot(*(w.cast.actors["a"].position() - home))))
        if late in {c.process for c in got} and all(
            a.motion.is_idle() for a in w.cast.actors.values()
        ):
            break
    done = {c.process: c for c in got}
    # before: "no nearer to the goal from (0.66, -0.15) in 64 decisions, blocked by 'a'"
    assert late in done and done[late].ok, done.get(late)
    assert np.hypot(*(w.cast.actors["late"].position() - (3.5, 0.0))) < ARRIVED_M
    ways = [c for c in got if c.actor == "a" and c.skill == "make_way"]
    assert ways and all(c.ok for c in ways), ways  # it made way ...
    assert moved > 0.3, moved
    assert np.hypot(*(w.cast.actors["a"].position() - home)) < ARRIVED_M  # ... and came back


def test_a_walker_nearer_its_goal_than_ever_is_not_failed_for_no_progress():
    w = default_world(25)
    w.create_actor("m", position=(0.0, 0.0), facing_deg=0.0)
    got = []
    w.listeners.append(got.append)
    proc = walk_crowd(w, [("m", "8.0000,0.0000")])[0].invocation.process
    walk = walks_of(w)["m"]
    # its progress along the path measured against a plan 0.5 m long it no longer follows,
    # 16 swings without progress by that measure: the next swing would fail it
    walk.best_left, walk.idle_swings = 0.5, 16
    done = _until_done(w, got, {proc})
    # before: "no progress from (0.79, 0.00) in 17 swings"
    assert done[proc].ok, done[proc].reason
    assert np.hypot(*(w.cast.actors["m"].position() - (8.0, 0.0))) < ARRIVED_M
