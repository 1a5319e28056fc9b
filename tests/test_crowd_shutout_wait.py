"""A walker that waits to let another take its place first does not wait on the goal of a
third walk under way (door_20 on the heel-rise gait: d13 waited for d12 standing 0.66 m from
d9's place, d9 coming back from making way waited 16 times for its place "occupied by 'd13'"
and failed, ending 0.39 m off its place)."""

import numpy as np

from bas.defaults import default_world
from bas.skills.walking import _fsm, walk_crowd


def test_a_walker_letting_another_in_first_steps_off_a_third_ones_goal(monkeypatch):
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)  # on c's goal, 1.5 m from its own
    w.create_actor("b", position=(12.0, 20.0), facing_deg=0.0)  # far off, walking 40 m
    w.create_actor("c", position=(-3.0, 0.0), facing_deg=0.0)
    real = _fsm._WalkTo.shuts_out

    def shuts_out(self, goal, here=None):
        # a always waits for b while b's walk is under way (all the while c comes in)
        if self.name == "a":
            return "b" if self.is_walking("b") else None
        return real(self, goal, here)

    monkeypatch.setattr(_fsm._WalkTo, "shuts_out", shuts_out)
    got = []
    w.listeners.append(got.append)
    moves = walk_crowd(w, [("b", "12.0000,-20.0000"), ("c", "0,0"), ("a", "1.5000,0.0000")])
    procs = {m.invocation.process: m.actor for m in moves}
    for _ in range(1500):
        w.step()
        if any(procs.get(x.process) == "c" for x in got):
            break
    done = {procs[x.process]: x for x in got if x.process in procs}
    assert "c" in done and done["c"].ok, done.get("c") and done["c"].reason
    assert np.hypot(*w.cast.actors["c"].position()) < 0.1
