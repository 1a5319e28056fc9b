"""The planner's kernels as they were before they were restacked (main b18aa0e, issue 17's
cost work), one kind of element at a time: the references that tests/test_planning_kernels.py
compares the kernels with, to the bit. Only the way the arrays are laid out changed since;
each element's arithmetic is the same, which these copies let the tests show."""

from __future__ import annotations

import math

import numpy as np

from bas.planning._exact import _Query
from bas.planning._obstacles import TOLERANCE_M, Circle, Rect
from bas.planning._scene import _FLOAT_MAX, _Scene
from bas.planning._tangents import (
    _NONE,
    _SU,
    _SW,
    _TRUE,
    _TWO_PI,
    _ZERO,
    MIN_CORNER_M,
    _circle_cuts,
    _Discs,
    _Shapes,
    cross,
)


class OldShapes:
    """``_Shapes``' arrays as its old constructor filled them, row by row."""

    def __init__(self, obstacles):
        n = len(obstacles)
        self.n = n
        self.c = np.zeros((n, 2))
        self.cos = np.ones(n)
        self.sin = np.zeros(n)
        self.h = np.zeros((n, 2))
        self.r = np.zeros(n)
        for j, ob in enumerate(obstacles):
            self.c[j] = ob.center
            if isinstance(ob, Circle):
                self.r[j] = ob.radius
            elif isinstance(ob, Rect):
                a = math.radians(ob.angle_deg)
                self.cos[j], self.sin[j] = math.cos(a), math.sin(a)
                r = max(ob.corner_radius, MIN_CORNER_M)
                hx, hz = ob.half_size
                self.h[j] = (max(hx - ob.corner_radius, 0.0), max(hz - ob.corner_radius, 0.0))
                self.r[j] = r
            else:
                raise TypeError(f"obstacles[{j}] must be a Circle or a Rect, got {ob!r}")


class OldDiscs:
    """``_Discs``' arrays as its old constructor made them from numpy scalars."""

    def __init__(self, shapes: _Shapes):
        ob, cen, sign = [], [], []
        for j in range(shapes.n):
            hx, hz = shapes.h[j]
            if hx == 0.0 and hz == 0.0:
                ob.append(j)
                cen.append(shapes.c[j])
                sign.append((0.0, 0.0))
                continue
            for su, sw in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)):
                u, w = su * hx, sw * hz
                c, s = shapes.cos[j], shapes.sin[j]
                cen.append((shapes.c[j, 0] + c * u + s * w, shapes.c[j, 1] - s * u + c * w))
                ob.append(j)
                # a degenerate side (hx or hz = 0) leaves that axis unconstrained
                sign.append((su if hx > 0.0 else 0.0, sw if hz > 0.0 else 0.0))
        self.ob = np.array(ob, dtype=np.intp)
        self.c = np.array(cen, dtype=float).reshape(-1, 2)
        self.r = shapes.r[self.ob]
        self.sign = np.array(sign, dtype=float).reshape(-1, 2)
        self.cos, self.sin = shapes.cos[self.ob], shapes.sin[self.ob]
        self.corner = np.abs(self.sign).sum(1) > 0  # the rim is exposed on part only
        self.n = len(ob)


