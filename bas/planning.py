"""Path planning on the floor by segment subdivision (seed 4.4 and 4.4.1).

The floor is the x-z plane of the right-handed, Y-up world; a point on it is an ``(x, z)`` pair
in metres. Obstacles are bounding areas (seed 4.4.1): a :class:`Circle` for a small object (a
chair, a table, another actor) and a :class:`Rect` for a large one (a counter).

:func:`plan_path` is the seed's Prolog ``find_path``::

    find_path(A, B) = find_path(A, M) ++ find_path(M, B)   if A-B is blocked, M a waypoint
    find_path(A, B) = [B]                                  otherwise

made safe (bounded depth and work, no waypoint inside an obstacle, backtracking to the other
side of an obstacle when one side fails) and followed by a greedy shortcut pass. See
``docs/planning.md`` for the rules and the limitations.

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


def _margin(margin: float) -> float:
    m = float(margin)
    if not (math.isfinite(m) and m >= 0.0):
        raise ValueError(f"margin must be a finite number >= 0 m, got {margin!r}")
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
# The vectorised core: M segments against all obstacles at once.


class _Scene:
    """Obstacles packed into arrays, circles and rectangles apart, for batched segment tests."""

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
        self.set_exempt(np.zeros(self.n, dtype=bool))

    def set_exempt(self, mask: np.ndarray) -> None:
        """Mark the obstacles that contain the start (see :meth:`entries`)."""
        self.exempt = np.array(mask, dtype=bool)
        self.any_exempt = bool(self.exempt.any())
        self._circ_exempt = self.exempt[self.circ_idx]
        self._rect_exempt = self.exempt[self.rect_idx]

    def label(self, i: int) -> str:
        name = self.obstacles[i].name
        return name if name else f"obstacles[{i}]"

    def containing(self, p) -> list[int]:
        """Indices of the obstacles that contain point ``p``."""
        px, pz = float(p[0]), float(p[1])
        fx = px - self.bcx
        fz = pz - self.bcz
        out = []
        for j in np.flatnonzero(fx * fx + fz * fz < self.br2).tolist():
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
        rect_axis : (M, Nr) int
            For rectangles, the local axis (0: x, 1: z) of the side first crossed.
        """
        m = a.shape[0]
        t = np.full((m, self.n), np.inf)
        d = b - a
        dd = (d * d).sum(-1)  # (M,)
        dlen = np.sqrt(dd)
        fs = np.broadcast_to(np.asarray(from_start, dtype=bool), (m,))
        rect_axis = np.zeros((m, self.rc.shape[0]), dtype=np.intp)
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
                rect_axis = (lo_w > lo_u).astype(np.intp)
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
        return t, rect_axis

    def first_hit(self, a, b, from_start: bool):
        """``(j, t, axis)`` of the first obstacle the segment a-b enters, or ``None``.

        The scalar fast path of :meth:`entries` (which it must agree with): one numpy pass
        against every obstacle's bounding circle, exact for circles, then an exact slab test in
        plain Python for the few rectangles whose bounding circle the segment crosses. ``axis``
        is the local axis of the rectangle side first crossed (0 for circles).
        """
        if self.n == 0:
            return None
        ax, az = float(a[0]), float(a[1])
        dx, dz = float(b[0]) - ax, float(b[1]) - az
        dd = dx * dx + dz * dz
        fx = ax - self.bcx
        fz = az - self.bcz
        bq = fx * dx + fz * dz
        cq = fx * fx + fz * fz - self.br2
        exempt = from_start and self.any_exempt
        if dd > 0.0:
            disc = bq * bq - dd * cq
            cand = disc > 0.0
            if exempt:
                cand |= self.exempt
            idx = np.flatnonzero(cand)
            if idx.size == 0:
                return None
            sq = np.sqrt(np.maximum(disc[idx], 0.0))
            t1 = ((-bq[idx] - sq) / dd).tolist()
            t2 = ((-bq[idx] + sq) / dd).tolist()
        else:
            idx = np.flatnonzero(cq < 0.0)
            if idx.size == 0:
                return None
            t1 = [0.0] * idx.size
            t2 = [1.0] * idx.size
        best, best_j, best_axis = math.inf, -1, 0
        dlen = math.sqrt(dd)
        for i, j in enumerate(idx.tolist()):
            if exempt and self.exempt[j]:
                t, axis = self._leaving(j, ax, az, dx, dz, dlen, float(bq[j]), float(cq[j]))
            elif self.is_rect[j]:
                t, axis = self._rect_entry(j, ax, az, dx, dz)
            elif t1[i] < 1.0 and t2[i] > 0.0:
                t, axis = max(t1[i], 0.0), 0
            else:
                continue
            if t < best:
                best, best_j, best_axis = t, j, axis
        if best_j < 0:
            return None
        return best_j, best, best_axis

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

    def _leaving(self, j, ax, az, dx, dz, dlen, bq, cq):
        """A segment from the start against obstacle j, which contains the start: blocked at
        t = 0 when it goes deeper (the signed distance decreases at a), else never."""
        if not self.is_rect[j]:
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
        t, _ = self.entries(a, b, from_start)
        return ~np.isfinite(t).any(axis=1)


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

    def __init__(self, scene: _Scene, start, max_depth: int, max_expansions: int):
        self.scene = scene
        self.start = start
        self.max_depth = max_depth
        self.max_expansions = max_expansions
        self.expansions = 0
        self.exhausted = False
        self.depth_hit = False
        self.no_waypoint = -1  # an obstacle all of whose waypoints were unusable
        self.first_block = -1

    # -- the seed's find_path, clauses 1 and 2, with backtracking over the waypoint --
    def find(self, a, b, from_start: bool, depth: int, stack: tuple) -> list | None:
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

        Candidates inside another obstacle are pushed further out along their own direction;
        the pushed ones come after all the unpushed ones.
        """
        scene = self.scene
        ob = scene.obstacles[j]
        a_arr, b_arr = np.asarray(a), np.asarray(b)
        if from_start and scene.exempt[j]:
            rays = _escape_rays(ob, a_arr, b_arr)
        elif isinstance(ob, Circle):
            rays = _circle_rays(ob, a_arr, b_arr)
        else:
            rays = _rect_rays(ob, a_arr, b_arr, axis)
        cands = []
        for k, (origin, direction, s0) in enumerate(rays):
            p = self.push_out(origin, direction, s0)
            if p is None:
                continue
            m = p[0]
            detour = math.hypot(m[0] - a[0], m[1] - a[1]) + math.hypot(b[0] - m[0], b[1] - m[1])
            cands.append((detour, k, m))
        cands.sort()
        return [m for _, _, m in cands]

    def push_out(self, origin, direction, s):
        """The first point origin + s' direction, s' >= s, outside every obstacle."""
        for pushes in range(_MAX_PUSHES + 1):
            p = origin + s * direction
            inside = self.scene.containing(p)
            if not inside:
                return (float(p[0]), float(p[1])), pushes
            s = max(_ray_exit(self.scene.obstacles[i], origin, direction) for i in inside)
            s = s * (1.0 + 1e-9) + RECT_PUSH_M
        return None


def _near_any(p, points) -> bool:
    return any(abs(p[0] - q[0]) < _SAME_POINT_M and abs(p[1] - q[1]) < _SAME_POINT_M for q in points)


def _left_normal(a, b):
    d = b - a
    n = np.array([-d[1], d[0]])
    ln = math.hypot(n[0], n[1])
    return n / ln if ln > 0 else np.array([0.0, 1.0])


def _circle_push(ob: Circle) -> float:
    return ob.radius * (1.0 + CIRCLE_PUSH) + _ABS_PUSH_M


def _circle_rays(ob: Circle, a, b):
    """Seed Figure 4-24: the two points on the normal to a-b through the centre, the one on the
    segment's side first (a centre on the line prefers the left normal)."""
    c = np.asarray(ob.center)
    n = _left_normal(a, b)
    h = float(np.dot(c - a, n))  # signed offset of the centre from the line a-b
    near = -n if h > 0.0 else n
    s = _circle_push(ob)
    return [(c, near, s), (c, -near, s)]


