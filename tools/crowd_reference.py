"""A reference for the crowd suite's time ratio (issue 17): the same walkers as holonomic discs.

The suite's ``crowd_time_ratio_p90`` (goal <= 1.5) measures the walkers' gait, planning and
avoidance together. This tool measures what the crowd itself asks: each walker of a scenario
(``tools/crowd_suite.py``'s starts, goals, body radius and props, read from there; its seeded
variants ``NAME@K`` through ``tools/crowd_variants.py``) is a disc of the body's radius that
moves at up to the walk's free speed (``DEFAULT_SPEED_MPS``, 1.2 m/s; a scenario's own
``speeds`` if it has them) in any direction, changes velocity instantly, and avoids the others
by ORCA (van den Berg, Guy, Lin and Manocha, "Reciprocal n-Body Collision Avoidance", 2011):
a small implementation of RVO2's method written here from the paper and the library's
published algorithm (its ``linearProgram1-3``), not ``bas/avoidance.py``'s, so that the
reference shares neither the project's code nor its choices (its keep-right turn, priorities).

Each step (``DT_S``) every disc that has not arrived

* plans round the props with ``bas.planning.plan_path`` from where it stands (the props grown by
  the walker's clearance, its radius and ``PATH_MARGIN_M``, as the walker's planner grows them,
  or by its radius alone if the goal lies in that margin) and prefers the velocity that carries
  it ``speed * DT_S`` along that path (the chord to the point that far along it: so a disc alone
  advances exactly ``speed`` along its path, corners included);
* takes the velocity nearest that preferred one permitted by ORCA's half-planes: one per
  neighbour (the ``MAX_NEIGHBOURS`` nearest within ``NEIGHBOUR_M``; reciprocal, each takes half
  of the change, over the horizon ``HORIZON_S``) and one per prop: the props are convex (boxes
  and circles), and the half-plane of the supporting line at the prop's point nearest the disc
  keeps the disc off the prop, approached at most as fast as it would reach it in
  ``OBSTACLE_HORIZON_S`` (a simplification of RVO2's polygon obstacles: conservative, and exact
  for a flat side); when no velocity satisfies every half-plane, RVO2's 3-D program finds the
  one that violates the walkers' half-planes least (the props' stay hard);
* moves by that velocity for ``DT_S``.

A disc that has arrived stays a disc of the crowd (it prefers to stand on its goal; pushed off,
it steps back). Symmetric meetings: on an exact collision course RVO2's least change only
brakes (the cut-off circle), and circle swaps of 3 to 32 deadlocked at the centre at horizons
of 1 to 10 s, with RVO2's perturbation of the preferred velocity (up to 0.1 m/s) or a turn of
it to the right (up to 0.5 rad) alike. So on a collision course within the horizon, both discs
of a pair take the leg that passes on the walker's right unless the relative velocity lies
more than ``PASS_RIGHT_RAD`` to the left (a convention like the project's ``pass_right``; it
keeps the pair reciprocal), and a hindered disc's preferred velocity is perturbed by up to
``PERTURB_MPS`` (seeded).

The figures, as ``crowd_suite.measure`` computes them:

* arrived: the disc reached its goal (within ``ARRIVED_EPS_M``) before ``CLOCK_S``; its arrival
  time is the start of the step in which it got there plus the rest of its planned path at that
  step's start over its speed (its last part-step counted at full speed);
* least gap: the least distance between two discs (bounding circles) at the ends of the steps;
* time ratio: arrival time over the same walk alone: the suite's is the walker's simulated walk
  with no other walker (its start-up, turns, strides, closing its feet), a disc's its planned
  path's length over its speed (what a lone disc takes exactly): like with like.

:func:`door_bound` is an exact lower bound on the p90 any method can reach in ``door_20``
(discs no faster than their free speed through the doorway; see its docstring).

    .venv/bin/python tools/crowd_reference.py [--seeds N] [--horizon S] [--dt S] [NAME ...]

prints per scenario variant its discs' arrival, least gap, mean ratio and p90, the doorway's
bound, the walkers' p90 (``--against``, main's saved figures), and the pooled p90s.
"""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import dataclass, field

