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

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence, Union

import numpy as np

__all__ = [
    "Circle",
    "Rect",
    "Obstacle",
    "PlanResult",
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

#: Penetration (m) below which a point counts as outside an obstacle.
TOLERANCE_M = 1e-9
#: A circle's waypoint sits at ``radius * (1 + CIRCLE_PUSH) + 1e-6`` m from its centre. The
#: push keeps the new segments off the tangent and bounds the arc subdivision: a chord between
#: two waypoints at that distance is free when it spans at most ``2 acos(1 / (1 + CIRCLE_PUSH))``
#: (16 degrees for 0.01), so half a turn round a circle costs at most 16 waypoints.
CIRCLE_PUSH = 0.01
#: A rectangle's corner waypoint is pushed this far (m) out along both of its local axes.
RECT_PUSH_M = 1e-3
DEFAULT_MAX_DEPTH = 32
DEFAULT_MAX_EXPANSIONS = 2000

_ABS_PUSH_M = 1e-6
_SAME_POINT_M = 1e-7  # waypoints closer than this are the same point (loop guard)
_MAX_PUSHES = 8  # how many obstacles a waypoint may be pushed through before it is given up
_NUMPY_FROM = 48  # scenes this large test one segment with numpy, smaller ones in plain Python


def _point(p, what: str) -> tuple[float, float]:
    try:
        x, z = (float(v) for v in p)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be an (x, z) pair of numbers, got {p!r}") from exc
    if not (math.isfinite(x) and math.isfinite(z)):
        raise ValueError(f"{what} must be finite, got {(x, z)!r}")
    return (x, z)


def _fmt(p) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f})"


@dataclass(frozen=True)
class Circle:
    """A circular bounding area on the floor (seed 4.4.1: chairs, tables, actors).

    Attributes
    ----------
    center : (x, z) float, metres
    radius : float, metres, > 0
    name : str
        Used in failure reasons; may be empty.
    """

    center: tuple[float, float]
    radius: float
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "center", _point(self.center, "Circle.center"))
        r = float(self.radius)
        if not (math.isfinite(r) and r > 0.0):
            raise ValueError(f"Circle.radius must be a finite number > 0 m, got {self.radius!r}")
        object.__setattr__(self, "radius", r)

    def grown(self, margin: float) -> "Circle":
        """This circle grown by ``margin`` metres (>= 0): the walker's radius."""
        return Circle(self.center, self.radius + _margin(margin), self.name)

    def contains(self, p) -> bool:
        """Whether the point ``p`` (x, z) lies more than ``TOLERANCE_M`` inside."""
        x, z = _point(p, "p")
        return math.hypot(x - self.center[0], z - self.center[1]) < self.radius - TOLERANCE_M

    def intersects_segment(self, a, b) -> bool:
        """Whether the segment ``a``-``b`` passes through the interior (touching is free)."""
        return not segment_is_free(a, b, (self,))


