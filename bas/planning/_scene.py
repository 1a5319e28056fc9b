"""The core of the segment tests: one segment (scalar fast path) or M segments (numpy)
against all obstacles, packed once per plan in a :class:`_Scene`."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from bas.planning import _small
from bas.planning._obstacles import TOLERANCE_M, Circle, Obstacle, Rect, _cos_sin

_NUMPY_FROM = 48  # scenes this large test one segment with numpy, smaller ones in plain Python


class _Scene:
    """Obstacles packed for segment tests: arrays (circles and rectangles apart) for batches of
    segments, bounding circles and plain tuples for the single segments of the search."""

    #: the packed arrays, made on first use (:meth:`__getattr__`): the single segments of
    #: the search and of :func:`bas.planning.segment_is_free` need the plain tuples only
    _PACKED = frozenset(
        "circ_idx rect_idx cc cr cr_in2 rc rh rh_in rcos rsin bcx bcz br2 rround any_round".split()
    )

    def __init__(self, obstacles: Sequence[Obstacle]):
        self.obstacles = tuple(obstacles)
        for i, ob in enumerate(self.obstacles):
            if not isinstance(ob, (Circle, Rect)):
                raise TypeError(f"obstacles[{i}] must be a Circle or a Rect, got {ob!r}")
        self.n = len(self.obstacles)
        # Every obstacle's bounding circle (exact for circles), for the scalar fast path:
        # (centre x, centre z, radius squared less the tolerance), the packed arrays' values
        self.is_rect = [isinstance(ob, Rect) for ob in self.obstacles]
        self.bounds = [
            (
                float(ob.center[0]),
                float(ob.center[1]),
                float(
                    math.hypot(*ob.half_size) ** 2 if r else max(ob.radius - TOLERANCE_M, 0.0) ** 2
                ),
            )
            for ob, r in zip(self.obstacles, self.is_rect)
        ]
        rect = [i for i, r in enumerate(self.is_rect) if r]
        self.rect_params = {
            i: (
                *self.obstacles[i].center,
                *_cos_sin(self.obstacles[i].angle_deg),
                self.obstacles[i].half_size[0] - TOLERANCE_M,
                self.obstacles[i].half_size[1] - TOLERANCE_M,
            )
            for i in rect
        }
        # Rounded corners (a grown rectangle is a Minkowski sum): the corner radius of each.
        self.corner_r = {i: self.obstacles[i].corner_radius for i in rect}
        # none exempt (set_exempt's answer for an all-False mask)
        self.exempt = np.zeros(self.n, dtype=bool)
        self.any_exempt = False
        self.exempt_list = []
        self.exempt_list_set = frozenset()
        self._rows = None  # the plain rows of bas.planning._small, made on first use

    def __getattr__(self, name: str):
        """The packed arrays (circles and rectangles apart, ``_PACKED``), made on first use."""
        if name in _Scene._PACKED:
            self._pack()
        elif name in ("_circ_exempt", "_rect_exempt"):
            self._circ_exempt = self.exempt[self.circ_idx]
            self._rect_exempt = self.exempt[self.rect_idx]
        else:
            raise AttributeError(name)
        return self.__dict__[name]

    def _pack(self) -> None:
        circ = [i for i, r in enumerate(self.is_rect) if not r]
        rect = [i for i, r in enumerate(self.is_rect) if r]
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
        b = np.array(self.bounds, dtype=float).reshape(-1, 3)
        self.bcx, self.bcz, self.br2 = b[:, 0].copy(), b[:, 1].copy(), b[:, 2].copy()
        self.rround = np.array([self.obstacles[i].corner_radius for i in rect], dtype=float)
        self.any_round = bool((self.rround > 0.0).any())

    def set_exempt(self, mask: np.ndarray) -> None:
        """Mark the obstacles that contain the start (see :meth:`entries`)."""
        self.exempt = np.array(mask, dtype=bool)
        self.any_exempt = bool(self.exempt.any())
        self.exempt_list = np.flatnonzero(self.exempt).tolist()
        self.exempt_list_set = frozenset(self.exempt_list)
        self.__dict__.pop("_circ_exempt", None)  # made again from this mask on first use
        self.__dict__.pop("_rect_exempt", None)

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
                r = self.corner_r[j]
                if r > 0.0 and not self.obstacles[j].contains((px, pz)):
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
                # both axes' slabs as the rows of (axis, M, Nr) arrays
                pos, h = np.array([lu, lw]), self.rh_in.T[:, None, :]
                in_axis = np.abs(pos) < h
                lo, hi = _slab(pos, np.array([du, dw]), h, in_axis)
                enter = np.maximum(np.maximum(lo[0], lo[1]), 0.0)
                leave = np.minimum(np.minimum(hi[0], hi[1]), 1.0)
                tr = np.where(enter < leave, enter, np.inf)
                inside = in_axis[0] & in_axis[1]
                if self.any_round:
                    tr, inside = _rounded_entries(lu, lw, du, dw, self.rh, self.rround, tr, inside)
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

    def ray_exits(self, j, ox, oz, ux: np.ndarray, uz: np.ndarray) -> np.ndarray:
        """:meth:`ray_exit` along many unit vectors (ux, uz) at once ((D,) each): the same
        arithmetic, direction by direction."""
        if not self.is_rect[j]:
            cx, cz, _ = self.bounds[j]
            fx, fz = ox - cx, oz - cz
            bq = fx * ux + fz * uz
            r = self.obstacles[j].radius
            return -bq + np.sqrt(np.maximum(bq * bq - (fx * fx + fz * fz - r * r), 0.0))
        lu, lw, du, dw, hu, hw = self._rect_local(j, ox, oz, ux, uz)
        hu, hw = hu + TOLERANCE_M, hw + TOLERANCE_M
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            eu = np.maximum((hu - lu) / du, (-hu - lu) / du)
            ew = np.maximum((hw - lw) / dw, (-hw - lw) / dw)
        nu, nw = du != 0.0, dw != 0.0  # the axes the ray is not parallel to
        return np.where(nu & nw, np.minimum(eu, ew), np.where(nu, eu, np.where(nw, ew, 0.0)))

    def _rect_local(self, j, ax, az, dx, dz):
        cx, cz, c, s, hu, hw = self.rect_params[j]
        fx, fz = ax - cx, az - cz
        return c * fx - s * fz, s * fx + c * fz, c * dx - s * dz, s * dx + c * dz, hu, hw

    def _rect_entry(self, j, ax, az, dx, dz):
        """Exact slab test of segment a + t d, t in [0, 1], against rectangle j's interior."""
        lu, lw, du, dw, hu, hw = self._rect_local(j, ax, az, dx, dz)
        slab_u, slab_w = _slab_scalar(lu, du, hu), _slab_scalar(lw, dw, hw)
        if slab_u is None or slab_w is None:
            return math.inf, 0
        (lo_u, hi_u), (lo_w, hi_w) = slab_u, slab_w
        enter = max(lo_u, lo_w, 0.0)
        if enter < min(hi_u, hi_w, 1.0):
            r = self.corner_r[j]
            if r > 0.0:
                enter = _rounded_entry(lu, lw, du, dw, hu + TOLERANCE_M, hw + TOLERANCE_M, r)
                if not math.isfinite(enter):
                    return math.inf, 0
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
        r = self.corner_r[j]
        if r > 0.0:
            # In the rounded band outside the core box, the signed distance grows along the
            # direction from the nearest core point.
            gu, gw = max(abs(lu) - (hu - r), 0.0), max(abs(lw) - (hw - r), 0.0)
            if gu > 0.0 or gw > 0.0:
                if not self.obstacles[j].contains((ax, az)):
                    return self._rect_entry(j, ax, az, dx, dz)
                g = (math.copysign(gu, lu) * du + math.copysign(gw, lw) * dw) / math.hypot(gu, gw)
                return (0.0 if g < -TOLERANCE_M * dlen else math.inf), int(gw > gu)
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
        """(M,) bool: which segments cross no obstacle (no finite :meth:`entries`; small
        batches in plain Python, :func:`bas.planning._small.free_many`: the same answers)."""
        if self.n == 0:
            return np.ones(a.shape[0], dtype=bool)
        if a.shape[0] * self.n <= _small.PY_FREE_PAIRS:
            return _small.free_many(self, a, b, from_start)
        return ~np.isfinite(self.entries(a, b, from_start)).any(axis=1)


