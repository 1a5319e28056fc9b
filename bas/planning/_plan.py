"""The planner's entry point, :func:`plan_path`: the seed's segment subdivision (4.4.1) first,
the exact tangent-graph method (:mod:`bas.planning._exact`) when the first try gives up or may
be far from the shortest, and its typed answer, :class:`PlanResult`."""

from __future__ import annotations

import functools
import math
from collections.abc import Iterable
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from bas.planning._exact import ARC_OVERSHOOT_M, polyline, room_for
from bas.planning._obstacles import (
    Circle,  # noqa: F401  (the example of plan_path uses it)
    Obstacle,
    _fmt,
    _margin,
    _point,
)
from bas.planning._proof import enclosure
from bas.planning._scene import _Scene
from bas.planning._search import _depth_schedule, _Search, _shortcut

DEFAULT_MAX_DEPTH = 32
#: The subdivision's budget of segment tests as the first try (the exact method answers when
#: it runs out); see docs/planning.md, "When the exact method answers".
DEFAULT_MAX_EXPANSIONS = 20
#: The subdivision's path is kept when it is at most this many times the straight distance
#: from start to goal, a lower bound of the shortest path: then it is within this ratio of the
#: optimum. Otherwise the exact method answers.
ACCEPT_RATIO = 1.03
_CACHE_PLANS = 256  # plan_path's answers kept (its memo)
_ESCAPE_M = 1e-7  # how far outside an obstacle (or inside the floor) a start is moved out to


class Failure(StrEnum):
    """Why :func:`plan_path` found no path (a ``str``: compares equal to its value)."""

    NONE = ""
    #: The goal lies inside a grown obstacle (``blockers`` names them).
    GOAL_INSIDE = "goal_inside"
    #: The goal lies off the floor (``bounds``).
    GOAL_OFF_FLOOR = "goal_off_floor"
    #: The start is inside grown obstacles and no straight way out of them was found.
    START_INSIDE = "start_inside"
    #: Proved: no path exists; ``blockers`` names the obstacles round the enclosed end.
    NO_PATH = "no_path"
    #: The subdivision gave up within its budget and the exact method was not asked for.
    BUDGET = "budget"
    #: The exact path was found but its polyline round an arc could not be kept clear of an
    #: obstacle within the arc tolerance (never seen in the tests and the bench).
    UNRESOLVED = "unresolved"