@dataclass(frozen=True)
class Rect:
    """A rectangular bounding area on the floor (seed 4.4.1: a counter).

    Attributes
    ----------
    center : (x, z) float, metres
    half_size : (hx, hz) float, metres, > 0
        Half extents along the rectangle's local x and z axes.
    angle_deg : float, degrees
        Rotation about +Y. A positive angle turns local +x towards -z: local ``(1, 0)`` maps to
        ``(cos a, -sin a)`` and local ``(0, 1)`` to ``(sin a, cos a)`` in world ``(x, z)``.
    name : str
        Used in failure reasons; may be empty.
    """

    center: tuple[float, float]
    half_size: tuple[float, float]
    angle_deg: float = 0.0
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "center", _point(self.center, "Rect.center"))
        hx, hz = _point(self.half_size, "Rect.half_size")
        if not (hx > 0.0 and hz > 0.0):
            raise ValueError(f"Rect.half_size must be > 0 m on both axes, got {(hx, hz)!r}")
        object.__setattr__(self, "half_size", (hx, hz))
        a = float(self.angle_deg)
        if not math.isfinite(a):
            raise ValueError(f"Rect.angle_deg must be finite, got {self.angle_deg!r}")
        object.__setattr__(self, "angle_deg", a)

    def grown(self, margin: float) -> "Rect":
        """This rectangle with both half sizes grown by ``margin`` metres (>= 0).

        The corners stay square, so the grown rectangle contains the true Minkowski sum (which
        has rounded corners): conservative, the walker keeps a little more than ``margin`` off
        the corners.
        """
        m = _margin(margin)
        hx, hz = self.half_size
        return Rect(self.center, (hx + m, hz + m), self.angle_deg, self.name)

    def to_local(self, p) -> tuple[float, float]:
        """World ``(x, z)`` to the rectangle's local frame (metres, origin at the centre)."""
        x, z = _point(p, "p")
        c, s = _cos_sin(self.angle_deg)
        dx, dz = x - self.center[0], z - self.center[1]
        return (c * dx - s * dz, s * dx + c * dz)

    def to_world(self, q) -> tuple[float, float]:
        """Local ``(u, w)`` (metres) to world ``(x, z)``."""
        u, w = _point(q, "q")
        c, s = _cos_sin(self.angle_deg)
        return (self.center[0] + c * u + s * w, self.center[1] - s * u + c * w)

    def corners(self) -> tuple[tuple[float, float], ...]:
        """The four corners in world ``(x, z)``, counter-clockwise in the local frame."""
        hx, hz = self.half_size
        return tuple(self.to_world(q) for q in ((hx, hz), (-hx, hz), (-hx, -hz), (hx, -hz)))

    def contains(self, p) -> bool:
        """Whether the point ``p`` (x, z) lies more than ``TOLERANCE_M`` inside."""
        u, w = self.to_local(p)
        hx, hz = self.half_size
        return abs(u) < hx - TOLERANCE_M and abs(w) < hz - TOLERANCE_M

    def intersects_segment(self, a, b) -> bool:
        """Whether the segment ``a``-``b`` passes through the interior (touching is free)."""
        return not segment_is_free(a, b, (self,))


Obstacle = Union[Circle, Rect]


def _margin(margin: float, what: str = "margin") -> float:
    m = float(margin)
    if not (math.isfinite(m) and m >= 0.0):
        raise ValueError(f"{what} must be a finite number >= 0 m, got {margin!r}")
    return m


def _cos_sin(angle_deg: float) -> tuple[float, float]:
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)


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


# --------------------------------------------------------------------------------------------
# The core: one segment (scalar fast path) or M segments (numpy) against all obstacles.


