"""Walkers that have arrived let a late one through (docs/walking.md, "Crowds"): a walker
held up with an arrived walker standing in its way asks it to make way, and that one steps
aside off the late walker's way, waits there until the late one has gone by (or its walk has
ended), and walks back to its place, facing as it stood, as people standing in a crowd do.

Without it the walkers that arrived first stand for good, and in a dense crowd they fence the
late ones out of their own places (the circle of 32: a ring of walkers on their goals 0.9 m
apart, bodies 0.6 m across) or block their way (the circle of 16: one standing on the way
across). Seed 4.3.2 (the cast: who is where).
"""

from __future__ import annotations

import math

import numpy as np

from bas.planning import segment_is_free
from bas.skills.registry import procedure
from bas.skills.walking._obstacles import prop_obstacles
from bas.skills.walking._places import is_walking, segment_gap, walks_of

#: A walker asks for way after this many decisions without progress along its path
ASK_IDLE = 3
#: An arrived walker this close (m, between the circles) to the way ahead is in it (the
#: personal gap and a little: one merely beside the way is passed)
WAY_M = 0.1
#: ... for a walker this close (m) to its goal: the way into its place
GOAL_M = 2.0
#: An arrived walker makes way at most this many times (a crowd cannot keep it moving for ever)
MAX_MAKE_WAY = 3
#: It steps aside until the late walker's way passes its body by this much (m) more than the
#: two bodies and the personal gaps
ASIDE_PAD_M = 0.15
_ASIDE_MIN_M, _ASIDE_MAX_M = 0.25, 0.8
_TIGHT_M = 0.07  # a spot keeps two personal gaps from the others, or this (m) nearer the way
#: The ring of spots an arrived walker in a block of places steps to (aside_point): every
#: ``_RING_DEG`` degrees, at these distances (m), the nearest first
_RING_DEG = 22.5
_RING_M = (0.45, 0.65, 0.85, 1.05)
_HOME_M = 0.1  # an arrived walker still counts as on its place this close to it (m)
_PASSED_M = 1.5  # the late walker has gone by when this far (m) from the place, and receding


def _table(world) -> dict:
    traffic = world.traffic
    got = getattr(traffic, "arrived", None)
    if got is None:
        got = traffic.arrived = {}
    return got


def note_arrival(walk) -> None:
    """Record that ``walk`` (a ``_WalkTo``) arrived: where its actor stands and faces, and
    its goal, so that a late walker may ask it to make way and it can come back there."""
    pos, heading = walk.body.rest()
    rec = _table(walk.world).get(walk.name)
    made = rec["made"] if rec is not None else 0
    goal = _goal_of(walk)
    _table(walk.world)[walk.name] = {
        "at": np.asarray(pos, float).copy(),
        # its place: the goal it walked to (walking back to where it stood instead, within
        # ARRIVE_M of that, drifts: circle_32@5's w15 ended 0.103 m off its goal)
        "goal": np.asarray(pos if goal is None else goal, float).copy(),
        "heading": float(heading),
        "made": made,
        "asked": rec["asked"] if rec is not None else set(),
    }


def arrived_standing(world, name: str):
    """The arrival record of actor ``name`` if it arrived with a walk, still stands on that
    place and does nothing else (idle); else None."""
    rec = _table(world).get(name)
    if rec is None:
        return None
    a = world.cast.actors.get(name)
    if a is None or not a.motion.is_idle():
        return None
    if float(np.hypot(*(a.position() - rec["at"]))) > _HOME_M:
        return None
    return rec


def _goal_of(walk) -> np.ndarray | None:
    """The goal of ``walk``: its route's, or before any route its target point's (None for a
    prop or an actor target not planned yet)."""
    if walk.route is not None:
        return np.asarray(walk.route.goal, float)
    point = getattr(walk.target, "point", None)
    return None if point is None else np.asarray(point, float)