@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan_path` found: a path, or the kind of failure with a reason.

    Attributes
    ----------
    ok : bool
    waypoints : tuple of (x, z) float, metres
        The points to walk through in order, excluding the start and ending with the goal when
        ``ok``; empty when not ``ok``.
    reason : str
        ``""`` when ``ok``; otherwise one sentence naming the cause.
    blocking : str
        The first obstacle at fault (its name, or ``"obstacles[i]"`` when it has none); ``""``
        when ``ok`` or unknown.
    expansions : int
        Segments tested by the subdivision (a measure of its work).
    failure : Failure
        ``Failure.NONE`` when ``ok``.
    blockers : tuple of str
        Every obstacle at fault: those round the enclosed end for ``NO_PATH``, those holding
        the goal for ``GOAL_INSIDE``.
    method : str
        Which method answered: ``"straight"``, ``"subdivision"`` or ``"visibility"`` (the exact
        tangent graph); ``""`` for a failure found before planning.
    """

    ok: bool
    waypoints: tuple[tuple[float, float], ...]
    reason: str = ""
    blocking: str = ""
    expansions: int = 0
    failure: Failure = Failure.NONE
    blockers: tuple[str, ...] = ()
    method: str = ""


def plan_path(
    start,
    goal,
    obstacles: Iterable[Obstacle],
    clearance: float = 0.0,
    max_depth: int = DEFAULT_MAX_DEPTH,
    shortcut: bool = True,
    *,
    max_expansions: int = DEFAULT_MAX_EXPANSIONS,
    bounds=None,
    exact: bool = True,
    arc_overshoot: float = ARC_OVERSHOOT_M,
) -> PlanResult:
    """Plan a collision-free polyline on the floor from ``start`` to ``goal``.

    First the seed's segment subdivision (4.4.1): if the straight segment is blocked, pick a
    waypoint M beside the first obstacle it crosses (Figure 4-24 for a circle, 4-25 for a
    rectangle) and solve start-M and M-goal the same way; then (``shortcut``) drop the
    waypoints that a straight free segment can skip. Its path is kept when it is no longer
    than ``ACCEPT_RATIO`` times the straight distance (so within that of the optimum) and stays
    on the floor. Otherwise (``exact``) the shortest path on the tangent graph of the grown
    obstacles answers, or the proof that there is none.

    Parameters
    ----------
    start, goal : (x, z) float, metres
        On the floor (the x-z plane).
    obstacles : iterable of Circle or Rect
        The bounding areas, not yet grown (a Rect grows with rounded corners).
    clearance : float, metres, >= 0
        The walker's radius: every obstacle is grown by it before planning.
    max_depth : int
        Deepest recursion of the subdivision (iterative deepening 4, 6, 8, 11, ... up to it).
    shortcut : bool
        Run the greedy shortcut pass over the subdivision's waypoints.
    max_expansions : int
        Most segments the subdivision tests before it gives up.
    bounds : (x_min, z_min, x_max, z_max) float, metres, or None
        Where the path may go (the floor, shrunk by the walker's radius if its body must stay
        on it); ``None`` for an unbounded floor.
    exact : bool
        Let the exact method answer (``False``: the subdivision alone, as in the seed).
    arc_overshoot : float, metres
        The exact method's arcs round grown corners and circles come out as circumscribed
        polygons (no side cuts into the disc) whose vertices lie at most this far out of it:
        0.2 mm by default (lengths within a hair of the optimum); a walker asks for 2 cm (sides
        of ~36 degrees on a 0.4 m corner, which it strides along, where 2.5 cm sides made it
        step in place). A finer polygon is used where a coarse one meets another obstacle.

    Returns
    -------
    PlanResult
        ``ok`` with ``waypoints`` ending in ``goal`` (exactly ``(goal,)`` when the straight line
        is free), or ``ok=False`` with the ``failure`` kind, a ``reason`` and the ``blockers``.

    Raises
    ------
    ValueError
        A point that is not a finite (x, z) pair, a negative clearance or limit, bad bounds.
    TypeError
        An obstacle that is neither a Circle nor a Rect.

    Notes
    -----
    A start inside a grown obstacle (an actor standing close to a table) may leave it: the
    segments from the start are blocked by such an obstacle only where they would go deeper
    into it. A goal inside one is a failure. No waypoint lies inside any grown obstacle. The
    static obstacles are indexed once per room for the exact method (cached on the grown
    obstacles and the bounds), and the last 256 answers are kept (a memo: the same
    question gets the same, frozen answer). Re-plan when something moves.

    Examples
    --------
    >>> res = plan_path((-3.0, 0.0), (3.0, 0.0), [Circle((0.0, -0.2), 1.0, "table")])
    >>> res.ok, res.waypoints[-1]
    (True, (3.0, 0.0))
    >>> plan_path((0.0, 0.0), (1.0, 0.0), [Circle((1.0, 0.0), 0.5, "table")]).reason
    "goal (1.000, 0.000) is inside obstacle 'table' (grown by 0.00 m)"
    """
    start = _point(start, "start")
    goal = _point(goal, "goal")
    if int(max_depth) < 0 or int(max_expansions) < 1:
        raise ValueError(
            f"max_depth must be >= 0 and max_expansions >= 1, got {max_depth!r}, {max_expansions!r}"
        )
    return _plan(
        start,
        goal,
        tuple(obstacles),
        _margin(clearance, "clearance"),
        int(max_depth),
        bool(shortcut),
        int(max_expansions),
        _bounds(bounds),
        bool(exact),
        float(arc_overshoot),
    )


@functools.lru_cache(maxsize=_CACHE_PLANS)
def _plan(
    start,
    goal,
    obstacles,
    clearance,
    max_depth,
    shortcut,
    max_expansions,
    bounds,
    exact,
    arc_overshoot,
) -> PlanResult:
    """:func:`plan_path` on checked arguments: a memo of a pure function (its answer is frozen),
    least recently used of ``_CACHE_PLANS`` queries. The walkers ask the same question again
    when nothing it depends on moved (one standing and waiting, the rounds of a plan that find
    nobody new on the way), and get the same answer without planning it again."""
    grown, scene = _prepared(obstacles, clearance)

    if bounds is not None and not _on_floor(goal, bounds):
        x0, z0, x1, z1 = bounds
        return PlanResult(
            False,
            (),
            f"goal {_fmt(goal)} is off the floor (x {x0:.3f} to {x1:.3f}, z {z0:.3f} to {z1:.3f})",
            failure=Failure.GOAL_OFF_FLOOR,
        )
    inside_goal = scene.containing(goal)
    if inside_goal:
        names = tuple(scene.label(j) for j in inside_goal)
        return PlanResult(
            False,
            (),
            f"goal {_fmt(goal)} is inside obstacle {names[0]!r} (grown by {clearance:.2f} m)",
            names[0],
            failure=Failure.GOAL_INSIDE,
            blockers=names,
        )
    mask = np.zeros(scene.n, dtype=bool)
    inside_start = scene.containing(start)
    mask[inside_start] = True
    scene.set_exempt(mask)

    # 1. The seed's subdivision, with iterative deepening: the first path found is one of the
    # shallowest, and a cluttered corner cannot swallow the whole budget at the deepest level.
    search = _Search(scene, 0, int(max_expansions))
    pts = None
    for depth in _depth_schedule(int(max_depth)):
        search.max_depth = depth
        search.depth_hit = False
        pts = search.find(start, goal, True, 0, ())
        if pts is not None or search.exhausted or not search.depth_hit:
            break
    sub = None
    if pts is not None:
        if shortcut and len(pts) > 1:
            pts = _shortcut(scene, start, pts)
        if bounds is None or all(_on_floor(p, bounds) for p in pts):
            sub = tuple(pts)
    straight = math.hypot(goal[0] - start[0], goal[1] - start[1])
    if sub is not None:
        method = "straight" if len(sub) == 1 else "subdivision"
        if not exact or _length(start, sub) <= ACCEPT_RATIO * straight + 1e-12:
            return PlanResult(True, sub, "", "", search.expansions, method=method)
    if not exact:
        return _failure(search, scene, start, inside_start)

    # 2. The exact method: the tangent graph of the grown obstacles (indexed once per room).
    return _exact(
        start, goal, grown, scene, bounds, clearance, sub, search.expansions, arc_overshoot
    )


def _exact(
    start, goal, grown, scene, bounds, clearance, sub, expansions, arc_overshoot=ARC_OVERSHOOT_M
) -> PlanResult:
    room = room_for(grown, bounds)
    escape = _escape(start, grown, scene, bounds)
    if escape is None:
        names = tuple(scene.label(j) for j in scene.containing(start))
        return PlanResult(
            False,
            (),
            f"the start {_fmt(start)} is inside obstacle{'s' if len(names) > 1 else ''} "
            + ", ".join(repr(n) for n in names)
            + " and no straight way out of them was found",
            names[0] if names else "",
            expansions,
            Failure.START_INSIDE,
            names,
            "visibility",
        )
    prefix, s_free = escape
    pieces, enclosed = room.plan(s_free, goal)
    if pieces is None:
        return _no_path(room, scene, start, goal, enclosed, expansions, s_free)
    overshoot = None
    for _ in range(4):
        overshoot = arc_overshoot if overshoot is None else min(overshoot * 0.1, ARC_OVERSHOOT_M)
        wps = tuple(prefix) + tuple(polyline(room, pieces, overshoot))
        wps = wps[:-1] + ((float(goal[0]), float(goal[1])),)
        if _clear(room, bounds, wps[len(prefix) - 1] if prefix else start, wps[len(prefix) :]):
            break
    else:
        if sub is not None:
            return PlanResult(True, sub, "", "", expansions, method="subdivision")
        return PlanResult(
            False,
            (),
            "the exact path could not be kept clear of the obstacles round its arcs",
            failure=Failure.UNRESOLVED,
            method="visibility",
        )
    if sub is not None and _length(start, sub) <= _length(start, wps):
        return PlanResult(True, sub, "", "", expansions, method="subdivision")
    return PlanResult(True, wps, "", "", expansions, method="visibility")


def _no_path(room, scene, start, goal, enclosed, expansions, searched) -> PlanResult:
    """The proof's answer (:func:`bas.planning._proof.enclosure`) as a result (``searched``:
    the free point the search set out from)."""
    reason, names = enclosure(room, scene, start, goal, enclosed, searched)
    return PlanResult(
        False,
        (),
        reason,
        names[0] if names else "",
        expansions,
        Failure.NO_PATH,
        names,
        "visibility",
    )


@functools.lru_cache(maxsize=16)
def _prepared(obstacles: tuple, clearance: float):
    """The grown obstacles and their packed segment tests, kept per room (the obstacles as
    given and the clearance: frozen dataclasses, so the key is their values; a memo of a pure
    function, least recently used of 16 rooms)."""
    grown = tuple(ob.grown(clearance) for ob in obstacles) if clearance else obstacles
    return grown, _Scene(grown)


def _bounds(bounds):
    if bounds is None:
        return None
    try:
        x0, z0, x1, z1 = (float(v) for v in bounds)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"bounds must be (x_min, z_min, x_max, z_max), got {bounds!r}") from exc
    if not all(math.isfinite(v) for v in (x0, z0, x1, z1)) or x0 > x1 or z0 > z1:
        raise ValueError(f"bounds must be finite with x_min <= x_max, z_min <= z_max: {bounds!r}")
    return (x0, z0, x1, z1)


def _on_floor(p, bounds, tol: float = 1e-9) -> bool:
    x0, z0, x1, z1 = bounds
    return x0 - tol <= p[0] <= x1 + tol and z0 - tol <= p[1] <= z1 + tol


def _length(start, pts) -> float:
    out, (x, z) = 0.0, start
    for px, pz in pts:
        out += math.hypot(px - x, pz - z)
        x, z = px, pz
    return out


def _clear(room, bounds, start, wps) -> bool:
    """Whether the polyline from ``start`` (outside every grown obstacle) keeps out of them
    and on the floor (the exact shapes of the tangent graph)."""
    if bounds is not None and not all(_on_floor(p, bounds) for p in wps):
        return False
    chain = np.asarray((start,) + tuple(wps), dtype=float)
    return not bool(room.shapes.blocked(chain[:-1], chain[1:]).any())


_ESCAPE_DIRECTIONS = 72  # directions tried to leave the obstacles a start is inside
_ESCAPE_BATCH = 8  # ways out tested against the obstacles in one batch
#: the unit vectors of those directions, (cos, sin) of 2 pi k / _ESCAPE_DIRECTIONS
_ESCAPE_UNITS = tuple(
    (math.cos(a), math.sin(a))
    for a in (2.0 * math.pi * k / _ESCAPE_DIRECTIONS for k in range(_ESCAPE_DIRECTIONS))
)


def _escape(start, grown, scene: _Scene, bounds):
    """A start inside grown obstacles or off the floor moved out: ``(waypoints to the free
    point, the point)``, or ``None`` when there is no straight way out.

    Off the floor, the start is first brought onto it. Inside obstacles, the way out is the
    shortest straight move, among ``_ESCAPE_DIRECTIONS`` directions and each obstacle's own
    outward direction, that leaves every obstacle holding the start without going deeper into
    any of them (the signed distances are convex, so one that grows at the start grows all the
    way), enters no other obstacle and ends on the floor."""
    p, out = (float(start[0]), float(start[1])), []
    if bounds is not None and not _on_floor(p, bounds, 0.0):
        x0, z0, x1, z1 = bounds
        p = (min(max(p[0], x0), x1), min(max(p[1], z0), z1))
        out.append(p)
    inside = scene.containing(p)
    if not inside:
        return out, p
    units = list(_ESCAPE_UNITS)
    for j in inside:  # straight out of each obstacle, as _push_out would go
        q = _push_out(grown[j], p)
        if q != p:
            ang = math.atan2(q[1] - p[1], q[0] - p[0])
            units.append((math.cos(ang), math.sin(ang)))
    # the shortest move first (the first direction of equal length): the first that ends
    # outside every obstacle and on the floor and whose segment enters none; the exits along
    # every direction at once, the segment tests in batches (row by row the same arithmetic
    # as one at a time)
    ux, uz = np.array(units).T
    s_out = None
    for j in inside:  # the last exit (the first of equal ones, as max() keeps)
        e = scene.ray_exits(j, p[0], p[1], ux, uz)
        s_out = e if s_out is None else np.maximum(s_out, e)
    s_out = s_out + _ESCAPE_M
    idx = np.flatnonzero(s_out > 0.0)
    idx = idx[np.lexsort((idx, s_out[idx]))]  # by length, then direction
    moves = list(
        zip((p[0] + s_out[idx] * ux[idx]).tolist(), (p[1] + s_out[idx] * uz[idx]).tolist())
    )
    pending = []
    for k, q in enumerate(moves):
        if not scene.containing(q) and (bounds is None or _on_floor(q, bounds)):
            pending.append(q)
        if pending and (len(pending) == _ESCAPE_BATCH or k == len(moves) - 1):
            ends = np.array(pending)
            free = np.flatnonzero(
                scene.free_many(np.broadcast_to(np.array(p), ends.shape), ends, True)
            )
            if free.size:
                q = pending[int(free[0])]
                out.append(q)
                return out, q
            pending = []
    return None


def _push_out(ob, p):
    if isinstance(ob, Circle):
        dx, dz = p[0] - ob.center[0], p[1] - ob.center[1]
        n = math.hypot(dx, dz)
        ux, uz = (dx / n, dz / n) if n > 0.0 else (1.0, 0.0)
        s = ob.radius + _ESCAPE_M
        return (ob.center[0] + s * ux, ob.center[1] + s * uz)
    u, w = ob.to_local(p)
    hx, hz = ob.half_size
    r = ob.corner_radius
    cu, cw = hx - r, hz - r
    nu, nw = min(max(u, -cu), cu), min(max(w, -cw), cw)
    if r > 0.0 and (abs(u) > cu or abs(w) > cw):
        du, dw = u - nu, w - nw
        n = math.hypot(du, dw)
        q = (nu + du / n * (r + _ESCAPE_M), nw + dw / n * (r + _ESCAPE_M))
    elif hx - abs(u) < hz - abs(w):
        q = (math.copysign(hx + _ESCAPE_M, u), w)
    else:
        q = (u, math.copysign(hz + _ESCAPE_M, w))
    return ob.to_world(q)


def _failure(search: _Search, scene: _Scene, start, inside_start) -> PlanResult:
    j = search.no_waypoint if search.no_waypoint >= 0 else search.first_block
    name = scene.label(j) if j >= 0 else ""
    if search.exhausted:
        why = f"no path found within {search.max_expansions} segment tests (max_expansions)"
    elif search.depth_hit:
        why = f"no path found within depth {search.max_depth} (max_depth)"
    elif search.no_waypoint >= 0:
        why = f"no path found: every waypoint round obstacle {name!r} lies inside another obstacle"
    else:
        why = "no path found"
    if inside_start:
        names = ", ".join(repr(scene.label(k)) for k in inside_start)
        plural = "s" if len(inside_start) > 1 else ""
        why += f"; the start {_fmt(start)} is inside obstacle{plural} {names}"
        if j < 0:
            name = scene.label(inside_start[0])
    elif j >= 0 and search.no_waypoint < 0:
        why += f"; the way is first blocked by obstacle {name!r}"
    why += " (the subdivision alone: exact=False)"
    return PlanResult(
        False, (), why, name, search.expansions, Failure.BUDGET, (name,) if name else ()
    )