import numpy as np

_HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, _HERE)
import crowd_suite as cs  # noqa: E402  (beside this file: the scenarios; it puts bas on the path)

from bas.planning import Circle, plan_path  # noqa: E402
from bas.skills.walking import PATH_MARGIN_M, prop_obstacles  # noqa: E402
from bas.skills.walking._gait import DEFAULT_SPEED_MPS  # noqa: E402  (walk_to's default)
from bas.skills.walking._planner import WALK_ARC_M  # noqa: E402  (the walker's arc tolerance)

DT_S = 0.05  # the step (s)
HORIZON_S = 1.0  # ORCA's time horizon for other discs (s)
OBSTACLE_HORIZON_S = 0.5  # ... and for props (s)
NEIGHBOUR_M = 6.0  # discs whose centres are this close are neighbours (m)
MAX_NEIGHBOURS = 10  # at most this many, the nearest first
PERTURB_MPS = 1e-3  # the seeded perturbation of a hindered disc's preferred velocity (m/s, at most)
PASS_RIGHT_RAD = 0.3  # on a collision course, pass on the right unless this far to the left
ARRIVED_EPS_M = 1e-3  # a disc this close to its goal has arrived (m)
SAFE_M = 0.003  # the planner's margin for a goal in the clearance (the walker's _SAFE_M)
CLOCK_S = 120.0  # a disc not arrived by then did not arrive (s)
_EPS = 1e-5  # RVO2's RVO_EPSILON: parallel lines


# -- ORCA (after RVO2's Agent.cpp), in plain floats: a line is (px, pz, dx, dz) --------------------


def _det(ax, az, bx, bz):
    return ax * bz - az * bx


def _lp1(lines, k, radius, opt, direction_opt, result):
    """The best point on line k within the speed circle and lines[:k]; False if none."""
    px, pz, dx, dz = lines[k]
    dot = px * dx + pz * dz
    disc = dot * dot + radius * radius - (px * px + pz * pz)
    if disc < 0.0:
        return False
    sq = math.sqrt(disc)
    t_left, t_right = -dot - sq, -dot + sq
    for i in range(k):
        qx, qz, ex, ez = lines[i]
        den = _det(dx, dz, ex, ez)
        num = _det(ex, ez, px - qx, pz - qz)
        if abs(den) <= _EPS:
            if num < 0.0:
                return False
            continue
        t = num / den
        if den >= 0.0:
            t_right = min(t_right, t)
        else:
            t_left = max(t_left, t)
        if t_left > t_right:
            return False
    if direction_opt:
        t = t_right if opt[0] * dx + opt[1] * dz > 0.0 else t_left
    else:
        t = min(max(dx * (opt[0] - px) + dz * (opt[1] - pz), t_left), t_right)
    result[0], result[1] = px + t * dx, pz + t * dz
    return True


def _lp2(lines, radius, opt, direction_opt, result):
    """The point nearest ``opt`` (or farthest along it) in every line and the speed circle;
    returns the index of the line it failed at (``len(lines)``: none)."""
    if direction_opt:
        result[0], result[1] = opt[0] * radius, opt[1] * radius
    else:
        n = math.hypot(opt[0], opt[1])
        s = radius / n if n > radius else 1.0
        result[0], result[1] = opt[0] * s, opt[1] * s
    for i, (px, pz, dx, dz) in enumerate(lines):
        if _det(dx, dz, px - result[0], pz - result[1]) > 0.0:
            keep = result[:]
            if not _lp1(lines, i, radius, opt, direction_opt, result):
                result[:] = keep
                return i
    return len(lines)