class _Scene:
    """Obstacles packed for segment tests: arrays (circles and rectangles apart) for batches of
    segments, bounding circles and plain tuples for the single segments of the search."""

    def __init__(self, obstacles: Sequence[Obstacle]):
        self.obstacles = tuple(obstacles)
        for i, ob in enumerate(self.obstacles):
            if not isinstance(ob, (Circle, Rect)):
                raise TypeError(f"obstacles[{i}] must be a Circle or a Rect, got {ob!r}")
        circ = [i for i, ob in enumerate(self.obstacles) if isinstance(ob, Circle)]
        rect = [i for i, ob in enumerate(self.obstacles) if isinstance(ob, Rect)]
        self.circ_idx = np.array(circ, dtype=np.intp)
        self.rect_idx = np.array(rect, dtype=np.intp)
        self.cc = np.array([self.obstacles[i].center for i in circ], dtype=float).reshape(-1, 2)
        self.cr = np.array([self.obstacles[i].radius for i in circ], dtype=float)
        self.cr_in2 = np.maximum(self.cr - TOLERANCE_M, 0.0) ** 2
        self.rc = np.array([self.obstacles[i].center for i in rect], dtype=float).reshape(-1, 2)
        self.rh = np.array([self.obstacles[i].half_size for i in rect], dtype=float).reshape(-1, 2)
        self.rh_in = self.rh - TOLERANCE_M
        ang = np.radians([self.obstacles[i].angle_deg for i in rect])
        self.rcos, self.rsin = np.cos(ang), np.sin(ang)
        self.n = len(self.obstacles)
        # Every obstacle's bounding circle (exact for circles), for the scalar fast path.
        self.is_rect = [isinstance(ob, Rect) for ob in self.obstacles]
        self.bcx = np.array([ob.center[0] for ob in self.obstacles], dtype=float)
        self.bcz = np.array([ob.center[1] for ob in self.obstacles], dtype=float)
        self.br2 = np.array(
            [
                math.hypot(*ob.half_size) ** 2 if r else max(ob.radius - TOLERANCE_M, 0.0) ** 2
                for ob, r in zip(self.obstacles, self.is_rect)
            ],
            dtype=float,
        )
        self.rect_params = {
            i: (
                *self.obstacles[i].center,
                *_cos_sin(self.obstacles[i].angle_deg),
                self.obstacles[i].half_size[0] - TOLERANCE_M,
                self.obstacles[i].half_size[1] - TOLERANCE_M,
            )
            for i in rect
        }
        self.bounds = list(zip(self.bcx.tolist(), self.bcz.tolist(), self.br2.tolist()))
        self.set_exempt(np.zeros(self.n, dtype=bool))

    def set_exempt(self, mask: np.ndarray) -> None:
        """Mark the obstacles that contain the start (see :meth:`entries`)."""
        self.exempt = np.array(mask, dtype=bool)
        self.any_exempt = bool(self.exempt.any())
        self.exempt_list = np.flatnonzero(self.exempt).tolist()
        self.exempt_list_set = frozenset(self.exempt_list)
        self._circ_exempt = self.exempt[self.circ_idx]
        self._rect_exempt = self.exempt[self.rect_idx]

    def label(self, i: int) -> str:
        name = self.obstacles[i].name
        return name if name else f"obstacles[{i}]"

    def containing(self, p) -> list[int]:
        """Indices of the obstacles that contain point ``p``."""
        px, pz = float(p[0]), float(p[1])
        if self.n < _NUMPY_FROM:
            near = [
                j
                for j, (cx, cz, r2) in enumerate(self.bounds)
                if (px - cx) * (px - cx) + (pz - cz) * (pz - cz) < r2
            ]
        else:
            fx = px - self.bcx
            fz = pz - self.bcz
            near = np.flatnonzero(fx * fx + fz * fz < self.br2).tolist()
        out = []
        for j in near:
            if self.is_rect[j]:
                lu, lw, _, _, hu, hw = self._rect_local(j, px, pz, 0.0, 0.0)
                if not (abs(lu) < hu and abs(lw) < hw):
                    continue
            out.append(j)
        return out

    def _local(self, v: np.ndarray):
        """World points ``v`` (M, 2) to every rectangle's local frame: two (M, Nr) arrays."""
        dx = v[:, 0:1] - self.rc[:, 0]
        dz = v[:, 1:2] - self.rc[:, 1]
        return self.rcos * dx - self.rsin * dz, self.rsin * dx + self.rcos * dz

    def entries(self, a: np.ndarray, b: np.ndarray, from_start: np.ndarray | bool):
        """Where each segment first enters each obstacle.

        Parameters
        ----------
        a, b : (M, 2) float
            Segment ends, metres.
        from_start : (M,) bool or bool
            Segments that leave from the start: for them an obstacle containing the start only
            blocks if the segment goes deeper into it (its signed distance decreases at ``a``).

        Returns
        -------
        t : (M, N) float
            The segment parameter in [0, 1] of the first entry into obstacle j, ``inf`` where
            segment i does not pass through obstacle j.
        """
        m = a.shape[0]
        t = np.full((m, self.n), np.inf)
        d = b - a
        dd = (d * d).sum(-1)  # (M,)
        dlen = np.sqrt(dd)
        fs = np.broadcast_to(np.asarray(from_start, dtype=bool), (m,))
        with np.errstate(divide="ignore", invalid="ignore"):
            if self.cc.shape[0]:
                fx = a[:, 0:1] - self.cc[:, 0]  # (M, Nc)
                fz = a[:, 1:2] - self.cc[:, 1]
                bq = fx * d[:, 0:1] + fz * d[:, 1:2]
                cq = fx * fx + fz * fz - self.cr_in2
                ddc = dd[:, None]
                disc = bq * bq - ddc * cq
                sq = np.sqrt(np.maximum(disc, 0.0))
                t1 = (-bq - sq) / ddc
                t2 = (-bq + sq) / ddc
                hit = (disc > 0.0) & (t1 < 1.0) & (t2 > 0.0) & (ddc > 0.0)
                tc = np.where(hit, np.maximum(t1, 0.0), np.inf)
                inside = cq < 0.0
                tc = np.where(inside & (ddc == 0.0), 0.0, tc)  # a point segment inside
                ex = inside & self._circ_exempt & fs[:, None]
                if ex.any():
                    # Leaving the circle: the distance to the centre must not decrease at a.
                    deeper = bq < -TOLERANCE_M * dlen[:, None]
                    tc = np.where(ex, np.where(deeper, 0.0, np.inf), tc)
                t[:, self.circ_idx] = tc
            if self.rc.shape[0]:
                lu, lw = self._local(a)  # (M, Nr)
                cos, sin = self.rcos, self.rsin
                du = cos * d[:, 0:1] - sin * d[:, 1:2]
                dw = sin * d[:, 0:1] + cos * d[:, 1:2]
                hu, hw = self.rh_in[:, 0], self.rh_in[:, 1]
                in_u, in_w = np.abs(lu) < hu, np.abs(lw) < hw
                lo_u, hi_u = _slab(lu, du, hu, in_u)
                lo_w, hi_w = _slab(lw, dw, hw, in_w)
                enter = np.maximum(np.maximum(lo_u, lo_w), 0.0)
                leave = np.minimum(np.minimum(hi_u, hi_w), 1.0)
                tr = np.where(enter < leave, enter, np.inf)
                inside = in_u & in_w
                ex = inside & self._rect_exempt & fs[:, None]
                if ex.any():
                    # Directional derivative of the signed distance max(|u|-hu, |w|-hw) at a,
                    # over the active axes; by convexity, >= 0 there means never deeper.
                    qu, qw = np.abs(lu) - hu, np.abs(lw) - hw
                    qmax = np.maximum(qu, qw)
                    gu = np.where(np.abs(lu) > TOLERANCE_M, np.sign(lu) * du, np.abs(du))
                    gw = np.where(np.abs(lw) > TOLERANCE_M, np.sign(lw) * dw, np.abs(dw))
                    act = 1e-12 * (1.0 + np.abs(qmax))
                    g = np.maximum(
                        np.where(qu >= qmax - act, gu, -np.inf),
                        np.where(qw >= qmax - act, gw, -np.inf),
                    )
                    deeper = g < -TOLERANCE_M * dlen[:, None]
                    tr = np.where(ex, np.where(deeper, 0.0, np.inf), tr)
                t[:, self.rect_idx] = tr
        return t

    def first_hit(self, a, b, from_start: bool):
        """``(j, t, axis)`` of the first obstacle the segment a-b enters, or ``None``.

        The scalar fast path of :meth:`entries` (which it must agree with): a pass against
        every obstacle's bounding circle (exact for circles), then an exact slab test for the
        few rectangles whose bounding circle the segment crosses. ``axis`` is the local axis of
        the rectangle side first crossed (0 for circles).
        """
        if self.n == 0:
            return None
        ax, az = float(a[0]), float(a[1])
        dx, dz = float(b[0]) - ax, float(b[1]) - az
        dd = dx * dx + dz * dz
        exempt = self.exempt_list if from_start and self.any_exempt else ()
        best, best_j, best_axis = math.inf, -1, 0
        for j in exempt:  # obstacles that contain the start: leaving them is allowed
            t, axis = self._leaving(j, ax, az, dx, dz, dd)
            if t < best:
                best, best_j, best_axis = t, j, axis
        hits = self._bounding_hits(ax, az, dx, dz, dd)
        for t1, j in hits:
            if t1 >= best:
                break  # sorted by bounding-circle entry, a lower bound of the exact entry
            if exempt and j in self.exempt_list_set:
                continue
            if self.is_rect[j]:
                t, axis = self._rect_entry(j, ax, az, dx, dz)
            else:
                t, axis = t1, 0
            if t < best:
                best, best_j, best_axis = t, j, axis
        if best_j < 0:
            return None
        return best_j, best, best_axis

    def _bounding_hits(self, ax, az, dx, dz, dd) -> list[tuple[float, int]]:
        """``(t_entry, j)`` sorted, for the bounding circles the segment passes inside.

        Plain Python below ``_NUMPY_FROM`` obstacles: per segment, numpy's call overhead costs
        more than the loop there (measured ~6 us against ~12 us for 20 circles).
        """
        out = []
        if self.n < _NUMPY_FROM:
            for j, (cx, cz, r2) in enumerate(self.bounds):
                fx, fz = ax - cx, az - cz
                bq = fx * dx + fz * dz
                cq = fx * fx + fz * fz - r2
                if dd > 0.0:
                    disc = bq * bq - dd * cq
                    if disc <= 0.0:
                        continue
                    sq = math.sqrt(disc)
                    t1, t2 = (-bq - sq) / dd, (-bq + sq) / dd
                    if t1 < 1.0 and t2 > 0.0:
                        out.append((max(t1, 0.0), j))
                elif cq < 0.0:
                    out.append((0.0, j))
        else:
            fx = ax - self.bcx
            fz = az - self.bcz
            bq = fx * dx + fz * dz
            cq = fx * fx + fz * fz - self.br2
            if dd > 0.0:
                disc = bq * bq - dd * cq
                idx = np.flatnonzero(disc > 0.0)
                sq = np.sqrt(disc[idx])
                t1 = (-bq[idx] - sq) / dd
                t2 = (-bq[idx] + sq) / dd
                keep = (t1 < 1.0) & (t2 > 0.0)
                out = list(zip(np.maximum(t1[keep], 0.0).tolist(), idx[keep].tolist()))
            else:
                out = [(0.0, j) for j in np.flatnonzero(cq < 0.0).tolist()]
        out.sort()
        return out

    def ray_exit(self, j, ox, oz, ux, uz) -> float:
        """The parameter s where o + s u (u a unit vector) last leaves obstacle j."""
        if not self.is_rect[j]:
            cx, cz, _ = self.bounds[j]
            fx, fz = ox - cx, oz - cz
            bq = fx * ux + fz * uz
            r = self.obstacles[j].radius
            return -bq + math.sqrt(max(bq * bq - (fx * fx + fz * fz - r * r), 0.0))
        lu, lw, du, dw, hu, hw = self._rect_local(j, ox, oz, ux, uz)
        hu, hw = hu + TOLERANCE_M, hw + TOLERANCE_M
        exits = [
            max((h - p) / dp, (-h - p) / dp) for p, dp, h in ((lu, du, hu), (lw, dw, hw)) if dp
        ]
        return min(exits) if exits else 0.0

    def _rect_local(self, j, ax, az, dx, dz):
        cx, cz, c, s, hu, hw = self.rect_params[j]
        fx, fz = ax - cx, az - cz
        return c * fx - s * fz, s * fx + c * fz, c * dx - s * dz, s * dx + c * dz, hu, hw

    def _rect_entry(self, j, ax, az, dx, dz):
        """Exact slab test of segment a + t d, t in [0, 1], against rectangle j's interior."""
        lu, lw, du, dw, hu, hw = self._rect_local(j, ax, az, dx, dz)
        if du == 0.0:
            if abs(lu) >= hu:
                return math.inf, 0
            lo_u, hi_u = -math.inf, math.inf
        else:
            t1, t2 = (-hu - lu) / du, (hu - lu) / du
            lo_u, hi_u = (t1, t2) if t1 < t2 else (t2, t1)
        if dw == 0.0:
            if abs(lw) >= hw:
                return math.inf, 0
            lo_w, hi_w = -math.inf, math.inf
        else:
            t1, t2 = (-hw - lw) / dw, (hw - lw) / dw
            lo_w, hi_w = (t1, t2) if t1 < t2 else (t2, t1)
        enter = max(lo_u, lo_w, 0.0)
        if enter < min(hi_u, hi_w, 1.0):
            return enter, (1 if lo_w > lo_u else 0)
        return math.inf, 0

    def _leaving(self, j, ax, az, dx, dz, dd):
        """A segment from the start against obstacle j, which contains the start: blocked at
        t = 0 when it goes deeper (the signed distance decreases at a), else never."""
        dlen = math.sqrt(dd)
        if not self.is_rect[j]:
            cx, cz, _ = self.bounds[j]
            bq = (ax - cx) * dx + (az - cz) * dz  # d . (a - c): < 0 moves towards the centre
            return (0.0 if bq < -TOLERANCE_M * dlen else math.inf), 0
        lu, lw, du, dw, hu, hw = self._rect_local(j, ax, az, dx, dz)
        if not (abs(lu) < hu and abs(lw) < hw):
            return self._rect_entry(j, ax, az, dx, dz)
        qu, qw = abs(lu) - hu, abs(lw) - hw
        qmax = max(qu, qw)
        act = 1e-12 * (1.0 + abs(qmax))
        g = -math.inf
        if qu >= qmax - act:
            g = max(g, math.copysign(1.0, lu) * du if abs(lu) > TOLERANCE_M else abs(du))
        if qw >= qmax - act:
            g = max(g, math.copysign(1.0, lw) * dw if abs(lw) > TOLERANCE_M else abs(dw))
        return (0.0 if g < -TOLERANCE_M * dlen else math.inf), int(qw > qu)

    def free_many(self, a: np.ndarray, b: np.ndarray, from_start) -> np.ndarray:
        """(M,) bool: which segments cross no obstacle."""
        if self.n == 0:
            return np.ones(a.shape[0], dtype=bool)
        return ~np.isfinite(self.entries(a, b, from_start)).any(axis=1)


