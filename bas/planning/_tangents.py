"""The geometry of the exact method (:mod:`bas.planning._exact`): the grown obstacles as rounded
boxes, their corner discs, the tangents among the discs and from a point, and the stretches of
each disc's rim that other obstacles or the floor's edges block.

Every obstacle is a *rounded box*: a core rectangle (half sizes >= 0) grown by a disc of
radius r, which is the Minkowski sum that growing by the walker's radius makes. A circle is a
rounded box with an empty core; a rectangle has four corner discs joined by straight sides.
Angles are radians from +x towards +z in the floor's (x, z) plane.

numpy and the standard library only.
"""

from __future__ import annotations

import functools
import math

import numpy as np

from bas.planning import _small
from bas.planning._obstacles import TOLERANCE_M, Circle, Rect

#: A sharp corner (a rectangle grown by 0 m) is planned as a disc of this radius (m): the
#: obstacle grows by 1 micrometre, so the paths stay outside the true one.
MIN_CORNER_M = 1e-6
_TWO_PI = 2.0 * math.pi
# one-element pieces for np.concatenate (np.r_'s, without its index tricks)
_TRUE, _ZERO, _NONE = np.ones(1, bool), np.zeros(1), np.zeros(1, np.intp)


class _Shapes:
    """Obstacles packed as rounded boxes: centre (N, 2), cos/sin of the angle (N,), core half
    sizes (N, 2) and radius (N,), for the signed distances and the segment tests."""

    def __init__(self, obstacles):
        n = len(obstacles)
        self.n = n
        c, cos, sin, h, r = [], [], [], [], []  # the rows in plain floats, packed once
        for j, ob in enumerate(obstacles):
            c.append(ob.center)
            if isinstance(ob, Circle):
                cos.append(1.0)
                sin.append(0.0)
                h.append((0.0, 0.0))
                r.append(ob.radius)
            elif isinstance(ob, Rect):
                a = math.radians(ob.angle_deg)
                cos.append(math.cos(a))
                sin.append(math.sin(a))
                hx, hz = ob.half_size
                h.append((max(hx - ob.corner_radius, 0.0), max(hz - ob.corner_radius, 0.0)))
                r.append(max(ob.corner_radius, MIN_CORNER_M))
            else:
                raise TypeError(f"obstacles[{j}] must be a Circle or a Rect, got {ob!r}")
        self.c = np.array(c, dtype=float).reshape(n, 2)
        self.cos = np.array(cos, dtype=float)
        self.sin = np.array(sin, dtype=float)
        self.h = np.array(h, dtype=float).reshape(n, 2)
        self.r = np.array(r, dtype=float)
        self.reach = np.hypot(self.h[:, 0], self.h[:, 1]) + self.r  # bounding radius
        # for the segment tests' broad phase: the centres' columns, the reach less the
        # tolerance squared
        self._cx, self._cz = self.c[:, 0].copy(), self.c[:, 1].copy()
        self._reach2 = (self.reach - TOLERANCE_M) ** 2
        # the bounding boxes' half side for the broad phase's first test (the reach and a
        # hair: 1 um, and 1e-9 of the coordinates' size)
        self._pad = self.reach + 1e-6 + 1e-9 * (np.abs(self._cx) + np.abs(self._cz) + self.reach)
        self._rows = None  # the plain rows of bas.planning._small, made on first use

    def local(self, x, z, j):
        """World coordinates (arrays) to obstacle ``j``'s frame (j an index array or int)."""
        dx, dz = x - self.c[j, 0], z - self.c[j, 1]
        c, s = self.cos[j], self.sin[j]
        return c * dx - s * dz, s * dx + c * dz

    def sdf(self, pts: np.ndarray, js=None) -> np.ndarray:
        """Signed distance (K, len(js)) of points (K, 2) to obstacles ``js`` (all by default),
        negative inside."""
        js = np.arange(self.n) if js is None else np.asarray(js, dtype=np.intp)
        u, w = self.local(pts[:, 0:1], pts[:, 1:2], js)
        qu, qw = np.abs(u) - self.h[js, 0], np.abs(w) - self.h[js, 1]
        out = np.hypot(np.maximum(qu, 0.0), np.maximum(qw, 0.0))
        return out + np.minimum(np.maximum(qu, qw), 0.0) - self.r[js]

    def sdf_pairs(self, pts: np.ndarray, js: np.ndarray) -> np.ndarray:
        """Signed distance (K,) of each point pts[i] (K, 2) to obstacle js[i]."""
        u, w = self.local(pts[:, 0], pts[:, 1], js)
        qu, qw = np.abs(u) - self.h[js, 0], np.abs(w) - self.h[js, 1]
        out = np.hypot(np.maximum(qu, 0.0), np.maximum(qw, 0.0))
        return out + np.minimum(np.maximum(qu, qw), 0.0) - self.r[js]

    def blocked(self, a: np.ndarray, b: np.ndarray, js=None) -> np.ndarray:
        """(M,) bool: whether segment i (a[i]-b[i], (M, 2) each) enters the interior of one of
        the obstacles ``js`` (all by default): its distance to the core is below r."""
        m = a.shape[0]
        if js is None and 0 < m * self.n <= _small.PY_PAIRS:  # the same answers, plain Python
            return _small.blocked(_small.rows_of(self, _small.shape_rows), a, b)
        out = np.zeros(m, dtype=bool)
        if m == 0 or self.n == 0:
            return out
        if js is None:
            cx, cz, reach2, pad = self._cx, self._cz, self._reach2, self._pad
        else:
            js = np.asarray(js, dtype=np.intp)
            if js.size == 0:
                return out
            cx, cz, reach2, pad = self._cx[js], self._cz[js], self._reach2[js], self._pad[js]
        # Broad phase: the distance from each obstacle's centre to the segment. Many pairs
        # first go through a cheaper test that keeps every pair the distance can keep: the
        # segment's bounding box meets the obstacle's reach grown by a hair (1 um and more,
        # far beyond the distance's rounding); the distance is then the same arithmetic on
        # the pairs left, in the same order.
        d = b - a
        dd = np.maximum((d * d).sum(-1), 1e-300)
        if m * cx.size >= _BOX_FIRST_FROM:
            lo, hi = np.minimum(a, b), np.maximum(a, b)
            pi, pj = np.nonzero(
                (lo[:, 0:1] <= cx + pad)
                & (hi[:, 0:1] >= cx - pad)
                & (lo[:, 1:2] <= cz + pad)
                & (hi[:, 1:2] >= cz - pad)
            )
            dx, dz, ddp = d[pi, 0], d[pi, 1], dd[pi]
            fx = cx[pj] - a[pi, 0]
            fz = cz[pj] - a[pi, 1]
            t = np.minimum(np.maximum((fx * dx + fz * dz) / ddp, 0.0), 1.0)
            gx, gz = fx - t * dx, fz - t * dz
            near = gx * gx + gz * gz < reach2[pj]
            si, sj = pi[near], pj[near]
        else:
            dx, dz = d[:, 0:1], d[:, 1:2]
            fx = cx - a[:, 0:1]
            fz = cz - a[:, 1:2]
            t = np.minimum(np.maximum((fx * dx + fz * dz) / dd[:, None], 0.0), 1.0)
            gx, gz = fx - t * dx, fz - t * dz
            si, sj = np.nonzero(gx * gx + gz * gz < reach2)
        if si.size == 0:
            return out
        jj = sj if js is None else js[sj]
        dist = self._segment_distance(a[si], b[si], jj)
        out[si[dist < self.r[jj] - TOLERANCE_M]] = True
        return out

    def _segment_distance(self, a: np.ndarray, b: np.ndarray, jj: np.ndarray) -> np.ndarray:
        """(P,) distance from segment a[i]-b[i] ((P, 2) each) to obstacle jj[i]'s core, both
        ends moved to its frame at once (:func:`_segment_box_distance`'s arithmetic)."""
        j2 = np.concatenate([jj, jj])
        ends = np.concatenate([a, b])
        u, w = self.local(ends[:, 0], ends[:, 1], j2)
        return _segment_box_distance(u, w, a.shape[0], self.h[j2])

    def blockers(self, a, b) -> list[int]:
        """The obstacles that the single segment a-b enters."""
        a2, b2 = np.asarray([a], float), np.asarray([b], float)
        return [j for j in range(self.n) if self.blocked(a2, b2, [j])[0]]


