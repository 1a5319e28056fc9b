"""Path planning on the floor by segment subdivision (seed 4.4 and 4.4.1).

The floor is the x-z plane of the right-handed, Y-up world; a point on it is an ``(x, z)`` pair
in metres. Obstacles are bounding areas (seed 4.4.1): a :class:`Circle` for a small object (a
chair, a table, another actor) and a :class:`Rect` for a large one (a counter).

:func:`plan_path` is the seed's Prolog ``find_path``::

    find_path(A, B) = find_path(A, M) ++ find_path(M, B)   if A-B is blocked, M a waypoint
    find_path(A, B) = [B]                                  otherwise

made safe (bounded depth and work, iterative deepening, no waypoint inside an obstacle,
backtracking to the other side of an obstacle when one side fails) and followed by a greedy
shortcut pass. See ``docs/planning.md`` for the rules and the limitations.

Conventions
-----------
* A point is *inside* an obstacle when it lies more than ``TOLERANCE_M`` inside its boundary; a
  segment that only touches the boundary (tangent, or running along a side) is free.
* ``Rect.angle_deg`` is the rotation about +Y, right-handed: a positive angle turns the
  rectangle's local +x axis towards -z, i.e. local ``(1, 0)`` is ``(cos a, -sin a)`` in
  ``(x, z)`` and local ``(0, 1)`` is ``(sin a, cos a)`` (the same as ``geometry.rotation_y``).
* The obstacles given to :func:`segment_is_free` and :func:`first_blocking` are used as they
  are; :func:`plan_path` first grows them by the walker's ``clearance``.
"""

from bas.planning._obstacles import CIRCLE_PUSH, RECT_PUSH_M, TOLERANCE_M, Circle, Obstacle, Rect
from bas.planning._plan import (
    ACCEPT_RATIO,
    DEFAULT_MAX_DEPTH,
    DEFAULT_MAX_EXPANSIONS,
    Failure,
    PlanResult,
    plan_path,
)
from bas.planning._segments import first_blocking, path_length, segment_is_free, segments_are_free

__all__ = [
    "Circle",
    "Rect",
    "Obstacle",
    "PlanResult",
    "Failure",
    "ACCEPT_RATIO",
    "plan_path",
    "segment_is_free",
    "segments_are_free",
    "first_blocking",
    "path_length",
    "TOLERANCE_M",
    "CIRCLE_PUSH",
    "RECT_PUSH_M",
    "DEFAULT_MAX_DEPTH",
    "DEFAULT_MAX_EXPANSIONS",
]