def _slab(p, dp, h, inside_axis):
    """Entry and exit parameters of p + t dp through the slab |.| < h (arrays of one shape)."""
    lo = (-h - p) / dp
    hi = (h - p) / dp
    tmin = np.minimum(lo, hi)
    tmax = np.maximum(lo, hi)
    par = dp == 0.0
    tmin = np.where(par, np.where(inside_axis, -np.inf, np.inf), tmin)
    tmax = np.where(par, np.where(inside_axis, np.inf, -np.inf), tmax)
    return tmin, tmax


# --------------------------------------------------------------------------------------------
# Public helpers.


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


# --------------------------------------------------------------------------------------------
# The planner (seed 4.4.1).


class _Search:
    """State of one ``find_path`` run: the scene, the work budget and what went wrong."""

    def __init__(self, scene: _Scene, max_depth: int, max_expansions: int):
        self.scene = scene
        self.max_depth = max_depth
        self.max_expansions = max_expansions
        self.expansions = 0
        self.exhausted = False
        self.depth_hit = False
        self.no_waypoint = -1  # an obstacle all of whose waypoints were unusable
        self.first_block = -1
        self.memo: dict = {}

    # -- the seed's find_path, clauses 1 and 2, with backtracking over the waypoint --
    def find(self, a, b, from_start: bool, depth: int, stack: tuple) -> list | None:
        """Waypoints from ``a`` (excluded) to ``b`` (included), or ``None``.

        Sub-problems are memoised for the whole plan: a solved one is reused, and one that
        failed with at least as much depth left fails again at once.
        """
        key = (a, b, from_start)
        left_depth = self.max_depth - depth
        memo = self.memo.get(key)
        if memo is not None:
            if memo[0] is not None:
                return memo[0]
            if left_depth <= memo[1]:
                self.depth_hit |= memo[2]
                return None
        outer_depth_hit, self.depth_hit = self.depth_hit, False
        found = self._find(a, b, from_start, depth, stack)
        if found is not None:
            self.memo[key] = (found, 0, False)
        elif not self.exhausted:
            self.memo[key] = (None, left_depth, self.depth_hit)
        self.depth_hit |= outer_depth_hit
        return found

    def _find(self, a, b, from_start: bool, depth: int, stack: tuple) -> list | None:
        if self.expansions >= self.max_expansions:
            self.exhausted = True
            return None
        self.expansions += 1
        hit = self.scene.first_hit(a, b, from_start)
        if hit is None:
            return [b]  # clause 2: the straight segment is free
        j, _, axis = hit
        if self.first_block < 0:
            self.first_block = j
        if depth >= self.max_depth:
            self.depth_hit = True
            return None
        tried = False
        for m in self.waypoints(a, b, j, axis, from_start):
            if _near_any(m, (a, b) + stack):
                continue  # would go round in a circle
            tried = True
            left = self.find(a, m, from_start, depth + 1, stack + (b,))
            if left is None:
                if self.exhausted:
                    return None
                continue
            right = self.find(m, b, False, depth + 1, stack + (a,))
            if right is None:
                if self.exhausted:
                    return None
                continue
            return left + right  # clause 1: append(Phase1, Phase2)
        if not tried and self.no_waypoint < 0:
            self.no_waypoint = j
        return None

    def waypoints(self, a, b, j, axis, from_start):
        """Candidate waypoints round obstacle ``j`` for the blocked segment a-b, best first.

        Ordered by the detour ``|AM| + |MB|`` (for a circle's two points, the same as the seed's
        "closest to the segment"); a candidate inside another obstacle is pushed further out
        along its own ray. Each ray is ``(ox, oz, ux, uz, s)``: the candidate is o + s u.
        """
        ob = self.scene.obstacles[j]
        if from_start and self.scene.exempt[j]:
            rays = _escape_rays(ob, a, b)
        elif isinstance(ob, Circle):
            rays = _circle_rays(ob, a, b)
        else:
            rays = _rect_rays(ob, a, b, axis)
        order = []
        for k, (ox, oz, ux, uz, s0) in enumerate(rays):
            mx, mz = ox + s0 * ux, oz + s0 * uz
            order.append((math.hypot(mx - a[0], mz - a[1]) + math.hypot(b[0] - mx, b[1] - mz), k))
        order.sort()
        for _, k in order:  # pushed lazily: most searches never look past the first
            p = self.push_out(*rays[k])
            if p is not None:
                yield p

    def push_out(self, ox, oz, ux, uz, s):
        """The first point o + s' u, s' >= s, outside every obstacle (``None`` past
        ``_MAX_PUSHES`` obstacles)."""
        scene = self.scene
        for _ in range(_MAX_PUSHES + 1):
            p = (ox + s * ux, oz + s * uz)
            inside = scene.containing(p)
            if not inside:
                return p
            s = max(scene.ray_exit(i, ox, oz, ux, uz) for i in inside)
            s = s * (1.0 + 1e-9) + RECT_PUSH_M
        return None


