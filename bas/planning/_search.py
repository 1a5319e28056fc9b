"""The subdivision search of :func:`bas.planning.plan_path` (seed 4.4.1's ``find_path``): the
waypoints round a blocking obstacle (Figures 4-24 and 4-25), the way out of an obstacle that
contains the start, the depth schedule of the iterative deepening and the greedy shortcut."""

from __future__ import annotations

import math

import numpy as np

from bas.planning._obstacles import CIRCLE_PUSH, RECT_PUSH_M, Circle, Obstacle, Rect, _cos_sin
from bas.planning._scene import _Scene

_ABS_PUSH_M = 1e-6
_SAME_POINT_M = 1e-7  # waypoints closer than this are the same point (loop guard)
_MAX_PUSHES = 8  # how many obstacles a waypoint may be pushed through before it is given up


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
            (near if (su, sw)[axis] == side else far).append((off_line, ray))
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

    From each point the jumps past the next one are tested in one batched call, and only
    from the points the greedy reaches (adjacent pairs are the planner's own, already free
    segments; each segment's answer is its own, whatever else the batch holds).
    """
    chain = np.asarray([start] + pts, dtype=float)
    n = chain.shape[0]
    out, k = [], 0
    while k < n - 1:
        nxt = k + 1
        if k + 2 < n:
            ends = chain[k + 2 :]
            free = scene.free_many(np.broadcast_to(chain[k], ends.shape), ends, k == 0)
            f = np.flatnonzero(free)
            if f.size:
                nxt = k + 2 + int(f[-1])
        k = nxt
        out.append(pts[k - 1])
    return out


def _depth_schedule(max_depth: int) -> list[int]:
    """Depth limits tried in turn: 4, 6, 8, 11, 15, ... (about x1.4), ending at max_depth."""
    out, d = [], 4
    while d < max_depth:
        out.append(d)
        d = max(d + 2, int(d * 1.4))
    return out + [max_depth]
