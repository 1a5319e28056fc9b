"""The analytic solution (seed 4.3.6, steps iii to vii): every configuration the geometry
gives for a set of wing and hand candidates, the choice among them, and the pattern search for
the goals the grids miss."""

from __future__ import annotations

import numpy as np

from bas.reach._chain import ArmChain, _readonly

_LIMIT_TOL_DEG = 1e-7
_X_STEP_DEG = 5.0
# Hand X/Z grids (degrees) tried after the straight and current hand, coarse then fine: the
# configurations that reach a goal near the limits of arm Z and the elbow can be a band only
# a few degrees wide in hand Z.
_HAND_GRID_AXES = (
    ((-30.0, -15.0, 0.0, 15.0, 30.0), tuple(np.arange(-70.0, 71.0, 17.5))),
    ((-30.0, -15.0, 0.0, 15.0, 30.0), tuple(np.arange(-70.0, 71.0, 5.0))),
)


def _trig_roots(a, b, k):
    """Both solutions x of ``a cos x + b sin x = k`` (radians, a last axis of 2) and whether
    they are real (a last axis of 1). With ``a = b = 0`` only ``k = 0`` is solvable (any x)."""
    r = np.hypot(a, b)
    c = k / np.maximum(r, 1e-12)
    d = np.arccos(np.minimum(np.maximum(c, -1.0), 1.0))[..., None]
    phi = np.arctan2(b, a)[..., None]
    return phi + _PM * d, (np.abs(c) <= 1.0 + 1e-9)[..., None]


_PM = np.array([-1.0, 1.0])
_PM.flags.writeable = False


def _into_limits(x_deg, lo, hi):
    """Represent angles (any turn) inside [lo, hi] where possible; returns (angle, excess),
    excess being the circular distance to the interval in degrees (0 when inside)."""
    lo = np.where(np.isfinite(lo), lo, -180.0)
    span = np.where(np.isfinite(hi), hi, lo + 360.0)
    x = lo + np.mod(x_deg - lo, 360.0)
    over = x - span
    excess = np.where(over <= 0.0, 0.0, np.minimum(over, lo + 360.0 - x))
    # Prefer the in-range neighbour below lo when that is nearer (x just under lo wraps high).
    x = np.where((over > 0.0) & (lo + 360.0 - x < over), x - 360.0, x)
    return x, excess


