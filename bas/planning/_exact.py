"""The exact planner behind :func:`bas.planning.plan_path`: shortest paths among the grown
obstacles on their tangent (visibility) graph, searched with A* (docs/planning.md, "The exact
method").

Every obstacle is a *rounded box*: a core rectangle (half sizes >= 0) grown by a disc of
radius r, which is the Minkowski sum that growing by the walker's radius makes. A circle is a
rounded box with an empty core; a rectangle has four corner discs joined by straight sides.
The shortest path from start to goal in the plane minus these convex shapes is a chain of
straight segments tangent to the corner discs and arcs along them, so its graph has:

* nodes: the points where a common tangent of two corner discs (or a tangent from the start or
  to the goal) touches a disc, each with the way round that disc (counter-clockwise or
  clockwise) that the tangent continues;
* edges: the free tangent segments, and the free arcs between consecutive nodes of one disc
  and one way round.

The tangents among the static obstacles are built once per room (:class:`_Room`, cached on the
obstacles and the floor); a query adds the start's and the goal's tangents and runs A* with the
straight-line distance as heuristic. A* that runs out of nodes has proved that there is no path
(each arc is checked exactly, against the stretches of its disc's rim that other obstacles
and the floor's edges block, computed once per disc).

numpy and the standard library only.
"""

from __future__ import annotations

import bisect
import functools
import heapq
import math

import numpy as np

from bas.planning._obstacles import TOLERANCE_M, Circle, Rect

#: A sharp corner (a rectangle grown by 0 m) is planned as a disc of this radius (m): the
#: obstacle grows by 1 micrometre, so the paths stay outside the true one.
MIN_CORNER_M = 1e-6
#: The polyline that replaces an arc lies at most this far (m) outside the arc (its vertices
#: are those of a circumscribed polygon, so it never cuts into the disc).
ARC_OVERSHOOT_M = 2e-4
_CACHE_ROOMS = 16  # rooms kept indexed
_TWO_PI = 2.0 * math.pi


class _Shapes:
    """Obstacles packed as rounded boxes: centre (N, 2), cos/sin of the angle (N,), core half
    sizes (N, 2) and radius (N,), for the signed distances and the segment tests."""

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
        self.reach = np.hypot(self.h[:, 0], self.h[:, 1]) + self.r  # bounding radius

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
        out = np.zeros(m, dtype=bool)
        if m == 0 or self.n == 0:
            return out
        js = np.arange(self.n) if js is None else np.asarray(js, dtype=np.intp)
        if js.size == 0:
            return out
        # Broad phase: the distance from each obstacle's centre to the segment.
        d = b - a
        dd = np.maximum((d * d).sum(-1), 1e-300)[:, None]
        fx = self.c[js, 0] - a[:, 0:1]
        fz = self.c[js, 1] - a[:, 1:2]
        t = np.clip((fx * d[:, 0:1] + fz * d[:, 1:2]) / dd, 0.0, 1.0)
        gx, gz = fx - t * d[:, 0:1], fz - t * d[:, 1:2]
        near = gx * gx + gz * gz < (self.reach[js] - TOLERANCE_M) ** 2
        si, sj = np.nonzero(near)
        if si.size == 0:
            return out
        jj = js[sj]
        au, aw = self.local(a[si, 0], a[si, 1], jj)
        bu, bw = self.local(b[si, 0], b[si, 1], jj)
        dist = _segment_box_distance(au, aw, bu, bw, self.h[jj, 0], self.h[jj, 1])
        hit = dist < self.r[jj] - TOLERANCE_M
        np.logical_or.at(out, si[hit], True)
        return out

    def blockers(self, a, b) -> list[int]:
        """The obstacles that the single segment a-b enters."""
        a2, b2 = np.asarray([a], float), np.asarray([b], float)
        return [j for j in range(self.n) if self.blocked(a2, b2, [j])[0]]


