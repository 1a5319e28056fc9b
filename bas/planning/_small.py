"""Plain-Python forms of the planner's kernels for small rooms and batches, where numpy's
per-call overhead costs more than the arithmetic (a crowd's rooms are small: median 4
obstacles, 8 corner discs): the exact method's segment test (:func:`blocked`, of
:meth:`bas.planning._tangents._Shapes.blocked`, one segment at a time :func:`first_blocker`),
each disc's blocked rim stretches (:func:`disc_rim`, one disc when asked, of
:func:`bas.planning._tangents.rim_stretches`) and the subdivision's batched segment test
(:func:`free_many`, of :meth:`bas.planning._scene._Scene.free_many`). Their callers choose
them by size. The query's end tangents and a room's tangents, in plain Python from the
pieces that earlier rooms made, are :mod:`bas.planning._reuse`'s.

Each value is the numpy form's, to the bit: the same IEEE operations (+, -, *, /, sqrt, min,
max, abs, float ``%``) in the same order on the same float64 values, so the same roundings.
``np.hypot`` (libm's ``hypot``, which ``math.hypot`` is not: they differ in the last bit now
and then) is numpy's, in one call for all the values a kernel needs, or, in :func:`blocked`,
not evaluated where the answer does not depend on it: a distance is compared with a threshold
through its square, and only a square within a relative 1e-11 of the threshold's (far beyond
the few ulps both can be off) asks ``np.hypot`` itself. ``math``'s acos, atan2, cos and sin
are libm's, as numpy's are on this build; :data:`LIBM_AS_NUMPY` checks that at import, and
the kernels that use them are not used where it fails.

numpy and the standard library only.
"""

from __future__ import annotations

import math

import numpy as np

from bas.planning._obstacles import TOLERANCE_M

#: blocked() tests batches of at most this many (segment, obstacle) pairs in plain Python
PY_PAIRS = 128
_LO = (1.0 - 1e-11) ** 2  # a square below thr^2 * _LO is surely a distance below thr ...
_HI = (1.0 + 1e-11) ** 2  # ... and one above thr^2 * _HI surely one that is not
#: _Query's end tangents in plain Python for rooms of at most this many corner discs
PY_DISCS = 40
#: a room of at most this many corner discs builds its tangents in plain Python
PY_BUILD_DISCS = 9
#: the subdivision's batched segment tests (_Scene.free_many) of at most this many
#: (segment, obstacle) pairs run in plain Python
PY_FREE_PAIRS = 160
_TWO_PI = 2.0 * math.pi


def _libm_as_numpy() -> bool:
    """Whether ``math``'s acos, atan2, cos, sin and float ``%`` give numpy's values to the bit
    (both call libm here; a numpy built with its own SIMD forms of them would not): checked
    once, on seeded values, and the plain-Python end tangents are used only when they do."""
    rng = np.random.default_rng(20261218)
    u = rng.uniform(-1.0, 1.0, 512)
    x, z = rng.uniform(-20.0, 20.0, (2, 512))
    th = np.concatenate([rng.uniform(-20.0, 20.0, 512), [-0.0, 0.0, -1e-300, _TWO_PI]])
    pairs = [
        (np.arccos(u), [math.acos(v) for v in u.tolist()]),
        (np.arctan2(z, x), [math.atan2(b, a) for a, b in zip(x.tolist(), z.tolist())]),
        (np.cos(th), [math.cos(v) for v in th.tolist()]),
        (np.sin(th), [math.sin(v) for v in th.tolist()]),
        (th % _TWO_PI, [v % _TWO_PI for v in th.tolist()]),
    ]
    return all(np.array_equal(a.view(np.uint64), np.array(b).view(np.uint64)) for a, b in pairs)


#: whether math's libm functions are numpy's here (end_tangents' condition)
LIBM_AS_NUMPY = _libm_as_numpy()


