"""Turns in place on the ball of the support foot (issue 19; docs/walking.md "Turning in
place"), with the seed's operators: ``fix`` on the ball, ``pivot`` about it.

A turn in place of swing leg ``w`` by ``T`` degrees (``s`` supports) lasts ``N = 3 * S``
frames (``S`` the stage):

=========  ================================================  ===============================
frames     support leg ``s``                                 swing leg ``w``
=========  ================================================  ===============================
0          ``fix`` of the toe: the ball (its joint) held     (picked up if on its toe)
0 .. S     the heel rises ``BALL_HEEL_RISE_DEG`` about the   lifted (the compass swing's
           ball (toe Z); ``pivot`` of the toe's Y to ``-T``:  stage 1)
           the foot turns ``T`` about the vertical through
           the ball, the toes held; the body turns ``T``
           about its own vertical, over the rest point ``C``
S .. 2S    on the ball, held                                 put down beside: the stance
                                                             about ``C``, the new heading
2S         (the weight passes)                               ``fix`` of the foot
2S .. N    rolls off the ball, lifted under the body         holds the body over ``C``
=========  ================================================  ===============================

``C`` is the rest point over the support foot when the turn starts (the body's floor point
with the feet together). Every frame to ``2S`` the support leg's femur X, Y, Z, tibia Z and
foot X, Z are solved in closed form (:func:`_solve`) so that the body is where the turn puts it:
upright, turned, its floor point going from where it is to ``C`` over stage 1 and held there,
at the height it has standing. The swing foot lands straight below its hip, where the
feet-together stance about ``C`` puts it along the new heading, so the turn ends where it
began: no drift, and none mid-turn either (the body never leaves ``C``). The support foot is
left turned about its ball, ``2 |C - ball| sin(T / 2)`` from the stance about ``C`` (0.115 m
at 45 degrees): it is the one lifted and put down again by the next swing or the stop.

:func:`plan_ball_turns` gives the angles of every frame (one array computation for K turns of
the same leg); the swing skill bends each DOF to them frame by frame, and the walker's
prediction (:mod:`._kinematics`) forward-kinematicks the same angles.
"""

from __future__ import annotations

import functools

import numpy as np

from bas.geometry import rigid_inverses, rotations3_x, rotations3_y, rotations3_z
from bas.skills.walking._chains import chain_poses
from bas.skills.walking._gait import (
    _HIP_MARGIN_DEG,
    LIFT_KNEE_DEG,
    RETRACT_KNEE_DEG,
    BallTurn,
    _other,
    leg_angles,
    roll_flat,
    rolled,
)
from bas.skills.walking._memo import Memo

#: How far the support heel rises about the ball for a turn in place (toe Z), degrees.
BALL_HEEL_RISE_DEG = 15.0

#: The support leg's DOFs solved every frame (limb suffix, axis).
_SOLVED = (("femur", "X"), ("femur", "Y"), ("femur", "Z"), ("tibia", "Z"), ("foot", "X"))
_SOLVED += (("foot", "Z"),)


def has_ball(figure, side: str) -> bool:
    """Whether ``figure`` turns in place on the ball of foot ``side``: it has a toe limb
    whose Y (the twist about the ball) is a DOF."""
    i = figure.index.get(f"{side}_toe")
    return i is not None and bool(figure.has_dof[i, 1]) and bool(figure.has_dof[i, 2])