def _near_any(p, points) -> bool:
    tol = _SAME_POINT_M
    return any(abs(p[0] - q[0]) < tol and abs(p[1] - q[1]) < tol for q in points)


def _right_normal(a, b) -> tuple[float, float]:
    """Unit normal ``(-dz, dx)`` of a-b: the walker's right, seen with +Y up (heading x up)."""
    dx, dz = b[0] - a[0], b[1] - a[1]
    ln = math.hypot(dx, dz)
    return (-dz / ln, dx / ln) if ln > 0.0 else (0.0, 1.0)


def _circle_push(ob: Circle) -> float:
    return ob.radius * (1.0 + CIRCLE_PUSH) + _ABS_PUSH_M


def _circle_rays(ob: Circle, a, b):
    """Seed Figure 4-24: the two points on the normal to a-b through the centre, the one on the
    segment's side first. A centre exactly on the line is passed with the waypoint on the
    walker's right."""
    cx, cz = ob.center
    nx, nz = _right_normal(a, b)
    h = (cx - a[0]) * nx + (cz - a[1]) * nz  # signed offset of the centre from the line a-b
    if h > 0.0:
        nx, nz = -nx, -nz
    s = _circle_push(ob)
    return [(cx, cz, nx, nz, s), (cx, cz, -nx, -nz, s)]