def shape_rows(sh) -> list[tuple]:
    """Each obstacle of the packed shapes ``sh`` (:class:`bas.planning._tangents._Shapes`) as
    one tuple of plain floats: centre x, z, the broad phase's squared reach and box pad, the
    cos and sin of its angle, the core's half sizes, and the narrow phase's threshold
    ``r - TOLERANCE_M`` with its squared bounds (see the module's note)."""
    thr = (sh.r - TOLERANCE_M).tolist()
    return [
        (cx, cz, r2, pad, c, s, hx, hz, t, t * t * _LO, t * t * _HI)
        for cx, cz, r2, pad, c, s, (hx, hz), t in zip(
            sh._cx.tolist(),
            sh._cz.tolist(),
            sh._reach2.tolist(),
            sh._pad.tolist(),
            sh.cos.tolist(),
            sh.sin.tolist(),
            sh.h.tolist(),
            thr,
        )
    ]


def rows_of(x, make):
    """``x``'s plain rows (``x._rows``, a _Shapes, _Discs or _Scene), made by ``make(x)`` on
    first use."""
    if x._rows is None:
        x._rows = make(x)
    return x._rows


def _segments_blocked(sh, a: list, b: list) -> list:
    """:meth:`bas.planning._tangents._Shapes.blocked` (all obstacles) of the segments
    a[i]-b[i] given as (x, z) pairs: (M,) bools, in plain Python for a small batch."""
    if 0 < len(a) * sh.n <= PY_PAIRS:
        return blocked(rows_of(sh, shape_rows), a, b).tolist()
    a, b = (np.array(e, dtype=float).reshape(-1, 2) for e in (a, b))
    return sh.blocked(a, b).tolist()


def _near(x: float, y: float, thr: float) -> bool:
    """Whether ``np.hypot(x, y) < thr``: the exact test, for a square too near thr's."""
    return bool(np.hypot(x, y) < thr)


def _apart(ua, wa, ub, wb, du, dw, hx, hz, thr, lo2, hi2) -> bool:
    """Whether the segment (ua, wa)-(ub, wb) (d = (du, dw)), which misses the box of half
    sizes hx, hz, keeps ``thr`` or more from it: the ends' distances to the box and the box
    corners' to the segment, each tested through its square."""
    x, y = max(abs(ua) - hx, 0.0), max(abs(wa) - hz, 0.0)
    sq = x * x + y * y
    if sq < lo2 or (sq <= hi2 and _near(x, y, thr)):
        return False
    x, y = max(abs(ub) - hx, 0.0), max(abs(wb) - hz, 0.0)
    sq = x * x + y * y
    if sq < lo2 or (sq <= hi2 and _near(x, y, thr)):
        return False
    dd = max(du * du + dw * dw, 1e-300)
    for cu, cw in (
        (hx - ua, hz - wa),
        (hx - ua, -hz - wa),
        (-hx - ua, hz - wa),
        (-hx - ua, -hz - wa),
    ):
        t = min(max((cu * du + cw * dw) / dd, 0.0), 1.0)
        x, y = cu - t * du, cw - t * dw
        sq = x * x + y * y
        if sq < lo2 or (sq <= hi2 and _near(x, y, thr)):
            return False
    return True


def blocked(rows: list[tuple], a, b) -> np.ndarray:
    """:meth:`bas.planning._tangents._Shapes.blocked` of every obstacle (``js=None``) in
    plain Python: (M,) bool, whether segment a[i]-b[i] ((M, 2) arrays, or lists of (x, z)
    pairs) enters an obstacle's interior. The broad phase (the distance from each centre to
    the segment against the reach, the bounding boxes first), then the distance to the core
    box against the radius (:func:`bas.planning._tangents._segment_box_distance`: 0 where
    they meet, else the least of the ends' distances to the box and the box corners' to the
    segment, each through its square); a segment is left at the first obstacle it enters
    (the answer is an OR)."""
    return np.array(
        [
            first_blocker(rows, ax, az, bx, bz) >= 0
            for (ax, az), (bx, bz) in zip(_pairs(a), _pairs(b))
        ],
        dtype=bool,
    )


