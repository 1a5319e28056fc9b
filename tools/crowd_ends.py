"""How a run of the crowd suite ends (issue 17; tools/crowd_suite.py): the clock it runs to,
and the make-way walks that ended badly.

An arrived walker asked to make way for a late one (the skill ``make_way``,
``bas.skills.walking._giveway``) walks aside and back to its place. Its own ``walk_to`` had
ended ok before, so the suite's arrival saw such a failure only by where the body ended, with
no reason. :func:`make_way_failures` names each one: a ``make_way`` that failed (its walk
aside or its walk back failed; the reason is that walk's), and a walker whose last
``make_way`` ended ok but whose body ends off its goal (farther than the suite's
``ARRIVED_M``) though its own walk ended ok. A ``make_way`` still running when the clock ran
out is the suite's "out of clock" already (``Run.busy``).
"""

from __future__ import annotations

import math

import numpy as np

#: Frames the suite's clock runs past the last bound of the walks (a walk that fails steps
#: off another's goal and closes its feet; one that made way walks back to its place)
CLOCK_MARGIN_S = 20.0
#: The clock of a walker with no bound of its own (a checkout before the walks had one)
OLD_CLOCK = 1500


def clock_of(world) -> int:
    """The frames to run a world whose walks have all started: past the last frame any walk
    under way may end by (each ``walk_to`` fails by its own bound,
    ``bas.skills.walking.walk_time_bound_s``) by ``CLOCK_MARGIN_S``, so that a walker that
    neither arrived nor failed by the clock would be a walk that broke its bound."""
    try:
        from bas.skills.walking._places import walks_of
    except ImportError:
        return OLD_CLOCK
    ends = [getattr(w, "deadline", None) for w in walks_of(world).values()]
    if not ends or any(e is None for e in ends):
        return OLD_CLOCK if not ends else max(OLD_CLOCK, *(e for e in ends if e is not None))
    return int(math.ceil(max(ends) - world.time + CLOCK_MARGIN_S * world.fps))


def make_way_failures(r, arrived_m: float) -> list[str]:
    """The make-way failures of a suite run ``r`` (``crowd_suite.Run``: its ``make_way``
    completions in the order they came, its walkers' ``done``, last body positions ``body[-1]``
    (N, 2) and ``goals`` (N, 2), m), as sentences: each ``make_way`` that failed, with the
    frame and the reason, then each walker whose last ``make_way`` ended ok, whose own walk
    ended ok, and whose body ends more than ``arrived_m`` (m) from its goal."""
    out, last = [], {}
    for c in getattr(r, "make_way", ()):
        last[c.actor] = c
        if not c.ok:
            out.append(f"{c.actor} failed to make way (frame {c.frame}): {c.reason}")
    if not len(r.body):
        return out
    off = dict(zip(r.names, np.hypot(*(r.body[-1] - r.goals).T)))
    for n, c in last.items():
        own = r.done.get(n)
        if c.ok and own is not None and own.ok and n in off and off[n] > arrived_m:
            out.append(f"{n} made way (frame {c.frame}) and ended {off[n]:.3f} m off its goal")
    return out
