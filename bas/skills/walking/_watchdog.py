"""The watchdog of a walk's progress along its path (``walk_to``, walking._fsm): a walker
that comes no nearer its goal along the path for ``_IDLE_SWINGS`` swings re-plans, asks an
arrived walker in its way to make way (walking._giveway), and past twice as many (or
``_CROWD_IDLE_SWINGS`` while held up by walkers who will move on) fails, naming the actor in
its way (issue 17: "a walker that makes no progress for a bounded time fails with a reason
naming who blocks it"), and past the bound of its whole time
(``walking._passing.walk_time_bound_s``) fails the same way (:func:`over_bound`). One that
came nearer its goal straight than ever meanwhile is not failed: measured afresh. A walk that
has come no nearer its goal in ``_STUCK_DECISIONS`` decisions asks an arrived walker on its
way to make way, or fails (:func:`stuck`)."""

from __future__ import annotations

import math

import numpy as np

from bas.skills.walking import _passing
from bas.skills.walking._giveway import ASK_IDLE, ask_way
from bas.skills.walking._planner import path_left

_PROGRESS_M = 0.05  # progress along the path that counts (m) ...
_IDLE_SWINGS = 8  # ... within this many swings (re-plan), or twice as many (fail)
_CROWD_IDLE_SWINGS = 48  # ... or this many while making way for other walkers (about 29 s)
_AHEAD_M = 0.9  # how far ahead (m) an ORCA walker's watchdog looks for who is in its way
_STUCK_DECISIONS = 64  # decisions without coming nearer the goal that fail any walk ...
#: ... unless an arrived walker in its way makes way: then it has this many more
_STUCK_GRACE = 16


def watch_progress(walk, ctx, pos, heading) -> bool:
    """Measure the progress of ``walk`` (a ``_WalkTo`` at ``pos``, facing ``heading``) along
    its path at this decision and act on it: True when the decision is made here (an arrived
    walker asked to make way, a re-plan and its swing, a wait or a failure), False when the
    walker goes on to choose its swing."""
    left = path_left(walk.path, walk.i, pos)
    if left < walk.best_left - _PROGRESS_M:
        if math.isfinite(walk.best_left):  # real progress (after a re-plan: its measure)
            walk.idle_swings, walk.made_way, walk.crowd_waits = 0, False, 0
        walk.best_left = left
    else:
        walk.idle_swings += 1
        if walk.idle_swings >= ASK_IDLE and ask_way(walk, ctx, pos):
            return True  # an arrived walker in the way makes way (walking._giveway)
        # a walker making way for other walkers (a queue at a door) waits longer, but
        # not for ever
        limit = _CROWD_IDLE_SWINGS if walk.made_way else 2 * _IDLE_SWINGS
        blocker, to = None, None
        if walk.idle_swings > limit or walk.idle_swings > 2 * _IDLE_SWINGS:
            # ORCA: the actor in its way within a step (its most binding neighbour can stand
            # a metre off the way: not what holds it up)
            blocker, to = blocker_ahead(
                walk, pos, walk.path[walk.i], _AHEAD_M if walk.orca else None
            )
        if not walk.orca and blocker is not None and walk.is_walking(blocker):
            limit = _CROWD_IDLE_SWINGS  # the way is held up by a walker: it will move on
        if walk.idle_swings > limit and not walk.orca and walk.far_decisions < walk.idle_swings:
            # it came nearer its goal straight meanwhile (:func:`stuck`), on a plan longer than
            # one it had (circle_32@5's w14, measured against a short plan it had dropped, failed
            # walking round the crowd towards its goal): no failure, measured from here on
            walk.idle_swings, walk.best_left = 0, left
            return False
        if walk.idle_swings > limit and not ask_way(walk, ctx, pos, blocked=True):
            why = f"no progress from ({pos[0]:.2f}, {pos[1]:.2f}) in {walk.idle_swings} swings"
            walk.fail_now(ctx, why + blocked_by(blocker, to))
        if walk.idle_swings > limit:  # failed, or one that arrived makes way: it waits
            return True
        if walk.idle_swings % _IDLE_SWINGS == 0:
            if not walk.replan(ctx, pos):  # no path (fail), or an actor in the way (wait)
                return True
            walk.best_left = math.inf  # a fresh plan is measured afresh
            walk.decide_on(ctx, pos, heading)
            return True  # decided here: the caller must not choose a second swing
    return False


