"""One goal, :func:`solve_reach`, with the optional alignment of a hand axis with a world
direction (:func:`hand_angles_aligning`)."""

from __future__ import annotations

import numpy as np

from bas.figure import Figure
from bas.geometry import rotations3_x, rotations3_z, turn_vectors
from bas.reach._batch import solve_reach_batch
from bas.reach._chain import ArmChain, ReachSolution, _joint2world, arm_forward
from bas.reach._solve import (
    _HAND_GRIDS,
    _LIMIT_TOL_DEG,
    _X_STEP_DEG,
    _candidates,
    _into_limits,
    _trig_roots,
    _x_candidates,
)


def hand_angles_aligning(chain: ArmChain, biceps2world: np.ndarray, axis_hand, axis_world):
    """Hand X/Z (degrees, within limits) that turn ``axis_hand`` (a direction in the hand's
    frame) closest to ``axis_world``, given the forearm's world pose.

    Solves ``Rb @ Rx(hx) @ Rz(hz) @ u = v`` analytically: Rz keeps u's z, which fixes hx by
    ``v_z cos hx - v_y sin hx = u_z`` (v in the biceps frame), then hz turns the rest.

    Returns
    -------
    (2,) float64 degrees, and the angle left between the two axes in degrees.
    """
    u = np.asarray(axis_hand, dtype=float)
    u = u / np.linalg.norm(u)
    v = biceps2world[:3, :3].T @ (np.asarray(axis_world, dtype=float) / np.linalg.norm(axis_world))
    roots, real = _trig_roots(np.array(v[2]), np.array(-v[1]), np.array(u[2]))
    cands = list(roots) if real.all() else [np.arctan2(-v[1], v[2])]
    lim = chain.limits[4:6]
    best, best_err = np.zeros(2), np.inf
    for hx in cands:
        hx_deg = float(np.clip(_into_limits(np.degrees(hx), -180.0, 180.0)[0], *lim[0]))
        r = rotations3_x(hx_deg).T @ v
        hz = np.arctan2(r[1], r[0]) - np.arctan2(u[1], u[0])
        hz_deg = float(np.clip(_into_limits(np.degrees(hz), -180.0, 180.0)[0], *lim[1]))
        got = rotations3_x(hx_deg) @ rotations3_z(hz_deg) @ u
        err = float(np.degrees(np.arccos(np.clip(got @ v, -1.0, 1.0))))
        if err < best_err:
            best, best_err = np.array([hx_deg, hz_deg]), err
    return best, best_err


def solve_reach(
    figure: Figure,
    parent2world: np.ndarray,
    goal_world,
    side: str = "r",
    current_angles=None,
    *,
    tool=None,
    align=None,
    wing_max_deg: float = 45.0,
    hand: str = "free",
    align_iterations: int = 8,
) -> ReachSolution:
    """Put the hand's tip (or ``tool``) of one arm on a goal point (seed 4.3.6, i to vii).

    Parameters
    ----------
    figure : Figure
    parent2world : (4, 4) float64
        World pose of the arm's parent limb (``r_shoulder`` for the right arm), e.g.
        ``actor.limb2world("r_shoulder")``.
    goal_world : (3,) float
        The goal, world metres.
    side : "r"/"right" or "l"/"left"
    current_angles : optional
        The actor's angles (L, 3) degrees, or see :func:`solve_reach_batch`.
    tool : (3,) float, optional
        The point of the hand's frame to put on the goal (default: the hand's tip).
    align : pair of (3,) float, optional
        ``(axis_in_hand, axis_in_world)``: choose the hand's X/Z so that this hand direction
        points as near the world direction as the limits allow, e.g. a held glass's up axis
        and world +Y to carry it upright. Position always comes first.
    wing_max_deg, hand : see :func:`solve_reach_batch`.
    align_iterations : int
        Rounds of (hand angles from the forearm, then the arm for those hand angles).

    Returns
    -------
    ReachSolution
        ``ok=False`` with a reason when the goal is unreachable (never silently approximated);
        :meth:`ReachSolution.require` raises :class:`UnreachableGoal` then.
    """
    chain = ArmChain.from_figure(figure, side)
    p2w = np.asarray(parent2world, dtype=float)
    goal = np.asarray(goal_world, dtype=float).reshape(1, 3)
    batch = solve_reach_batch(
        figure, p2w, goal, side, current_angles, tool=tool, wing_max_deg=wing_max_deg, hand=hand
    )
    sol = batch.solution(0)
    if align is None or not sol.ok:
        return sol
    axis_hand, axis_world = (np.asarray(v, dtype=float) for v in align)
    vec = batch.angles[0]
    best, best_err = sol, _align_error(chain, p2w, vec, axis_hand, axis_world)
    # Of every analytic configuration on the wing and hand grids, start from the one whose
    # hand is best aligned (a little preference for keeping the wing), then refine.
    if hand == "free":
        cand = _best_aligned(chain, p2w, goal[0], tool, axis_hand, axis_world, vec)
        if cand is not None:
            b = solve_reach_batch(
                figure, p2w, goal, side, cand, tool=tool, hand="keep", wing_max_deg=180.0
            )
            if b.ok[0]:
                err = _align_error(chain, p2w, b.angles[0], axis_hand, axis_world)
                if err < best_err:
                    vec, best, best_err = b.angles[0], b.solution(0), err
    for _ in range(int(align_iterations)):
        fk = arm_forward(chain, p2w, vec)
        h, _ = hand_angles_aligning(chain, fk["biceps"], axis_hand, axis_world)
        # Move the hand towards the aligning angles, less far when the arm cannot follow.
        moved = False
        for frac in (1.0, 0.5, 0.25, 0.125):
            cur = vec.copy()
            cur[4:6] = vec[4:6] + frac * (h - vec[4:6])
            b = solve_reach_batch(
                figure, p2w, goal, side, cur, tool=tool, hand="keep", wing_max_deg=180.0
            )
            if not b.ok[0]:
                continue
            err = _align_error(chain, p2w, b.angles[0], axis_hand, axis_world)
            if err < best_err - 1e-9:
                vec, moved = b.angles[0], True
                best, best_err = b.solution(0), err
                break
        if not moved or best_err < 1e-6:
            break
    return ReachSolution(
        best.ok,
        best.angles,
        best.reason,
        best.tip_error_m,
        best.elbow_world,
        best.tip_world,
        float(best_err),
    )


