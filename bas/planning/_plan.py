"""The planner's entry point, :func:`plan_path` (seed 4.4.1), and its answer,
:class:`PlanResult`."""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from bas.planning._obstacles import (
    Circle,  # noqa: F401  (the example of plan_path uses it)
    Obstacle,
    _fmt,
    _margin,
    _point,
)
from bas.planning._scene import _Scene
from bas.planning._search import _depth_schedule, _Search, _shortcut

DEFAULT_MAX_DEPTH = 32
DEFAULT_MAX_EXPANSIONS = 2000


@dataclass(frozen=True)
class PlanResult:
    """What :func:`plan_path` found.

    Attributes
    ----------
    ok : bool
    waypoints : tuple of (x, z) float, metres
        The points to walk through in order, excluding the start and ending with the goal when
        ``ok``; empty when not ``ok``.
    reason : str
        ``""`` when ``ok``; otherwise one sentence naming the cause.
    blocking : str
        The obstacle at fault (its name, or ``"obstacles[i]"`` when it has none); ``""`` when
        ``ok`` or unknown.
    expansions : int
        Segments tested by the subdivision (a measure of the work done).
    """

    ok: bool
    waypoints: tuple[tuple[float, float], ...]
    reason: str = ""
    blocking: str = ""
    expansions: int = 0


def plan_path(
    start,
    goal,
    obstacles: Iterable[Obstacle],
    clearance: float = 0.0,
    max_depth: int = DEFAULT_MAX_DEPTH,
    shortcut: bool = True,
    *,
    max_expansions: int = DEFAULT_MAX_EXPANSIONS,
) -> PlanResult:
    """Plan a collision-free polyline on the floor from ``start`` to ``goal`` (seed 4.4.1).

    The seed's segment subdivision: if the straight segment is blocked, pick a waypoint M
    beside the first obstacle it crosses (Figure 4-24 for a circle, 4-25 for a rectangle) and
    solve start-M and M-goal the same way; then (``shortcut``) drop the waypoints that a
    straight free segment can skip.

    Parameters
    ----------
    start, goal : (x, z) float, metres
        On the floor (the x-z plane).
    obstacles : iterable of Circle or Rect
        The bounding areas, not yet grown.
    clearance : float, metres, >= 0
        The walker's radius: every obstacle is grown by it before planning.
    max_depth : int
        Deepest recursion of the subdivision. The search is run with rising depth limits
        (4, 6, 8, 11, ...) up to this one and stops at the first that finds a path.
    shortcut : bool
        Run the greedy shortcut pass over the waypoints.
    max_expansions : int
        Most segments tested in all; the search gives up (``ok=False``) past it.

    Returns
    -------
    PlanResult
        ``ok`` with ``waypoints`` ending in ``goal`` (exactly ``(goal,)`` when the straight line
        is free), or ``ok=False`` with a ``reason`` and the ``blocking`` obstacle.

    Raises
    ------
    ValueError
        A point that is not a finite (x, z) pair, a negative clearance or limit.
    TypeError
        An obstacle that is neither a Circle nor a Rect.

    Notes
    -----
    A start inside a grown obstacle (an actor standing close to a table) may leave it: the
    segments from the start are blocked by such an obstacle only where they would go deeper
    into it. A goal inside one is a failure. No waypoint lies inside any grown obstacle.
    Obstacles are static: re-plan when an actor moves.

    Examples
    --------
    >>> res = plan_path((-3.0, 0.0), (3.0, 0.0), [Circle((0.0, -0.2), 1.0, "table")])
    >>> res.ok, res.waypoints[-1]
    (True, (3.0, 0.0))
    >>> plan_path((0.0, 0.0), (1.0, 0.0), [Circle((1.0, 0.0), 0.5, "table")]).reason
    "goal (1.000, 0.000) is inside obstacle 'table' (grown by the clearance of 0.000 m)"
    """
    start = _point(start, "start")
    goal = _point(goal, "goal")
    if int(max_depth) < 0 or int(max_expansions) < 1:
        raise ValueError(
            f"max_depth must be >= 0 and max_expansions >= 1, got {max_depth!r}, {max_expansions!r}"
        )
    clearance = _margin(clearance, "clearance")
    grown = tuple(ob.grown(clearance) for ob in obstacles) if clearance else tuple(obstacles)
    scene = _Scene(grown)

    inside_goal = scene.containing(goal)
    if inside_goal:
        j = inside_goal[0]
        return PlanResult(
            False,
            (),
            f"goal {_fmt(goal)} is inside obstacle {scene.label(j)!r}"
            f" (grown by the clearance of {float(clearance):.3f} m)",
            scene.label(j),
        )
    mask = np.zeros(scene.n, dtype=bool)
    inside_start = scene.containing(start)
    mask[inside_start] = True
    scene.set_exempt(mask)

    # Iterative deepening: the first path found is one of the shallowest (fewest nested
    # detours), and a cluttered corner cannot swallow the whole budget at the deepest level.
    search = _Search(scene, 0, int(max_expansions))
    pts = None
    for depth in _depth_schedule(int(max_depth)):
        search.max_depth = depth
        search.depth_hit = False
        pts = search.find(start, goal, True, 0, ())
        if pts is not None or search.exhausted or not search.depth_hit:
            break
    if pts is None:
        return _failure(search, scene, start, inside_start)
    if shortcut and len(pts) > 1:
        pts = _shortcut(scene, start, pts)
    return PlanResult(True, tuple(pts), "", "", search.expansions)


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
    return PlanResult(False, (), why, name, search.expansions)