def _segment_box_distance(au, aw, bu, bw, hx, hz):
    """Distance from the segments a-b to the solid boxes |u| <= hx, |w| <= hz (arrays of one
    shape, in each box's frame): 0 where they meet, else the least of the endpoints' distances
    to the box and the box corners' distances to the segment."""
    du, dw = bu - au, bw - aw
    with np.errstate(divide="ignore", invalid="ignore"):
        lo, hi = np.zeros_like(au), np.ones_like(au)
        for p, dp, h in ((au, du, hx), (aw, dw, hz)):
            par = np.abs(dp) < 1e-300
            t1, t2 = (-h - p) / dp, (h - p) / dp
            tmin = np.where(par, np.where(np.abs(p) <= h, -np.inf, np.inf), np.minimum(t1, t2))
            tmax = np.where(par, np.where(np.abs(p) <= h, np.inf, -np.inf), np.maximum(t1, t2))
            lo, hi = np.maximum(lo, tmin), np.minimum(hi, tmax)
    meet = lo <= hi

    def point_box(pu, pw):
        return np.hypot(np.maximum(np.abs(pu) - hx, 0.0), np.maximum(np.abs(pw) - hz, 0.0))

    best = np.minimum(point_box(au, aw), point_box(bu, bw))
    dd = np.maximum(du * du + dw * dw, 1e-300)
    for su in (1.0, -1.0):
        for sw in (1.0, -1.0):
            cu, cw = su * hx - au, sw * hz - aw
            t = np.clip((cu * du + cw * dw) / dd, 0.0, 1.0)
            best = np.minimum(best, np.hypot(cu - t * du, cw - t * dw))
    return np.where(meet, 0.0, best)