def stuck(walk, ctx, pos) -> bool:
    """Whether ``walk`` (a ``_WalkTo`` at ``pos``, planned) is done with for this decision
    because its body has come no nearer (``_PROGRESS_M``, straight to the goal) in
    ``_STUCK_DECISIONS`` decisions, whatever it did meanwhile (waits, swings, re-plans whose
    shorter paths looked like progress): the bound that keeps a walk among walkers from
    running on for ever. Then it asks an arrived walker on its way (straight to the goal or
    to its waypoint) to make way and has ``_STUCK_GRACE`` decisions more (each arrived walker
    is asked once by a walker: circle_32@4's w25, round the outside of a ring of walkers on
    their places, came to one standing on its way back in and failed), or fails naming the
    actor in its way. False (nothing done) while it is not stuck."""
    d = float(np.hypot(*(walk.route.goal - pos)))
    if d < walk.best_dist - _PROGRESS_M:
        walk.best_dist, walk.far_decisions, walk.stuck_limit = d, 0, _STUCK_DECISIONS
        return False
    walk.far_decisions += 1
    if walk.far_decisions <= walk.stuck_limit:
        return False
    if ask_way(walk, ctx, pos, blocked=True):
        walk.stuck_limit = walk.far_decisions + _STUCK_GRACE
        return True
    blocker = walk.in_the_way(pos, walk.route.goal)
    why = f"no nearer to the goal from ({pos[0]:.2f}, {pos[1]:.2f}) in {walk.far_decisions - 1}"
    walk.fail_now(ctx, why + " decisions" + blocked_by(blocker, walk.route.goal))
    return True


def blocker_ahead(walk, pos, w, ahead: float | None = None) -> tuple[str | None, np.ndarray]:
    """The actor in the way of ``walk`` from ``pos`` towards the waypoint ``w`` (x, z), or
    within ``ahead`` m of that way, if given (None if nobody), and the end of the way looked
    along (the waypoint, or the point ``ahead`` m towards it)."""
    w = np.asarray(w, float)
    if ahead is not None:
        w = pos + (w - pos) * min(1.0, ahead / max(float(np.hypot(*(w - pos))), 1e-9))
    return walk.in_the_way(pos, w), w


def blocked_by(blocker: str | None, to) -> str:
    """The words a failure's reason ends with when actor ``blocker`` stands in the walker's
    way towards the floor point ``to`` (x, z): its name and that point, so that the claim
    carries the geometry it is true of (the way from where the body stands, its "from (x,
    z)", to ``to``; tools/crowd_suite.py checks it against that segment). "" for nobody."""
    if blocker is None:
        return ""
    return f", blocked by {blocker!r} on its way to ({to[0]:.2f}, {to[1]:.2f})"


def over_bound(walk, pos, ahead: float | None = None) -> str | None:
    """Why ``walk`` (at ``pos``) fails now that it is past its bound (``walk.deadline``),
    naming the actor in its way to the waypoint it aims at (within ``ahead`` m, if given);
    None while it is within it."""
    if walk.deadline is None or walk.world.time <= walk.deadline:
        return None
    fps = walk.world.fps
    w = walk.path[walk.i] if walk.path else walk.target.centre()
    blocker, to = blocker_ahead(walk, pos, w, ahead)
    why = (
        f"took {(walk.world.time - walk.started) / fps:.1f} s, longer than its bound of "
        f"{(walk.deadline - walk.started) / fps:.1f} s ({_passing._BOUND_FACTOR:g} times its way "
        f"at its pace + {_passing._BOUND_SLACK_S:g} s), from ({pos[0]:.2f}, {pos[1]:.2f})"
    )
    return why + blocked_by(blocker, to)
