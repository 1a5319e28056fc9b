"""Local avoidance among walkers: optimal reciprocal collision avoidance (ORCA), batched.

After van den Berg, Guy, Lin and Manocha, "Reciprocal n-Body Collision Avoidance" (2011), the
method of the RVO2 library. Every walker has a floor position, a current velocity, a
preferred velocity (towards the next waypoint of its static plan) and a bounding circle. For
each pair of neighbours the velocity obstacle truncated at the time horizon ``tau`` (the
velocities that collide within ``tau``) gives one half-plane of permitted velocities: the
relative velocity is moved out of the obstacle by the least change ``u``, and each walker of a
reciprocal pair takes half of it (``responsibility`` 0.5); a neighbour that is not deciding
(a standing actor, or one whose velocity is fixed) is an obstacle and the walker takes all of
it. Props are convex obstacles: the half-plane of the supporting line at the point of the prop
nearest the walker, which the body may approach no faster than it reaches in ``tau_obst``.
The walker's new velocity is the one nearest its preferred velocity in all the half-planes and
inside its speed circle: a 2-D linear program (incremental, Seidel-style, as RVO2). When the
half-planes leave nothing (a dense crowd), a 3-D program finds the velocity that violates the
walkers' half-planes least (the props' stay hard).

Everything is vectorised across walkers: the neighbour search is one pairwise distance matrix
(chunked), the half-planes of all pairs are built at once, and the linear programs of all
walkers advance constraint by constraint in lockstep, with masks for the walkers a constraint
does not change. The same input gives the same output to the bit.

Conventions: floor coordinates ``(x, z)`` in metres (docs/conventions.md: heading 0 faces +x,
a positive turn is to the left, towards -z, so the walker's right of a direction ``(dx, dz)``
is ``(-dz, dx)``); velocities in metres per second, times in seconds. A half-plane is a line
``(point, direction)`` (unit direction); the permitted side is where ``det(direction, point -
v) <= 0``, i.e. to the left of the direction in the ``(x, z)`` plane's own orientation
(``det(a, b) = a_x b_z - a_z b_x``), as in RVO2.

This module imports numpy only (the simulation core).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["OrcaParams", "OrcaResult", "orca_velocities", "neighbours", "Obstacles"]

_EPS = 1e-5  # parallel lines, in the units of a determinant of unit directions


@dataclass(frozen=True)
class OrcaParams:
    """The parameters of the velocity choice.

    Attributes
    ----------
    horizon_s : float
        Time horizon for other walkers: a velocity is safe if it collides with none of them
        within this many seconds.
    obstacle_horizon_s : float
        Time horizon for props (shorter: a prop does not come towards the walker).
    step_s : float
        The time until the walker decides again (one swing): when two bodies already overlap,
        the half-plane asks them to separate within it.
    neighbour_m : float
        Only walkers whose centres are this close are neighbours.
    max_neighbours : int
        At most this many neighbours, the nearest first (ties by index).
    keep_right : float
        The preferred velocity is turned to the walker's right by this angle (radians), the
        same for everyone: symmetric meetings (head-on, a circle swap) then break the same way
        every time, as people keep right.
    pass_right : float
        Two walkers pass each other on the right (the leg of the velocity obstacle that sends
        both to their right) unless the relative velocity lies more than this angle (radians)
        to the other side of the line between them.
    """

    horizon_s: float = 3.0
    obstacle_horizon_s: float = 1.0
    step_s: float = 0.6
    neighbour_m: float = 5.0
    max_neighbours: int = 10
    keep_right: float = 0.02
    pass_right: float = 0.02


@dataclass(frozen=True)
class Obstacles:
    """Convex props on the floor, packed into arrays.

    Attributes
    ----------
    circle_centres : (C, 2) float
    circle_radii : (C,) float
    rect_centres : (R, 2) float
    rect_half : (R, 2) float
        Half sizes along the rectangle's own u and w axes.
    rect_cos, rect_sin : (R,) float
        Its orientation: local ``u = cos dx - sin dz``, ``w = sin dx + cos dz`` (as
        :class:`bas.planning.Rect` with ``angle_deg``).
    """

    circle_centres: np.ndarray
    circle_radii: np.ndarray
    rect_centres: np.ndarray
    rect_half: np.ndarray
    rect_cos: np.ndarray
    rect_sin: np.ndarray

    @classmethod
    def empty(cls) -> Obstacles:
        z2, z1 = np.zeros((0, 2)), np.zeros(0)
        return cls(z2, z1, z2, z2, z1, z1)

    @classmethod
    def from_planning(cls, obstacles) -> Obstacles:
        """From :class:`bas.planning.Circle` and :class:`bas.planning.Rect` objects (anything
        with ``radius`` is a circle; the rest are rectangles with ``half_size`` and
        ``angle_deg``)."""
        circ = [o for o in obstacles if hasattr(o, "radius")]
        rect = [o for o in obstacles if not hasattr(o, "radius")]
        ang = np.radians(np.array([o.angle_deg for o in rect], dtype=float))
        return cls(
            np.array([o.center for o in circ], dtype=float).reshape(-1, 2),
            np.array([o.radius for o in circ], dtype=float),
            np.array([o.center for o in rect], dtype=float).reshape(-1, 2),
            np.array([o.half_size for o in rect], dtype=float).reshape(-1, 2),
            np.cos(ang),
            np.sin(ang),
        )

    def nearest(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """The point of each obstacle nearest each floor point, and the signed distance.

        Parameters
        ----------
        points : (N, 2) float

        Returns
        -------
        near : (N, C + R, 2) float
            The nearest boundary point (for a point inside, the nearest point of the boundary).
        dist : (N, C + R) float
            Distance to it, negative inside.
        """
        p = np.asarray(points, float)[:, None, :]
        # circles
        d = p - self.circle_centres[None]
        n = np.hypot(d[..., 0], d[..., 1])
        unit = np.where(n[..., None] > 1e-12, d / np.maximum(n, 1e-12)[..., None], [1.0, 0.0])
        c_near = self.circle_centres[None] + unit * self.circle_radii[None, :, None]
        c_dist = n - self.circle_radii[None]
        # rectangles, in their own frame
        dx = p[..., 0] - self.rect_centres[None, :, 0]
        dz = p[..., 1] - self.rect_centres[None, :, 1]
        c, s = self.rect_cos[None], self.rect_sin[None]
        u, w = c * dx - s * dz, s * dx + c * dz
        hu, hw = self.rect_half[None, :, 0], self.rect_half[None, :, 1]
        qu, qw = np.clip(u, -hu, hu), np.clip(w, -hw, hw)
        inside = (np.abs(u) < hu) & (np.abs(w) < hw)
        # inside: push to the nearest side
        to_u, to_w = hu - np.abs(u), hw - np.abs(w)
        side_u = inside & (to_u <= to_w)
        side_w = inside & ~side_u
        qu = np.where(side_u, np.copysign(hu, u), qu)
        qw = np.where(side_w, np.copysign(hw, w), qw)
        r_dist = np.hypot(u - qu, w - qw)
        r_dist = np.where(inside, -np.minimum(to_u, to_w), r_dist)
        # back to the world: dx = c u + s w, dz = -s u + c w
        r_near = np.stack(
            [
                self.rect_centres[None, :, 0] + c * qu + s * qw,
                self.rect_centres[None, :, 1] - s * qu + c * qw,
            ],
            axis=-1,
        )
        return np.concatenate([c_near, r_near], axis=1), np.concatenate([c_dist, r_dist], axis=1)

    def __len__(self) -> int:
        return len(self.circle_radii) + len(self.rect_cos)


@dataclass(frozen=True)
class OrcaResult:
    """What :func:`orca_velocities` chose.

    Attributes
    ----------
    velocity : (N, 2) float
        The new velocity of each walker, m/s (a walker not deciding keeps its velocity).
    feasible : (N,) bool
        Whether the 2-D program found a velocity in every half-plane (else the 3-D program
        chose the least violating one).
    neighbours : (N, K) int
        The neighbours considered, nearest first, -1 past the last.
    points, directions : (N, K + M, 2) float
        The half-planes (obstacle lines first), for inspection and tests.
    valid : (N, K + M) bool
        Which of them are in use.
    n_obstacle_lines : int
        How many of the lines (the first) come from props.
    unhindered : (N,) bool
        Whether the preferred velocity as given (before the keep-right turn) lies in every
        half-plane of the other walkers: nobody is in the way, and a walker may walk on as it
        would alone.
    """

    velocity: np.ndarray
    feasible: np.ndarray
    neighbours: np.ndarray
    points: np.ndarray
    directions: np.ndarray
    valid: np.ndarray
    n_obstacle_lines: int
    unhindered: np.ndarray


def _det(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]


def _dot(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return a[..., 0] * b[..., 0] + a[..., 1] * b[..., 1]


def neighbours(
    positions: np.ndarray, max_neighbours: int, within_m: float, chunk: int = 512
) -> np.ndarray:
    """The nearest other walkers of every walker.

    Parameters
    ----------
    positions : (N, 2) float
    max_neighbours : int
    within_m : float
        Only centres closer than this count.
    chunk : int
        Rows of the pairwise distance matrix computed at once (memory ``chunk * N``).

    Returns
    -------
    (N, K) int
        Indices, nearest first (equal distances by index), -1 where there are fewer;
        ``K = min(max_neighbours, N - 1)``.
    """
    p = np.asarray(positions, float)
    n = len(p)
    k = max(0, min(int(max_neighbours), n - 1))
    out = np.full((n, k), -1, dtype=np.intp)
    if k == 0:
        return out
    for lo in range(0, n, chunk):
        hi = min(n, lo + chunk)
        d2 = ((p[lo:hi, None, :] - p[None, :, :]) ** 2).sum(axis=-1)
        d2[np.arange(hi - lo), np.arange(lo, hi)] = np.inf  # not its own neighbour
        d2[d2 >= within_m * within_m] = np.inf
        order = np.argsort(d2, axis=1, kind="stable")[:, :k]
        ok = np.isfinite(np.take_along_axis(d2, order, axis=1))
        out[lo:hi] = np.where(ok, order, -1)
    return out


def _agent_lines(pos, vel, radius, deciding, nb, params, reciprocal=True, priority=None, pref=None):
    """The ORCA half-planes of every walker against its neighbours: (N, K, 2) points and
    directions, (N, K) valid (RVO2's agent lines, with the responsibility of a neighbour
    that does not decide given wholly to the walker)."""
    valid = nb >= 0
    j = np.where(valid, nb, 0)
    rel_p = pos[j] - pos[:, None]  # (N, K, 2)
    rel_v = vel[:, None] - vel[j]
    dist2 = _dot(rel_p, rel_p)
    r = radius[:, None] + radius[j]
    r2 = r * r
    inv_tau = 1.0 / params.horizon_s
    share = np.where(deciding[j] & reciprocal, 0.5, 1.0)
    ignore = np.zeros(nb.shape, bool)
    if priority is not None:
        # right of way: of two deciding walkers the one of higher priority ignores the other,
        # which avoids it alone; of two of equal priority going the same way (within 60
        # degrees), the one ahead (along the sum of their preferred velocities) ignores the
        # one behind: a follower keeps clear of its leader, the leader is not pushed on
        mine, theirs = priority[:, None], priority[j]
        both = deciding[:, None] & deciding[j] & (nb >= 0)
        pi, pj = pref[:, None], pref[j]
        same = _dot(pi, pj) > 0.5 * np.sqrt(_dot(pi, pi) * _dot(pj, pj))
        lead = same & (_dot(-rel_p, pi + pj) > 0.0)  # this walker is ahead of its neighbour
        follow = same & (_dot(rel_p, pi + pj) > 0.0)
        tied = mine == theirs
        share = np.where(both & ((theirs > mine) | (tied & follow)), 1.0, share)
        ignore = both & ((mine > theirs) | (tied & lead))

    apart = dist2 > r2
    # apart: w from the cut-off centre to the relative velocity
    w = rel_v - inv_tau * rel_p
    w2 = _dot(w, w)
    wp = _dot(w, rel_p)
    on_circle = apart & (wp < 0.0) & (wp * wp > r2 * w2)
    # overlapping: the cut-off circle of one step
    w_hit = rel_v - rel_p / params.step_s
    w = np.where(apart[..., None], w, w_hit)
    w_len = np.sqrt(_dot(w, w))
    unit_w = np.where(w_len[..., None] > 1e-12, w / np.maximum(w_len, 1e-12)[..., None], [1.0, 0.0])
    circle_dir = np.stack([unit_w[..., 1], -unit_w[..., 0]], axis=-1)
    cut = np.where(apart, r * inv_tau, r / params.step_s)
    circle_u = (cut - w_len)[..., None] * unit_w
    # legs
    leg = np.sqrt(np.maximum(dist2 - r2, 0.0))
    safe2 = np.where(dist2 > 0.0, dist2, 1.0)[..., None]
    px, pz = rel_p[..., 0], rel_p[..., 1]
    left = np.stack([px * leg - pz * r, px * r + pz * leg], axis=-1) / safe2
    right = -np.stack([px * leg + pz * r, -px * r + pz * leg], axis=-1) / safe2
    # the left leg (in the (x, z) orientation: the walker's right) unless w lies clearly on
    # the other side: a meeting exactly head-on passes on the right, for both walkers
    tie = np.sin(params.pass_right) * np.sqrt(dist2 * w2)
    leg_dir = np.where((_det(rel_p, w) >= -tie)[..., None], left, right)
    leg_u = _dot(rel_v, leg_dir)[..., None] * leg_dir - rel_v
    use_circle = (on_circle | ~apart)[..., None]
    direction = np.where(use_circle, circle_dir, leg_dir)
    u = np.where(use_circle, circle_u, leg_u)
    point = vel[:, None] + share[..., None] * u
    valid &= deciding[:, None] & ~ignore
    return point, direction, valid


def _obstacle_lines(pos, radius, deciding, obstacles, params, max_speed):
    """One half-plane per prop within reach of each walker: the velocity may approach the
    supporting line at the prop's nearest point at most as fast as it reaches it (less the
    body's radius) in ``obstacle_horizon_s``; a body already touching it may not go further
    in. (N, M, 2) points and directions, (N, M) valid."""
    n = len(pos)
    if obstacles is None or len(obstacles) == 0:
        return np.zeros((n, 0, 2)), np.zeros((n, 0, 2)), np.zeros((n, 0), bool)
    near, dist = obstacles.nearest(pos)
    away = pos[:, None] - near
    sign = np.where(dist < 0.0, -1.0, 1.0)[..., None]  # inside: the normal points out
    length = np.hypot(away[..., 0], away[..., 1])
    normal = np.where(
        length[..., None] > 1e-12, sign * away / np.maximum(length, 1e-12)[..., None], [1.0, 0.0]
    )
    gap = dist - radius[:, None]
    floor = np.where(gap > 0.0, -gap / params.obstacle_horizon_s, 0.0)  # v . normal >= floor
    point = floor[..., None] * normal
    direction = np.stack([normal[..., 1], -normal[..., 0]], axis=-1)
    reach = radius[:, None] + params.obstacle_horizon_s * max_speed[:, None]
    valid = deciding[:, None] & (gap < reach)
    return point, direction, valid


def _lp1(P, D, valid, i, radius, opt, direction_opt, rows):
    """RVO2's linearProgram1 for the walkers ``rows`` at once: the best point on line ``i``
    within the speed circle and the lines before it. Returns (new result (M, 2), ok (M,))."""
    p, d = P[rows, i], D[rows, i]
    dot = _dot(p, d)
    disc = dot * dot + radius[rows] ** 2 - _dot(p, p)
    ok = disc >= 0.0
    sq = np.sqrt(np.maximum(disc, 0.0))
    t_left, t_right = -dot - sq, -dot + sq
    if i > 0:
        pj, dj, vj = P[rows, :i], D[rows, :i], valid[rows, :i]
        denom = _det(d[:, None], dj)
        numer = _det(dj, p[:, None] - pj)
        parallel = np.abs(denom) <= _EPS
        ok &= ~(vj & parallel & (numer < 0.0)).any(axis=1)
        t = numer / np.where(parallel, 1.0, denom)
        bound = vj & ~parallel
        t_right = np.minimum(t_right, np.where(bound & (denom >= 0.0), t, np.inf).min(axis=1))
        t_left = np.maximum(t_left, np.where(bound & (denom < 0.0), t, -np.inf).max(axis=1))
        ok &= t_left <= t_right
    o = opt[rows]
    if direction_opt:
        t = np.where(_dot(o, d) > 0.0, t_right, t_left)
    else:
        t = np.clip(_dot(d, o - p), t_left, t_right)
    return p + t[:, None] * d, ok


def _lp2(P, D, valid, radius, opt, direction_opt, rows):
    """RVO2's linearProgram2 for the walkers ``rows`` in lockstep. Returns the result
    (M, 2) and the line each failed on (M,), ``K`` where it did not."""
    o = opt[rows]
    r = radius[rows]
    if direction_opt:
        result = o * r[:, None]
    else:
        n = np.hypot(o[:, 0], o[:, 1])
        outside = n > r
        result = np.where(outside[:, None], o / np.where(outside, n, 1.0)[:, None] * r[:, None], o)
    K = P.shape[1]
    fail = np.full(len(rows), K, dtype=np.intp)
    result = result.copy()
    for i in range(K):
        live = fail == K
        viol = live & valid[rows, i] & (_det(D[rows, i], P[rows, i] - result) > 0.0)
        if not viol.any():
            continue
        sub = np.flatnonzero(viol)
        got, ok = _lp1(P, D, valid, i, radius, opt, direction_opt, rows[sub])
        result[sub[ok]] = got[ok]
        fail[sub[~ok]] = i
    return result, fail


def _lp3(P, D, valid, n_obst, begin, radius, result, rows):
    """RVO2's linearProgram3 for the walkers ``rows`` in lockstep: the velocity that
    violates the walkers' lines least (the obstacle lines, the first ``n_obst``, stay
    hard), from line ``begin`` (M,) on. Returns the result (M, 2)."""
    K = P.shape[1]
    result = result.copy()
    distance = np.zeros(len(rows))
    for i in range(int(begin.min()), K):
        need = (i >= begin) & valid[rows, i] & (_det(D[rows, i], P[rows, i] - result) > distance)
        if not need.any():
            continue
        sub = rows[need]
        pi, di = P[sub, i], D[sub, i]
        # the projected lines: the obstacle lines as they are, and for each walker line j
        # before i the bisector of lines i and j (RVO2)
        pp, dd, vv = P[sub].copy(), D[sub].copy(), valid[sub].copy()
        js = np.arange(K)
        agent = (js >= n_obst) & (js < i)
        vv &= (js < n_obst) | agent
        if agent.any():
            pj, dj = P[sub][:, agent], D[sub][:, agent]
            det_ij = _det(di[:, None], dj)
            parallel = np.abs(det_ij) <= _EPS
            same = parallel & (_dot(di[:, None], dj) > 0.0)
            t = _det(dj, pi[:, None] - pj) / np.where(parallel, 1.0, det_ij)
            pnew = np.where(
                parallel[..., None],
                0.5 * (pi[:, None] + pj),
                pi[:, None] + t[..., None] * di[:, None],
            )
            dnew = dj - di[:, None]
            dn = np.hypot(dnew[..., 0], dnew[..., 1])
            dnew = dnew / np.where(dn > 0.0, dn, 1.0)[..., None]
            pp[:, agent], dd[:, agent] = pnew, dnew
            vv[:, agent] &= ~same & (dn > 0.0)
        opt = np.stack([-di[:, 1], di[:, 0]], axis=-1)
        got, fail = _lp2(pp, dd, vv, radius[sub], opt, True, np.arange(len(sub)))
        keep = fail == K  # else floating-point trouble: keep the result as it was (RVO2)
        where = np.flatnonzero(need)
        result[where[keep]] = got[keep]
        distance[where] = _det(di, pi - result[where])
    return result


def orca_velocities(
    positions: np.ndarray,
    velocities: np.ndarray,
    preferred: np.ndarray,
    radii: np.ndarray,
    max_speeds: np.ndarray,
    deciding: np.ndarray | None = None,
    obstacles: Obstacles | None = None,
    params: OrcaParams = OrcaParams(),
    reciprocal: bool = True,
    priority: np.ndarray | None = None,
) -> OrcaResult:
    """Choose a collision-free velocity for every deciding walker (ORCA).

    Parameters
    ----------
    positions : (N, 2) float
        Floor positions ``(x, z)``, metres.
    velocities : (N, 2) float
        Current velocities, m/s (0 for a standing actor).
    preferred : (N, 2) float
        Preferred velocities, m/s: towards the next waypoint at the walker's pace.
    radii : (N,) float
        Bounding-circle radii, metres.
    max_speeds : (N,) float
        The speed circle of each walker's program, m/s.
    deciding : (N,) bool, optional
        The walkers whose velocity is chosen (default all). The others (standing actors,
        walkers between decisions) are obstacles with the velocity given: a deciding walker
        takes the whole avoidance against them.
    obstacles : Obstacles, optional
        Convex props.
    params : OrcaParams
    reciprocal : bool
        False: every deciding walker takes the whole avoidance against every other, as if
        the others kept their velocities (each walker's velocity alone, all at once).
    priority : (N,) float, optional
        Right of way between deciding walkers: of two, the one of higher priority ignores the
        other, which takes the whole avoidance; of two of equal priority going the same way
        (preferred velocities within 60 degrees) the one ahead ignores the one behind. Without
        it every pair shares the avoidance (RVO2).

    Returns
    -------
    OrcaResult
    """
    pos = np.asarray(positions, float).reshape(-1, 2)
    n = len(pos)
    vel = np.asarray(velocities, float).reshape(n, 2)
    pref = np.asarray(preferred, float).reshape(n, 2)
    radius = np.broadcast_to(np.asarray(radii, float), (n,)).copy()
    vmax = np.broadcast_to(np.asarray(max_speeds, float), (n,)).copy()
    dec = np.ones(n, bool) if deciding is None else np.asarray(deciding, bool).reshape(n)
    given = pref
    # keep right: turn the preferred velocity by a fixed small angle to the walker's right
    # ((dx, dz) -> (-dz, dx) is a quarter turn to the right, docs/conventions.md)
    c, s = np.cos(params.keep_right), np.sin(params.keep_right)
    pref = c * pref + s * np.stack([-pref[:, 1], pref[:, 0]], axis=-1)

    nb = neighbours(pos, params.max_neighbours, params.neighbour_m)
    prio = None if priority is None else np.asarray(priority, float).reshape(n)
    ap, ad, av = _agent_lines(pos, vel, radius, dec, nb, params, reciprocal, prio, pref)
    op, od, ov = _obstacle_lines(pos, radius, dec, obstacles, params, vmax)
    P = np.concatenate([op, ap], axis=1)
    D = np.concatenate([od, ad], axis=1)
    V = np.concatenate([ov, av], axis=1)
    n_obst = op.shape[1]

    hit = av & (_det(ad, ap - given[:, None]) > 0.0)
    unhindered = dec & ~hit.any(axis=1)
    out = vel.copy()
    feasible = np.ones(n, bool)
    rows = np.flatnonzero(dec)
    if len(rows):
        result, fail = _lp2(P, D, V, vmax, pref, False, rows)
        bad = fail < P.shape[1]
        if bad.any():
            result[bad] = _lp3(P, D, V, n_obst, fail[bad], vmax, result[bad], rows[bad])
        out[rows] = result
        feasible[rows] = ~bad
    return OrcaResult(out, feasible, nb, P, D, V, n_obst, unhindered)