def _lp3(lines, n_obst, begin, radius, result):
    """The velocity that violates the discs' lines least (the first ``n_obst``, the props',
    stay hard), from line ``begin`` on, where the 2-D program failed."""
    distance = 0.0
    for i in range(begin, len(lines)):
        px, pz, dx, dz = lines[i]
        if _det(dx, dz, px - result[0], pz - result[1]) <= distance:
            continue
        proj = list(lines[:n_obst])
        for j in range(n_obst, i):
            qx, qz, ex, ez = lines[j]
            den = _det(dx, dz, ex, ez)
            if abs(den) <= _EPS:
                if dx * ex + dz * ez > 0.0:
                    continue  # the same direction
                ox, oz = 0.5 * (px + qx), 0.5 * (pz + qz)
            else:
                t = _det(ex, ez, px - qx, pz - qz) / den
                ox, oz = px + t * dx, pz + t * dz
            ux, uz = ex - dx, ez - dz
            n = math.hypot(ux, uz)
            proj.append((ox, oz, ux / n, uz / n))
        keep = result[:]
        if _lp2(proj, radius, (-dz, dx), True, result) < len(proj):
            result[:] = keep
        distance = _det(dx, dz, px - result[0], pz - result[1])


def _disc_line(p, v, q, u, r, tau, dt, pass_right=0.0):
    """ORCA's half-plane for disc (p, v) against disc (q, u), combined radius r: the line
    (point, direction) whose left side holds the permitted velocities, each disc taking half.
    On a collision course within ``tau`` whose relative velocity lies less than ``pass_right``
    (rad) to the walker's left of the line between them, the change moves it onto the leg
    that passes the other on the walker's right (both take the same rule, so the pair stays
    reciprocal); otherwise it is RVO2's least change."""
    rx, rz = q[0] - p[0], q[1] - p[1]
    vx, vz = v[0] - u[0], v[1] - u[1]
    d2, r2 = rx * rx + rz * rz, r * r
    if d2 > r2:
        wx, wz = vx - rx / tau, vz - rz / tau
        w2 = wx * wx + wz * wz
        dot1 = wx * rx + wz * rz
        leg = math.sqrt(d2 - r2)
        # the right (RVO2's "left" leg: towards (-rz, rx), the walker's right of (rx, rz))
        right = (rx * leg - rz * r) / d2, (rx * r + rz * leg) / d2
        if pass_right > 0.0 and _collides(rx, rz, vx, vz, r, tau):
            sv = _det(rx, rz, vx, vz) / (math.sqrt(d2) * math.hypot(vx, vz))
            if sv > -math.sin(pass_right):  # not well to its left: pass on the right
                dx, dz = right
                dot2 = vx * dx + vz * dz
                return (v[0] + 0.5 * (dot2 * dx - vx), v[1] + 0.5 * (dot2 * dz - vz), dx, dz)
        if dot1 < 0.0 and dot1 * dot1 > r2 * w2:  # the cut-off circle
            wl = math.sqrt(w2)
            nx, nz = wx / wl, wz / wl
            dx, dz = nz, -nx
            ux, uz = (r / tau - wl) * nx, (r / tau - wl) * nz
        else:  # a leg of the cone
            if _det(rx, rz, wx, wz) > 0.0:
                dx, dz = right
            else:
                dx, dz = -(rx * leg + rz * r) / d2, -(-rx * r + rz * leg) / d2
            dot2 = vx * dx + vz * dz
            ux, uz = dot2 * dx - vx, dot2 * dz - vz
    else:  # already overlapping: separate within the step
        wx, wz = vx - rx / dt, vz - rz / dt
        wl = math.hypot(wx, wz)
        nx, nz = wx / wl, wz / wl
        dx, dz = nz, -nx
        ux, uz = (r / dt - wl) * nx, (r / dt - wl) * nz
    return (v[0] + 0.5 * ux, v[1] + 0.5 * uz, dx, dz)