def _rect_rays(ob: Rect, a, b, axis: int):
    """Seed Figure 4-25: the two corners of the side first crossed, the one nearer the line a-b
    first, then the two far corners; each pushed out diagonally by ``RECT_PUSH_M``."""
    hx, hz = ob.half_size
    cx, cz = ob.center
    cs, sn = _cos_sin(ob.angle_deg)
    dx, dz = b[0] - a[0], b[1] - a[1]
    d_axis = cs * dx - sn * dz if axis == 0 else sn * dx + cs * dz
    side = -1.0 if d_axis > 0 else 1.0  # the segment enters through the side facing a
    nx, nz = _right_normal(a, b)
    near, far = [], []
    for su in (1.0, -1.0):
        for sw in (1.0, -1.0):
            lu, lw = su * (hx + RECT_PUSH_M), sw * (hz + RECT_PUSH_M)
            ox, oz = cs * lu + sn * lw, -sn * lu + cs * lw  # corner offset in world
            dist = math.hypot(ox, oz)
            off_line = abs((cx + ox - a[0]) * nx + (cz + oz - a[1]) * nz)
            ray = (cx, cz, ox / dist, oz / dist, dist)
            ((near if (su, sw)[axis] == side else far)).append((off_line, ray))
    near.sort()
    far.sort()
    return [r for _, r in near] + [r for _, r in far]