def _candidates(chain: ArmChain, g, xa_deg, hands_deg, tool, joint_rot_y=None):
    """Every analytic configuration for goals ``g`` (N, 3) in the arm's joint frame.

    Parameters
    ----------
    xa_deg : (N, KX) arm X candidates; hands_deg : (N, KH, 2) hand X/Z candidates.
    joint_rot_y : (N, 3), optional
        The world-Y row of the joint frame's rotation, for the elbow's height (None: not
        computed).

    Returns
    -------
    angles (N, KX, KH, 2, 2, 6) deg, excess (same shape without 6) deg (inf: no real root),
    elbow_y (N, KX, KH, 2, 2) world height of the elbow above the shoulder joint (None without
    ``joint_rot_y``).

    Arm X and the hand angles are the candidates themselves and the elbow depends on the hand
    candidate only, so each angle is brought into its limits at the shape it has (the arm's Y
    and Z alone vary over every configuration) and broadcast afterwards.
    """
    ob, oh = chain.elbow, chain.wrist
    lim = chain.limits
    hx, hz = np.radians(hands_deg[..., 0]), np.radians(hands_deg[..., 1])
    # iv. the segment elbow -> tool point in the biceps frame: w = o_h + Rx(hx) Rz(hz) tool.
    ch, sh = np.cos(hz), np.sin(hz)
    tx, ty, tz = tool
    ux, uy, uz = tx * ch - ty * sh, tx * sh + ty * ch, tz  # Rz(hz) tool
    cx, sx = np.cos(hx), np.sin(hx)
    wx, wy, wz = oh[0] + ux, oh[1] + uy * cx - uz * sx, oh[2] + uy * sx + uz * cx  # (N, KH)
    # vii. the elbow from the triangle: |o_b + Rz(e) w|^2 = |g|^2 is a cos e + b sin e = k.
    gg = np.einsum("ni,ni->n", g, g)[:, None]
    ww = wx * wx + wy * wy + wz * wz
    a = ob[0] * wx + ob[1] * wy
    b = ob[1] * wx - ob[0] * wy
    k = 0.5 * (gg - ob @ ob - ww) - ob[2] * wz
    e, e_real = _trig_roots(a, b, k)  # (N, KH, 2)
    ce, se = np.cos(e), np.sin(e)
    wx_, wy_, wz_ = wx[..., None], wy[..., None], wz[..., None]
    px = ob[0] + wx_ * ce - wy_ * se  # the tool point in the arm frame, (N, KH, 2)
    py = ob[1] + wx_ * se + wy_ * ce
    pz = ob[2] + wz_  # (N, KH, 1): Rz(e) keeps z
    # iii. the goal in the frame of the arm after its X rotation (g1 = Rx(a)^T g).
    xa = np.radians(xa_deg)
    ca, sa = np.cos(xa), np.sin(xa)  # (N, KX)
    g1x = g[:, 0:1]  # (N, 1)
    g1y = ca * g[:, 1:2] + sa * g[:, 2:3]
    g1z = -sa * g[:, 1:2] + ca * g[:, 2:3]
    # vi. arm Z: the tool point's height along the arm's Y axis equals the goal's
    # (px sin c + py cos c = g1y): the two circle intersections.
    P = (slice(None), None, slice(None), slice(None))  # (N, 1, KH, 2)
    G = (slice(None), slice(None), None, None)  # (N, KX, 1, 1)
    c, c_real = _trig_roots(py[P], px[P], g1y[G])  # (N, KX, KH, 2, 2)
    cc, sc = np.cos(c), np.sin(c)
    qx = px[P][..., None] * cc - py[P][..., None] * sc
    qz = pz[P][..., None]
    # v. arm Y: turn about the arm's long axis so the tool point comes into the plane of the
    # arm and the goal (Ry maps (qx, qz) onto (g1x, g1z)).
    by = np.arctan2(g1x[G][..., None], g1z[G][..., None]) - np.arctan2(qx, qz)
    # Each angle into its limits at its own shape; the excess is their sum, in DOF order.
    x0, ex0 = _into_limits(xa_deg, lim[0, 0], lim[0, 1])  # (N, KX)
    x1, ex1 = _into_limits(np.degrees(by), lim[1, 0], lim[1, 1])  # (N, KX, KH, 2, 2)
    x2, ex2 = _into_limits(np.degrees(c), lim[2, 0], lim[2, 1])
    x3, ex3 = _into_limits(np.degrees(e), lim[3, 0], lim[3, 1])  # (N, KH, 2)
    x4, ex4 = _into_limits(hands_deg[..., 0], lim[4, 0], lim[4, 1])  # (N, KH)
    x5, ex5 = _into_limits(hands_deg[..., 1], lim[5, 0], lim[5, 1])
    X = (slice(None), slice(None), None, None, None)  # (N, KX, 1, 1, 1)
    E = (slice(None), None, slice(None), slice(None), None)  # (N, 1, KH, 2, 1)
    H = (slice(None), None, slice(None), None, None)  # (N, 1, KH, 1, 1)
    ang = np.empty(c.shape + (6,))
    ang[..., 0] = x0[X]
    ang[..., 1] = x1
    ang[..., 2] = x2
    ang[..., 3] = x3[E]
    ang[..., 4] = x4[H]
    ang[..., 5] = x5[H]
    excess = ex0[X] + ex1 + ex2 + ex3[E] + ex4[H] + ex5[H]  # degrees outside the limits
    real = e_real[P][..., None] & c_real
    excess = np.where(real, excess, np.inf)
    if joint_rot_y is None:
        return ang, excess, None
    # The elbow's world height above the shoulder joint: R_joint Rx Ry Rz o_b.
    ex = ob[0] * cc - ob[1] * sc
    ey = ob[0] * sc + ob[1] * cc
    ez = ob[2]
    cb, sb = np.cos(by), np.sin(by)
    ex, ez = ex * cb + ez * sb, -ex * sb + ez * cb
    ca_, sa_ = ca[G][..., None], sa[G][..., None]
    ey, ez = ey * ca_ - ez * sa_, ey * sa_ + ez * ca_
    ry = joint_rot_y[:, None, None, None, None, :]
    elbow_y = ry[..., 0] * ex + ry[..., 1] * ey + ry[..., 2] * ez
    return ang, excess, elbow_y


def _x_candidates(chain: ArmChain, x_pref: np.ndarray, step_deg: float) -> np.ndarray:
    """Arm X candidates (N, KX): the preferred wing first, then the grid over the limits in
    order of distance from it (Korein: change q_1 only as much as necessary)."""
    lo, hi = chain.limits[0]
    grid = np.arange(np.ceil(lo / step_deg) * step_deg, hi + 1e-9, step_deg)
    grid = np.unique(np.concatenate([grid, [lo, hi]]))
    d = np.abs(grid[None, :] - x_pref[:, None])
    order = np.argsort(d, axis=1, kind="stable")
    return np.concatenate([x_pref[:, None], grid[order]], axis=1)