def _collides(rx, rz, vx, vz, r, tau) -> bool:
    """Whether relative velocity (vx, vz) brings the centres (rx, rz) apart within r of each
    other within tau seconds (a collision course)."""
    vv = vx * vx + vz * vz
    b = rx * vx + rz * vz
    if vv <= 1e-18 or b <= 0.0:
        return False
    disc = b * b - vv * (rx * rx + rz * rz - r * r)
    return disc >= 0.0 and (b - math.sqrt(disc)) / vv <= tau


def _prop_line(p, near, radius, tau, dt):
    """The half-plane keeping disc p (radius) off a convex prop whose point nearest p is
    ``near``: the velocity towards the prop at most the gap over ``tau`` (over ``dt`` when the
    disc already overlaps it, so it steps out)."""
    nx, nz = p[0] - near[0], p[1] - near[1]
    d = math.hypot(nx, nz)
    nx, nz = (nx / d, nz / d) if d > 1e-12 else (1.0, 0.0)
    gap = d - radius
    s = gap / tau if gap > 0.0 else gap / dt
    # permitted: v . n >= -s, i.e. left of direction (nz, -nx) through -s n
    return (-s * nx, -s * nz, nz, -nx)


def _nearest(ob, p) -> tuple[float, float]:
    """The point of prop ``ob`` (a bas.planning Circle or Rect, not grown) nearest floor point
    p (outside it)."""
    if isinstance(ob, Circle):
        dx, dz = p[0] - ob.center[0], p[1] - ob.center[1]
        n = math.hypot(dx, dz) or 1.0
        return (ob.center[0] + ob.radius * dx / n, ob.center[1] + ob.radius * dz / n)
    a = math.radians(ob.angle_deg)  # local (1, 0) is (cos a, -sin a), (0, 1) is (sin a, cos a)
    c, s = math.cos(a), math.sin(a)
    dx, dz = p[0] - ob.center[0], p[1] - ob.center[1]
    lu, lw = c * dx - s * dz, s * dx + c * dz
    hu, hw = ob.half_size
    lu, lw = min(max(lu, -hu), hu), min(max(lw, -hw), hw)
    return (ob.center[0] + c * lu + s * lw, ob.center[1] - s * lu + c * lw)


# -- the walk --------------------------------------------------------------------------------------


@dataclass
class Reference:
    """One run of a scenario's discs: per walker (in the scenario's order) its arrival time
    (s; nan if it did not arrive), its alone time (planned path over speed, s), and the run's
    least gaps (m) between discs and between a disc and a prop."""

    name: str
    names: list[str]
    arrival_s: np.ndarray  # (N,)
    alone_s: np.ndarray  # (N,)
    min_gap_m: float
    min_prop_gap_m: float
    steps: int
    cpu_s: float
    track: np.ndarray = field(repr=False, default=None)  # (steps + 1, N, 2) positions (m)
    hindered: int = 0  # disc-steps whose preferred velocity was not permitted
    infeasible: int = 0  # disc-steps where the 3-D program answered
    plan_failures: int = 0  # disc-steps with no plan (the disc headed straight for its goal)

    @property
    def arrived(self) -> np.ndarray:
        return np.isfinite(self.arrival_s)

    @property
    def ratios(self) -> list[float]:  # arrival over alone of those that arrived, as the suite
        ok = self.arrived & (self.alone_s > 0)
        return list(map(float, self.arrival_s[ok] / self.alone_s[ok]))


class _Planner:
    """The static plan of one walker from where it stands round the scene's props."""

    def __init__(self, obstacles, radius, goal):
        self.goal = (float(goal[0]), float(goal[1]))
        self.grown = []
        for ob in obstacles:  # the walker's planner's rule (_planner.grow)
            g = ob.grown(radius + PATH_MARGIN_M)
            self.grown.append(ob.grown(radius + SAFE_M) if g.contains(self.goal) else g)
        self.tight = [ob.grown(radius + SAFE_M) for ob in obstacles]

    def path(self, p) -> list[tuple[float, float]] | None:
        """The waypoints from p to the goal (p first), or None if no plan."""
        p = (float(p[0]), float(p[1]))
        if not self.grown:
            return [p, self.goal]
        for grown in (self.grown, self.tight):  # pushed into the margin: plan with less
            res = plan_path(p, self.goal, grown, arc_overshoot=WALK_ARC_M)
            if res.ok:
                return [p, *res.waypoints]
        return None