_FLOAT_MAX = float(np.finfo(float).max)


def _slab(p, dp, h, inside_axis):
    """Entry and exit parameters of p + t dp through the slab |.| < h (arrays of one shape)."""
    lo, hi = _quotient(-h - p, dp), _quotient(h - p, dp)
    tmin = np.minimum(lo, hi)
    tmax = np.maximum(lo, hi)
    par = dp == 0.0
    if par.any():  # (where no segment is parallel, the wheres below keep tmin and tmax)
        tmin = np.where(par, np.where(inside_axis, -np.inf, np.inf), tmin)
        tmax = np.where(par, np.where(inside_axis, np.inf, -np.inf), tmax)
    return tmin, tmax


def _quotient(num, den):
    """``num / den`` where ``den != 0``, a quotient beyond the largest float being the infinity
    of its sign (what IEEE division rounds it to) without numpy's overflow warning: a segment
    parallel to a side but for a few subnormal metres (hypothesis draws them) has slab
    parameters that large. Where ``den == 0`` the value is left to the caller (``_slab``'s
    parallel case); the finite quotients are ``num / den`` exactly. (The usual case, no
    quotient that large and no zero divisor, is one division: the same values. ``num`` and
    ``den`` broadcast.)"""
    big = np.abs(num) / _FLOAT_MAX > np.abs(den)  # |num / den| > the largest float
    zero = den == 0.0
    if not big.any():
        return num / np.where(zero, 1.0, den) if zero.any() else num / den
    q = num / np.where(big | zero, 1.0, den)
    return np.where(big, np.copysign(np.inf, num) * np.copysign(1.0, den), q)