def _hand_grid(axes) -> np.ndarray:
    hx, hz = np.meshgrid(*axes, indexing="ij")
    g = np.stack([hx.ravel(), hz.ravel()], -1)
    return _readonly(g[np.argsort(np.abs(g).sum(1), kind="stable")])


_HAND_GRIDS = tuple(_hand_grid(a) for a in _HAND_GRID_AXES)


def _as_current(chain: ArmChain, current, n: int) -> np.ndarray:
    """Current arm angles (N, 6) degrees from a figure-shaped (L, 3)/(N, L, 3) array, a
    (6,)/(N, 6) vector, a dict of (limb, axis) -> deg, or None (rest)."""
    if current is None:
        return np.zeros((n, 6))
    if isinstance(current, dict):
        return np.broadcast_to(
            np.array([float(current.get(d, 0.0)) for d in chain.dofs]), (n, 6)
        ).copy()
    c = np.asarray(current, dtype=float)
    if c.shape[-1] == 6 and c.ndim <= 2:
        return np.broadcast_to(c, (n, 6)).copy()
    arm, bic, hand = chain.limbs
    v = np.stack(
        [
            c[..., arm, 0],
            c[..., arm, 1],
            c[..., arm, 2],
            c[..., bic, 2],
            c[..., hand, 0],
            c[..., hand, 2],
        ],
        -1,
    )
    return np.broadcast_to(v, (n, 6)).copy()


def _select(chain, g, xa, hands, tool, ry, seeds=1):
    """The best feasible configuration per goal of the candidate sets (see
    :func:`_candidates`; NaN where none), and the least-violating candidate (its limit excess
    in degrees and its angles; with ``seeds`` > 1 the that many best, (n, seeds[, 6])), which
    the refinement starts from."""
    ang, excess, elbow_y = _candidates(chain, g, xa, hands, tool, ry)
    n, kx, kh = ang.shape[:3]
    feasible = excess <= _LIMIT_TOL_DEG
    # Preference: the nearest wing (X index), then the hand candidate, then the lower elbow
    # (the "lower" circle intersection of step vi; elbow_y is within +-0.3 m).
    ix = np.arange(kx)[None, :, None, None, None]
    ih = np.arange(kh)[None, None, :, None, None]
    cost = np.where(feasible, ix * 100.0 + ih * 1.0 + 0.5 * elbow_y, np.inf).reshape(n, -1)
    best = np.argmin(cost, axis=1)
    flat = ang.reshape(n, -1, 6)
    rows = np.arange(n)
    found = np.isfinite(cost[rows, best])
    out = np.where(found[:, None], flat[rows, best], np.nan)
    ex = excess.reshape(n, -1)
    if seeds == 1:
        least = np.argmin(ex, axis=1)
        return out, found, ex[rows, least], flat[rows, least]
    least = np.argsort(ex, axis=1)[:, :seeds]
    return out, found, np.take_along_axis(ex, least, 1), flat[rows[:, None], least]


_OFFSETS3 = np.array([0.0, -1.0, 1.0])
_OFFSETS_HAND = _readonly(
    np.stack(np.meshgrid(_OFFSETS3, _OFFSETS3, indexing="ij"), -1).reshape(-1, 2)
)


def _refine(chain, g, tool, ry, params, excess, step, iterations=40):
    """Pattern search over the three free parameters (wing X, hand X, hand Z) for goals the
    grids missed: every probe is an exact analytic configuration, and the search minimises its
    largest limit excess until one is within the limits. Returns (angles, found)."""
    n = len(g)
    lim = chain.limits
    d = np.broadcast_to(np.asarray(step, dtype=float), (n, 3)).copy()
    angles = np.full((n, 6), np.nan)
    todo = np.arange(n)
    for _ in range(iterations):
        if todo.size == 0:
            break
        p = params[todo]
        xa = np.clip(p[:, 0:1] + d[todo, 0:1] * _OFFSETS3, *lim[0])
        hands = p[:, None, 1:3] + d[todo, None, 1:3] * _OFFSETS_HAND
        hands = np.clip(hands, lim[4:6, 0], lim[4:6, 1])
        out, found, lex, lang = _select(chain, g[todo], xa, hands, tool, ry[todo])
        angles[todo[found]] = out[found]
        better = lex < excess[todo] - 1e-12
        params[todo[better]] = lang[better][:, [0, 4, 5]]
        excess[todo[better]] = lex[better]
        d[todo[~better]] *= 0.5
        keep = ~found & (d[todo].max(1) > 1e-3)
        todo = todo[keep]
    return angles, ~np.isnan(angles[:, 0])