def _along(path, s) -> tuple[tuple[float, float], float]:
    """The point at arc length s along polyline ``path`` (its end if shorter), and the path's
    length."""
    total, point = 0.0, None
    for a, b in zip(path, path[1:]):
        seg = math.dist(a, b)
        if point is None and total + seg >= s:
            t = (s - total) / seg if seg > 0 else 0.0
            point = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
        total += seg
    return (point or path[-1]), total


def speeds_of(sc) -> np.ndarray:
    """(N,) each walker's free speed (m/s): the scenario's ``speeds`` if it has them, else the
    walk's default."""
    own = getattr(sc, "speeds", None)
    return np.array(own if own is not None else [DEFAULT_SPEED_MPS] * len(sc.walkers), float)


def start(sc, seed: int | None = None):
    """A disc run's start: ``names``, ``pos`` and ``goals`` (N, 2) m, ``speed`` (N,) m/s, the
    ``radius`` m, the props, each disc's planner round them, its ``alone`` time (N,) s and the
    seeded ``rng`` (``seed``; None: the suite's SEED and the scenario's name)."""
    pos = np.array([w[1] for w in sc.walkers], float).reshape(-1, 2)
    goals = np.array([w[3] for w in sc.walkers], float).reshape(-1, 2)
    speed, radius = speeds_of(sc), float(cs.FIG.radius)
    obstacles = prop_obstacles(cs.build(sc, only=()))
    planners = [_Planner(obstacles, radius, g) for g in goals]
    paths = [p.path(q) for p, q in zip(planners, pos)]
    alone = np.array([_along(p, 0.0)[1] / v if p else np.nan for p, v in zip(paths, speed)])
    key = seed if seed is not None else [cs.SEED, sum(map(ord, sc.name)), len(sc.name)]
    rng = np.random.default_rng(key)
    return [w[0] for w in sc.walkers], pos, goals, speed, radius, obstacles, planners, alone, rng