def first_blocker(rows: list[tuple], ax: float, az: float, bx: float, bz: float) -> int:
    """The first of the obstacles ``rows`` (:func:`shape_rows`) whose interior the segment
    (ax, az)-(bx, bz) enters (its index in ``rows``), or -1: :func:`blocked`'s test of one
    segment, obstacle by obstacle (each obstacle's answer depends on it alone)."""
    inf = np.inf
    dx, dz = bx - ax, bz - az
    dd = max(dx * dx + dz * dz, 1e-300)
    # the segment's bounding box (a -0.0 for a 0.0 changes no comparison)
    lox, hix = (ax, bx) if ax <= bx else (bx, ax)
    loz, hiz = (az, bz) if az <= bz else (bz, az)
    for i, (cx, cz, reach2, pad, c, s, hx, hz, thr, lo2, hi2) in enumerate(rows):
        if thr <= 0.0:  # a circle under a nanometre: numpy's distance < thr never holds
            continue
        if lox > cx + pad or hix < cx - pad or loz > cz + pad or hiz < cz - pad:
            continue
        fx, fz = cx - ax, cz - az
        t = min(max((fx * dx + fz * dz) / dd, 0.0), 1.0)
        gx, gz = fx - t * dx, fz - t * dz
        if not (gx * gx + gz * gz < reach2):
            continue
        # both ends in the obstacle's frame
        fx, fz = ax - cx, az - cz
        ua, wa = c * fx - s * fz, s * fx + c * fz
        fx, fz = bx - cx, bz - cz
        ub, wb = c * fx - s * fz, s * fx + c * fz
        du, dw = ub - ua, wb - wa
        # the slab test on both axes (a parallel axis: all or nothing)
        if abs(du) < 1e-300:
            umin, umax = (-inf, inf) if abs(ua) <= hx else (inf, -inf)
        else:
            t1, t2 = (-hx - ua) / du, (hx - ua) / du
            umin, umax = (t1, t2) if t1 <= t2 else (t2, t1)
        if abs(dw) < 1e-300:
            wmin, wmax = (-inf, inf) if abs(wa) <= hz else (inf, -inf)
        else:
            t1, t2 = (-hz - wa) / dw, (hz - wa) / dw
            wmin, wmax = (t1, t2) if t1 <= t2 else (t2, t1)
        if max(max(umin, wmin), 0.0) <= min(min(umax, wmax), 1.0):
            return i  # they meet: distance 0 < thr (thr > 0 here)
        # the ends' distances to the box, then the box corners' to the segment
        if not _apart(ua, wa, ub, wb, du, dw, hx, hz, thr, lo2, hi2):
            return i
    return -1


def _pairs(a) -> list:
    """Segment ends as a list of (x, z) float pairs (an (M, 2) array or such a list)."""
    return a.tolist() if isinstance(a, np.ndarray) else a


def _exposed(row: tuple, nx: float, nz: float) -> bool:
    """:meth:`bas.planning._tangents._Discs.exposed` of one disc row (:func:`disc_rows`) at the
    rim normal (nx, nz): inside its corner's quarter, with the same slack."""
    _, _, _, c, sn, su, sw = row
    return su * (c * nx - sn * nz) >= -1e-9 and sw * (sn * nx + c * nz) >= -1e-9


def disc_rows(d) -> list[tuple]:
    """Each corner disc of ``d`` (:class:`bas.planning._tangents._Discs`) as plain floats:
    centre x, z, radius, the cos and sin of its obstacle's angle and the signs of its quarter."""
    return list(
        zip(
            d.c[:, 0].tolist(),
            d.c[:, 1].tolist(),
            d.r.tolist(),
            d.cos.tolist(),
            d.sin.tolist(),
            d.sign[:, 0].tolist(),
            d.sign[:, 1].tolist(),
        )
    )