def segment_box_distance(au, aw, bu, bw, hx, hz):
    """Distance from the segments a-b to the solid boxes |u| <= hx, |w| <= hz (arrays of one
    shape (P,), in each box's frame): 0 where they meet, else the least of the endpoints'
    distances to the box and the box corners' distances to the segment."""
    du, dw = bu - au, bw - aw
    pos = np.array([au, aw])  # (2, P): the slab test on both axes at once
    dp = np.array([du, dw])
    h = np.array([hx, hz])
    with np.errstate(divide="ignore", invalid="ignore"):
        par = np.abs(dp) < 1e-300
        t1, t2 = (-h - pos) / dp, (h - pos) / dp
    inside = np.abs(pos) <= h
    tmin = np.where(par, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
    tmax = np.where(par, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    meet = np.maximum(tmin.max(0), 0.0) <= np.minimum(tmax.min(0), 1.0)
    ends_u, ends_w = np.concatenate([au, bu]), np.concatenate([aw, bw])
    hx2, hz2 = np.concatenate([hx, hx]), np.concatenate([hz, hz])
    pb = np.hypot(np.maximum(np.abs(ends_u) - hx2, 0.0), np.maximum(np.abs(ends_w) - hz2, 0.0))
    n = au.shape[0]
    best = np.minimum(pb[:n], pb[n:])
    dd = np.maximum(du * du + dw * dw, 1e-300)
    cu, cw = _SU * hx - au, _SW * hz - aw  # (4, P): each corner from a
    t = np.minimum(np.maximum((cu * du + cw * dw) / dd, 0.0), 1.0)
    best = np.minimum(best, np.hypot(cu - t * du, cw - t * dw).min(0))
    return np.where(meet, 0.0, best)


def _line_cuts(c, r: float, line) -> np.ndarray:
    """(2, ...) angles psi where the circle of centre coordinate c (along an axis) and radius
    r crosses the line at coordinate ``line`` on that axis: c + r cos(psi) = line (NaN where
    it does not)."""
    with np.errstate(invalid="ignore"):
        a = np.arccos((line - c) / r)  # NaN when |line - c| > r
    return np.array([a, -a])


def point_tangents(d: _Discs, end: np.ndarray, with_directions: bool = False):
    """The tangents from the point ``end`` (2,) to the discs ``d`` (two per disc the point is
    outside), kept where they touch a rim on its obstacle's boundary. Returns ``(k, th)``: the
    discs (M,) and the touching points' angles (M,), radians; with ``with_directions`` also
    ``(cos th, sin th)`` (numpy's), (M,) each."""
    v = end - d.c
    dist = np.hypot(v[:, 0], v[:, 1])
    ok = dist > d.r + 1e-12
    with np.errstate(invalid="ignore"):
        beta = np.arccos(np.minimum(np.maximum(d.r / dist, -1.0), 1.0))
    base = np.arctan2(v[:, 1], v[:, 0])
    k = np.concatenate([np.flatnonzero(ok)] * 2)
    th = np.concatenate([(base + beta)[ok], (base - beta)[ok]]) % _TWO_PI
    nx, nz = np.cos(th), np.sin(th)
    keep = d.exposed(k, th, nx, nz)
    if with_directions:
        return k[keep], th[keep], nx[keep], nz[keep]
    return k[keep], th[keep]


def neighbours(room) -> list:
    """The old ``_Room._neighbours``: per disc, (its neighbours' indices, whether it may leave
    the floor)."""
    self = room
    dc, dr, nk = self.discs.c, self.discs.r, self.discs.n
    if self.shapes.n and nk:
        meets = self.shapes.sdf(dc) < dr[:, None]  # (K, N)
        meets[np.arange(nk), self.discs.ob] = False  # not its own obstacle
        rows, cols = np.nonzero(meets)
        ptr = np.searchsorted(rows, np.arange(nk + 1)).tolist()
        js = [cols[ptr[k] : ptr[k + 1]] for k in range(nk)]
    else:
        js = [np.zeros(0, np.intp)] * nk
    edge = [False] * nk
    if self.bounds is not None and nk:
        x0, z0, x1, z1 = self.bounds
        cx, cz = dc[:, 0], dc[:, 1]
        edge = ((cx - dr < x0) | (cx + dr > x1) | (cz - dr < z0) | (cz + dr > z1)).tolist()
    return list(zip(js, edge))


def rim_stretches(d: _Discs, sh: _Shapes, near: list, bounds):
    """Every disc's rim stretches that lie inside another obstacle (deeper than
    ``TOLERANCE_M``) or off the floor ``bounds`` (by more), for all discs at once: ``near[k]``
    is ``(the obstacles disc k's rim may meet, whether it may leave the floor)``. Returns
    ``(lo, hi, ptr)``: disc k's stretches are the open angle intervals ``(lo[i], hi[i])``
    (radians, counter-clockwise, lo in [0, 2 pi), hi > lo) for i in ``ptr[k]:ptr[k + 1]``;
    touching ones are not merged.

    Exact up to rounding: each rim is cut at every angle where it crosses the boundary of
    a neighbour shrunk by the tolerance (a rounded box is two cross-shaped rectangles and
    four corner discs: the crossings with their lines and circles include those with the
    boundary), or an edge of the floor moved out by it, and each piece between two cuts
    is tested at its middle."""
    tol = TOLERANCE_M
    nk = d.n
    counts = np.array([js.size for js, _ in near], dtype=np.intp)
    edge = np.array([e for _, e in near], dtype=bool) & (bounds is not None)
    if not counts.any() and not edge.any():  # no rim meets anything: nothing is blocked
        return np.zeros(0), np.zeros(0), np.zeros(nk + 1, dtype=np.intp)
    pk = np.repeat(np.arange(nk), counts)  # (P,) pairs disc - neighbour
    pj = np.concatenate([js for js, _ in near] + [np.zeros(0, np.intp)])
    r = d.r[pk]
    u, w = sh.local(d.c[pk, 0], d.c[pk, 1], pj)
    rot = np.arctan2(-sh.sin[pj], sh.cos[pj])  # world angle of the local +u axis
    hx, hz, rj = sh.h[pj, 0], sh.h[pj, 1], sh.r[pj] - tol
    # the cross's lines u = +-(hx + rj), +-hx and w likewise, and the four corner circles,
    # each kind for every pair at once ((4, P) rows; the same arithmetic as one at a time)
    ext_u, ext_w = hx + rj, hz + rj
    lines_u = np.array([ext_u, hx, -ext_u, -hx])
    lines_w = np.array([ext_w, hz, -ext_w, -hz])
    cuts = [
        rot + _line_cuts(u, r, lines_u),
        rot + 0.5 * math.pi + _line_cuts(w, r, lines_w),
        rot + _circle_cuts(u - _SU * hx, w - _SW * hz, r, rj),
    ]
    ang = [c.ravel() for c in cuts] + [np.zeros(nk)]
    disc = [pk[None].repeat(c.size // max(pk.size, 1), 0).reshape(-1) for c in cuts]
    disc.append(np.arange(nk))
    ke = np.flatnonzero(edge)
    if ke.size:
        x0, z0, x1, z1 = bounds
        cx, cz, re = d.c[ke, 0], d.c[ke, 1], d.r[ke]
        for line in (x0 - tol, x1 + tol):
            ang.append(_line_cuts(cx, re, line).ravel())
            disc.append(np.concatenate([ke, ke]))
        for line in (z0 - tol, z1 + tol):
            ang.append(0.5 * math.pi + _line_cuts(cz, re, line).ravel())
            disc.append(np.concatenate([ke, ke]))
    ang, disc = np.concatenate(ang), np.concatenate(disc)
    ok = np.isfinite(ang)
    ang, disc = ang[ok] % _TWO_PI, disc[ok]
    order = np.lexsort((ang, disc))
    ang, disc = ang[order], disc[order]
    keep = np.concatenate([_TRUE, (np.diff(ang) > 0.0) | (np.diff(disc) != 0)])
    ang, disc = ang[keep], disc[keep]
    # each piece runs to the next cut of its disc, the last round to the first + 2 pi
    last = np.concatenate([disc[1:] != disc[:-1], _TRUE])
    first_of = np.searchsorted(disc, np.arange(nk))
    nxt = np.where(last, ang[first_of[disc]] + _TWO_PI, np.concatenate([ang[1:], _ZERO]))
    mid = 0.5 * (ang + nxt)
    rr = d.r[disc]
    pts = d.c[disc] + rr[:, None] * np.array([np.cos(mid), np.sin(mid)]).T
    bad = np.zeros(mid.size, dtype=bool)
    # each middle against its disc's neighbours only
    reps = counts[disc]
    if reps.sum():
        mi = np.repeat(np.arange(mid.size), reps)
        ptr = np.concatenate([_NONE, np.cumsum(counts)])
        offs = np.arange(mi.size) - np.repeat(np.cumsum(reps) - reps, reps)
        jj = pj[ptr[disc[mi]] + offs]
        inside = sh.sdf_pairs(pts[mi], jj) < -tol
        bad[mi[inside]] = True  # (an OR: a middle inside any neighbour is blocked)
    if ke.size:
        x0, z0, x1, z1 = bounds
        off = (pts[:, 0] < x0 - tol) | (pts[:, 0] > x1 + tol)
        off |= (pts[:, 1] < z0 - tol) | (pts[:, 1] > z1 + tol)
        bad |= off & edge[disc]
    return ang[bad], nxt[bad], np.searchsorted(disc[bad], np.arange(nk + 1))


def slab(p, dp, h, inside_axis):
    """Entry and exit parameters of p + t dp through the slab |.| < h (arrays of one shape)."""
    lo, hi = quotient(-h - p, dp), quotient(h - p, dp)
    tmin = np.minimum(lo, hi)
    tmax = np.maximum(lo, hi)
    par = dp == 0.0
    tmin = np.where(par, np.where(inside_axis, -np.inf, np.inf), tmin)
    tmax = np.where(par, np.where(inside_axis, np.inf, -np.inf), tmax)
    return tmin, tmax


def quotient(num, den):
    """``num / den`` where ``den != 0``, a quotient beyond the largest float being the infinity
    of its sign (what IEEE division rounds it to) without numpy's overflow warning: a segment
    parallel to a side but for a few subnormal metres (hypothesis draws them) has slab
    parameters that large. Where ``den == 0`` the value is left to the caller (``_slab``'s
    parallel case); the finite quotients are ``num / den`` exactly."""
    num, den = np.broadcast_arrays(num, den)
    big = np.abs(num) / _FLOAT_MAX > np.abs(den)  # |num / den| > the largest float
    q = num / np.where(big | (den == 0.0), 1.0, den)
    return np.where(big, np.copysign(np.inf, num) * np.copysign(1.0, den), q)


def rounded_entries(lu, lw, du, dw, half, rad, tr, inside):
    """:func:`_rounded_entry` for (M, Nr) arrays: ``tr`` (the square-box entries) refined
    where the rectangle's corner radius is > 0; returns it and the rounded ``inside``."""
    rnd = rad > 0.0
    hx, hz = half[:, 0], half[:, 1]
    best = np.full(tr.shape, np.inf)
    for bu, bw in ((hx - TOLERANCE_M, hz - rad), (hx - rad, hz - TOLERANCE_M)):
        ok = (bu > 0.0) & (bw > 0.0)
        lo_u, hi_u = slab(lu, du, bu, np.abs(lu) < bu)
        lo_w, hi_w = slab(lw, dw, bw, np.abs(lw) < bw)
        enter = np.maximum(np.maximum(lo_u, lo_w), 0.0)
        leave = np.minimum(np.minimum(hi_u, hi_w), 1.0)
        best = np.where(ok & (enter < leave), np.minimum(best, enter), best)
    r2 = np.maximum(rad - TOLERANCE_M, 0.0) ** 2
    dd = du * du + dw * dw
    for su in (1.0, -1.0):
        for sw in (1.0, -1.0):
            px = lu - su * (hx - rad)
            pz = lw - sw * (hz - rad)
            bq = px * du + pz * dw
            cq = px * px + pz * pz - r2
            disc = bq * bq - dd * cq
            sq = np.sqrt(np.maximum(disc, 0.0))
            t1 = (-bq - sq) / dd
            t2 = (-bq + sq) / dd
            hit = (disc > 0.0) & (t1 < 1.0) & (t2 > 0.0) & (dd > 0.0)
            best = np.where(hit, np.minimum(best, np.maximum(t1, 0.0)), best)
            best = np.where((cq < 0.0) & (dd == 0.0), 0.0, best)
    qu, qw = np.abs(lu) - (hx - rad), np.abs(lw) - (hz - rad)
    in_round = (
        np.hypot(np.maximum(qu, 0.0), np.maximum(qw, 0.0))
        + np.minimum(np.maximum(qu, qw), 0.0)
        - rad
    ) < -TOLERANCE_M
    return np.where(rnd, best, tr), np.where(rnd, inside & in_round, inside)


class OldQuery(_Query):
    """``_Query`` with its old ``_tangents``: each end's tangents on their own, the node lists
    filled one tangent at a time."""

    def _tangents(self) -> None:
        room, d = self.room, self.room.discs
        s, g = self.s, self.g
        if d.n == 0:
            self.direct = not room.shapes.blocked(s[None], g[None])[0]
            return
        # the straight way and both ends' tangents in one segment test (row by row the same
        # arithmetic as one test each)
        ends, parts = [], []
        for end in (s, g):
            k, th, nx, nz = point_tangents(d, end, with_directions=True)
            p = d.c[k] + d.r[k, None] * np.array([nx, nz]).T
            keep = room.in_bounds(p)
            k, th, p, nx, nz = k[keep], th[keep], p[keep], nx[keep], nz[keep]
            parts.append((k, th, p, nx, nz))
            ends.append(end[None].repeat(len(p), 0))
        a = np.concatenate([s[None], *ends])
        b = np.concatenate([g[None], parts[0][2], parts[1][2]])
        hit = room.shapes.blocked(a, b)
        self.direct = not hit[0]
        if self.direct:
            return
        n_s = parts[0][0].size
        for (k, th, p, nx, nz), free, end, is_start in (
            (parts[0], ~hit[1 : 1 + n_s], s, True),
            (parts[1], ~hit[1 + n_s :], g, False),
        ):
            k, th, p = k[free], th[free], p[free]
            t = (p - end) if is_start else (end - p)  # the way of travel
            o = np.where(cross(nx[free], nz[free], t[:, 0], t[:, 1]) > 0.0, 1, -1)
            length = np.hypot(t[:, 0], t[:, 1])
            for kk, tt, oo, pp, ll in zip(
                k.tolist(), th.tolist(), o.tolist(), p.tolist(), length.tolist()
            ):
                n = len(self.K)
                self.K.append(kk)
                self.T.append(tt)
                self.O.append(oo)
                self.XY.append(tuple(pp))
                self.extra.setdefault((kk, oo), []).append(n)
                if is_start:
                    self.from_start.append((n, ll))
                else:
                    self.to_goal[n] = ll


class OldScene(_Scene):
    """``_Scene`` with its old ``entries``: each axis's slab on its own, the rounded corners
    box by box and corner by corner."""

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
                lo_u, hi_u = slab(lu, du, hu, in_u)
                lo_w, hi_w = slab(lw, dw, hw, in_w)
                enter = np.maximum(np.maximum(lo_u, lo_w), 0.0)
                leave = np.minimum(np.minimum(hi_u, hi_w), 1.0)
                tr = np.where(enter < leave, enter, np.inf)
                inside = in_u & in_w
                if self.any_round:
                    tr, inside = rounded_entries(lu, lw, du, dw, self.rh, self.rround, tr, inside)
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