def arrived_in_the_way(
    walk, pos, blocked: bool = False, boxed: bool = False
) -> tuple[str, np.ndarray, np.ndarray] | None:
    """The arrived walker (:func:`arrived_standing`) nearest the way ahead of ``walk`` from
    ``pos`` when its goal is within ``GOAL_M`` (straight to its goal, and towards its
    waypoint; its circle within ``WAY_M`` of either), or, ``blocked`` (no path, none but
    through standing actors, or no progress for as long as the walk would bear), anywhere on
    the straight way to its goal or its waypoint (so too, from any distance, when its goal
    is :func:`boxed_in`); with the segment it
    is nearest; None if nobody. Held up farther from its goal, a walker plans round the
    arrived ones as round any standing actor: asking them to move there only stirs a crowd.
    One that has made way ``MAX_MAKE_WAY`` times, or once for ``walk`` already, is not
    asked. ``boxed`` (no safe step at all): with nobody ahead, the arrived walker pressing on
    its body (within ``WAY_M``, beside or behind it) instead, with the way to its waypoint."""
    pos = np.asarray(pos, float)
    goal = _goal_of(walk)
    if goal is None:
        return None
    if not blocked and float(np.hypot(*(goal - pos))) >= GOAL_M:
        if not boxed_in(walk, goal):
            return None  # held up on the way: walkers who arrived are planned round, as props
        blocked = True  # its only way in passes arrived walkers: ask them from here
    ways = [goal] if blocked or not walk.path else []  # with a path, the way it plans
    if walk.path:
        ways.append(np.asarray(walk.path[walk.i], float))
    best, out = WAY_M, None
    for n, o in _askable(walk):
        p = o.position()
        for w in ways:
            if float((p - pos) @ (w - pos)) <= 0.0:
                continue  # beside or behind it: not in the way ahead
            d, _ = segment_gap(pos, w, p)
            gap = d - o.radius - walk.body.radius
            if gap < best:
                best, out = gap, (n, pos, w)
    if out is None and boxed:
        out = _pressing(walk, pos, ways[-1])
    return out


def _askable(walk):
    """The arrived walkers ``walk`` may still ask to make way, by name: ``(name, actor)``
    of each standing idle on its place that has made way fewer than ``MAX_MAKE_WAY`` times
    and not yet for ``walk``."""
    for n in sorted(walk.world.cast.actors):
        if n == walk.name or is_walking(walk.world, n):
            continue
        rec = arrived_standing(walk.world, n)
        if rec is None or rec["made"] >= MAX_MAKE_WAY or walk.name in rec["asked"]:
            continue
        yield n, walk.world.cast.actors[n]


def boxed_in(walk, goal) -> bool:
    """Whether the ``goal`` of ``walk`` is fenced in by standing actors: no straight way out
    of it (one of 24 directions) passes them all, each grown by the walker's clearance (the
    late one's place in a block of places taken before it: 0.9 m apart, bodies 0.6 m)."""
    circles = [
        (o.position(), o.radius + walk.body.clearance)
        for n, o in walk.world.cast.actors.items()
        if n != walk.name and not is_walking(walk.world, n)
    ]
    if not circles:
        return False
    c = np.array([x for x, _ in circles])
    r = np.array([x for _, x in circles])
    t = np.radians(np.arange(0.0, 360.0, 15.0))
    u = np.stack([np.cos(t), np.sin(t)], axis=1)  # (24, 2)
    far = float((np.hypot(*(c - goal).T) + r).max()) + 0.05
    # each ray from the goal against each circle: the nearest approach within the ray
    proj = np.clip(np.einsum("kd,rd->rk", c - goal, u), 0.0, far)  # (24, K)
    near = goal + proj[:, :, None] * u[:, None, :]  # (24, K, 2)
    gap = np.hypot(*(near - c[None]).transpose(2, 0, 1)) - r[None]
    return not bool((gap > 0.0).all(axis=1).any())