def simulate(
    sc,
    dt: float = DT_S,
    horizon_s: float = HORIZON_S,
    obstacle_horizon_s: float = OBSTACLE_HORIZON_S,
    clock_s: float = CLOCK_S,
    seed: int | None = None,
    perturb_mps: float = PERTURB_MPS,
    pass_right_rad: float = PASS_RIGHT_RAD,
) -> Reference:
    """Walk the scenario's walkers as discs with ORCA (the module's docstring) until every disc
    has arrived or ``clock_s`` has passed; the perturbation seeded by ``seed`` (:func:`start`)."""
    t_cpu = time.process_time()
    names, pos, goals, speed, radius, obstacles, planners, alone, rng = start(sc, seed)
    n = len(names)
    vel = np.zeros((n, 2))
    arrival = np.full(n, np.nan)
    track = [pos.copy()]
    min_gap, min_prop_gap, infeasible, failures, hindered = math.inf, math.inf, 0, 0, 0
    steps = 0
    iu, ju = np.triu_indices(n, 1)
    while steps * dt < clock_s and not np.isfinite(arrival).all():
        steps += 1
        pref = np.zeros((n, 2))
        rest = np.zeros(n)  # the planned path's length left (m)
        for i in range(n):
            path = planners[i].path(pos[i])
            if path is None:
                failures += 1
                path = [tuple(pos[i]), tuple(goals[i])]
            q, rest[i] = _along(path, speed[i] * dt)
            pref[i] = (np.array(q) - pos[i]) / dt
        # the seeded perturbation, for a disc whose preferred velocity is not permitted (a
        # hindered one: a disc alone walks its path exactly)
        a = rng.uniform(0.0, 2 * math.pi, n)
        turned = (
            pref + perturb_mps * rng.uniform(0.0, 1.0, n)[:, None] * np.c_[np.cos(a), np.sin(a)]
        )
        d = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1))
        np.fill_diagonal(d, np.inf)
        order = np.argsort(d, axis=1, kind="stable")[:, :MAX_NEIGHBOURS]
        new = np.empty_like(vel)
        for i in range(n):
            p, v = tuple(pos[i]), tuple(vel[i])
            near = [_nearest(ob, p) for ob in obstacles]
            reach = radius + speed[i] * obstacle_horizon_s + 0.5  # props beyond cannot matter
            lines = [
                _prop_line(p, q, radius, obstacle_horizon_s, dt)
                for q in near
                if math.dist(p, q) < reach
            ]
            n_obst = len(lines)
            for j in (j for j in order[i] if d[i, j] <= NEIGHBOUR_M):
                q, u = tuple(pos[j]), tuple(vel[j])
                lines.append(_disc_line(p, v, q, u, 2 * radius, horizon_s, dt, pass_right_rad))
            result = [float(pref[i, 0]), float(pref[i, 1])]
            if all(_det(dx, dz, px - result[0], pz - result[1]) <= 0.0 for px, pz, dx, dz in lines):
                new[i] = result  # unhindered
                continue
            hindered += 1
            fail = _lp2(lines, speed[i], tuple(turned[i]), False, result)
            if fail < len(lines):
                infeasible += 1
                _lp3(lines, n_obst, fail, speed[i], result)
            new[i] = result
        vel = new
        pos = pos + vel * dt
        track.append(pos.copy())
        near = np.hypot(*(pos - goals).T) <= ARRIVED_EPS_M
        first = near & ~np.isfinite(arrival)
        arrival[first] = (steps - 1) * dt + np.minimum(dt, rest[first] / speed[first])
        if n > 1:
            gaps = np.hypot(*(pos[iu] - pos[ju]).T) - 2 * radius
            min_gap = min(min_gap, float(gaps.min()))
        for ob in obstacles:
            for i in range(n):
                min_prop_gap = min(min_prop_gap, math.dist(pos[i], _nearest(ob, pos[i])) - radius)
    cpu = time.process_time() - t_cpu
    return Reference(sc.name, names, arrival, alone, min_gap, min_prop_gap, steps, cpu,
                     np.array(track), hindered, infeasible, failures)  # fmt: skip


# -- the doorway's capacity --------------------------------------------------------------------


def _door_walls(sc):
    """The doorway of a scene walled as door_20 (two boxes, unturned, in line along z with a gap
    between them): ``(x0, gap_lo, gap_hi, z_min, z_max)`` in m, the wall line's x, the gap's
    edges and the walls' far ends; None for another scene."""
    rects = [p for p in sc.props if p[1] == "box" and abs(p[4] % 180.0) < 1e-9]
    if len(rects) != 2 or abs(rects[0][3][0] - rects[1][3][0]) > 1e-9:
        return None
    (lo, hi) = sorted(rects, key=lambda p: p[3][1])
    x0 = float(lo[3][0])
    return (
        x0,
        lo[3][1] + lo[2][2] / 2,
        hi[3][1] - hi[2][2] / 2,
        lo[3][1] - lo[2][2] / 2,
        hi[3][1] + hi[2][2] / 2,
    )


def _via(s, g, x0, z_lo, z_hi) -> float:
    """The shortest length (m) from s to g through a point (x0, z) with z in [z_lo, z_hi]
    (s and g on either side of x = x0)."""
    t = (x0 - s[0]) / (g[0] - s[0])
    z = min(max(s[1] + t * (g[1] - s[1]), z_lo), z_hi)
    return math.dist(s, (x0, z)) + math.dist((x0, z), g)