def _align_error(chain, p2w, vec, axis_hand, axis_world) -> float:
    hand = arm_forward(chain, p2w, vec)["hand"]
    a = hand[:3, :3] @ (axis_hand / np.linalg.norm(axis_hand))
    b = axis_world / np.linalg.norm(axis_world)
    return float(np.degrees(np.arccos(np.clip(a @ b, -1.0, 1.0))))


def _best_aligned(chain, p2w, goal, tool, axis_hand, axis_world, start):
    """The grid configuration (6,) reaching ``goal`` whose hand turns ``axis_hand`` nearest to
    ``axis_world`` (degrees of misalignment + 0.02 per degree of wing change), or None.

    The hand axis in the joint frame is ``Rx(a0) Ry(a1) Rz(a2) Rz(a3) Rx(a4) Rz(a5) u``; its
    cosine with ``v`` is ``(Ry(a1) Rz(a2) w) . (Rx(a0)^T v)`` with ``w = Rz(a3) Rx(a4) Rz(a5)
    u``, which depends on the hand candidate and elbow root only, and ``Rx(a0)^T v`` on the wing
    only: just the arm's Y and Z are turned per configuration."""
    tool = chain.hand_tip if tool is None else np.asarray(tool, dtype=float).reshape(3)
    j2w = _joint2world(chain, p2w)
    g = (j2w[:3, :3].T @ (goal - j2w[:3, 3]))[None]
    xs = _x_candidates(chain, np.array([start[0]]), _X_STEP_DEG)
    hands = np.concatenate([start[None, 4:6], np.zeros((1, 2)), _HAND_GRIDS[-1]])[None]
    ang, excess, _ = _candidates(chain, g, xs, hands, tool)
    ang = ang[0]  # (KX, KH, 2, 2, 6)
    ix, ih, ie, ic = np.nonzero(excess[0] <= _LIMIT_TOL_DEG)
    if len(ix) == 0:
        return None
    u = axis_hand / np.linalg.norm(axis_hand)
    v = j2w[:3, :3].T @ (axis_world / np.linalg.norm(axis_world))  # in the joint frame
    axis = ["XYZ".index(a) for _, a in chain.dofs]  # what each arm DOF turns about
    w = turn_vectors(axis[5], ang[0, :, 0, 0, 5], u)  # (KH, 3)
    w = turn_vectors(axis[4], ang[0, :, 0, 0, 4], w)
    w = turn_vectors(axis[3], ang[0, :, :, 0, 3], w[:, None])  # (KH, 2, 3)
    v0 = turn_vectors(axis[0], -ang[:, 0, 0, 0, 0], v)  # (KX, 3)
    sel = ang[ix, ih, ie, ic]  # (M, 6), the feasible configurations in grid order
    w = turn_vectors(axis[1], sel[:, 1], turn_vectors(axis[2], sel[:, 2], w[ih, ie]))
    cos = np.clip(np.einsum("mi,mi->m", w, v0[ix]), -1.0, 1.0)
    cost = np.degrees(np.arccos(cos)) + 0.02 * np.abs(sel[:, 0] - start[0])
    return sel[int(np.argmin(cost))]