def _pressing(walk, pos, w) -> tuple[str, np.ndarray, np.ndarray] | None:
    """The arrived walker (one that may still be asked) whose body is within ``WAY_M`` of
    that of ``walk`` at ``pos``, nearest first, with the way ``pos``-``w``; None if nobody."""
    best, out = WAY_M, None
    for n, o in _askable(walk):
        gap = float(np.hypot(*(o.position() - pos))) - o.radius - walk.body.radius
        if gap < best:
            best, out = gap, (n, pos, np.asarray(w, float))
    return out


def aside_point(walk, name: str, a, b, ways=()) -> np.ndarray | None:
    """Where the arrived walker ``name`` steps to, off the way a-b of ``walk``: straight away
    from that way (perpendicular to it) until the way passes its body by the two bodies, the
    personal gaps and ``ASIDE_PAD_M``, else as far the other side of the way, else straight
    away from the late walker's goal; the first of these spots that keeps a body and two
    personal gaps from every other actor and whose way there crosses no prop, else one
    just off the way either side (without the ``ASIDE_PAD_M``) that keeps ``_TIGHT_M``. None when no
    spot is free.

    Each spot must also leave ``ways`` (segments (a, b): the late walker's way into its goal)
    as clear as a-b. Where none of the spots above does (in a block of places 0.9 m apart:
    straight off the way is a neighbour's place, away from the goal is the late walker's way
    in), the nearest spot of a ring round it (``_RING_DEG`` apart, ``_RING_M`` away) that
    does: out of the block, off the way in, as people in a crowd step back to let one
    through. Of these, the first off the goals of the walks under way (standing on one, it
    would keep that walker out until it walks back: door_20@6's d15 made way for d10 on d16's
    goal, and d16 gave up 5 frames before it left), else the first."""
    from bas.skills.walking._choice import PERSONAL_M

    world = walk.world
    o = world.cast.actors[name]
    p = o.position()
    a, b = np.asarray(a, float), np.asarray(b, float)
    d, q = segment_gap(a, b, p)
    u = b - a
    u = u / max(float(np.hypot(*u)), 1e-9)
    right = np.array([u[1], -u[0]])
    side = (p - q) / d if d > 1e-6 else right
    need = o.radius + walk.body.radius + 2 * PERSONAL_M + ASIDE_PAD_M
    step = min(_ASIDE_MAX_M, max(_ASIDE_MIN_M, need - d))
    spots = [p + side * step, p - side * (need + d)]  # off the way: this side, the other
    out = p - _goal_of(walk)
    n = float(np.hypot(*out))
    if n > 1e-6:
        spots.append(p + out / n * step)  # away from its goal
    props = [g.grown(o.radius) for g in prop_obstacles(world)]
    # then, where none of those is clear, nearer spots off the way, keeping less room
    tight = need - ASIDE_PAD_M - d
    near = [p + side * tight, p - side * (need - ASIDE_PAD_M + d)]
    ways = [(a, b)] + [(np.asarray(x, float), np.asarray(y, float)) for x, y in ways]
    ring = [
        p + r * np.array([math.cos(t), math.sin(t)])
        for r in _RING_M
        for t in np.radians(np.arange(0.0, 360.0, _RING_DEG))
    ]
    cands = [(x, 2 * PERSONAL_M, need) for x in spots]
    cands += [(x, 2 * PERSONAL_M, need) for x in ring] if len(ways) > 1 else []
    cands += [(x, _TIGHT_M, need - ASIDE_PAD_M) for x in near]
    goals = _goals_under_way(world, o.radius)
    for off_goals in (True, False):  # off the goals of the walks under way, if it can
        for spot, least, off in cands:
            if float(np.hypot(*(spot - p))) > _ASIDE_MAX_M + 0.5:
                continue
            if len(ways) > 1 and any(segment_gap(x, y, spot)[0] < off - 1e-6 for x, y in ways[1:]):
                continue  # it would stand in the late walker's way in
            if off_goals and len(goals) and bool((np.hypot(*(goals[0] - spot).T) < goals[1]).any()):
                continue  # on another's goal: that one would wait for it there
            clear = True
            for m, other in world.cast.actors.items():
                if m == name:
                    continue
                gap = float(np.hypot(*(other.position() - spot))) - other.radius - o.radius
                if gap < least:
                    clear = False
                    break
            if clear and segment_is_free(tuple(p), tuple(spot), props):
                return spot
    return None


