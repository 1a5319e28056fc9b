"""A walker that waits because no path exists (its goal fenced in by actors standing round
it) steps off the goal of another walk under way first (issue 17, "no deadlock"): standing
there it would keep that walker out for as long as it waits. door_20@4's d13, its goal
fenced in by four arrived walkers, waited on d19's goal until d19 gave up ("the goal is
occupied by 'd13'")."""

import numpy as np

from bas.defaults import default_world
from bas.skills.walking import walk_crowd

ARRIVED_M = 0.1  # the crowd suite's arrival (tools/crowd_suite.py)


def test_a_walker_fenced_out_of_its_goal_steps_off_anothers():
    w = default_world(25)
    # f's goal (3, 0) is fenced in by four actors standing 0.8 m round it (each grown by the
    # walker's clearance, 0.7 m, they overlap): no path exists, it waits for them
    fence = [(3.8, 0.0), (2.2, 0.0), (3.0, 0.8), (3.0, -0.8)]
    for k, p in enumerate(fence):
        w.create_actor(f"s{k}", position=p, facing_deg=90.0)
    w.create_actor("f", position=(0.0, 0.0), facing_deg=0.0)  # standing on g's goal
    w.create_actor("g", position=(-2.5, 0.0), facing_deg=0.0)
    got = []
    w.listeners.append(got.append)
    moves = walk_crowd(w, [("f", "3.0000,0.0000"), ("g", "0.0000,0.0000")])
    procs = {m.invocation.process for m in moves}
    for _ in range(1500):
        w.step()
        if procs <= {c.process for c in got}:
            break
    done = {c.actor: c for c in got if c.process in procs}
    assert set(done) == {"f", "g"}
    # f cannot get in (its goal is shut by people who never move) and says so...
    assert not done["f"].ok and "no path exists" in done["f"].reason, done["f"].reason
    assert "enclosed by" in done["f"].reason
    # ... but it stepped off g's goal while it waited: g arrived (before: "the goal is
    # occupied by 'f'; gave up after waiting 16 times")
    assert done["g"].ok, done["g"].reason
    off = float(np.hypot(*(w.cast.actors["g"].position() - np.array([0.0, 0.0]))))
    assert off < ARRIVED_M, off
    for k, p in enumerate(fence):  # nobody standing round was moved
        assert np.hypot(*(w.cast.actors[f"s{k}"].position() - np.asarray(p))) < 1e-9