def disc_rim(rows, radius, js, edge, bounds, xk, zk, r) -> tuple[list, list]:
    """The blocked rim stretches of the disc at (xk, zk) of radius r (m), ``(lo, hi)`` lists of
    floats: the stretches that :func:`bas.planning._tangents.rim_stretches` finds for that
    disc among all the room's discs, for this one disc alone, in plain Python (the same cuts,
    sorted, the same middles and the same tests of them; the distances, numpy's ``hypot``, in
    one call for the disc). ``js``: the obstacles its rim may meet (their plain ``rows``,
    :func:`shape_rows`, and ``radius``), ``edge``: whether it may leave the floor ``bounds``.
    A disc is asked only when the search runs an arc round it: about a third of a crowd's
    discs (:func:`bas.planning._reuse.disc_rim` keeps the answers)."""
    tol = TOLERANCE_M
    cuts = [0.0]
    circ = []  # the corner circles: (du, dw, rot, rj), their distances asked at once
    quarter = 0.5 * math.pi
    for j in js:
        cx, cz, _, _, c, s, hx, hz, rj = rows[j][:9]
        fx, fz = xk - cx, zk - cz
        u, w = c * fx - s * fz, s * fx + c * fz
        rot = math.atan2(-s, c)
        ext_u, ext_w = hx + rj, hz + rj
        for turn, p, lines in (
            (rot, u, (ext_u, hx, -ext_u, -hx)),
            (rot + quarter, w, (ext_w, hz, -ext_w, -hz)),
        ):
            for line in lines:
                x = (line - p) / r
                if -1.0 <= x <= 1.0:
                    a = math.acos(x)
                    cuts += (turn + a, turn + -a)
        for su, sw in ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)):
            circ.append((u - su * hx, w - sw * hz, rot, rj))
    if circ:
        dist = np.hypot(np.array([c[0] for c in circ]), np.array([c[1] for c in circ])).tolist()
        for (du, dw, rot, rj), dd in zip(circ, dist):
            den = 2.0 * r * dd
            if den == 0.0:
                continue  # numpy's quotient is inf or NaN there: its arccos NaN, no cut
            x = (rj * rj - r * r - dd * dd) / den
            if -1.0 <= x <= 1.0:
                a = math.acos(x)
                phi = math.atan2(dw, du)
                cuts += (rot + (phi + a), rot + (phi - a))
    if edge:
        x0, z0, x1, z1 = bounds
        for line, p, turn in (
            (x0 - tol, xk, None),
            (x1 + tol, xk, None),
            (z0 - tol, zk, quarter),
            (z1 + tol, zk, quarter),
        ):
            x = (line - p) / r
            if -1.0 <= x <= 1.0:
                a = math.acos(x)
                cuts += (a, -a) if turn is None else (turn + a, turn + -a)
    ang = sorted({c % _TWO_PI for c in cuts})
    nxt = ang[1:] + [ang[0] + _TWO_PI]
    pts = []
    for a, b in zip(ang, nxt):
        mid = 0.5 * (a + b)
        pts.append((xk + r * math.cos(mid), zk + r * math.sin(mid)))
    bad = [False] * len(ang)
    if js:
        qx, qy, qm, owner = [], [], [], []
        for i, (px, pz) in enumerate(pts):
            for j in js:
                cx, cz, _, _, c, s, hx, hz = rows[j][:8]
                fx, fz = px - cx, pz - cz
                qu = abs(c * fx - s * fz) - hx
                qw = abs(s * fx + c * fz) - hz
                qx.append(max(qu, 0.0))
                qy.append(max(qw, 0.0))
                qm.append((min(max(qu, qw), 0.0), radius[j]))
                owner.append(i)
        hyp = np.hypot(np.array(qx), np.array(qy)).tolist()
        for i, h, (m, rj) in zip(owner, hyp, qm):
            if h + m - rj < -tol:
                bad[i] = True
    if edge:
        x0, z0, x1, z1 = bounds
        for i, (px, pz) in enumerate(pts):
            if px < x0 - tol or px > x1 + tol or pz < z0 - tol or pz > z1 + tol:
                bad[i] = True
    lo = [a for a, bd in zip(ang, bad) if bd]
    hi = [b for b, bd in zip(nxt, bad) if bd]
    return lo, hi