#: Segment tests of this many (segment, obstacle) pairs and more test the bounding boxes first
_BOX_FIRST_FROM = 1024
_SU = np.array([1.0, 1.0, -1.0, -1.0])[:, None]  # the four corners' signs along u ...
_SW = np.array([1.0, -1.0, 1.0, -1.0])[:, None]  # ... and w


def _segment_box_distance(u, w, p: int, h2):
    """Distance from the segments a-b to the solid boxes |u| <= hx, |w| <= hz, in each box's
    frame: ``u, w`` (2P,) the ends' coordinates (the P starts a, then the P ends b), ``h2``
    (2P, 2) the boxes' half sizes (hx, hz) for each end. 0 where they meet, else the least of
    the endpoints' distances to the box and the box corners' distances to the segment. Both
    axes go as rows of (2, P) arrays and both ends as (2P,) ones: each element the same
    arithmetic as one at a time."""
    uw = np.array([u, w])  # (axis, 2P)
    pos, dp = uw[:, :p], uw[:, p:] - uw[:, :p]  # a and b - a, (axis, P)
    h = h2[:p].T  # (axis, P)
    par = np.abs(dp) < 1e-300  # the slab test on both axes at once
    if par.any():
        with np.errstate(divide="ignore", invalid="ignore"):
            t1, t2 = (-h - pos) / dp, (h - pos) / dp
        inside = np.abs(pos) <= h
        tmin = np.where(par, np.where(inside, -np.inf, np.inf), np.minimum(t1, t2))
        tmax = np.where(par, np.where(inside, np.inf, -np.inf), np.maximum(t1, t2))
    else:
        t1, t2 = (-h - pos) / dp, (h - pos) / dp
        tmin, tmax = np.minimum(t1, t2), np.maximum(t1, t2)
    meet = np.maximum(tmin.max(0), 0.0) <= np.minimum(tmax.min(0), 1.0)
    pb = np.hypot(*np.maximum(np.abs(uw) - h2.T, 0.0))  # (2P,): each end's distance
    best = np.minimum(pb[:p], pb[p:])
    du, dw = dp
    dd = np.maximum(du * du + dw * dw, 1e-300)
    cu, cw = _SU * h[0] - pos[0], _SW * h[1] - pos[1]  # (4, P): each corner from a
    t = np.minimum(np.maximum((cu * du + cw * dw) / dd, 0.0), 1.0)
    best = np.minimum(best, np.hypot(cu - t * du, cw - t * dw).min(0))
    return np.where(meet, 0.0, best)


