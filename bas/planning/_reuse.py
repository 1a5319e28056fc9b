"""What the exact method's rooms share, kept by value (:mod:`bas.planning._exact`): a walker's
plan asks for up to five rooms in a row, each the last one's obstacles plus a few actors, and
every walker of a frame plans round the same grown props, so most of a new room's pieces were
made for an earlier one.

* :func:`disc_rim`: a disc's blocked rim stretches, by the disc and the rows of the obstacles
  its rim may meet (and the floor where it may leave it);
* :func:`pair_tangents`: the candidate common tangents of two discs (before the segment test),
  by the two discs' rows, whether they are of different obstacles, and the floor;
* :func:`segments_blocked`: the segment test of a room's obstacles, by the segment: an
  obstacle's answer depends on that obstacle alone and the test is an OR over them, so a
  segment blocked by an obstacle of the room is blocked, and one that a set of the room's
  obstacles left free needs testing against the others only.

Each memo is of a pure function of values, emptied when full: the same question gets the same
answer as made afresh, to the bit. The keys of the geometry are the floats' bytes (a -0.0 is
not a 0.0: an angle of atan2 may tell them apart); the segments' are the floats themselves,
whose answer, a comparison's, no signed zero changes. numpy and the standard library only.
"""

from __future__ import annotations

import math
import struct

import numpy as np

from bas.planning import _small
from bas.planning._small import _exposed, disc_rows, rows_of, shape_rows

#: entries each memo holds before it is emptied (a crowd of 50 makes some 10,000 a second)
KEPT = 1 << 16
_TWO_PI = 2.0 * math.pi


class _Memo(dict):
    """The answers of a pure function by their question, as ``functools.lru_cache`` keeps
    the planner's other memos (its plans and rooms): what it holds changes no answer, only
    how soon it comes, so the worlds of one process share it as they share those. Emptied
    when it holds ``KEPT``."""

    def keep(self, key, value):
        """Keep ``value`` as the answer to ``key`` and return it."""
        if len(self) >= KEPT:
            self.clear()
        self[key] = value
        return value


_RIMS = _Memo()
_PAIRS = _Memo()
_ENDS = _Memo()
_SEGS = _Memo()


def _bits(values) -> bytes:
    """Floats as their bytes (a key that tells -0.0 from 0.0)."""
    return struct.pack(f"{len(values)}d", *values)


def _row_keys(x, make) -> list[bytes]:
    """The bytes of each of ``x``'s plain rows (``make``: :func:`disc_rows` or
    :func:`shape_rows`; a shape's radius appended), made on first use."""
    got = x.__dict__.get("_row_keys")
    if got is None:
        rows = rows_of(x, make)
        if make is shape_rows:
            rows = [(*row, r) for row, r in zip(rows, x.r.tolist())]
        got = x._row_keys = [_bits(row) for row in rows]
    return got


def _floor_key(room) -> bytes | None:
    """The bytes of the room's floor, or None."""
    return None if room.bounds is None else _bits(room.bounds)


def room_rows(sh) -> tuple[list, frozenset]:
    """The plain rows of the packed shapes ``sh`` (:func:`bas.planning._small.shape_rows`)
    and the same as a frozenset (:func:`segments_blocked`'s arguments), made on first use."""
    rows = rows_of(sh, shape_rows)
    got = sh.__dict__.get("_row_set")
    if got is None:
        got = sh._row_set = frozenset(rows)
    return rows, got


def disc_rim(room, k: int) -> tuple[list, list]:
    """Disc k's blocked rim stretches in ``room`` (an :class:`bas.planning._exact._Room`):
    ``(lo, hi)`` lists, :func:`bas.planning._small.disc_rim`'s answer, kept by value."""
    js, edge = room._near_js[k], room._edge[k]
    if not js and not edge:
        return [], []  # one piece, the whole rim, which meets nothing
    rows = _small.rows_of(room.shapes, _small.shape_rows)
    xk, zk, r = _small.rows_of(room.discs, _small.disc_rows)[k][:3]
    radius = room._radius
    keys = _row_keys(room.shapes, shape_rows)
    key = (_row_keys(room.discs, disc_rows)[k], _floor_key(room) if edge else None)
    key += tuple(keys[j] for j in js)
    got = _RIMS.get(key)
    if got is None:
        got = _RIMS.keep(key, _small.disc_rim(rows, radius, js, edge, room.bounds, xk, zk, r))
    return list(got[0]), list(got[1])