def scene_rows(sc) -> list[tuple]:
    """Each obstacle of the subdivision's packed scene ``sc``
    (:class:`bas.planning._scene._Scene`) as plain floats, from its packed arrays: a circle
    ``(False, cx, cz, box, r_in^2)``, a rectangle ``(True, cx, cz, box, cos, sin, hu_in,
    hw_in, hx, hz, corner radius)``, in obstacle order; ``box`` ``(x0, x1, z0, z1)`` is a
    square round the centre that holds the obstacle with room to spare (its reach, and 1 um
    and 1e-9 of the coordinates' size: far beyond the rounding of any test of it)."""
    rows: list = [None] * sc.n
    for j, (cx, cz), r, r2 in zip(
        sc.circ_idx.tolist(), sc.cc.tolist(), sc.cr.tolist(), sc.cr_in2.tolist()
    ):
        rows[j] = (False, cx, cz, _pad(cx, cz, r), r2)
    for j, (cx, cz), c, s, (hu, hw), (hx, hz), rr in zip(
        sc.rect_idx.tolist(),
        sc.rc.tolist(),
        sc.rcos.tolist(),
        sc.rsin.tolist(),
        sc.rh_in.tolist(),
        sc.rh.tolist(),
        sc.rround.tolist(),
    ):
        rows[j] = (True, cx, cz, _pad(cx, cz, math.hypot(hx, hz)), c, s, hu, hw, hx, hz, rr)
    return rows


#: free_many tests the obstacles' squares for segments within this many metres of the origin
#: (where a quadratic's rounding, some 1e-16 of the squared coordinates, stays far below the
#: squares' margin of 1 um)
_BOX_WITHIN_M = 1e3


def _pad(cx: float, cz: float, reach: float) -> tuple:
    pad = reach + 1e-6 + 1e-9 * (abs(cx) + abs(cz) + reach)
    return cx - pad, cx + pad, cz - pad, cz + pad


def _slab1(p: float, dp: float, h: float):
    """:func:`bas.planning._scene._slab` of one element: (t_min, t_max) of p + t dp in |.| < h
    (IEEE's quotient, which overflows to the infinity of its sign: it is compared with 0 and
    1 only, where that and ``_quotient``'s agree)."""
    if dp == 0.0:
        return (-math.inf, math.inf) if abs(p) < h else (math.inf, -math.inf)
    lo, hi = (-h - p) / dp, (h - p) / dp
    return (lo, hi) if lo <= hi else (hi, lo)


def _rect_enters(lu, lw, du, dw, hu, hw, hx, hz, rr, exempt_from, dlen) -> bool:
    """Whether :meth:`bas.planning._scene._Scene.entries` finds a finite entry of the local
    segment l + t d into the rectangle (inner half sizes hu, hw; half sizes hx, hz; corner
    radius rr), ``exempt_from``: it contains the start and the segment leaves from it."""
    umin, umax = _slab1(lu, du, hu)
    wmin, wmax = _slab1(lw, dw, hw)
    enters = max(max(umin, wmin), 0.0) < min(min(umax, wmax), 1.0)
    inside = abs(lu) < hu and abs(lw) < hw
    if rr > 0.0:
        enters = False
        for bu, bw in ((hx - TOLERANCE_M, hz - rr), (hx - rr, hz - TOLERANCE_M)):
            if bu > 0.0 and bw > 0.0:
                umin, umax = _slab1(lu, du, bu)
                wmin, wmax = _slab1(lw, dw, bw)
                if max(max(umin, wmin), 0.0) < min(min(umax, wmax), 1.0):
                    enters = True
        t = max(rr - TOLERANCE_M, 0.0)
        r2 = t * t
        dd = du * du + dw * dw
        for su, sw in ((1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)):
            px, pz = lu - su * (hx - rr), lw - sw * (hz - rr)
            bq = px * du + pz * dw
            cq = px * px + pz * pz - r2
            if dd > 0.0:
                disc = bq * bq - dd * cq
                sq = math.sqrt(max(disc, 0.0))
                if disc > 0.0 and (-bq - sq) / dd < 1.0 and (-bq + sq) / dd > 0.0:
                    enters = True
            elif cq < 0.0:
                enters = True
        if inside and exempt_from:
            qu, qw = abs(lu) - (hx - rr), abs(lw) - (hz - rr)
            sd = np.hypot(max(qu, 0.0), max(qw, 0.0)) + min(max(qu, qw), 0.0) - rr
            inside = bool(sd < -TOLERANCE_M)
    if not (inside and exempt_from):
        return enters
    # leaving it: blocked where the signed distance decreases at a
    qu, qw = abs(lu) - hu, abs(lw) - hw
    qmax = max(qu, qw)
    gu = (du if lu > 0.0 else -du) if abs(lu) > TOLERANCE_M else abs(du)
    gw = (dw if lw > 0.0 else -dw) if abs(lw) > TOLERANCE_M else abs(dw)
    act = 1e-12 * (1.0 + abs(qmax))
    g = max(gu if qu >= qmax - act else -math.inf, gw if qw >= qmax - act else -math.inf)
    return g < -TOLERANCE_M * dlen