def turn_frames(stage: int) -> tuple[int, int, int]:
    """``(N, S, rise)``: the frames of a turn, of a stage, and of the heel's rise."""
    st = max(int(stage), 1)
    return 3 * st, st, max(1, (st + 1) // 2)


def _col(figure, limb: str, axis: str) -> tuple[int, int]:
    return figure.index[limb], "XYZ".index(axis)


def _lerp(a0, a1, u):
    """``a0 + (a1 - a0) * u``, exactly ``a1`` at ``u >= 1`` (a bend's interpolation)."""
    return np.where(u >= 1.0, a1, a0 + (a1 - a0) * u)


def plan_ball_turns(figure, angles: np.ndarray, turns: list[BallTurn], stage: int) -> np.ndarray:
    """The angles of every frame of each of ``turns`` (K, all of the same swing leg) from the
    pose ``angles`` (L, 3), degrees, the support foot flat on the floor.

    Returns
    -------
    (K, N + 1, L, 3) float, degrees; ``[:, 0]`` is the pose now. Every angle within its
    DOF's limits (a bend clamps to them too).
    """
    w = turns[0].side
    s = _other(w)
    cur0 = np.asarray(angles, dtype=float)
    t = np.array([float(b.turn) for b in turns])
    k_n = len(t)
    n, st, rise = turn_frames(stage)
    d = roll_frames(figure, cur0, s, stage)
    # a support foot still rolling flat about its heel finishes the roll first (frames 0 .. d,
    # the heel held); the turn runs from frame d, its stage 1 d frames shorter
    cur = roll_flat(figure, cur0, s) if d else cur0
    a = np.repeat(np.repeat(cur[None, None], n + 1, axis=1), k_n, axis=0)
    ks = np.arange(n + 1, dtype=float)
    u1 = np.maximum(ks - d, 0.0) / (st - d)  # the stage-1 bends' progress (past 1: done)
    ur = np.maximum(ks - d, 0.0) / max(rise - d, 1)

    def put(limb, axis, values):  # values (K, N + 1) or (N + 1,)
        i, j = _col(figure, limb, axis)
        a[:, :, i, j] = values

    def now(limb, axis):
        i, j = _col(figure, limb, axis)
        return float(cur[i, j])

    # -- what the turn prescribes: the body, the pelvis, the support's ball ------------------
    body_y0 = now("body", "Y")
    put("body", "Y", _lerp(body_y0, body_y0 + t[:, None], u1[None]))
    put("pelvis", "Y", _lerp(now("pelvis", "Y"), 0.0, u1))
    toe, heel = f"{s}_toe", f"{s}_heel"
    put(toe, "Y", _lerp(now(toe, "Y"), -t[:, None], u1[None]))  # the pivot about the ball
    rise_to = np.where(ks <= 2 * st, BALL_HEEL_RISE_DEG, 0.0)
    put(toe, "Z", _lerp(now(toe, "Z"), rise_to, ur))
    put(heel, "Z", _lerp(now(heel, "Z"), 0.0, u1))
    # -- the swing leg: the compass swing's lift and its foot put down beside (stage ends) --
    lift = leg_angles(0.0, 0.52 * LIFT_KNEE_DEG[0] + _HIP_MARGIN_DEG, -LIFT_KNEE_DEG[0], 0.0)
    down = leg_angles(0.0, 0.0, 0.0, 0.0)
    names = [("femur", "X"), ("femur", "Y"), ("femur", "Z"), ("tibia", "Z"), ("foot", "X")]
    names += [("foot", "Z")]
    u2 = ks / st - 1.0
    uw = ks / st  # the swing leg's lift (it does not hold the body): from frame 0
    for (limb, axis), v1, v2 in zip(names, lift, down):
        v0 = now(f"{w}_{limb}", axis)
        put(f"{w}_{limb}", axis, np.where(ks <= st, _lerp(v0, v1, uw), _lerp(v1, v2, u2)))
    for limb, axis in ((f"{w}_heel", "Z"), (f"{w}_toe", "Z"), (f"{w}_toe", "Y")):
        if limb in figure.index:
            put(limb, axis, _lerp(now(limb, axis), 0.0, uw))

    # -- the support leg, solved frame by frame: the body where the turn puts it -------------
    toe_c = figure.chain(toe)
    foot_c = figure.chain(f"{s}_foot")
    rel_toe0 = chain_poses(figure, toe_c, cur)
    root = figure.root
    rel_body0 = chain_poses(figure, [root], cur)
    # the rest point over the support foot (feet together), in the floor frame of now
    rest = chain_poses(figure, foot_c, cur) @ _rest_of(figure, s)
    p0, c = rel_body0[:3, 3], rest[:3, 3]
    cols = [_col(figure, f"{s}_{limb}", axis) for limb, axis in _SOLVED]
    ri = np.array([c_[0] for c_ in cols])
    ci = np.array([c_[1] for c_ in cols])
    lo, hi = figure.limits[ri, ci, 0], figure.limits[ri, ci, 1]
    e = 2 * st
    u = np.minimum(u1[d + 1 : e + 1], 1.0)  # (E - d,)
    g = np.zeros((k_n, e - d, 4, 4))
    g[..., 3, 3] = 1.0
    g[..., :3, :3] = rotations3_y(t[:, None] * u[None]) @ rel_body0[:3, :3]
    g[..., :3, 3] = p0 + (c - p0) * u[:, None]
    rel_body = chain_poses(figure, [root], a[:, d + 1 : e + 1])  # (K, E - d, 4, 4)
    target = rel_body @ rigid_inverses(g) @ rel_toe0  # where the chain must put the toe
    flat = a[:, d + 1 : e + 1].reshape((-1,) + cur.shape)
    prev = np.broadcast_to(cur[ri, ci], (len(flat), 6))
    a[:, d + 1 : e + 1, ri, ci] = _solve(figure, s, flat, prev, target.reshape(-1, 4, 4)).reshape(
        k_n, e - d, 6
    )
    a[:, : 2 * st + 1, ri, ci] = np.clip(a[:, : 2 * st + 1, ri, ci], lo, hi)
    # -- stage 3: the support rolls off its ball and is lifted under the body ----------------
    retract = leg_angles(0.0, 0.52 * RETRACT_KNEE_DEG - _HIP_MARGIN_DEG, -RETRACT_KNEE_DEG, 0.0)
    u3 = ks / st - 2.0
    for (limb, axis), v3 in zip(_SOLVED, retract):
        i, j = _col(figure, f"{s}_{limb}", axis)
        v2 = a[:, 2 * st, i, j][:, None]
        a[:, 2 * st :, i, j] = _lerp(v2, v3, u3[None, 2 * st :])
    for limb, axis in ((toe, "Y"), (toe, "Z")):
        i, j = _col(figure, limb, axis)
        v2 = a[:, 2 * st, i, j][:, None]
        a[:, 2 * st :, i, j] = _lerp(v2, 0.0, u3[None, 2 * st :])
    if d:
        a[:, 0] = cur0
    pose = (figure, int(stage), np.ascontiguousarray(cur0).tobytes(), w)
    tb = t.tobytes()
    _PLANNED.put_all(
        [(pose, tb[8 * k : 8 * k + 8]) for k in range(k_n)], [(a, k) for k in range(k_n)]
    )
    return a


#: The last turns planned, each row under what it depends on (the figure, the stage, the pose's
#: and the turn's bytes, the leg): the turn made is one the walker predicted just before, and a
#: row of a batch is the turn planned alone, to the bit (every operation of
#: :func:`plan_ball_turns` is row by row): :func:`planned_ball_turn`.
_PLANNED = Memo(16)


def planned_ball_turn(figure, angles: np.ndarray, turn: BallTurn, stage: int) -> np.ndarray:
    """``plan_ball_turns(figure, angles, [turn], stage)[0]`` (N + 1, L, 3), read-only: the row
    of the same turn planned from the same pose before (a prediction, or the same turn made
    by another walker), else planned now."""
    key = (
        (figure, int(stage), np.ascontiguousarray(angles, dtype=float).tobytes(), turn.side),
        np.array([float(turn.turn)]).tobytes(),
    )
    got = _PLANNED.get(key)
    if got is None:
        return plan_ball_turns(figure, angles, [turn], stage)[0]
    return got[0][got[1]]


def roll_frames(figure, angles: np.ndarray, s: str, stage: int) -> int:
    """1 when the support foot ``s`` is still rolling flat about its heel in the pose
    ``angles`` (the end of a swing with human phases) and the turn first finishes that roll
    (frame 0 .. 1, the heel held), else 0."""
    return int(rolled(figure, angles, s) != 0.0 and turn_frames(stage)[1] > 1)


@functools.lru_cache(maxsize=16)
def _rest_of(figure, side: str) -> np.ndarray:
    """foot2body of the feet-together stance: the body's pose over the foot ``side``
    (read-only; a memo per figure and side: every turn planned asks for it)."""
    zero = np.zeros((len(figure.names), 3))
    foot = chain_poses(figure, figure.chain(f"{side}_foot"), zero)
    out = rigid_inverses(foot) @ chain_poses(figure, [figure.root], zero)
    out.flags.writeable = False
    return out


def _solve(figure, s: str, poses: np.ndarray, prev: np.ndarray, target: np.ndarray) -> np.ndarray:
    """The support leg's femur X, Y, Z, tibia Z, foot X, Z (K, 6), degrees, that put the toe
    of ``s`` at ``target`` (K, 4, 4, relative to the floor frame) in each pose of ``poses``
    (K, L, 3) (the body, pelvis and toe angles given), in closed form; of the ankle's two
    solutions the one whose foot Z is nearer ``prev`` (K, 6).

    The foot's pose is the toe's less the toe's own joint; ``d``, the ankle from the hip joint
    in the hip's frame, fixes the knee (``|d|^2 = l1^2 + l2^2 + 2 l1 l2 cos k``, flexed:
    ``k <= 0``; femur and tibia along their -y). With ``M`` the foot's rotation in the hip's
    frame (``M = Rf Rz(k) Rx(ax) Rz(az)``) and ``w = Rz(-k) (0, -l1, 0) + (0, -l2, 0)`` the
    hip in the tibia's frame, ``Rx(-ax) w = Rz(az) M^T d``: its x row gives ``az``, its y-z
    rows ``ax``; then ``Rf = M Rz(-az) Rx(-ax) Rz(-k)``, written as its X, Y, Z angles."""
    fig = figure
    femur = fig.index[f"{s}_femur"]
    l1 = -float(fig.offsets[fig.index[f"{s}_tibia"], 1])
    l2 = -float(fig.offsets[fig.index[f"{s}_foot"], 1])
    toe_local = chain_poses(fig, [fig.index[f"{s}_toe"]], poses)
    foot = target @ rigid_inverses(toe_local)  # (K, 4, 4)
    hip = chain_poses(fig, fig.chain(f"{s}_femur")[:-1], poses)
    hip_r = hip[:, :3, :3]
    joint = (hip @ _translation(fig.offsets[femur]))[:, :3, 3]
    d = np.einsum("kji,kj->ki", hip_r, foot[:, :3, 3] - joint)
    m = np.swapaxes(hip_r, 1, 2) @ foot[:, :3, :3]
    cos_k = (np.einsum("ki,ki->k", d, d) - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
    k = -np.arccos(np.clip(cos_k, -1.0, 1.0))
    w = np.stack([-l1 * np.sin(k), -l1 * np.cos(k) - l2, np.zeros_like(k)], axis=-1)
    e = np.einsum("kji,kj->ki", m, d)
    r = np.hypot(e[:, 0], e[:, 1])
    beta = np.arctan2(e[:, 1], e[:, 0])
    gamma = np.arccos(np.clip(w[:, 0] / r, -1.0, 1.0))
    az_prev = np.radians(prev[:, 5])
    cands = np.stack([gamma - beta, -gamma - beta])
    cands = (cands + np.pi) % (2.0 * np.pi) - np.pi
    az = np.where(np.abs(cands[1] - az_prev) < np.abs(cands[0] - az_prev), cands[1], cands[0])
    f = np.einsum("kij,kj->ki", rotations3_z(np.degrees(az)), e)
    ax = np.arctan2(w[:, 2], w[:, 1]) - np.arctan2(f[:, 2], f[:, 1])
    rf = (
        m
        @ rotations3_z(-np.degrees(az))
        @ rotations3_x(-np.degrees(ax))
        @ rotations3_z(-np.degrees(k))
    )
    fx = np.arctan2(-rf[:, 1, 2], rf[:, 2, 2])
    fy = np.arcsin(np.clip(rf[:, 0, 2], -1.0, 1.0))
    fz = np.arctan2(-rf[:, 0, 1], rf[:, 0, 0])
    out = np.degrees(np.stack([fx, fy, fz, k, ax, az], axis=-1))
    out[:, 4] = (out[:, 4] + 180.0) % 360.0 - 180.0
    return out


def _translation(v) -> np.ndarray:
    out = np.eye(4)
    out[:3, 3] = v
    return out


def ball_rel(figure, a: np.ndarray, side: str, stage: int) -> tuple:
    """What :func:`ball_track` needs of the frames ``a`` (K, N + 1, L, 3) of turns of swing
    leg ``side`` (:func:`plan_ball_turns`) that does not depend on where the walker stands:
    the chains' poses relative to the floor frame and their inverses, read-only in use (a
    prediction shares them among walkers, :mod:`._kinematics`)."""
    s = _other(side)
    n, st, _ = turn_frames(stage)
    d = roll_frames(figure, a[0, 0], s, stage)
    e = 2 * st
    root = [figure.root]
    toe = chain_poses(figure, figure.chain(f"{s}_toe"), a[:, : e + 1])
    foot0 = chain_poses(figure, figure.chain(f"{s}_foot"), a[:, 0])
    body = chain_poses(figure, root, a)  # (K, N + 1, 4, 4)
    heel = None
    if d:  # the heel held while the foot rolls flat about it, frames 0 .. d
        heel = chain_poses(figure, figure.chain(f"{s}_heel"), a[:, : d + 1])
        heel = (heel[:, 0], rigid_inverses(heel), rigid_inverses(body[:, d]))
    land = chain_poses(figure, figure.chain(f"{side}_foot"), a[:, e:])
    return (
        d,
        e,
        body,
        rigid_inverses(foot0),
        heel,
        toe[:, d],
        rigid_inverses(toe[:, d:]),
        rigid_inverses(body[:, e]),
        land[:, 0],
        rigid_inverses(land),
    )


def ball_track(figure, support2world: np.ndarray, rel: tuple, side: str, stage: int):
    """The body's world poses over the frames of turns of swing leg ``side``
    (:func:`plan_ball_turns`; ``rel``, their :func:`ball_rel`), the support foot at
    ``support2world`` now: the toe (the ball) fixed to frame ``2S``, the landing foot after.
    Returns ``(body (K, N + 1, 4, 4), landing foot (K, 4, 4))``."""
    d, e, body, inv_foot0, heel, toe_d, inv_toe, inv_body_e, land0, inv_land = rel
    base0 = support2world @ inv_foot0  # the floor frame now
    out = np.empty_like(body)
    if d:  # the heel held while the foot rolls flat about it, frames 0 .. d
        heel0, inv_heel, inv_body_d = heel
        heel2world = base0 @ heel0
        out[:, : d + 1] = (heel2world[:, None] @ inv_heel) @ body[:, : d + 1]
        base0 = out[:, d] @ inv_body_d
    toe2world = base0 @ toe_d  # (K, 4, 4)
    out[:, d : e + 1] = (toe2world[:, None] @ inv_toe) @ body[:, d : e + 1]
    landing = out[:, e] @ inv_body_e @ land0
    out[:, e:] = (landing[:, None] @ inv_land) @ body[:, e:]
    return out, landing