def segments_blocked(rows: list, row_set: frozenset, a: list, b: list) -> list[bool]:
    """Whether each segment a[i]-b[i] ((x, z) pairs) enters one of the obstacles ``rows``
    (:func:`bas.planning._small.shape_rows`; ``row_set`` the same as a frozenset): the
    answers of :func:`bas.planning._small.blocked`, each segment tested only against the
    obstacles not yet tested for it (kept: the first obstacle found to block it, or the set
    of obstacles that left it free)."""
    out = []
    get = _SEGS.get
    left: dict = {}  # a set of obstacles tested -> the rows still to test (None: not a subset)
    for (ax, az), (bx, bz) in zip(a, b):
        key = (ax, az, bx, bz)
        got = get(key)
        if got is not None:
            blocker, tested = got
            if blocker is not None:
                if blocker in row_set:
                    out.append(True)
                    continue
            else:
                todo = left.get(tested, False)
                if todo is False:
                    todo = left[tested] = (
                        [r for r in rows if r not in tested] if tested <= row_set else None
                    )
            if blocker is None and todo is not None:
                i = _small.first_blocker(todo, ax, az, bx, bz) if todo else -1
                _SEGS.keep(key, (todo[i], None) if i >= 0 else (None, row_set))
                out.append(i >= 0)
                continue
        i = _small.first_blocker(rows, ax, az, bx, bz)
        _SEGS.keep(key, (rows[i], None) if i >= 0 else (None, row_set))
        out.append(i >= 0)
    return out


def _floor(bounds):
    """The floor's edges moved out by 1e-9 m (the tangent points' test), or None."""
    if bounds is None:
        return None
    x0, z0, x1, z1 = bounds
    return x0 - 1e-9, z0 - 1e-9, x1 + 1e-9, z1 + 1e-9


def _pair_tangents(rows, pairs, bounds) -> list[tuple]:
    """For each pair ``(i, j, apart)`` of discs (their ``rows``, :func:`disc_rows`), its
    candidate tangents of the four kinds (outer +, outer -, crossing +, crossing -): a tuple
    of four, each ``None`` or ``(th1, th2, p1, p2, o1, o2, length)``: exposed at both ends
    and on the floor ``bounds``, not yet tested against the obstacles. The distances and
    lengths are numpy's ``hypot``, one call each (the arithmetic of
    :meth:`bas.planning._exact._Room._build_tangents`, pair by pair)."""
    vx = [rows[j][0] - rows[i][0] for i, j, _ in pairs]
    vz = [rows[j][1] - rows[i][1] for i, j, _ in pairs]
    dist = np.hypot(np.array(vx), np.array(vz)).tolist()
    floor = _floor(bounds)
    cand = []  # (pair, kind, th1, th2, c1, s1, c2, s2, p1, p2)
    for n, ((i, j, apart), dd) in enumerate(zip(pairs, dist)):
        r1, r2 = rows[i][2], rows[j][2]
        if not (dd > abs(r1 - r2) + 1e-12):
            continue  # (a crossing one needs more still)
        alpha = math.atan2(rows[j][1] - rows[i][1], rows[j][0] - rows[i][0])
        ext = math.acos(min(max((r1 - r2) / dd, -1.0), 1.0))
        phis = [(0, alpha + ext), (1, alpha + -ext)]
        if dd > r1 + r2 + 1e-12 and apart:
            inn = math.acos(min(max((r1 + r2) / dd, -1.0), 1.0))
            phis += [(2, alpha + inn), (3, alpha + -inn)]
        xi, zi, ri = rows[i][:3]
        xj, zj, rj = rows[j][:3]
        for kind, phi in phis:
            th1 = phi % _TWO_PI
            th2 = (phi + math.pi if kind >= 2 else phi) % _TWO_PI
            c1, s1, c2, s2 = math.cos(th1), math.sin(th1), math.cos(th2), math.sin(th2)
            if not (_exposed(rows[i], c1, s1) and _exposed(rows[j], c2, s2)):
                continue
            p1 = (xi + ri * c1, zi + ri * s1)
            p2 = (xj + rj * c2, zj + rj * s2)
            if floor is not None:
                x0, z0, x1, z1 = floor
                if not (
                    x0 <= p1[0] <= x1
                    and z0 <= p1[1] <= z1
                    and x0 <= p2[0] <= x1
                    and z0 <= p2[1] <= z1
                ):
                    continue
            cand.append((n, kind, th1, th2, c1, s1, c2, s2, p1, p2))
    tx = [t[9][0] - t[8][0] for t in cand]
    tz = [t[9][1] - t[8][1] for t in cand]
    length = np.hypot(np.array(tx), np.array(tz)).tolist() if cand else []
    out = [[None] * 4 for _ in pairs]
    for e, (n, kind, th1, th2, c1, s1, c2, s2, p1, p2) in enumerate(cand):
        o1 = 1 if c1 * tz[e] - s1 * tx[e] > 0.0 else -1
        o2 = 1 if c2 * tz[e] - s2 * tx[e] > 0.0 else -1
        out[n][kind] = (th1, th2, p1, p2, o1, o2, length[e])
    return [tuple(v) for v in out]