def door_bound(sc, alone_s: np.ndarray, q: float = 90.0, c_s: float | None = None) -> dict | None:
    """A lower bound on the ``q`` th percentile of the time ratio that any walk of the scene's
    discs (radius rho, each no faster than its free speed v) can reach, where every walker
    crosses a wall's line through a doorway (door_20); None for another scene.

    The capacity: on the wall's line x = x0 the doorway is a segment of width w (the line runs
    inside the walls elsewhere). A disc crossing it cuts the line in a chord of length
    2 sqrt(rho^2 - dx^2) while its centre is dx from it, and since |dx/dt| <= v, the chord's
    integral over the crossing is at least pi rho^2 / v. Discs do not overlap, so their chords
    on the segment add up to w at most at any time. So the k-th disc to finish crossing
    finishes at ``t0 + k c`` at the earliest, ``c = pi rho^2 / (w v)``, where t0 is the
    earliest time any disc can touch the line (its distance to x0 - rho over v). Walker i then
    arrives at ``T_i >= max(D_i / v, t0 + k c + (g_x - x0 - rho) / v)``, D_i its shortest way
    through the doorway (its centre within w/2 - rho of the gap's middle); a walker may go
    round a wall's end instead (the shortest way past it, no capacity used). The least q-th
    percentile (numpy's linear one is at least the floor(q (n - 1) / 100)-th smallest ratio) is
    the least r for which that many walkers can have ``T_i / alone_i <= r``: the deadlines
    ``r alone_i``, met through the door in the order of the deadlines (optimal for jobs of one
    length), found by bisection. Assumes: bodies are their bounding circles (no overlap), no
    walker faster than its free speed, every start left of the wall and every goal right of it.
    It ignores that discs are round (they do not fill the doorway as a fluid would) and the
    crowd before and after the door: a bound, not an estimate.

    ``c_s`` replaces c (s a walker): ``2 rho / v`` is a single file of touching discs at free
    speed, no longer a bound but what the crowd costs when the doorway flows that well.

    Returns ``{"p90": the bound, "per_s": walkers a second at most (1 / c), "c_s": c,
    "t0_s": t0}``."""
    walls = _door_walls(sc)
    if walls is None:
        return None
    x0, gap_lo, gap_hi, z_min, z_max = walls
    rho = float(cs.FIG.radius)
    v = speeds_of(sc)
    s = np.array([w[1] for w in sc.walkers], float)
    g = np.array([w[3] for w in sc.walkers], float)
    if not ((s[:, 0] < x0 - rho).all() and (g[:, 0] > x0 + rho).all()):
        return None
    width = gap_hi - gap_lo
    c = math.pi * rho * rho / (width * float(v.max())) if c_s is None else c_s
    t0 = float(((x0 - rho - s[:, 0]) / v).min())
    mid, half = 0.5 * (gap_lo + gap_hi), 0.5 * width - rho
    own = np.array([_via(a, b, x0, mid - half, mid + half) for a, b in zip(s, g)]) / v
    out = (g[:, 0] - x0 - rho) / v
    far = max(z_max, -z_min) + 100.0
    ends = [(z_max + rho, far), (-far, z_min - rho)]  # round a wall's end instead
    round_s = np.array([min(_via(a, b, x0, *e) for e in ends) for a, b in zip(s, g)]) / v
    n = len(s)
    need = int(math.floor(q / 100.0 * (n - 1))) + 1  # walkers at or under the bound

    def feasible(r):
        dead = r * alone_s
        ok_round = round_s <= dead
        count = int(ok_round.sum())
        door = np.sort((dead - out)[~ok_round & (own <= dead)])
        k = 0  # through the door in the order of the deadlines, each when the capacity allows
        for d in door:
            k += t0 + (k + 1) * c <= d + 1e-12
        return count + k >= need

    lo, hi = 0.0, 1.0
    while not feasible(hi):
        hi *= 2.0
    for _ in range(60):
        mid_r = 0.5 * (lo + hi)
        lo, hi = (lo, mid_r) if feasible(mid_r) else (mid_r, hi)
    return {"p90": hi, "per_s": 1.0 / c, "c_s": c, "t0_s": t0}