def _goals_under_way(world, radius: float) -> tuple:
    """The goals (K, 2) of the walks under way and how near (K,) a body of ``radius`` stands
    on each (where that walk counts its goal occupied: its clearance and the radius)."""
    walks = [w for n, w in sorted(walks_of(world).items()) if is_walking(world, n)]
    walks = [w for w in walks if w.route is not None]
    if not walks:
        return ()
    goals = np.array([w.route.goal for w in walks], float)
    return goals, np.array([radius + w.body.clearance for w in walks])


def ask_way(walk, ctx, pos, blocked: bool = False, boxed: bool = False) -> bool:
    """``walk`` (a ``_WalkTo``) held up (``blocked``: it has no path; ``boxed``: no safe
    step either): ask the arrived walker in its way (:func:`arrived_in_the_way`) to make way
    (:func:`make_way`) and wait a swing for it. The spot it steps to leaves the straight way
    from ``pos`` into the goal clear too. True when it asked (and
    waits)."""
    got = arrived_in_the_way(walk, pos, blocked, boxed)
    if got is None:
        return False
    name, a, b = got
    world = walk.world
    rec = _table(world)[name]
    home = rec["goal"]
    h = math.radians(rec["heading"])
    face = home + np.array([math.cos(h), -math.sin(h)])  # heading 0 = +x, positive to -z
    rec["asked"].add(walk.name)
    goal = _goal_of(walk)
    aside = aside_point(walk, name, a, b, [(np.asarray(pos, float), goal)])
    if aside is None:
        return False
    rec["made"] += 1
    world.run_skill(
        name,
        "make_way",
        walk.name,
        f"{aside[0]:.4f},{aside[1]:.4f}",
        f"{home[0]:.4f},{home[1]:.4f}",
        f"{face[0]:.4f},{face[1]:.4f}",
    )
    walk.wait(ctx, f"waiting for {name!r} to make way", then=walk.decide, count=False)
    return True


@procedure("make_way")
def make_way(ctx, passer: str, aside: str, home: str, face: str):
    """Make way for the walker ``passer``: walk to ``aside`` (a point "x,z"), stand there until
    ``passer`` has gone by (its walk ended, or it came within ``_PASSED_M`` of ``home`` and is
    now that far, receding and nearer its goal than ``home`` is), then walk back to ``home``
    facing ``face``. A late walker asks this of an arrived one in its way (:func:`ask_way`).
    It stands aside as long as the passer walks (bounded by the passer's walk, which fails by
    its own bound): walking back earlier it would wait for the passer to take its place
    first, and give up (door_20@4: d18 walked back after 16 swings, when d13 walked away round
    the block, and gave up after waiting 48 times; d13 then found its way in shut)."""
    world = ctx.world
    xy = np.array([float(v) for v in home.split(",")])
    state = {"was": math.inf, "came": math.inf}

    def gone(c) -> bool:
        if not is_walking(world, passer):
            return True
        p = world.cast.actors.get(passer)
        if p is None:
            return True
        d = float(np.hypot(*(p.position() - xy)))
        went = d > _PASSED_M and d > state["was"] and state["came"] < _PASSED_M
        goal = _goal_of(walks_of(world)[passer])
        if went and goal is not None:  # by, on its way: nearer its goal than the place is
            went = float(np.hypot(*(p.position() - goal))) < float(np.hypot(*(xy - goal)))
        state["was"], state["came"] = d, min(state["came"], d)
        return went

    def wait(c) -> None:
        if gone(c):
            c.call("walk_to", home, face=face)
            return
        c.save_callback(15, then=wait)

    ctx.call("walk_to", aside, near=0.1, then=wait)
