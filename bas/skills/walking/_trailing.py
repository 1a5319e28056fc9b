"""The pre-swing solve of a swing with human phases (:mod:`._phases`): the trailing leg keeps
its toe on the floor where it is at heel strike while the body moves on over the landing heel."""

from __future__ import annotations

import numpy as np

from bas.geometry import rigid_inverses
from bas.skeleton import local_poses
from bas.skills.walking._chains import chain_poses, tiled


def solve_trailing(figure, lg, a: np.ndarray, s: str, w: str, ic: int, n: int) -> None:
    """Frames ``ic + 1 .. n``: the trailing leg's femur X, Y, Z, tibia Z, foot X, Z solved so
    that its toe keeps the pose it has at ``ic`` (Newton's method with a forward-difference
    Jacobian, to 1e-12 m), the body placed by the landing heel, fixed from ``ic``.

    Each frame starts from the last frame's solution (or the strike's pose). Within a frame
    only the limbs the unknowns move (femur to foot) are posed again per step, the chain's
    products above them (body to hip) and below them (the toe) made once: the same products
    as the whole chain's (:func:`chain_poses`), in the same order."""
    heel_c, toe_c = lg.chain[w]["heel"], lg.chain[s]["toe"]
    cols = [
        lg.col(f"{s}_femur", "X"),
        lg.col(f"{s}_femur", "Y"),
        lg.col(f"{s}_femur", "Z"),
        lg.col(f"{s}_tibia", "Z"),
        lg.col(f"{s}_foot", "X"),
        lg.col(f"{s}_foot", "Z"),
    ]
    ri = np.array([c[0] for c in cols])
    ci = np.array([c[1] for c in cols])
    # the chain's limbs the unknowns move: toe_c[lo:hi]; above them and below them, fixed
    at = [toe_c.index(int(r)) for r in ri]
    lo, hi = min(at), max(at) + 1
    moving = np.array(toe_c[lo:hi])
    mi = np.array(at) - lo  # each unknown's row among the moving limbs
    trials = np.arange(1, 7)
    limbs = np.tile(moving, 7)  # the moving limbs of the seven trials
    h = 1e-6
    # world = W_heel @ inv(rel_heel) @ rel: take the floor frame at ic as the reference
    heel_ic = chain_poses(figure, heel_c, a[ic])
    toe_ic = chain_poses(figure, toe_c, a[ic])
    heel2ic = rigid_inverses(heel_ic)
    # what does not depend on the unknowns, for every frame at once (the same products per
    # frame: the heel's chain holds none of them, and frame k's unknowns are written only
    # after its own solve): the toe's target in frame k's floor frame, inv(base_k) @ base_ic
    # @ toe_ic, where base_k = heel_world @ inv(rel_heel_k) and base_ic is the identity; the
    # local poses of the toe's chain
    frames = a[ic + 1 : n + 1]
    targets = chain_poses(figure, heel_c, frames) @ heel2ic @ toe_ic
    fixed_all = local_poses(
        figure, frames[:, toe_c].reshape(-1, 3), tiled(toe_c, len(frames))
    ).reshape(len(frames), len(toe_c), 4, 4)
    above_all = fixed_all[:, 0] if lo > 0 else None
    for j in range(1, lo):
        above_all = above_all @ fixed_all[:, j]
    for k in range(ic + 1, n + 1):
        pose = a[k]
        target = targets[k - ic - 1]
        fixed = fixed_all[k - ic - 1]
        above = None if above_all is None else above_all[k - ic - 1]
        q = a[k - 1, ri, ci].copy()  # from the last frame's solution (or the strike's pose)
        start = np.repeat(pose[moving][None], 7, axis=0)
        for _ in range(12):
            ang = start.copy()
            ang[:, mi, ci] = q
            ang[trials, mi, ci] += h
            loc = local_poses(figure, ang.reshape(-1, 3), limbs).reshape(7, len(moving), 4, 4)
            m = loc[:, 0] if above is None else above @ loc[:, 0]
            for j in range(1, len(moving)):
                m = m @ loc[:, j]
            for j in range(hi, len(toe_c)):
                m = m @ fixed[j]
            err = _pose_error(m, target)  # (7, 6)
            e0 = err[0]
            if np.abs(e0).max() < 1e-13:
                break
            jac = (err[1:] - e0).T / h  # (6, 6)
            q = q - np.linalg.solve(jac, e0)
        a[k, ri, ci] = q


def _pose_error(m: np.ndarray, target: np.ndarray) -> np.ndarray:
    """Position and small-rotation error of poses ``m`` (..., 4, 4) from ``target`` (4, 4):
    (..., 6), metres and radians."""
    dp = m[..., :3, 3] - target[:3, 3]
    r = np.swapaxes(target[:3, :3], -1, -2) @ m[..., :3, :3]
    dr = 0.5 * (r[..., _SKEW_I, _SKEW_J] - r[..., _SKEW_J, _SKEW_I])  # (r32 - r23, ...) / 2
    return np.concatenate([dp, dr], axis=-1)


_SKEW_I, _SKEW_J = np.array([2, 0, 1]), np.array([1, 2, 0])