# -- the table ---------------------------------------------------------------------------------

#: main's figures over variants 0-3 (crowd_suite --seeds 3 --save, 509f442, 2026-12-18)
AGAINST = os.path.join(_HERE, "crowd_seeds_goal17.json")


def _p90(x) -> float:
    return float(np.percentile(x, 90)) if len(x) else math.nan


def main(argv) -> None:
    import argparse

    ap = argparse.ArgumentParser(description="The crowd suite's walkers as ORCA discs.")
    ap.add_argument("names", nargs="*", help=f"scenarios (default all): {', '.join(cs.SCENARIOS)}")
    ap.add_argument("--seeds", type=int, default=0, help="variants 0..N of each (crowd_variants)")
    ap.add_argument("--horizon", type=float, default=HORIZON_S, help="ORCA's horizon (s)")
    ap.add_argument("--dt", type=float, default=DT_S, help="the step (s)")
    ap.add_argument("--pass-right", type=float, default=PASS_RIGHT_RAD, help="tie-break (rad)")
    ap.add_argument("--against", default=AGAINST, help="the walkers' figures (--save's JSON)")
    args = ap.parse_args(argv)
    base = (
        cs._tool("crowd_variants").load([args.against])["per"]
        if os.path.exists(args.against)
        else {}
    )
    pooled, per_k, theirs = [], {}, []
    for name in args.names or cs.SCENARIOS:
        p90s, their = [], []
        for k in range(args.seeds + 1):
            vname = f"{name}@{k}" if k else name
            sc = cs.scenario(vname)
            r = simulate(sc, args.dt, args.horizon, pass_right_rad=args.pass_right)
            rat = r.ratios
            pooled += rat
            per_k.setdefault(k, []).extend(rat)
            p90s.append(_p90(rat))
            b = door_bound(sc, r.alone_s)
            extra = f"; doorway bound p90 >= {b['p90']:.2f} ({b['per_s']:.2f}/s)" if b else ""
            if b:  # a single file of touching discs at free speed (not a bound)
                one = door_bound(sc, r.alone_s, c_s=2 * cs.FIG.radius / float(speeds_of(sc).max()))
                extra += f", in single file {one['p90']:.2f}"
            if k in base.get(name, {}):
                their.append(_p90(base[name][k]["ratios"]))
                theirs += base[name][k]["ratios"]
                extra += f"; the walkers' p90 {their[-1]:.2f}"
            print(
                f"{vname}: arrived {int(r.arrived.sum())}/{len(r.names)}, least gap "
                f"{r.min_gap_m:.3f} m (props {r.min_prop_gap_m:.3f} m), mean ratio "
                f"{np.mean(rat) if rat else math.nan:.2f}, p90 {_p90(rat):.2f}{extra} "
                f"({r.steps} steps, {r.infeasible} infeasible, {r.cpu_s:.1f} s cpu)",
                flush=True,
            )
        print(
            f"{name} disc p90 over {len(p90s)} variants: mean {np.mean(p90s):.2f} "
            f"({' '.join(f'{x:.2f}' for x in p90s)})"
            + (f"; the walkers' mean {np.mean(their):.2f}" if their else ""),
            flush=True,
        )
    vp = [_p90(x) for x in per_k.values()]
    print(
        f"pooled disc p90 {_p90(pooled):.3f} over {len(pooled)} arrivals; per-variant pooled "
        f"{' '.join(f'{x:.3f}' for x in vp)} (sd {np.std(vp):.3f})"
        + (f"; the walkers' pooled p90 {_p90(theirs):.3f} (the same variants)" if theirs else "")
    )


if __name__ == "__main__":
    main(sys.argv[1:])