class _Discs:
    """The corner discs of the obstacles: one per circle, four per rectangle, with the
    directions in which each one's rim is on the obstacle's boundary (a rectangle corner's
    quarter)."""

    def __init__(self, shapes: _Shapes):
        ob, cen, sign = [], [], []
        cs, hs = shapes.c.tolist(), shapes.h.tolist()  # plain floats: the same arithmetic
        coss, sins = shapes.cos.tolist(), shapes.sin.tolist()
        for j in range(shapes.n):
            hx, hz = hs[j]
            if hx == 0.0 and hz == 0.0:
                ob.append(j)
                cen.append(cs[j])
                sign.append((0.0, 0.0))
                continue
            cx, cz = cs[j]
            c, s = coss[j], sins[j]
            for su, sw in ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0)):
                u, w = su * hx, sw * hz
                cen.append((cx + c * u + s * w, cz - s * u + c * w))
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
        self._rows = None  # the plain rows of bas.planning._small, made on first use

    def exposed(self, k: np.ndarray, theta: np.ndarray, nx=None, nz=None) -> np.ndarray:
        """Whether the rim point of disc k at angle theta (outward normal) is on the boundary
        of its obstacle (inside the corner's quarter, with a little slack); ``nx, nz``: the
        cos and sin of theta when the caller has them."""
        if nx is None:
            nx, nz = np.cos(theta), np.sin(theta)
        nu = self.cos[k] * nx - self.sin[k] * nz
        nw = self.sin[k] * nx + self.cos[k] * nz
        return (self.sign[k, 0] * nu >= -1e-9) & (self.sign[k, 1] * nw >= -1e-9)


def cross(ax, az, bx, bz):
    return ax * bz - az * bx


def _circle_cuts(du, dw, r: float, rho) -> np.ndarray:
    """(2, ...) angles psi where the circle of radius r centred at (du, dw) from the centre of
    a circle of radius rho crosses it: |(du, dw) + r (cos psi, sin psi)| = rho (NaN where the
    circles do not cross)."""
    dist = np.hypot(du, dw)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = (rho * rho - r * r - dist * dist) / (2.0 * r * dist)
        a = np.arccos(k)  # NaN when |k| > 1 (no crossing) or dist = 0
    phi = np.arctan2(dw, du)
    return np.array([phi + a, phi - a])


@functools.lru_cache(maxsize=64)
def _pairs(n: int) -> tuple[np.ndarray, np.ndarray]:
    """``np.triu_indices(n, 1)``, kept (read-only) per n."""
    i, j = np.triu_indices(n, 1)
    i.flags.writeable = j.flags.writeable = False
    return i, j


