"""The public segment tests: is a segment free, which obstacle blocks it first, and the
length of a polyline."""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from bas.planning._obstacles import Obstacle, _point
from bas.planning._scene import _Scene


def segment_is_free(a, b, obstacles: Iterable[Obstacle]) -> bool:
    """Whether the straight segment from ``a`` to ``b`` crosses none of ``obstacles``.

    Parameters
    ----------
    a, b : (x, z) float, metres
    obstacles : iterable of Circle or Rect
        Used as given (grow them first for a walker of some radius).

    Returns
    -------
    bool
        ``True`` when the segment stays out of every obstacle's interior (touching a boundary
        is free).
    """
    return first_blocking(a, b, obstacles) is None


def segments_are_free(a, b, obstacles: Iterable[Obstacle]) -> np.ndarray:
    """Batched :func:`segment_is_free`: M segments against all obstacles in one numpy pass.

    Parameters
    ----------
    a, b : (M, 2) float, metres
        Segment starts and ends, ``(x, z)`` rows.
    obstacles : iterable of Circle or Rect
        Used as given.

    Returns
    -------
    (M,) bool
        ``True`` where segment i crosses no obstacle.

    Raises
    ------
    ValueError
        ``a`` and ``b`` not both of shape (M, 2), or not finite.
    """
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    if a.ndim != 2 or a.shape[1:] != (2,) or a.shape != b.shape:
        raise ValueError(f"a and b must both be (M, 2) arrays, got {a.shape} and {b.shape}")
    if not (np.isfinite(a).all() and np.isfinite(b).all()):
        raise ValueError("segment ends must be finite")
    return _Scene(tuple(obstacles)).free_many(a, b, from_start=False)


def first_blocking(a, b, obstacles: Iterable[Obstacle]) -> Obstacle | None:
    """The first obstacle the segment ``a`` -> ``b`` enters, walking from ``a``.

    Parameters
    ----------
    a, b : (x, z) float, metres
    obstacles : iterable of Circle or Rect

    Returns
    -------
    Circle or Rect or None
        The obstacle with the smallest entry parameter (the first in ``obstacles`` on a tie),
        ``None`` when the segment is free. An obstacle containing ``a`` is entered at once.
    """
    scene = _Scene(tuple(obstacles))
    hit = scene.first_hit(_point(a, "a"), _point(b, "b"), from_start=False)
    return None if hit is None else scene.obstacles[hit[0]]


def path_length(start, waypoints: Iterable) -> float:
    """Length in metres of the polyline ``start``, ``*waypoints``."""
    pts = np.array([_point(start, "start")] + [_point(w, "waypoint") for w in waypoints])
    if pts.shape[0] < 2:
        return 0.0
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())