def _slab_scalar(l: float, d: float, h: float) -> tuple[float, float] | None:
    """:func:`_slab` for one segment in plain floats (the per-segment test's fast path): the
    interval (t_in, t_out) in which l + t d lies strictly inside (-h, h), or None when a
    segment parallel to the axis never does."""
    if d == 0.0:
        return None if abs(l) >= h else (-math.inf, math.inf)
    t1, t2 = (-h - l) / d, (h - l) / d
    return (t1, t2) if t1 < t2 else (t2, t1)


def _circle_entry(px, pz, dx, dz, r2):
    """Entry parameter in [0, 1] of p + t d into the open disc of squared radius r2 at the
    origin, inf when it misses (scalar)."""
    dd = dx * dx + dz * dz
    bq = px * dx + pz * dz
    cq = px * px + pz * pz - r2
    if dd == 0.0:
        return 0.0 if cq < 0.0 else math.inf
    disc = bq * bq - dd * cq
    if disc <= 0.0:
        return math.inf
    sq = math.sqrt(disc)
    t1, t2 = (-bq - sq) / dd, (-bq + sq) / dd
    if t1 < 1.0 and t2 > 0.0:
        return max(t1, 0.0)
    return math.inf


def _rounded_entry(lu, lw, du, dw, hx, hz, r) -> float:
    """Entry parameter of the local segment l + t d into the interior of a rectangle of half
    sizes (hx, hz) with corners rounded to radius r: the first entry into the union of its two
    core boxes and four corner discs (each shrunk by ``TOLERANCE_M``)."""
    best = math.inf
    for bu, bw in ((hx - TOLERANCE_M, hz - r), (hx - r, hz - TOLERANCE_M)):
        su, sw = _slab_scalar(lu, du, bu), _slab_scalar(lw, dw, bw)
        if bu <= 0.0 or bw <= 0.0 or su is None or sw is None:
            continue
        enter = max(su[0], sw[0], 0.0)
        if enter < min(su[1], sw[1], 1.0):
            best = min(best, enter)
    ru = max(r - TOLERANCE_M, 0.0) ** 2
    for cu in (hx - r, r - hx):
        for cw in (hz - r, r - hz):
            best = min(best, _circle_entry(lu - cu, lw - cw, du, dw, ru))
    return best


