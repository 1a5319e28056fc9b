"""The vectorised solver, :func:`solve_reach_batch`: N goals at once (seed 4.3.6, i to vii)."""

from __future__ import annotations

import numpy as np

from bas.figure import Figure
from bas.reach._chain import ArmChain, ReachBatch, _joint2world, _tip_forward
from bas.reach._solve import (
    _HAND_GRIDS,
    _X_STEP_DEG,
    _as_current,
    _into_limits,
    _refine,
    _select,
    _x_candidates,
)

_REFINE_SEEDS = 8
_X_CHUNK = 6  # wing candidates evaluated together, at least
_X_AMORTISE = 20_000  # ... or enough for about this many candidates at once
_CHUNK = 200_000  # candidates evaluated at once (each carries ~20 float64 temporaries)


def solve_reach_batch(
    figure: Figure,
    parent2world: np.ndarray,
    goals_world: np.ndarray,
    side: str = "r",
    current_angles=None,
    *,
    tool=None,
    wing_max_deg: float = 45.0,
    hand: str = "free",
    hand_angles: np.ndarray | None = None,
    x_step_deg: float = _X_STEP_DEG,
) -> ReachBatch:
    """Solve the arm reach for N goals at once (vectorised :func:`solve_reach`).

    Parameters
    ----------
    figure : Figure
    parent2world : (4, 4) or (N, 4, 4) float64
        World pose of the arm's parent limb (``r_shoulder``/``l_shoulder``) for each goal.
    goals_world : (N, 3) float64
        Goal points in the world, metres.
    side : "r"/"right" or "l"/"left"
    current_angles : (L, 3) or (N, L, 3) degrees (an actor's ``angles``), (6,)/(N, 6) in
        :func:`arm_dofs` order, a dict of (limb, axis) -> deg, or None for the rest pose.
        The current arm X is the preferred wing; the current hand angles are tried first.
    tool : (3,) float, optional
        The point of the hand's frame to put on the goal (default: the hand's tip). A held
        object's point (``inv(hand2world) @ point``) makes it the end effector (seed 4.2.1).
    wing_max_deg : float
        The widest "open wing" (arm abduction) kept as it is; a wider one is closed to this
        (step ii's heuristic) before the search.
    hand : "free" or "keep"
        "keep" tries only the current hand angles (or ``hand_angles``).
    hand_angles : (2,) or (N, 2) degrees, optional
        Hand X/Z to use instead of the current ones.
    x_step_deg : float
        Grid step of the wing search.

    Returns
    -------
    ReachBatch

    Raises
    ------
    ValueError
        Bad side, shapes, or an arm that is not the seed's.
    """
    chain = ArmChain.from_figure(figure, side)
    goals = np.asarray(goals_world, dtype=float).reshape(-1, 3)
    n = len(goals)
    p2w = np.asarray(parent2world, dtype=float)
    if p2w.shape not in ((4, 4), (n, 4, 4)):
        raise ValueError(f"parent2world must be (4, 4) or ({n}, 4, 4), got {p2w.shape}")
    if hand not in ("free", "keep"):
        raise ValueError(f"hand must be 'free' or 'keep', got {hand!r}")
    tool = chain.hand_tip if tool is None else np.asarray(tool, dtype=float).reshape(3)
    j2w = np.broadcast_to(_joint2world(chain, p2w), (n, 4, 4))
    rj = j2w[:, :3, :3]
    g = np.einsum("nji,nj->ni", rj, goals - j2w[:, :3, 3])  # the goal in the joint frame
    cur = _as_current(chain, current_angles, n)
    lim = chain.limits
    # ii. the preferred wing: where it is, closed to wing_max_deg when opened wider.
    abd = chain.abduction_sign * np.clip(cur[:, 0], *lim[0])
    x_pref = chain.abduction_sign * np.minimum(abd, wing_max_deg)
    x_pref = np.clip(x_pref, *lim[0])
    h_cur = (
        cur[:, 4:6]
        if hand_angles is None
        else np.broadcast_to(np.asarray(hand_angles, dtype=float), (n, 2))
    )
    h_cur = np.clip(h_cur, lim[4:6, 0], lim[4:6, 1])
    first_hands = h_cur[:, None] if hand == "keep" else np.stack([h_cur, np.zeros_like(h_cur)], 1)
    ry = rj[:, 1, :]

    # i. reachability against the workspace (the stretched arm, the most folded one).
    dist = np.linalg.norm(g, axis=1)
    reach = chain.stretched_length(tool)
    beyond = dist > reach + 1e-9
    angles = np.full((n, 6), np.nan)
    least_excess = np.full(n, np.inf)
    least_angles = np.full((n, 6), np.nan)
    pending = np.flatnonzero(~beyond)

    # ii-vii with the preferred wing and hand; then other wings (nearest first); then other
    # hand angles; then a search between the grid points.
    def stages():
        yield x_pref[:, None], first_hands
        xs = _x_candidates(chain, x_pref, x_step_deg)
        yield xs, first_hands
        if hand == "free":
            for hg in _HAND_GRIDS:
                yield xs, np.concatenate([first_hands, np.broadcast_to(hg, (n,) + hg.shape)], 1)

    last = None
    for xa, hands in stages() if pending.size else ():
        last = xa, hands
        # The wings in order of preference, a few at a time: the nearest wing that reaches
        # wins, so the farther ones need not be computed. And about _CHUNK candidates at once.
        # (enough wings at once to amortise numpy's per-call cost when few goals are left)
        x_chunk = max(_X_CHUNK, -(-_X_AMORTISE // (4 * hands.shape[1] * pending.size)))
        for x0 in range(0, xa.shape[1], x_chunk):
            xc = xa[:, x0 : x0 + x_chunk]
            per_goal = 4 * xc.shape[1] * hands.shape[1]
            size = max(1, _CHUNK // per_goal)
            solved = np.zeros(pending.size, dtype=bool)
            for k in range(0, pending.size, size):
                idx = pending[k : k + size]
                out, found, lex, lang = _select(chain, g[idx], xc[idx], hands[idx], tool, ry[idx])
                angles[idx[found]] = out[found]
                better = lex < least_excess[idx]
                least_excess[idx[better]] = lex[better]
                least_angles[idx[better]] = lang[better]
                solved[k : k + size] = found
            pending = pending[~solved]
            if pending.size == 0:
                break
        if pending.size == 0:
            break
    pending = pending[np.isfinite(least_excess[pending])]
    if pending.size and hand == "free":
        # Start from the few least-violating configurations of the last grid.
        k = _REFINE_SEEDS
        xa, hands = last
        _, _, lex, lang = _select(
            chain, g[pending], xa[pending], hands[pending], tool, ry[pending], seeds=k
        )
        k = lex.shape[1]
        rep = np.repeat(pending, k)
        out, found = _refine(
            chain,
            g[rep],
            tool,
            ry[rep],
            lang.reshape(-1, 6)[:, [0, 4, 5]],
            lex.reshape(-1).copy(),
            (x_step_deg / 2, 2.5, 5.0),
        )
        for j in np.flatnonzero(found)[::-1]:  # the best seed wins: write it last
            angles[rep[j]] = out[j]

    ok = ~np.isnan(angles[:, 0])
    fk = _tip_forward(chain, j2w, np.where(ok[:, None], angles, 0.0), tool)
    err = np.where(ok, np.linalg.norm(fk["tip"] - goals, axis=1), np.inf)
    ok &= err <= 1e-6
    reasons = [""] * n
    names = [f"{l} {a}" for l, a in chain.dofs]
    for i in np.flatnonzero(~ok):
        if beyond[i]:
            reasons[i] = (
                f"unreachable: the goal is {dist[i]:.3f} m from the {chain.side}_arm "
                f"joint, beyond the fully stretched arm ({reach:.3f} m)"
            )
        elif not np.isfinite(least_excess[i]):
            reasons[i] = (
                f"unreachable: the goal is {dist[i]:.3f} m from the {chain.side}_arm "
                "joint, too close for the elbow to fold that far within its limits"
            )
        elif not np.isnan(angles[i, 0]):
            reasons[i] = f"internal error: tool point {err[i]:.2e} m off the goal"
        else:
            la = least_angles[i]
            _, exc = _into_limits(la, lim[:, 0], lim[:, 1])
            k = int(np.argmax(exc))
            reasons[i] = (
                f"unreachable within the joint limits: the closest configuration "
                f"needs {names[k]} = {la[k]:.1f} deg, outside "
                f"[{lim[k, 0]:g}, {lim[k, 1]:g}]"
            )
    return ReachBatch(
        ok,
        angles,
        err,
        tuple(reasons),
        np.where(ok[:, None], fk["elbow"], np.nan),
        np.where(ok[:, None], fk["tip"], np.nan),
        chain.dofs,
    )