def build_tangents(room) -> None:
    """:meth:`bas.planning._exact._Room._build_tangents` in plain Python: the same nodes in
    the same order with the same values (node_k, node_t, node_o, node_p, node_xy, tan_to,
    tan_len, chains). The tangents of each kind (outer +, outer -, crossing +, crossing -)
    over the pairs of :func:`bas.planning._tangents._disc_pairs` in order, as
    :func:`bas.planning._tangents.bitangents` has them; each pair's candidates kept by value
    (:func:`_pair_tangents`), their segment test by segment (:func:`segments_blocked`)."""
    d = room.discs
    rows = rows_of(d, disc_rows)
    n = d.n
    ob = d.ob.tolist()
    bounds = room.bounds
    pairs = []  # (i, j, apart): every pair of two obstacles' discs, of one rectangle its sides
    for i in range(n):
        si0, si1 = rows[i][5], rows[i][6]
        corner = si0 != 0.0 or si1 != 0.0
        for j in range(i + 1, n):
            if ob[i] != ob[j]:
                pairs.append((i, j, True))
            elif corner and (si0 == rows[j][5] or si1 == rows[j][6]):
                pairs.append((i, j, False))
    rk, fk = _row_keys(d, disc_rows), _floor_key(room)
    keys = [(rk[i], rk[j], apart, fk) for i, j, apart in pairs]
    got = [_PAIRS.get(key) for key in keys]
    missing = [m for m, v in enumerate(got) if v is None]
    if missing:
        made = _pair_tangents(rows, [pairs[m] for m in missing], bounds)
        for m, v in zip(missing, made):
            got[m] = _PAIRS.keep(keys[m], v)
    tans = [  # (i, j, th1, th2, p1, p2, o1, o2, length), kind by kind, pair by pair
        (i, j, *v[kind])
        for kind in range(4)
        for (i, j, _), v in zip(pairs, got)
        if v[kind] is not None
    ]
    if tans:
        srows, row_set = room_rows(room.shapes)
        hit = segments_blocked(srows, row_set, [t[4] for t in tans], [t[5] for t in tans])
        tans = [t for t, h in zip(tans, hit) if not h]
    node_k, node_t, node_o, node_xy, tan_to, tan_len = [], [], [], [], [], []
    for e, (i, j, th1, th2, p1, p2, o1, o2, ln) in enumerate(tans):
        # four nodes: A=(i, o1) leaves, B=(j, o2) arrives; B'=(j, -o2) leaves backwards,
        # A'=(i, -o1) arrives
        node_k += (i, j, j, i)
        node_t += (th1, th2, th2, th1)
        node_o += (o1, o2, -o2, -o1)
        node_xy += (p1, p2, p2, p1)
        tan_to += (4 * e + 1, -1, 4 * e + 3, -1)
        tan_len += (ln, ln, ln, ln)
    room.node_k, room.node_t, room.node_o = node_k, node_t, node_o
    room.node_p = np.array(node_xy, dtype=float).reshape(-1, 2)
    room.node_xy = node_xy
    room.tan_to, room.tan_len = tan_to, tan_len
    room.n_nodes = len(node_k)
    order = sorted(range(room.n_nodes), key=lambda m: (node_k[m], node_o[m], node_t[m], m))
    chains: dict = {}
    for m in order:
        chains.setdefault((node_k[m], node_o[m]), []).append((node_t[m], m))
    room.chains = chains
    room._arc_ok = {}