class _Discs:
    """The corner discs of the obstacles: one per circle, four per rectangle, with the
    directions in which each one's rim is on the obstacle's boundary (a rectangle corner's
    quarter)."""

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

    def exposed(self, k: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Whether the rim point of disc k at angle theta (outward normal) is on the boundary
        of its obstacle (inside the corner's quarter, with a little slack)."""
        nx, nz = np.cos(theta), np.sin(theta)
        nu = self.cos[k] * nx - self.sin[k] * nz
        nw = self.sin[k] * nx + self.cos[k] * nz
        return (self.sign[k, 0] * nu >= -1e-9) & (self.sign[k, 1] * nw >= -1e-9)


def _cross(ax, az, bx, bz):
    return ax * bz - az * bx


def _line_cuts(c, r: float, line) -> np.ndarray:
    """(2, ...) angles psi where the circle of centre coordinate c (along an axis) and radius
    r crosses the line at coordinate ``line`` on that axis: c + r cos(psi) = line (NaN where
    it does not)."""
    with np.errstate(invalid="ignore"):
        a = np.arccos((line - c) / r)  # NaN when |line - c| > r
    return np.stack([a, -a])


def _circle_cuts(du, dw, r: float, rho) -> np.ndarray:
    """(2, ...) angles psi where the circle of radius r centred at (du, dw) from the centre of
    a circle of radius rho crosses it: |(du, dw) + r (cos psi, sin psi)| = rho (NaN where the
    circles do not cross)."""
    dist = np.hypot(du, dw)
    with np.errstate(invalid="ignore", divide="ignore"):
        k = (rho * rho - r * r - dist * dist) / (2.0 * r * dist)
        a = np.arccos(k)  # NaN when |k| > 1 (no crossing) or dist = 0
    phi = np.arctan2(dw, du)
    return np.stack([phi + a, phi - a])


class _Room:
    """The static index of one room: the grown obstacles packed, their corner discs, the free
    tangents among the discs as directed graph edges, and each disc's nodes in angle order."""

    def __init__(self, obstacles: tuple, bounds):
        self.obstacles = obstacles
        self.bounds = bounds  # (xmin, zmin, xmax, zmax) or None
        self.shapes = _Shapes(obstacles)
        self.discs = _Discs(self.shapes)
        self._near = self._neighbours()
        self._build_tangents()
        self._build_rims()

    # -- the static part -------------------------------------------------------------------
    def in_bounds(self, p: np.ndarray) -> np.ndarray:
        """(K,) bool for points (K, 2): on the floor (everywhere when there is none)."""
        if self.bounds is None:
            return np.ones(p.shape[0], dtype=bool)
        x0, z0, x1, z1 = self.bounds
        t = 1e-9
        return (p[:, 0] >= x0 - t) & (p[:, 0] <= x1 + t) & (p[:, 1] >= z0 - t) & (p[:, 1] <= z1 + t)

    def _neighbours(self) -> list:
        """For each disc, the other obstacles that its rim may meet, and whether the rim may
        leave the floor: the arcs on it are checked against these only."""
        dc, dr = self.discs.c, self.discs.r
        near = []
        if self.shapes.n:
            sd = self.shapes.sdf(dc)  # (K, N)
        for k in range(self.discs.n):
            js = np.flatnonzero(sd[k] < dr[k]) if self.shapes.n else np.zeros(0, np.intp)
            js = js[js != self.discs.ob[k]]
            edge = False
            if self.bounds is not None:
                x0, z0, x1, z1 = self.bounds
                cx, cz = dc[k]
                edge = cx - dr[k] < x0 or cx + dr[k] > x1 or cz - dr[k] < z0 or cz + dr[k] > z1
            near.append((js, edge))
        return near

    def _build_tangents(self) -> None:
        d = self.discs
        nodes_k, nodes_t, nodes_o, nodes_p = [], [], [], []
        tan_to, tan_len = [], []
        if d.n >= 2:
            i, j = np.triu_indices(d.n, 1)
            # pairs of discs of one obstacle: only its sides (adjacent corners) can be on a path
            same = d.ob[i] == d.ob[j]
            adj = (
                same
                & ((d.sign[i, 0] == d.sign[j, 0]) | (d.sign[i, 1] == d.sign[j, 1]))
                & d.corner[i]
            )
            keep = ~same | adj
            i, j = i[keep], j[keep]
            c1, c2, r1, r2 = d.c[i], d.c[j], d.r[i], d.r[j]
            v = c2 - c1
            dist = np.hypot(v[:, 0], v[:, 1])
            alpha = np.arctan2(v[:, 1], v[:, 0])
            cand = []
            with np.errstate(invalid="ignore", divide="ignore"):
                ext = np.arccos(np.clip((r1 - r2) / dist, -1.0, 1.0))
                ok_e = dist > np.abs(r1 - r2) + 1e-12
                inn = np.arccos(np.clip((r1 + r2) / dist, -1.0, 1.0))
                ok_i = (dist > r1 + r2 + 1e-12) & ~(d.ob[i] == d.ob[j])
            for beta, ok, internal in ((ext, ok_e, False), (inn, ok_i, True)):
                for sgn in (1.0, -1.0):
                    phi = alpha + sgn * beta
                    phi2 = phi + math.pi if internal else phi
                    cand.append((ok, phi, phi2))
            ii = np.concatenate([i[ok] for ok, _, _ in cand])
            jj = np.concatenate([j[ok] for ok, _, _ in cand])
            th1 = np.concatenate([p[ok] for ok, p, _ in cand]) % _TWO_PI
            th2 = np.concatenate([p2[ok] for ok, _, p2 in cand]) % _TWO_PI
            keep = d.exposed(ii, th1) & d.exposed(jj, th2)
            ii, jj, th1, th2 = ii[keep], jj[keep], th1[keep], th2[keep]
            p1 = d.c[ii] + d.r[ii, None] * np.stack([np.cos(th1), np.sin(th1)], 1)
            p2 = d.c[jj] + d.r[jj, None] * np.stack([np.cos(th2), np.sin(th2)], 1)
            keep = self.in_bounds(p1) & self.in_bounds(p2)
            ii, jj, th1, th2, p1, p2 = ii[keep], jj[keep], th1[keep], th2[keep], p1[keep], p2[keep]
            free = ~self.shapes.blocked(p1, p2)
            ii, jj, th1, th2, p1, p2 = ii[free], jj[free], th1[free], th2[free], p1[free], p2[free]
            t = p2 - p1
            length = np.hypot(t[:, 0], t[:, 1])
            o1 = np.where(_cross(np.cos(th1), np.sin(th1), t[:, 0], t[:, 1]) > 0.0, 1, -1)
            o2 = np.where(_cross(np.cos(th2), np.sin(th2), t[:, 0], t[:, 1]) > 0.0, 1, -1)
            e = ii.size
            # four nodes per tangent: A=(i, o1) leaves, B=(j, o2) arrives; B'=(j, -o2) leaves
            # backwards, A'=(i, -o1) arrives
            base = np.arange(e) * 4
            nodes_k = np.stack([ii, jj, jj, ii], 1).ravel()
            nodes_t = np.stack([th1, th2, th2, th1], 1).ravel()
            nodes_o = np.stack([o1, o2, -o2, -o1], 1).ravel()
            nodes_p = np.stack([p1, p2, p2, p1], 1).reshape(-1, 2)
            tan_to = np.stack([base + 1, -np.ones(e, int), base + 3, -np.ones(e, int)], 1).ravel()
            tan_len = np.repeat(length, 4)
        self.node_k = np.asarray(nodes_k, dtype=np.intp).tolist()
        self.node_t = np.asarray(nodes_t, dtype=float).tolist()
        self.node_o = np.asarray(nodes_o, dtype=int).tolist()
        self.node_p = np.asarray(nodes_p, dtype=float).reshape(-1, 2)
        self.node_xy = [tuple(p) for p in self.node_p.tolist()]
        self.tan_to = np.asarray(tan_to, dtype=int).tolist()
        self.tan_len = np.asarray(tan_len, dtype=float).tolist()
        self.n_nodes = len(self.node_k)
        chains: dict = {}
        for n in range(self.n_nodes):
            chains.setdefault((self.node_k[n], self.node_o[n]), []).append((self.node_t[n], n))
        for lst in chains.values():
            lst.sort()
        self.chains = chains
        self._arc_ok: dict = {}

    def touches_edge(self, j: int) -> bool:
        """Whether obstacle j reaches past the floor's edge."""
        return any(e for k, (_, e) in enumerate(self._near) if self.discs.ob[k] == j)

    # -- arcs ------------------------------------------------------------------------------
    def arc_free(self, k: int, theta: float, delta: float, orient: int) -> bool:
        """Whether the arc of disc k from angle theta, delta radians round in the way orient
        (+1 counter-clockwise), stays on its obstacle's boundary, out of every other obstacle
        and on the floor: it meets none of the disc's blocked stretches (:meth:`blocked_rim`,
        open intervals, so an arc that only touches one is free)."""
        if delta <= 1e-12:
            return True
        d = self.discs
        if d.corner[k] and delta > 0.5 * math.pi + 1e-9:
            return False  # it would run through the corner's own obstacle
        lo, hi = self.blocked_rim(k)
        if lo.size == 0:
            return True
        a0 = theta if orient > 0 else theta - delta  # the arc as [a0, a0 + delta] ccw
        # each blocked stretch from its start's offset past a0: it meets the arc when it starts
        # inside it or runs on past 2 pi back into it
        off = (lo - a0) % _TWO_PI
        return not bool(((off < delta - 1e-12) | (off + (hi - lo) > _TWO_PI + 1e-12)).any())

    def blocked_rim(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Disc k's rim stretches that lie inside another obstacle (deeper than
        ``TOLERANCE_M``) or off the floor (by more): open angle intervals ``(lo, hi)``
        (radians, counter-clockwise, lo in [0, 2 pi), hi > lo; touching ones not merged)."""
        a, b = self._rim_ptr[k], self._rim_ptr[k + 1]
        return self._rim_lo[a:b], self._rim_hi[a:b]

    def _build_rims(self) -> None:
        """Every disc's blocked rim stretches (:meth:`blocked_rim`), for all discs at once.

        Exact up to rounding: each rim is cut at every angle where it crosses the boundary of
        a neighbour shrunk by the tolerance (a rounded box is two cross-shaped rectangles and
        four corner discs: the crossings with their lines and circles include those with the
        boundary), or an edge of the floor moved out by it, and each piece between two cuts
        is tested at its middle."""
        d, sh, tol = self.discs, self.shapes, TOLERANCE_M
        nk = d.n
        counts = np.array([js.size for js, _ in self._near], dtype=np.intp)
        pk = np.repeat(np.arange(nk), counts)  # (P,) pairs disc - neighbour
        pj = np.concatenate([js for js, _ in self._near] + [np.zeros(0, np.intp)])
        r = d.r[pk]
        u, w = sh.local(d.c[pk, 0], d.c[pk, 1], pj)
        rot = np.arctan2(-sh.sin[pj], sh.cos[pj])  # world angle of the local +u axis
        hx, hz, rj = sh.h[pj, 0], sh.h[pj, 1], sh.r[pj] - tol
        cuts = []
        for sgn in (1.0, -1.0):  # the cross's lines: u = +-(hx + rj), +-hx; w likewise
            for line in (hx + rj, hx):
                cuts.append(rot + _line_cuts(u, r, sgn * line))
            for line in (hz + rj, hz):
                cuts.append(rot + 0.5 * math.pi + _line_cuts(w, r, sgn * line))
        for su in (1.0, -1.0):  # the corner circles
            for sw in (1.0, -1.0):
                cuts.append(rot + _circle_cuts(u - su * hx, w - sw * hz, r, rj))
        ang = [np.concatenate(cuts, axis=0).ravel(), np.zeros(nk)]
        disc = [np.tile(pk, 2 * len(cuts)), np.arange(nk)]
        edge = np.array([e for _, e in self._near], dtype=bool) & (self.bounds is not None)
        ke = np.flatnonzero(edge)
        if ke.size:
            x0, z0, x1, z1 = self.bounds
            cx, cz, re = d.c[ke, 0], d.c[ke, 1], d.r[ke]
            for line in (x0 - tol, x1 + tol):
                ang.append(_line_cuts(cx, re, line).ravel())
                disc.append(np.tile(ke, 2))
            for line in (z0 - tol, z1 + tol):
                ang.append(0.5 * math.pi + _line_cuts(cz, re, line).ravel())
                disc.append(np.tile(ke, 2))
        ang, disc = np.concatenate(ang), np.concatenate(disc)
        ok = np.isfinite(ang)
        ang, disc = ang[ok] % _TWO_PI, disc[ok]
        order = np.lexsort((ang, disc))
        ang, disc = ang[order], disc[order]
        keep = np.r_[True, (np.diff(ang) > 0.0) | (np.diff(disc) != 0)]
        ang, disc = ang[keep], disc[keep]
        # each piece runs to the next cut of its disc, the last round to the first + 2 pi
        last = np.r_[disc[1:] != disc[:-1], True]
        first_of = np.searchsorted(disc, np.arange(nk))
        nxt = np.where(last, ang[first_of[disc]] + _TWO_PI, np.r_[ang[1:], 0.0])
        mid = 0.5 * (ang + nxt)
        rr = d.r[disc]
        pts = d.c[disc] + rr[:, None] * np.stack([np.cos(mid), np.sin(mid)], 1)
        bad = np.zeros(mid.size, dtype=bool)
        # each middle against its disc's neighbours only
        reps = counts[disc]
        if reps.sum():
            mi = np.repeat(np.arange(mid.size), reps)
            ptr = np.r_[0, np.cumsum(counts)]
            offs = np.arange(mi.size) - np.repeat(np.cumsum(reps) - reps, reps)
            jj = pj[ptr[disc[mi]] + offs]
            inside = sh.sdf_pairs(pts[mi], jj) < -tol
            np.logical_or.at(bad, mi[inside], True)
        if ke.size:
            x0, z0, x1, z1 = self.bounds
            off = (pts[:, 0] < x0 - tol) | (pts[:, 0] > x1 + tol)
            off |= (pts[:, 1] < z0 - tol) | (pts[:, 1] > z1 + tol)
            bad |= off & edge[disc]
        self._rim_lo, self._rim_hi = ang[bad], nxt[bad]
        self._rim_ptr = np.searchsorted(disc[bad], np.arange(nk + 1))

    # -- a query ---------------------------------------------------------------------------
    def plan(self, start, goal):
        """A* from ``start`` to ``goal`` (both outside every obstacle and on the floor).

        Returns ``(pieces, None)`` with the path as pieces (``("pt", (x, z))`` and
        ``("arc", k, theta, delta, orient)``), or ``(None, (from_start, from_goal))``: the
        obstacles that bound the region each end can reach, when there is no path.
        """
        q = _Query(self, start, goal)
        found = q.search()
        if found is not None:
            return found, None
        from_start = q.reached_obstacles()
        back = _Query(self, goal, start)
        back.search()
        return None, (from_start, back.reached_obstacles())


class _Query:
    """One A* run on a room's graph plus the start's and the goal's tangents. Nodes are
    numbered: the room's, then the start S and the goal G, then the tangent points of the
    start's and the goal's tangents."""

    def __init__(self, room: _Room, start, goal):
        self.room = room
        self.s = np.asarray(start, float)
        self.g = np.asarray(goal, float)
        self.base = room.n_nodes
        self.S, self.G = self.base, self.base + 1
        s, g = (float(self.s[0]), float(self.s[1])), (float(self.g[0]), float(self.g[1]))
        self.K = room.node_k + [-1, -1]
        self.T = room.node_t + [0.0, 0.0]
        self.O = room.node_o + [0, 0]
        self.XY = room.node_xy + [s, g]
        self.to_goal: dict = {}  # tangent point -> length of its tangent to the goal
        self.from_start: list = []  # (tangent point, length)
        self.extra: dict = {}  # (disc, way round) -> the query's nodes on it
        self.direct = False
        self.merged: dict = {}
        self.settled: set = set()
        self._tangents()

    def _tangents(self) -> None:
        room, d = self.room, self.room.discs
        s, g = self.s, self.g
        self.direct = not room.shapes.blocked(s[None], g[None])[0]
        if self.direct or d.n == 0:
            return
        for end, is_start in ((s, True), (g, False)):
            v = end - d.c
            dist = np.hypot(v[:, 0], v[:, 1])
            ok = dist > d.r + 1e-12
            with np.errstate(invalid="ignore"):
                beta = np.arccos(np.clip(d.r / dist, -1.0, 1.0))
            base = np.arctan2(v[:, 1], v[:, 0])
            k = np.concatenate([np.flatnonzero(ok)] * 2)
            th = np.concatenate([(base + beta)[ok], (base - beta)[ok]]) % _TWO_PI
            keep = d.exposed(k, th)
            k, th = k[keep], th[keep]
            p = d.c[k] + d.r[k, None] * np.stack([np.cos(th), np.sin(th)], 1)
            keep = room.in_bounds(p)
            k, th, p = k[keep], th[keep], p[keep]
            ends = np.broadcast_to(end, p.shape)
            free = ~room.shapes.blocked(ends, p)
            k, th, p = k[free], th[free], p[free]
            t = (p - end) if is_start else (end - p)  # the way of travel
            o = np.where(_cross(np.cos(th), np.sin(th), t[:, 0], t[:, 1]) > 0.0, 1, -1)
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

    def chain(self, k, o):
        key = (k, o)
        ch = self.merged.get(key)
        if ch is None:
            lst = self.room.chains.get(key, [])
            mine = self.extra.get(key)
            if mine:
                lst = list(lst)
                for n in mine:
                    bisect.insort(lst, (self.T[n], n))
            pos = {n: i for i, (_, n) in enumerate(lst)}
            ch = self.merged[key] = (lst, pos)
        return ch

    def arc_next(self, n):
        """The next node round n's disc the way n goes, and the angle to it (radians)."""
        o = self.O[n]
        lst, pos = self.chain(self.K[n], o)
        if len(lst) < 2:
            return None
        m = lst[(pos[n] + o) % len(lst)][1]
        return m, ((self.T[m] - self.T[n]) * o) % _TWO_PI

    def search(self):
        room = self.room
        gx, gz = self.XY[self.G]
        if self.direct:
            return [("pt", (gx, gz))]
        XY, K, T, O = self.XY, self.K, self.T, self.O
        S, G, base = self.S, self.G, self.base
        tan_to, tan_len, to_goal = room.tan_to, room.tan_len, self.to_goal
        hypot, heappush, heappop = math.hypot, heapq.heappush, heapq.heappop
        best = {S: 0.0}
        parent = {S: None}
        sx, sz = XY[S]
        heap = [(hypot(sx - gx, sz - gz), 0.0, S)]
        settled = self.settled
        arc_cache = room._arc_ok
        radius = room.discs.r.tolist()
        while heap:
            _, gcost, u = heappop(heap)
            if u in settled:
                continue
            settled.add(u)
            if u == G:
                return self._pieces(parent)
            if u == S:
                out = list(self.from_start)
            else:
                out = []
                if u < base:
                    v = tan_to[u]
                    if v >= 0:
                        out.append((v, tan_len[u]))
                tg = to_goal.get(u)
                if tg is not None:
                    out.append((G, tg))
                nxt = self.arc_next(u)
                if nxt is not None:
                    m, delta = nxt
                    k = K[u]
                    static = u < base and m < base
                    ok = arc_cache.get((u, m)) if static else None
                    if ok is None:
                        ok = room.arc_free(k, T[u], delta, O[u])
                        if static:
                            arc_cache[(u, m)] = ok
                    if ok:
                        out.append((m, radius[k] * delta))
            for v, cost in out:
                if v in settled:
                    continue
                ng = gcost + cost
                if ng < best.get(v, math.inf) - 1e-15:
                    best[v] = ng
                    parent[v] = u
                    x, z = XY[v]
                    heappush(heap, (ng + hypot(x - gx, z - gz), ng, v))
        return None

    def _pieces(self, parent):
        seq = []
        n = self.G
        while n is not None:
            seq.append(n)
            n = parent[n]
        seq.reverse()
        pieces = []
        ends = (self.S, self.G)
        for a, b in zip(seq[:-1], seq[1:]):
            if (
                a not in ends
                and b not in ends
                and self.K[a] == self.K[b]
                and self.O[a] == self.O[b]
            ):
                nxt = self.arc_next(a)
                if nxt is not None and nxt[0] == b:
                    pieces.append(("arc", self.K[a], self.T[a], nxt[1], self.O[a]))
                    continue
            pieces.append(("pt", self.XY[b]))
        return pieces

    def reached_obstacles(self) -> set:
        ob = self.room.discs.ob
        return {int(ob[self.K[n]]) for n in self.settled if n not in (self.S, self.G)}


def polyline(room: _Room, pieces, overshoot: float = ARC_OVERSHOOT_M) -> list:
    """The path's pieces as waypoints: arcs replaced by the vertices of circumscribed polygons
    (each side tangent to the arc, so none cuts into its disc), at most ``overshoot`` m out."""
    d = room.discs
    merged = []
    for pc in pieces:  # one arc for the consecutive arcs round one disc
        if (
            pc[0] == "arc"
            and merged
            and merged[-1][0] == "arc"
            and merged[-1][1] == pc[1]
            and merged[-1][4] == pc[4]
        ):
            last = merged[-1]
            merged[-1] = ("arc", last[1], last[2], last[3] + pc[3], last[4])
        else:
            merged.append(pc)
    out = []
    for i, pc in enumerate(merged):
        if pc[0] == "pt":
            # a tangent point followed by its arc lies on the line to the arc's first vertex
            if i + 1 < len(merged) and merged[i + 1][0] == "arc" and merged[i + 1][3] > 1e-12:
                continue
            out.append(pc[1])
            continue
        _, k, theta, delta, orient = pc
        r = float(d.r[k])
        if delta <= 1e-12:
            continue
        step = 2.0 * math.acos(1.0 / (1.0 + overshoot / max(r, 1e-300)))
        m = max(1, int(math.ceil(delta / max(step, 1e-9))))
        half = delta / (2 * m)
        rr = r / math.cos(half)
        cx, cz = float(d.c[k, 0]), float(d.c[k, 1])
        for i in range(m):
            a = theta + orient * (2 * i + 1) * half
            out.append((cx + rr * math.cos(a), cz + rr * math.sin(a)))
    return out


@functools.lru_cache(maxsize=_CACHE_ROOMS)
def room_for(obstacles: tuple, bounds) -> _Room:
    """The index of a room, built on first use and kept (least recently used of
    ``_CACHE_ROOMS``): the key is the grown obstacles (frozen dataclasses) and the floor, so
    the same room always gets the same index (a memo of a pure function, not state)."""
    return _Room(obstacles, bounds)
