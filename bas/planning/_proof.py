"""The proofs of no path (docs/planning.md, "No path"): an A* search of the exact method
(:mod:`bas.planning._exact`) that runs out of nodes has visited every node the start can reach,
so no path exists; this module says which end is enclosed and by what.

numpy and the standard library only.
"""

from __future__ import annotations

import math

import numpy as np

from bas.planning._obstacles import _fmt
from bas.planning._scene import _Scene

_NAMES_SHOWN = 6


def enclosure(
    room, scene: _Scene, start, goal, enclosed, searched=None
) -> tuple[str, tuple[str, ...]]:
    """What a failed search proved, in words: which end is enclosed (the one whose search
    reached fewer obstacles), by which obstacles (those its search reached and those that rays
    from it meet first) and whether by the floor's edge too (a ray from it meets the edge
    first). ``enclosed`` is ``(obstacles reached from the start, from the goal)`` (indices);
    ``searched``: the point the search set out from when the start lay inside obstacles and
    was moved out of them (None: the start): the rays go out from there, since rays from
    inside an obstacle meet none of its neighbours that wall the start in with it (room_30@4:
    a start inside 't2' and a walker's swept area, walled in beyond them by two walkers, was
    said to be enclosed by 't2' alone). Returns ``(reason, the obstacles' names)``."""
    from_start, from_goal = enclosed
    if len(from_goal) <= len(from_start):
        who, p, ray_p, js = "goal", goal, goal, set(from_goal)
    else:
        ray_p = start if searched is None else searched
        who, p, js = "start", start, set(from_start)
    hits, edge = _ray_hits(scene, room.bounds, ray_p)
    js = sorted(js | hits)
    names = tuple(scene.label(j) for j in js)
    shown = ", ".join(repr(n) for n in names[:_NAMES_SHOWN])
    if len(names) > _NAMES_SHOWN:
        shown += f" and {len(names) - _NAMES_SHOWN} more"
    if not names:
        what = "the edge of the floor"
    else:
        what = shown + (" and the edge of the floor" if edge else "")
    return f"no path exists: the {who} {_fmt(p)} is enclosed by {what}", names


_RAYS = 72


def _ray_hits(scene: _Scene, bounds, p) -> tuple[set, bool]:
    """The obstacles that rays from ``p`` (every 5 degrees) meet first, and whether one ray
    meets the floor's edge first."""
    ang = np.arange(_RAYS) * (2.0 * math.pi / _RAYS)
    u = np.stack([np.cos(ang), np.sin(ang)], 1)
    if bounds is not None:
        x0, z0, x1, z1 = bounds
        with np.errstate(divide="ignore", invalid="ignore"):
            tx = np.where(u[:, 0] > 0, (x1 - p[0]) / u[:, 0], (x0 - p[0]) / u[:, 0])
            tz = np.where(u[:, 1] > 0, (z1 - p[1]) / u[:, 1], (z0 - p[1]) / u[:, 1])
        tx = np.where(np.abs(u[:, 0]) > 1e-12, tx, np.inf)
        tz = np.where(np.abs(u[:, 1]) > 1e-12, tz, np.inf)
        reach = np.maximum(np.minimum(tx, tz), 0.0)
    else:
        span = max((abs(c) for ob in scene.obstacles for c in ob.center), default=0.0)
        reach = np.full(_RAYS, 2.0 * span + 1e3)
    a = np.broadcast_to(np.asarray(p, float), u.shape)
    b = a + u * reach[:, None]
    if scene.n == 0:
        return set(), bounds is not None
    t = scene.entries(a, b, from_start=False)
    first = np.argmin(t, axis=1)
    met = np.isfinite(t[np.arange(_RAYS), first])
    return set(first[met].tolist()), bool(bounds is not None and (~met).any())