def _rect_rays(ob: Rect, a, b, axis: int):
    """Seed Figure 4-25: the two corners of the side first crossed, the one nearer the line a-b
    first, then the two far corners; each pushed out diagonally by ``RECT_PUSH_M``."""
    hx, hz = ob.half_size
    c = np.asarray(ob.center)
    cs, sn = _cos_sin(ob.angle_deg)
    d_local = (cs * (b[0] - a[0]) - sn * (b[1] - a[1]), sn * (b[0] - a[0]) + cs * (b[1] - a[1]))
    side = -1.0 if d_local[axis] > 0 else 1.0  # the segment enters through the side facing a
    near_corners, far_corners = [], []
    for s1 in (1.0, -1.0):
        for s2 in (1.0, -1.0):
            q = (s1, s2)
            (near_corners if q[axis] == side else far_corners).append(q)
    n = _left_normal(a, b)
    rays = []
    for group in (near_corners, far_corners):
        cand = []
        for su, sw in group:
            lu, lw = su * (hx + RECT_PUSH_M), sw * (hz + RECT_PUSH_M)
            off = np.array([cs * lu + sn * lw, -sn * lu + cs * lw])
            p = c + off
            dist = math.hypot(off[0], off[1])
            cand.append((abs(float(np.dot(p - a, n))), (c, off / dist, dist)))
        cand.sort(key=lambda e: e[0])
        rays.extend(r for _, r in cand)
    return rays


