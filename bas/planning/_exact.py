"""The exact planner behind :func:`bas.planning.plan_path`: shortest paths among the grown
obstacles on their tangent (visibility) graph, searched with A* (docs/planning.md, "The exact
method").

The geometry (rounded boxes, corner discs, tangents, blocked rim stretches) is in
:mod:`bas.planning._tangents`; what a failed search proves, in words, in
:mod:`bas.planning._proof`. The shortest path from start to goal in the plane minus the grown
obstacles is a chain of straight segments tangent to the corner discs and arcs along them, so
its graph has:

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

from bas.planning import _reuse, _small
from bas.planning._tangents import (
    _Discs,
    _Shapes,
    bitangents,
    cross,
    ends_tangents,
    rim_stretches,
)

#: The polyline that replaces an arc lies at most this far (m) outside the arc (its vertices
#: are those of a circumscribed polygon, so it never cuts into the disc).
ARC_OVERSHOOT_M = 2e-4
#: Rooms kept indexed: a crowd's walker that stands plans the same room again some 130 to 250
#: plans later (lane_25's first 150 frames: 125 of 1,250 rooms again with 256 kept, 28 with 16
#: or 64); the largest rooms of the crowd suite (30 obstacles, ~500 nodes) take ~0.2 MB each
_CACHE_ROOMS = 256
_TWO_PI = 2.0 * math.pi


class _Room:
    """The static index of one room: the grown obstacles packed, their corner discs, the free
    tangents among the discs as directed graph edges, and each disc's nodes in angle order."""

    def __init__(self, obstacles: tuple, bounds):
        self.obstacles = obstacles
        self.bounds = bounds  # (xmin, zmin, xmax, zmax) or None
        self.shapes = _Shapes(obstacles)
        self.discs = _Discs(self.shapes)
        near = self._neighbours()
        if self.discs.n <= _small.PY_BUILD_DISCS and _small.LIBM_AS_NUMPY:
            _reuse.build_tangents(self)  # the same nodes, in plain Python
        else:
            self._build_tangents()
        # each disc's blocked rim stretches: made for a disc when an arc round it is first
        # asked (_small.disc_rim, plain Python), or all at once where math is not numpy's
        self._rims: dict = {}
        if _small.LIBM_AS_NUMPY:
            pk, pj, _, edge = near
            self._near_js = [[] for _ in range(self.discs.n)]
            for k, j in zip(pk.tolist(), pj.tolist()):
                self._near_js[k].append(j)
            self._edge = (edge & (bounds is not None)).tolist()
            self._radius = self.shapes.r.tolist()
        else:
            lo, hi, ptr = rim_stretches(self.discs, self.shapes, near, bounds)
            lo, hi, ptr = lo.tolist(), hi.tolist(), ptr.tolist()
            for k in range(self.discs.n):
                self._rims[k] = lo[ptr[k] : ptr[k + 1]], hi[ptr[k] : ptr[k + 1]]

    # -- the static part -------------------------------------------------------------------
    def in_bounds(self, p: np.ndarray) -> np.ndarray:
        """(K,) bool for points (K, 2): on the floor (everywhere when there is none)."""
        if self.bounds is None:
            return np.ones(p.shape[0], dtype=bool)
        x0, z0, x1, z1 = self.bounds
        t = 1e-9
        return (p[:, 0] >= x0 - t) & (p[:, 0] <= x1 + t) & (p[:, 1] >= z0 - t) & (p[:, 1] <= z1 + t)

    def _neighbours(self) -> tuple:
        """For each disc, the other obstacles that its rim may meet, and whether the rim may
        leave the floor: the arcs on it are checked against these only. Returns ``(pk, pj,
        counts, edge)``: the pairs (disc pk[i], obstacle pj[i]) by disc (then obstacle),
        ``counts`` (K,) the pairs of each disc, ``edge`` (K,) bool."""
        dc, dr, nk = self.discs.c, self.discs.r, self.discs.n
        if self.shapes.n and nk:
            meets = self.shapes.sdf(dc) < dr[:, None]  # (K, N)
            meets[np.arange(nk), self.discs.ob] = False  # not its own obstacle
            pk, pj = np.nonzero(meets)
            counts = np.count_nonzero(meets, axis=1)
        else:
            pk = pj = np.zeros(0, np.intp)
            counts = np.zeros(nk, np.intp)
        edge = np.zeros(nk, dtype=bool)
        if self.bounds is not None and nk:
            x0, z0, x1, z1 = self.bounds
            cx, cz = dc[:, 0], dc[:, 1]
            edge = (cx - dr < x0) | (cx + dr > x1) | (cz - dr < z0) | (cz + dr > z1)
        return pk, pj, counts, edge

    def _build_tangents(self) -> None:
        d = self.discs
        nodes_k, nodes_t, nodes_o, nodes_p = [], [], [], []
        tan_to, tan_len = [], []
        if d.n >= 2:
            # the touching points' normals (numpy's cos and sin of their angles) come along
            ii, jj, th1, th2, c1, s1, c2, s2 = bitangents(d, with_directions=True)
            m = ii.size
            kk = np.concatenate([ii, jj])
            p12 = (
                d.c[kk]
                + d.r[kk, None] * np.array([np.concatenate([c1, c2]), np.concatenate([s1, s2])]).T
            )
            p1, p2 = p12[:m], p12[m:]
            inb = self.in_bounds(p12)
            keep = inb[:m] & inb[m:]
            keep[keep] = ~self.shapes.blocked(p1[keep], p2[keep])  # and free
            ii, jj, th1, th2, p1, p2 = ii[keep], jj[keep], th1[keep], th2[keep], p1[keep], p2[keep]
            t = p2 - p1
            length = np.hypot(t[:, 0], t[:, 1])
            o1 = np.where(cross(c1[keep], s1[keep], t[:, 0], t[:, 1]) > 0.0, 1, -1)
            o2 = np.where(cross(c2[keep], s2[keep], t[:, 0], t[:, 1]) > 0.0, 1, -1)
            e = ii.size
            # four nodes per tangent: A=(i, o1) leaves, B=(j, o2) arrives; B'=(j, -o2) leaves
            # backwards, A'=(i, -o1) arrives
            base = np.arange(e) * 4
            # (4, E) arrays read tangent by tangent (their transposes, copied in order)
            nodes_k = np.array([ii, jj, jj, ii]).T.ravel()
            nodes_t = np.array([th1, th2, th2, th1]).T.ravel()
            nodes_o = np.array([o1, o2, -o2, -o1]).T.ravel()
            nodes_p = np.array([p1, p2, p2, p1]).transpose(1, 0, 2).reshape(-1, 2)
            none = -np.ones(e, int)
            tan_to = np.array([base + 1, none, base + 3, none]).T.ravel()
            tan_len = np.repeat(length, 4)
        self.node_k = np.asarray(nodes_k, dtype=np.intp).tolist()
        self.node_t = np.asarray(nodes_t, dtype=float).tolist()
        self.node_o = np.asarray(nodes_o, dtype=int).tolist()
        self.node_p = np.asarray(nodes_p, dtype=float).reshape(-1, 2)
        self.node_xy = list(map(tuple, self.node_p.tolist()))
        self.tan_to = np.asarray(tan_to, dtype=int).tolist()
        self.tan_len = np.asarray(tan_len, dtype=float).tolist()
        self.n_nodes = len(self.node_k)
        # each disc's nodes one way round, (angle, node) in order: sorted by disc, way, angle
        # and node at once, then cut where the disc or the way changes
        kk = np.asarray(nodes_k, dtype=np.intp)
        oo = np.asarray(nodes_o, dtype=int)
        tt = np.asarray(nodes_t, dtype=float)
        order = np.lexsort((np.arange(self.n_nodes), tt, oo, kk))
        ks, os_ = kk[order], oo[order]
        cut = np.flatnonzero((ks[1:] != ks[:-1]) | (os_[1:] != os_[:-1])) + 1
        pairs = list(zip(tt[order].tolist(), order.tolist()))
        starts = [0, *cut.tolist()]
        ends = [*cut.tolist(), self.n_nodes]
        self.chains = {(int(ks[a]), int(os_[a])): pairs[a:b] for a, b in zip(starts, ends) if b > a}
        self._arc_ok: dict = {}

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
        rim = self._rim(k)
        a0 = theta if orient > 0 else theta - delta  # the arc as [a0, a0 + delta] ccw
        # each blocked stretch from its start's offset past a0: it meets the arc when it starts
        # inside it or runs on past 2 pi back into it (float % is numpy's remainder)
        for lo, hi in zip(*rim):
            off = (lo - a0) % _TWO_PI
            if off < delta - 1e-12 or off + (hi - lo) > _TWO_PI + 1e-12:
                return False
        return True

    def _rim(self, k: int) -> tuple[list, list]:
        """Disc k's blocked rim stretches as lists ``(lo, hi)`` (:meth:`blocked_rim`), made when
        first asked (:func:`bas.planning._small.disc_rim`) unless made with the room."""
        rim = self._rims.get(k)
        if rim is None:
            rim = self._rims[k] = _reuse.disc_rim(self, k)
        return rim

    def blocked_rim(self, k: int) -> tuple[np.ndarray, np.ndarray]:
        """Disc k's rim stretches that lie inside another obstacle (deeper than
        ``TOLERANCE_M``) or off the floor (by more): open angle intervals ``(lo, hi)``
        (radians, counter-clockwise, lo in [0, 2 pi), hi > lo; touching ones not merged)."""
        rim = self._rim(k)
        return np.array(rim[0], dtype=float), np.array(rim[1], dtype=float)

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
        if d.n == 0:
            self.direct = not room.shapes.blocked(s[None], g[None])[0]
            return
        if d.n <= _small.PY_DISCS and _small.LIBM_AS_NUMPY:
            _reuse.end_tangents(self)  # the same nodes, in plain Python
            return
        # the straight way and both ends' tangents in one segment test (row by row the same
        # arithmetic as one test each); both ends' tangents found at once
        ends, parts = [], []
        for end, (k, th, nx, nz) in zip((s, g), ends_tangents(d, np.array([s, g]))):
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
            length = np.hypot(t[:, 0], t[:, 1]).tolist()
            n0 = len(self.K)
            ks, os_ = k.tolist(), o.tolist()
            self.K += ks
            self.T += th.tolist()
            self.O += os_
            self.XY += map(tuple, p.tolist())
            nodes = range(n0, n0 + len(ks))
            extra = self.extra
            for n, kk, oo in zip(nodes, ks, os_):
                extra.setdefault((kk, oo), []).append(n)
            if is_start:
                self.from_start += zip(nodes, length)
            else:
                self.to_goal.update(zip(nodes, length))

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