def free_many(sc, a, b, from_start) -> np.ndarray:
    """:meth:`bas.planning._scene._Scene.free_many` in plain Python: (M,) bool, which of the
    segments a[i]-b[i] ((M, 2) each) :meth:`~bas.planning._scene._Scene.entries` finds no
    finite entry for, obstacle by obstacle with the same arithmetic (``from_start``: (M,)
    bool or one bool, the segments leaving from the start)."""
    rows, exempt = rows_of(sc, scene_rows), sc.exempt.tolist()
    m = len(a)
    fs = np.broadcast_to(np.asarray(from_start, dtype=bool), (m,)).tolist()
    out = []
    for (ax, az), (bx, bz), from_a in zip(_pairs(a), _pairs(b), fs):
        dx, dz = bx - ax, bz - az
        dd = dx * dx + dz * dz
        dlen = math.sqrt(dd)
        lox, hix = (ax, bx) if ax <= bx else (bx, ax)
        loz, hiz = (az, bz) if az <= bz else (bz, az)
        if max(-lox, hix, -loz, hiz) > _BOX_WITHIN_M:  # far out: no square is tested
            lox = loz = -math.inf
            hix = hiz = math.inf
        free = True
        for j, row in enumerate(rows):
            # an obstacle whose square the segment's bounding box misses cannot be entered
            # (every entry, and every start inside, is a point of the segment in it)
            x0, x1, z0, z1 = row[3]
            if lox > x1 or hix < x0 or loz > z1 or hiz < z0:
                continue
            if row[0]:
                _, cx, cz, _, c, s, hu, hw, hx, hz, rr = row
                fx, fz = ax - cx, az - cz
                lu, lw = c * fx - s * fz, s * fx + c * fz
                du, dw = c * dx - s * dz, s * dx + c * dz
                enters = _rect_enters(
                    lu, lw, du, dw, hu, hw, hx, hz, rr, exempt[j] and from_a, dlen
                )
            else:
                _, cx, cz, _, r2 = row
                fx, fz = ax - cx, az - cz
                bq = fx * dx + fz * dz
                cq = fx * fx + fz * fz - r2
                if cq < 0.0 and exempt[j] and from_a:
                    enters = bq < -TOLERANCE_M * dlen  # leaving it: blocked if deeper
                elif dd > 0.0:
                    disc = bq * bq - dd * cq
                    sq = math.sqrt(max(disc, 0.0))
                    enters = disc > 0.0 and (-bq - sq) / dd < 1.0 and (-bq + sq) / dd > 0.0
                else:
                    enters = cq < 0.0  # a point segment inside
            if enters:
                free = False
                break
        out.append(free)
    return np.array(out, dtype=bool)