def _escape_rays(ob: Obstacle, a, b):
    """Ways out of an obstacle that contains the start: straight out, or sideways along the
    boundary's level set, so the first segment never goes deeper (see ``docs/planning.md``).
    Ordered by the length of the detour a -> exit -> b."""
    rays = []
    if isinstance(ob, Circle):
        c = np.asarray(ob.center)
        s = _circle_push(ob)
        f = a - c
        df = math.hypot(f[0], f[1])
        if df < 1e-12:
            n = _left_normal(a, b)
            dirs = [n, -n]
            d = b - a
            if np.any(d):
                dirs.append(-d / math.hypot(d[0], d[1]))
            rays = [(c, u, s) for u in dirs]
        else:
            u = f / df
            rays.append((c, u, s))
            t = math.sqrt(max(s * s - df * df, 0.0))
            perp = np.array([-u[1], u[0]])
            rays.append((a, perp, t))
            rays.append((a, -perp, t))
    else:
        hx, hz = ob.half_size
        cs, sn = _cos_sin(ob.angle_deg)
        ex = np.array([cs, -sn])  # local +x in world
        ez = np.array([sn, cs])  # local +z in world
        lu, lw = ob.to_local(a)
        qu, qw = abs(lu) - hx, abs(lw) - hz
        # Straight out through a side; a side across the rectangle only if moving towards it
        # does not go deeper (the start is not nearer the other axis's sides).
        for axis_dir, l, h, q, q_other in ((ex, lu, hx, qu, qw), (ez, lw, hz, qw, qu)):
            for sgn in (1.0, -1.0):
                if sgn * l < 0.0 and q >= q_other:
                    continue
                rays.append((a, sgn * axis_dir, h + RECT_PUSH_M - sgn * l))

    def detour(r):
        p = r[0] + r[2] * r[1]
        return math.hypot(*(p - a)) + math.hypot(*(b - p))

    return sorted(rays, key=detour)


def _ray_exit(ob: Obstacle, origin, u) -> float:
    """The parameter s where origin + s u (u a unit vector) last leaves ``ob``."""
    if isinstance(ob, Circle):
        f = origin - np.asarray(ob.center)
        bq = float(np.dot(f, u))
        disc = bq * bq - (float(np.dot(f, f)) - ob.radius**2)
        return -bq + math.sqrt(max(disc, 0.0))
    lu, lw = ob.to_local(origin)
    cs, sn = _cos_sin(ob.angle_deg)
    du, dw = cs * u[0] - sn * u[1], sn * u[0] + cs * u[1]
    exits = []
    for p, dp, h in ((lu, du, ob.half_size[0]), (lw, dw, ob.half_size[1])):
        if dp != 0.0:
            exits.append(max((h - p) / dp, (-h - p) / dp))
    return min(exits) if exits else 0.0


def _shortcut(scene: _Scene, start, pts: list) -> list:
    """Greedy: from each point jump to the farthest later waypoint in a free straight line."""
    out = []
    cur, i = start, -1
    chain = np.asarray(pts, dtype=float)
    while i < len(pts) - 1:
        rest = chain[i + 1 :]
        a = np.broadcast_to(np.asarray(cur, dtype=float), rest.shape)
        free = scene.free_many(np.ascontiguousarray(a), rest, from_start=(i == -1))
        free[0] = True  # the planner's own segment (already known free)
        k = int(np.flatnonzero(free)[-1])
        i += k + 1
        cur = pts[i]
        out.append(cur)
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
        Deepest recursion of the subdivision (each level adds one waypoint to a sub-path).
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
    """
    start = _point(start, "start")
    goal = _point(goal, "goal")
    if int(max_depth) < 0 or int(max_expansions) < 1:
        raise ValueError(
            f"max_depth must be >= 0 and max_expansions >= 1, got {max_depth!r}, {max_expansions!r}"
        )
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
    search = _Search(scene, start, 0, int(max_expansions))
    pts = None
    for depth in _depth_schedule(int(max_depth)):
        search.max_depth = depth
        search.depth_hit = False
        pts = search.find(start, goal, True, 0, ())
        if pts is not None or search.exhausted or not search.depth_hit:
            break
    if pts is None:
        return _failure(search, scene, start, inside_start)
    pts[-1] = goal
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
        k = inside_start[0]
        why += f"; the start {_fmt(start)} is inside obstacle {scene.label(k)!r}"
        if j < 0:
            name = scene.label(k)
    elif j >= 0 and search.no_waypoint < 0:
        why += f"; the way is first blocked by obstacle {name!r}"
    return PlanResult(False, (), why, name, search.expansions)