def _escape_rays(ob: Obstacle, a, b):
    """Ways out of an obstacle that contains the start: straight out, or sideways along the
    boundary's level set, so the first segment never goes deeper (see ``docs/planning.md``)."""
    ax, az = a
    if isinstance(ob, Circle):
        cx, cz = ob.center
        s = _circle_push(ob)
        fx, fz = ax - cx, az - cz
        df = math.hypot(fx, fz)
        if df < 1e-12:
            nx, nz = _right_normal(a, b)
            rays = [(cx, cz, nx, nz, s), (cx, cz, -nx, -nz, s)]
            dx, dz = b[0] - ax, b[1] - az
            if dx or dz:
                ln = math.hypot(dx, dz)
                rays.append((cx, cz, -dx / ln, -dz / ln, s))
            return rays
        ux, uz = fx / df, fz / df
        t = math.sqrt(max(s * s - df * df, 0.0))
        return [(cx, cz, ux, uz, s), (ax, az, -uz, ux, t), (ax, az, uz, -ux, t)]
    hx, hz = ob.half_size
    cs, sn = _cos_sin(ob.angle_deg)
    lu, lw = ob.to_local(a)
    qu, qw = abs(lu) - hx, abs(lw) - hz
    rays = []
    # Straight out through a side; through a side across the rectangle only if moving towards
    # it does not go deeper (the start is not nearer the other axis's sides).
    for (ex, ez), l, h, q, q_other in (((cs, -sn), lu, hx, qu, qw), ((sn, cs), lw, hz, qw, qu)):
        for sgn in (1.0, -1.0):
            if sgn * l < 0.0 and q >= q_other:
                continue
            rays.append((ax, az, sgn * ex, sgn * ez, h + RECT_PUSH_M - sgn * l))
    return rays


def _shortcut(scene: _Scene, start, pts: list) -> list:
    """Greedy: from each point jump to the farthest later waypoint in a free straight line.

    Every non-adjacent pair of the chain is tested in one batched call (adjacent pairs are the
    planner's own, already free segments).
    """
    chain = np.asarray([start] + pts, dtype=float)
    n = chain.shape[0]
    i, j = np.triu_indices(n, 2)
    free = np.zeros((n, n), dtype=bool)
    free[np.arange(n - 1), np.arange(1, n)] = True
    if i.size:
        free[i, j] = scene.free_many(chain[i], chain[j], from_start=(i == 0))
    out, k = [], 0
    while k < n - 1:
        k = int(np.flatnonzero(free[k])[-1])
        out.append(pts[k - 1])
    return out


def _depth_schedule(max_depth: int) -> list[int]:
    """Depth limits tried in turn: 4, 6, 8, 11, 15, ... (about x1.4), ending at max_depth."""
    out, d = [], 4
    while d < max_depth:
        out.append(d)
        d = max(d + 2, int(d * 1.4))
    return out + [max_depth]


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
