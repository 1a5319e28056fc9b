"""Walkers among walkers: the walks under way (on the world's traffic table) and taking turns
for places (a walker waits rather than stand where it would shut another out of its goal).
Seed 4.3.2 (the cast: who is where), docs/walking.md, "Crowds"."""

from __future__ import annotations

import numpy as np

from bas.planning import Circle, plan_path
from bas.skills.walking._choice import PERSONAL_M
from bas.skills.walking._obstacles import prop_obstacles

_SHUT_M = 1.5  # a walker takes its place after those whose places are this close (m) ...
# ... if its standing there would shut them out (shuts_out)


def _circle_at(p, radius, name):
    return Circle((float(p[0]), float(p[1])), float(radius), name=name)


def walks_of(world) -> dict:
    """The world's ``walk_to`` walks under way (either ``avoid``), by actor name: who among
    the actors in a walker's way will move on (a walker) and who stands for good. Kept on the
    world's traffic table, not in the module."""
    traffic = world.traffic
    got = getattr(traffic, "walks", None)
    if got is None:
        got = traffic.walks = {}
    return got


def is_walking(world, name: str) -> bool:
    """Whether actor ``name`` has a ``walk_to`` under way (it will move on)."""
    w = walks_of(world).get(name)
    return w is not None and not w.process.done and w.actor is world.cast.actors.get(name)


def stays_clear(walk, rest: np.ndarray, least: float) -> bool:
    """Whether the body of ``walk`` standing at ``rest`` for the rest of a wait (stages 2-4)
    keeps at least ``least`` of room from the swings the others have published and are making
    (a walker that decided before this one, seeing it feet apart, may be swinging towards
    where it will stand). Only the published tracks: a walker deciding later sees this one's
    wait."""
    body, now = walk.body, walk.world.time
    f = now + np.array([2.0, 3.0, 4.0]) * body.stage
    for n, o in walk.world.cast.actors.items():
        if n == walk.name:
            continue
        intent = body.traffic.intent(o)
        if intent is None or intent[0][-1] <= now:
            continue
        fr, pts = intent
        at = np.stack([np.interp(f, fr, pts[:, 0]), np.interp(f, fr, pts[:, 1])], axis=1)
        gap = np.hypot(*(at - rest).T) - (o.radius + body.radius + PERSONAL_M)
        if float(gap.min()) < least:
            return False
    return True


def shuts_out(walk, goal, here=None) -> str | None:
    """The walker (a walk under way, its goal within ``_SHUT_M`` of ``goal``) that ``walk``
    standing at ``goal`` would shut out of its own goal: the others standing for good
    and the props leave it a way there, but not with this body at ``goal`` too (a place
    in a block of places, the last way in between two taken ones). Of two walkers that
    would shut each other out, only the later in the cast's order waits. With ``here``
    (where it would wait), only one that it does not shut out standing there: waiting in
    its way would help nobody. None if nobody."""
    walks = walks_of(walk.world)
    cast = walk.world.cast
    mine = list(cast.actors).index(walk.name)
    for n in sorted(walks):
        w = walks[n]
        if n == walk.name or not is_walking(walk.world, n) or w.route is None:
            continue
        theirs = w.route.goal
        if float(np.hypot(*(theirs - goal))) > _SHUT_M:
            continue
        there = w.body.actor.position()
        if float(np.hypot(*(there - theirs))) < w.near + 0.05:
            continue  # there already
        if _shuts(walk, w, goal, theirs, there):
            if here is not None and _shuts(walk, w, here, theirs, there):
                continue  # it stands in the way already: no use waiting here
            if list(cast.actors).index(n) > mine and walk.route is not None:
                if _shuts(w, walk, theirs, goal, walk.body.actor.position()):
                    continue  # each would shut the other out: the later one waits
            return n
    return None


def _shuts(walk, other, goal, theirs, there) -> bool:
    """Whether ``other`` (at ``there``) has a way to ``theirs`` round the props and the
    actors standing for good, and none once this walker stands at ``goal`` too."""
    cast = walk.world.cast
    stand = [
        _circle_at(o.position(), o.radius, n)
        for n, o in cast.actors.items()
        if n not in (walk.name, other.name) and not is_walking(walk.world, n)
    ]
    props = prop_obstacles(walk.world, other.exclude_props)
    r = other.body.radius
    bounds = other.planner.floor_bounds()
    free = plan_path(tuple(there), tuple(theirs), props + stand, clearance=r, bounds=bounds)
    if not free.ok:
        return False  # shut out already, or never had a way: not this walker's doing
    me = _circle_at(goal, walk.body.radius, walk.name)
    obs = props + stand + [me]
    return not plan_path(tuple(there), tuple(theirs), obs, clearance=r, bounds=bounds).ok