def _rounded_entries(lu, lw, du, dw, half, rad, tr, inside):
    """:func:`_rounded_entry` for (M, Nr) arrays: ``tr`` (the square-box entries) refined
    where the rectangle's corner radius is > 0; returns it and the rounded ``inside``.

    The two core boxes' slabs on both axes are one stacked :func:`_slab` (axis, box, M, Nr),
    and the four corner discs' quadratics one stacked computation (corner, M, Nr); the least
    entry is then taken box by box and corner by corner in that order, as one at a time: each
    element the same arithmetic."""
    rnd = rad > 0.0
    hx, hz = half[:, 0], half[:, 1]
    bu = np.array([hx - TOLERANCE_M, hx - rad])  # (box, Nr): the two core boxes' half sizes
    bw = np.array([hz - rad, hz - TOLERANCE_M])
    ok = (bu > 0.0) & (bw > 0.0)
    h = np.array([bu, bw])[:, :, None, :]  # (axis, box, 1, Nr)
    p = np.array([lu, lw])[:, None]  # (axis, 1, M, Nr)
    lo, hi = _slab(p, np.array([du, dw])[:, None], h, np.abs(p) < h)
    enter = np.maximum(np.maximum(lo[0], lo[1]), 0.0)  # (box, M, Nr)
    leave = np.minimum(np.minimum(hi[0], hi[1]), 1.0)
    into = ok[:, None, :] & (enter < leave)
    best = np.where(into[0], np.minimum(np.inf, enter[0]), np.inf)
    best = np.where(into[1], np.minimum(best, enter[1]), best)
    r2 = np.maximum(rad - TOLERANCE_M, 0.0) ** 2
    dd = du * du + dw * dw
    px = lu - _CORNER_SU * (hx - rad)  # (corner, M, Nr)
    pz = lw - _CORNER_SW * (hz - rad)
    bq = px * du + pz * dw
    cq = px * px + pz * pz - r2
    disc = bq * bq - dd * cq
    sq = np.sqrt(np.maximum(disc, 0.0))
    t1 = (-bq - sq) / dd
    t2 = (-bq + sq) / dd
    hit = (disc > 0.0) & (t1 < 1.0) & (t2 > 0.0) & (dd > 0.0)
    t1 = np.maximum(t1, 0.0)
    point = (cq < 0.0) & (dd == 0.0)
    for c in range(4):
        best = np.where(hit[c], np.minimum(best, t1[c]), best)
        best = np.where(point[c], 0.0, best)
    qu, qw = np.abs(lu) - (hx - rad), np.abs(lw) - (hz - rad)
    in_round = (
        np.hypot(np.maximum(qu, 0.0), np.maximum(qw, 0.0))
        + np.minimum(np.maximum(qu, qw), 0.0)
        - rad
    ) < -TOLERANCE_M
    return np.where(rnd, best, tr), np.where(rnd, inside & in_round, inside)


#: The corner discs' signs along u and w, in the order (1, 1), (1, -1), (-1, 1), (-1, -1),
#: as (corner, 1, 1) arrays for :func:`_rounded_entries`.
_CORNER_SU = np.array([1.0, 1.0, -1.0, -1.0])[:, None, None]
_CORNER_SW = np.array([1.0, -1.0, 1.0, -1.0])[:, None, None]