@functools.lru_cache(maxsize=256)
def _disc_pairs(ob: bytes, sign: bytes, n: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pairs (i, j), i < j, of the discs whose common tangents may be on a shortest path,
    and whether the two are of different obstacles: every pair of discs of two obstacles,
    and of one rectangle's corners only its sides (adjacent corners). ``ob`` and ``sign`` are
    the discs' ``_Discs.ob`` (intp) and ``_Discs.sign`` (float) as bytes: the pairs depend on
    the room's make-up alone (which obstacles are circles and which rectangles, in order), so
    they are kept (read-only) per make-up, least recently used of 256."""
    ob_ = np.frombuffer(ob, dtype=np.intp)
    sign_ = np.frombuffer(sign, dtype=float).reshape(-1, 2)
    corner = np.abs(sign_).sum(1) > 0
    i, j = _pairs(n)
    same = ob_[i] == ob_[j]
    adj = same & ((sign_[i, 0] == sign_[j, 0]) | (sign_[i, 1] == sign_[j, 1])) & corner[i]
    keep = ~same | adj
    i, j = i[keep], j[keep]
    apart = ~(ob_[i] == ob_[j])
    for a in (i, j, apart):
        a.flags.writeable = False
    return i, j, apart


def bitangents(d: _Discs, with_directions: bool = False):
    """The common tangents of the discs ``d`` that may be on a shortest path: four per pair
    (two outer, two crossing; none crossing between discs of one obstacle, and between one
    rectangle's corners only its sides), each touching both discs where their rims are on
    their obstacles' boundaries (the tangent supports both obstacles). Returns ``(i, j, th1,
    th2)``: the discs (M,) and the angles (M,) of the touching points on them, radians; with
    ``with_directions`` also the touching points' outward normals ``(cos th1, sin th1, cos
    th2, sin th2)``, (M,) each (numpy's cos and sin of those angles).

    The four kinds of tangent are computed as rows of one (4, P) array and kept in the order
    outer +, outer -, crossing +, crossing - (each kind's pairs in order): each angle the same
    arithmetic as one kind at a time."""
    i, j, apart = _disc_pairs(d.ob.tobytes(), d.sign.tobytes(), d.n)
    c1, c2, r1, r2 = d.c[i], d.c[j], d.r[i], d.r[j]
    v = c2 - c1
    dist = np.hypot(v[:, 0], v[:, 1])
    alpha = np.arctan2(v[:, 1], v[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        ext = np.arccos(np.minimum(np.maximum((r1 - r2) / dist, -1.0), 1.0))
        ok_e = dist > np.abs(r1 - r2) + 1e-12
        inn = np.arccos(np.minimum(np.maximum((r1 + r2) / dist, -1.0), 1.0))
        ok_i = (dist > r1 + r2 + 1e-12) & apart
    beta = np.array([ext, ext, inn, inn])  # (4, P)
    ok = np.array([ok_e, ok_e, ok_i, ok_i])
    phi = alpha + _SIGNS * beta  # alpha + sgn * beta, the kinds' rows
    th1 = phi[ok] % _TWO_PI
    phi[2:] += math.pi  # the crossing ones touch the second disc opposite
    th2 = phi[ok] % _TWO_PI
    ii = i[None].repeat(4, 0)[ok]
    jj = j[None].repeat(4, 0)[ok]
    # both ends' exposure in one pass (the same elementwise arithmetic)
    m = ii.size
    k2, t2 = np.concatenate([ii, jj]), np.concatenate([th1, th2])
    cos2, sin2 = np.cos(t2), np.sin(t2)
    both = d.exposed(k2, t2, cos2, sin2)
    keep = both[:m] & both[m:]
    out = ii[keep], jj[keep], th1[keep], th2[keep]
    if with_directions:
        return out + (cos2[:m][keep], sin2[:m][keep], cos2[m:][keep], sin2[m:][keep])
    return out


_SIGNS = np.array([1.0, -1.0, 1.0, -1.0])[:, None]


def ends_tangents(d: _Discs, ends: np.ndarray) -> list:
    """The tangents from each of the points ``ends`` (E, 2) to the discs ``d`` (two per disc
    the point is outside), kept where they touch a rim on its obstacle's boundary: a list of
    E tuples ``(k, th, cos th, sin th)``, the discs (M,), the touching points' angles (M,),
    radians, and their cosines and sines (numpy's), (M,) each. The ends go as the rows of
    (E, K) arrays and their angles as one array: each element the same arithmetic as one end
    at a time."""
    v = ends[:, None, :] - d.c  # (E, K, 2)
    dist = np.hypot(v[..., 0], v[..., 1])
    ok = dist > d.r + 1e-12
    with np.errstate(invalid="ignore"):
        beta = np.arccos(np.minimum(np.maximum(d.r / dist, -1.0), 1.0))
    base = np.arctan2(v[..., 1], v[..., 0])
    plus, minus = base + beta, base - beta
    ks, ths = [], []
    for e in range(ends.shape[0]):
        idx = np.flatnonzero(ok[e])
        ks += [idx, idx]
        ths += [plus[e, idx], minus[e, idx]]
    k = np.concatenate(ks)
    th = np.concatenate(ths) % _TWO_PI
    nx, nz = np.cos(th), np.sin(th)
    keep = d.exposed(k, th, nx, nz)
    out, a = [], 0
    for e in range(ends.shape[0]):
        b = a + 2 * ks[2 * e].size
        kp = keep[a:b]
        out.append((k[a:b][kp], th[a:b][kp], nx[a:b][kp], nz[a:b][kp]))
        a = b
    return out


def rim_stretches(d: _Discs, sh: _Shapes, near: tuple, bounds):
    """Every disc's rim stretches that lie inside another obstacle (deeper than
    ``TOLERANCE_M``) or off the floor ``bounds`` (by more), for all discs at once: ``near``
    is ``(pk, pj, counts, edge)``, the pairs (disc pk[i], obstacle pj[i] its rim may meet) in
    disc order, the pairs of each disc (K,), and whether each rim may leave the floor (K,)
    (:meth:`bas.planning._exact._Room._neighbours`). Returns ``(lo, hi, ptr)``: disc k's
    stretches are the open angle intervals ``(lo[i], hi[i])`` (radians, counter-clockwise, lo
    in [0, 2 pi), hi > lo) for i in ``ptr[k]:ptr[k + 1]``; touching ones are not merged.

    Exact up to rounding: each rim is cut at every angle where it crosses the boundary of
    a neighbour shrunk by the tolerance (a rounded box is two cross-shaped rectangles and
    four corner discs: the crossings with their lines and circles include those with the
    boundary), or an edge of the floor moved out by it, and each piece between two cuts
    is tested at its middle. The kinds of cut are rows of stacked arrays (each element the
    same arithmetic as one kind at a time), in the order: the u lines, the w lines, the
    corner circles, every disc's angle 0, the floor's edges x0, x1, z0, z1."""
    tol = TOLERANCE_M
    nk = d.n
    pk, pj, counts, edge = near
    edge = edge & (bounds is not None)
    if not pk.size and not edge.any():  # no rim meets anything: nothing is blocked
        return np.zeros(0), np.zeros(0), np.zeros(nk + 1, dtype=np.intp)
    r = d.r[pk]
    u, w = sh.local(d.c[pk, 0], d.c[pk, 1], pj)
    rot = np.arctan2(-sh.sin[pj], sh.cos[pj])  # world angle of the local +u axis
    hx, hz, rj = sh.h[pj, 0], sh.h[pj, 1], sh.r[pj] - tol
    # the cross's lines u = +-(hx + rj), +-hx and w likewise, and the four corner circles,
    # each kind for every pair at once ((4, P) rows; the same arithmetic as one at a time)
    ext_u, ext_w = hx + rj, hz + rj
    lines = np.array([[ext_u, hx, -ext_u, -hx], [ext_w, hz, -ext_w, -hz]])  # (axis, 4, P)
    with np.errstate(invalid="ignore"):
        a = np.arccos((lines - np.array([u, w])[:, None, :]) / r)  # NaN: no crossing
    turn = np.array([rot, rot + 0.5 * math.pi])[:, None, None, :]  # (axis, 1, 1, P)
    line_cuts = turn + np.stack([a, -a], axis=1)  # (axis, 2, 4, P)
    circle_cuts = rot + _circle_cuts(u - _SU * hx, w - _SW * hz, r, rj)  # (2, 4, P)
    ang = [line_cuts.ravel(), circle_cuts.ravel(), np.zeros(nk)]
    disc = [np.tile(pk, 24), np.arange(nk)]
    ke = np.flatnonzero(edge)
    if ke.size:
        x0, z0, x1, z1 = bounds
        cx, cz, re = d.c[ke, 0], d.c[ke, 1], d.r[ke]
        edges = np.array([[x0 - tol], [x1 + tol], [z0 - tol], [z1 + tol]])
        with np.errstate(invalid="ignore"):
            ae = np.arccos((edges - np.array([cx, cx, cz, cz])) / re)  # (4, E)
        edge_cuts = np.stack([ae, -ae], axis=1)  # (4, 2, E)
        edge_cuts[2:] = 0.5 * math.pi + edge_cuts[2:]
        ang.append(edge_cuts.ravel())
        disc.append(np.tile(ke, 8))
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
    if pk.size:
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


# -- a query ---------------------------------------------------------------------------