def _end_tangents(rows, ks, end, is_start, bounds) -> list[tuple]:
    """For each disc k of ``ks`` (its row of ``rows``, :func:`disc_rows`), the tangents from
    ``end`` (the start, ``is_start``) or to it (the goal): ``(plus, minus)``, each ``None`` or
    ``(th, px, pz, o, length)``, kept where they touch the rim on its obstacle's boundary and
    the floor (the arithmetic of :meth:`bas.planning._exact._Query._tangents`)."""
    ex, ez = end
    vx = [ex - rows[k][0] for k in ks]
    vz = [ez - rows[k][1] for k in ks]
    dist = np.hypot(np.array(vx), np.array(vz)).tolist()
    floor = _floor(bounds)
    cand = []  # (disc's place, way, th, nx, nz, px, pz)
    for n, k in enumerate(ks):
        cx, cz, r = rows[k][:3]
        if not (dist[n] > r + 1e-12):
            continue
        beta = math.acos(min(max(r / dist[n], -1.0), 1.0))
        base = math.atan2(vz[n], vx[n])
        for way, phi in ((0, base + beta), (1, base - beta)):
            th = phi % _TWO_PI
            nx, nz = math.cos(th), math.sin(th)
            if not _exposed(rows[k], nx, nz):
                continue  # not on its obstacle's boundary
            px, pz = cx + r * nx, cz + r * nz
            if floor is not None:
                x0, z0, x1, z1 = floor
                if not (x0 <= px <= x1 and z0 <= pz <= z1):
                    continue
            cand.append((n, way, th, nx, nz, px, pz))
    if is_start:  # the way of travel: from the start, to the goal
        tx, tz = [t[5] - ex for t in cand], [t[6] - ez for t in cand]
    else:
        tx, tz = [ex - t[5] for t in cand], [ez - t[6] for t in cand]
    length = np.hypot(np.array(tx), np.array(tz)).tolist() if cand else []
    out = [[None, None] for _ in ks]
    for e, (n, way, th, nx, nz, px, pz) in enumerate(cand):
        o = 1 if nx * tz[e] - nz * tx[e] > 0.0 else -1
        out[n][way] = (th, px, pz, o, length[e])
    return [tuple(v) for v in out]


def end_tangents(q) -> None:
    """:meth:`bas.planning._exact._Query._tangents` in plain Python (the same nodes, in the
    same order, with the same values): the straight way and the tangents from the start and
    to the goal. ``math``'s acos, atan2, cos and sin are libm's, as numpy's are here
    (:data:`bas.planning._small.LIBM_AS_NUMPY` checks it); the distances are numpy's
    ``hypot``. Each end's tangents to a disc are kept by value (the rounds of one plan ask
    for the same start, goal and props), their segment test by segment."""
    room = q.room
    rows = rows_of(room.discs, disc_rows)
    bounds = room.bounds
    s = (float(q.s[0]), float(q.s[1]))
    g = (float(q.g[0]), float(q.g[1]))
    rk, fk = _row_keys(room.discs, disc_rows), _floor_key(room)
    parts = []
    for end, is_start in ((s, True), (g, False)):
        ek = (is_start, _bits(end), fk)
        keys = [(ek, row) for row in rk]
        got = [_ENDS.get(key) for key in keys]
        missing = [k for k, v in enumerate(got) if v is None]
        if missing:
            for k, v in zip(missing, _end_tangents(rows, missing, end, is_start, bounds)):
                got[k] = _ENDS.keep(keys[k], v)
        # every disc's + tangent, then every disc's - one
        parts.append([(k, *v[way]) for way in (0, 1) for k, v in enumerate(got) if v[way]])
    end_s, end_g = parts
    srows, row_set = room_rows(room.shapes)
    a = [s] + [s] * len(end_s) + [g] * len(end_g)
    b = [g] + [(p[2], p[3]) for p in end_s] + [(p[2], p[3]) for p in end_g]
    hit = segments_blocked(srows, row_set, a, b)
    q.direct = not hit[0]
    if q.direct:
        return
    extra = q.extra
    n_s = len(end_s)
    for i, (p, h) in enumerate(zip(end_s + end_g, hit[1:])):
        if h:
            continue
        k, th, px, pz, o, length = p
        node = len(q.K)
        q.K.append(k)
        q.T.append(th)
        q.O.append(o)
        q.XY.append((px, pz))
        extra.setdefault((k, o), []).append(node)
        if i < n_s:
            q.from_start.append((node, length))
        else:
            q.to_goal[node] = length


def clear() -> None:
    """Empty every memo of this module (a bench's cold start; the answers do not change)."""
    for memo in (_RIMS, _PAIRS, _ENDS, _SEGS):
        memo.clear()
