"""The human phases of a forward swing (issue 19, docs/walking.md "The walk cycle"): heel
strike, loading, mid-stance, heel off, double support and toe off, on the three stages of the
seed's swing (4.3.8.1).

One swing of leg ``w`` (the other, ``s``, supports) lasts ``N = 3 * stage`` frames and covers
half a gait cycle, from the toe off of ``w`` to the toe off of ``s``:

========  ===========================  ===========================================
frames    swing leg ``w``              support leg ``s``
========  ===========================  ===========================================
0 .. S    stage 1: lift, knee to 60    mid-stance over the fixed heel; the turn
S .. 2S   stage 2: stride, knee opens  mid-stance; heel off at ``ho`` (0.5 N): fix
                                       the toe, pivot about the ball (toe Z)
2S .. ic  stage 3: reach, heel strike  terminal stance, rolling on the ball
ic .. N   loading: fix the heel, the   pre-swing: the toe stays on the floor (the
          foot rolls flat about it,    leg is solved for it every frame), the heel
          the knee bends to 16         rises on, the knee bends: toe off at N
========  ===========================  ===========================================

``ic = N + 1 - round(0.2 N)``: both feet are on the floor for a fifth of the frames of every
swing (frames ``ic .. N``), 20 % of the cycle in two periods, as people's. The landing foot's
roll flat about its heel runs on to the next swing's frame 1 (``ROLL_END``): ``round(0.2 N)``
frames, about a tenth of the cycle, at least 2; whatever comes next finishes it there. The swing
foot lands at ``ic`` exactly on its heel (the hip flexion at heel strike is solved in closed
form for it, like the mirror-image legs of the compass gait). Each hand-over is one of the
seed's operators: ``fix`` of the support heel at frame 0, ``pivot`` of the support toe from heel
off to heel strike (the ball holds still while the foot rolls about it), ``fix`` of the landing
heel at ``ic``. Every support joint is chosen so the body stays upright: the sagittal angles of
the chain from the body down to the fixed contact limb sum to 0 (femur Z + tibia Z + foot Z +
heel or toe Z), the femur Y takes the pelvis's rotation and the turn (the seed's "supporting leg
and body by the same amount, in opposite directions").

:func:`plan_swing` returns the angles of every frame; the swing skills bend each DOF to them
frame by frame, and the walker's prediction (:mod:`._kinematics`) forward-kinematicks the same
angles, without the pre-swing solve of the trailing leg, which does not move the body.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from bas.geometry import rigid_inverses
from bas.skeleton import local_poses
from bas.skills.walking._chains import rel_poses, tiled
from bas.skills.walking._memo import Memo
from bas.skills.walking._trailing import solve_trailing as _solve_trailing

#: Knee flexion of the swing leg at the end of stage 1 (its peak), degrees.
SWING_KNEE_DEG = 60.0
#: Knee flexion at heel strike, at the end of loading (its peak in stance) and at mid-stance.
IC_KNEE_DEG, LOAD_KNEE_DEG, MID_KNEE_DEG = 4.0, 16.0, 4.0
#: Swing ankle (foot Z, + = toes up) at the ends of stages 1 and 2, degrees.
SWING_ANKLE_DEG = (8.0, 4.0)
#: Support hip at heel off (an even pace over the stance), * forward.
MID_EXTEND_DEG = 8.0
#: Support hip and knee at the other foot's heel strike, * forward.
EXTEND_DEG, PRE_KNEE_DEG = 12.5, 16.0
#: The heel rise (the support's roll about the ball, toe Z) at the other foot's heel strike: from
#: heel off the ankle holds its angle (the calf stops the shank turning over the foot, Perry,
#: "Gait Analysis", terminal stance: the heel rises as the tibia advances), so the foot rolls on
#: the ball by what the shank advances from heel off to heel strike (hip extension + knee
#: flexion gained: 20.5 f - 4 deg at a steady walk's keys; 13.1 deg at 0.6 m/s, the cap's
#: 16.5 from 1.1 m/s on). The body vaults over the longer lever (hip to ball), so it sinks
#: less into double support: steady vertical travel 4.2 cm at 1.2 m/s (was 4.8 with 10 f deg;
#: people's ~4 cm). At most a full stride's rise, ``HEEL_RISE_MAX_DEG``: a fast walk's longer
#: strides (1.8 m/s, 12 frames a swing) would roll the foot 25 deg by heel strike and its ball
#: dip 2.8 mm under the floor as the foot leaves it one frame later (docs/walking.md).
HEEL_RISE_MAX_DEG = EXTEND_DEG + PRE_KNEE_DEG - MID_EXTEND_DEG - MID_KNEE_DEG
#: How much further the support hip extends in a first step from standing.
FIRST_STEP_GAIN = 0.15
#: The longest first step from standing, fractions of a full stride (a fast walk's longer
#: strides start from the second: the support hip would pass its limit).
FIRST_STEP_MAX_FORWARD = 1.25
#: Support hip after loading: femur Z = heel-strike flexion - LOAD_SWEEP_DEG * forward.
LOAD_SWEEP_DEG = 1.5
#: The roll about the ball at toe off (toe Z), degrees: TOE_OFF_ROLL_DEG[0] + [1] * forward, at
#: most TOE_OFF_ROLL_MAX_DEG (the toe's limit is 70): toe-off plantarflexion ~20 deg from 1.1 to
#: 1.8 m/s, as people's (was 10 + 50 f, at most 60: 16-18 deg, the bar scene's 9.7 with its
#: short steps out of 10-25).
TOE_OFF_ROLL_DEG = (16.0, 50.0)
TOE_OFF_ROLL_MAX_DEG = 63.0
#: Pelvic rotation at heel strike (the swing side forward), degrees * forward.
PELVIS_DEG = 4.0
#: Forward fractions below this one swing with the compass gait (docs/walking.md).
MIN_FORWARD = 0.3
#: The landing foot's roll flat about its heel (loading response) ends this many frames
#: after the swing's last, in the next swing's first: from heel strike ``ic`` to ``N + 1``,
#: ``round(N / 5)`` frames, about a tenth of the cycle at any stage (people's: heel strike to
#: foot flat ~10 %), at least 2. Every swing or stop after a swing with human phases finishes
#: it in its frame 1 about the fixed heel (:func:`finish_roll`).
ROLL_END = 1

_SAG = ("femur", "tibia", "foot")


@dataclass(frozen=True)
class HumanSwing:
    """The parameters of one swing with human phases: the swing leg (``"r"``/``"l"``), the
    forward fraction (``MIN_FORWARD`` .. 1) and the turn, degrees (+ = left)."""

    side: str
    forward: float
    turn: float


@dataclass
class SwingPlan:
    """The frames of one swing.

    Attributes
    ----------
    angles : (N + 1, L, 3) float, degrees; ``angles[0]`` is the pose now
    fixes : list of (frame, limb name): ``fix`` at that frame (0 < frame < N, or 0)
    pivot : (frame, limb name, duration): the support toe's Z is bent by a ``pivot`` from that
        frame (heel off) to heel strike; after it, by bends, frame by frame
    ic : the frame of heel strike
    """

    angles: np.ndarray
    fixes: list
    pivot: tuple
    ic: int


def _other(side: str) -> str:
    return "l" if side == "r" else "r"


def frames_of(stage: int) -> tuple[int, int, int]:
    """``(N, ho, ic)``: the frames of a swing, of heel off and of heel strike."""
    n = 3 * int(stage)
    # both feet down from ic to n inclusive: a fifth of the swing's frames
    ic = min(max(n + 1 - max(round(0.2 * n), 1), 2), n - 1)
    ho = min(max(round(0.5 * n), 1), ic - 1)
    return n, ho, ic


class _Legs:
    """Index helpers for one figure: the (limb, axis) columns of the walking DOFs."""

    def __init__(self, figure):
        self.fig = figure
        ix = figure.index
        self.ix = ix
        self.body = figure.root
        self.pelvis = ix["pelvis"]
        self.chain = {}
        for s in "lr":
            self.chain[s] = {
                "heel": figure.chain(f"{s}_heel"),
                "toe": figure.chain(f"{s}_toe"),
                "foot": figure.chain(f"{s}_foot"),
            }
        # the support femur's yaw limit nearest 0 (how far the pelvis and the turn may twist it)
        self.yaw_limit = {
            s: float(np.min(np.abs(figure.limits[self.col(f"{s}_femur", "Y")]))) for s in "lr"
        }

    def col(self, limb: str, axis: str) -> tuple[int, int]:
        return self.ix[limb], "XYZ".index(axis)


@functools.lru_cache(maxsize=16)
def legs_of(figure) -> _Legs:
    """The walking DOFs' indices of ``figure``: a memo per figure (a figure's limbs never
    change; every plan of a swing asks for them)."""
    return _Legs(figure)


def plan_swing(
    figure, angles: np.ndarray, swing: HumanSwing, stage: int, solve_trailing: bool = True
) -> SwingPlan:
    """The angles of every frame of a swing with human phases (the module's table), from the
    pose ``angles`` (L, 3), degrees, with the support foot on the floor.

    ``solve_trailing`` False leaves out the pre-swing solve of the trailing leg (frames
    ``ic + 1 .. N``: the body's track does not depend on it), for predictions.
    """
    return plan_swings(figure, angles, [swing], stage, solve_trailing)[0]


def plan_swings(
    figure, angles: np.ndarray, swings: list[HumanSwing], stage: int, solve_trailing: bool = True
) -> list[SwingPlan]:
    """:func:`plan_swing` for each of ``swings`` (all of the same leg), from the same pose, in
    one array computation (:func:`plan_batch`); each plan's ``angles`` is a view of the batch."""
    if solve_trailing and len(swings) == 1:
        a, ho, ic = _made_plan(figure, angles, swings[0], stage)
    else:
        a, ho, ic = plan_batch(figure, angles, swings, stage, solve_trailing)
    s, w = _other(swings[0].side), swings[0].side
    fixes = [(0, f"{s}_heel"), (ic, f"{w}_heel")]
    return [SwingPlan(a[k], list(fixes), (ho, f"{s}_toe", ic - ho), ic) for k in range(len(a))]


def interp_rows(x: np.ndarray, xp: np.ndarray, fp: np.ndarray) -> np.ndarray:
    """``np.interp(x, xp, row)`` for every row of ``fp`` (..., M) at once: (..., len(x)).

    ``xp`` (M,) increasing (repeats allowed); before ``xp[0]`` the first value, past ``xp[-1]``
    the last. The same floating-point operations as numpy's (``slope * (x - xp[j]) + fp[j]``,
    ``fp[j]`` where ``x == xp[j]``), so the same results to the bit."""
    x = np.asarray(x, dtype=float)
    xp = np.asarray(xp, dtype=float)
    fp = np.asarray(fp, dtype=float)
    j, jn, at, den, dx, exact = _interp_table(x.tobytes(), xp.tobytes())
    with np.errstate(divide="ignore", invalid="ignore"):  # repeated keys: never used
        slope = (fp[..., jn] - fp[..., j]) / den
        out = slope * dx + fp[..., j]
    return np.where(exact, fp[..., at], out)


@functools.lru_cache(maxsize=64)
def _interp_table(x: bytes, xp: bytes) -> tuple[np.ndarray, ...]:
    """For :func:`interp_rows` at ``x`` (len(x),) over keys ``xp`` (M,) (float arrays'
    bytes): each point's key below and above (``j``, ``jn``), the key it takes exactly
    (where it is one, or lies outside), ``xp[jn] - xp[j]``, ``x - xp[j]`` and whether it is
    exact; read-only. A memo: a prediction's samples and frames are the same every swing."""
    x, xp = np.frombuffer(x), np.frombuffer(xp)
    m = len(xp)
    j = np.minimum(np.maximum(np.searchsorted(xp, x, side="right") - 1, 0), m - 1)
    last, first = x >= xp[-1], x < xp[0]
    jn = np.minimum(j + 1, m - 1)
    exact = last | first | (xp[j] == x)
    out = (j, jn, np.where(last, m - 1, np.where(first, 0, j)), xp[jn] - xp[j], x - xp[j], exact)
    for c in out:
        c.flags.writeable = False
    return out


@functools.lru_cache(maxsize=64)
def _ramp_table(n: int, keys: tuple[tuple[int, ...], ...]) -> tuple[np.ndarray, ...]:
    """For ramps through the key frames ``keys`` (R tuples of M_r frames, increasing) over
    frames 0 .. n: where each frame's value comes from among the R * M key values (flat, M the
    longest), as :func:`interp_rows` takes it. Returns ``(lo, hi, exact_at, dx, den, exact)``,
    each (R, n + 1)."""
    m = max(len(k) for k in keys)
    x = np.arange(n + 1, dtype=float)
    rows = []
    for r, frames in enumerate(keys):
        xp = np.asarray(frames, dtype=float)
        j = np.clip(np.searchsorted(xp, x, side="right") - 1, 0, len(xp) - 1)
        jn = np.minimum(j + 1, len(xp) - 1)
        last, first = x >= xp[-1], x < xp[0]
        exact = last | first | (xp[j] == x)
        at = np.where(last, len(xp) - 1, np.where(first, 0, j))
        den = np.where(exact, 1.0, xp[jn] - xp[j])
        rows.append((r * m + j, r * m + jn, r * m + at, x - xp[j], den, exact))
    out = tuple(np.stack(c) for c in zip(*rows))
    for c in out:
        c.flags.writeable = False
    return out


def _ramps(n: int, k: int, ramps: list[list[tuple[int, object]]]) -> np.ndarray:
    """R ramps over frames 0 .. n at once, for each of K rows: each ramp a list of keys
    (frame, value: a number or (K,) values) interpolated linearly, constant before its first
    key and after its last. (K, R, n + 1); each row what ``np.interp`` gives, to the bit."""
    lo, hi, at, dx, den, exact = _ramp_table(n, tuple([tuple([f for f, _ in r]) for r in ramps]))
    m = max([len(r) for r in ramps])
    fp = np.zeros((len(ramps) * m, k))  # the key values, a row each
    rows, vals, arows, avals = [], [], [], []  # numbers; (K,) arrays
    for r, keys in enumerate(ramps):
        for i, (_, v) in enumerate(keys, start=r * m):
            if isinstance(v, np.ndarray) and v.ndim:
                arows.append(i)
                avals.append(v)
            else:
                rows.append(i)
                vals.append(v)
    fp[rows] = np.array(vals, dtype=float)[:, None]
    if arows:
        fp[arows] = avals
    a = fp[lo]
    out = (fp[hi] - a) / den[..., None] * dx[..., None] + a
    return np.where(exact[..., None], fp[at], out).transpose(2, 0, 1)  # (K, R, n + 1)


def plan_batch(
    figure, angles: np.ndarray, swings: list[HumanSwing], stage: int, solve_trailing: bool = True
) -> tuple[np.ndarray, int, int]:
    """The angles of every frame of each of ``swings`` (K, all of the same leg) from the same
    pose ``angles`` (L, 3): one array computation over the K swings (their forward fractions
    and turns as (K,) arrays; the frames of the phases are those of ``stage``, shared, so the
    ramps through them are interpolated together), the heel strikes' forward kinematics in
    one batch. One swing is the case K = 1.

    Returns
    -------
    angles : (K, N + 1, L, 3) float, degrees; ``angles[:, 0]`` is the pose now
    ho, ic : the frames of the support's heel off and of the swing's heel strike
    """
    lg = legs_of(figure)
    w, s = swings[0].side, _other(swings[0].side)
    f = np.array([float(sw.forward) for sw in swings])
    turn = np.array([float(sw.turn) for sw in swings])
    K = len(f)
    n, ho, ic = frames_of(stage)
    st = int(stage)
    cur = np.asarray(angles, dtype=float)
    a = np.repeat(np.repeat(cur[None, None], n + 1, axis=1), K, axis=0)

    def dof(limb, axis):  # (K, N + 1): a view
        i, j = lg.col(limb, axis)
        return a[:, :, i, j]

    def now(limb, axis):
        i, j = lg.col(limb, axis)
        return float(cur[i, j])

    standing = abs(now(f"{s}_femur", "Z")) < 1e-6  # the support leg straight under the body
    if standing:
        f = np.minimum(f, FIRST_STEP_MAX_FORWARD)

    # -- the ramps that depend on the swing's parameters only ------------------------------
    sign_w = 1.0 if w == "r" else -1.0  # pelvis Y + brings the right hip forward
    yaw0 = now(f"{s}_femur", "Y") + now("pelvis", "Y")
    # the pelvis turns less when the support femur's Y would pass its limit with the turn
    lim = lg.yaw_limit[s]
    p_ic = sign_w * np.minimum(PELVIS_DEG * f, np.maximum(0.0, lim - np.abs(turn) - abs(yaw0)))
    # from standing (the support leg straight under the body) the first step reaches further
    # back: it starts the stance at mid-stance, and would otherwise be a short step
    start = 1.0 + FIRST_STEP_GAIN * standing
    ext = EXTEND_DEG * f * start
    # the heel rise: the ankle holds its heel-off angle (the shank's advance over it since)
    roll_ic = np.clip(
        (ext + PRE_KNEE_DEG * f) - (MID_EXTEND_DEG * f * start + MID_KNEE_DEG),
        0.0,
        HEEL_RISE_MAX_DEG,
    )
    roll_end = np.minimum(TOE_OFF_ROLL_DEG[0] + TOE_OFF_ROLL_DEG[1] * f, TOE_OFF_ROLL_MAX_DEG)
    body_y = now("body", "Y")
    az_now = now(f"{w}_foot", "Z")
    first = {
        ("pelvis", "Y"): [(0, now("pelvis", "Y")), (ic, p_ic), (n, 0.6 * p_ic)],
        ("body", "Y"): [(0, body_y), (st, body_y + turn)],
        # the swing foot lands along the new heading
        (f"{w}_femur", "Y"): [(0, now(f"{w}_femur", "Y")), (ic, -p_ic)],
        # the support leg up to heel strike
        (f"{s}_femur", "Z"): [
            (0, now(f"{s}_femur", "Z")),
            (ho, -MID_EXTEND_DEG * f * start),
            (ic, -ext),
        ],
        (f"{s}_tibia", "Z"): [
            (0, now(f"{s}_tibia", "Z")),
            (ho, -MID_KNEE_DEG),
            (ic, -PRE_KNEE_DEG * f),
        ],
        (f"{s}_toe", "Z"): [(0, 0.0), (ho, 0.0), (ic, roll_ic), (n, roll_end)],
        (f"{s}_heel", "Z"): [(0, now(f"{s}_heel", "Z")), (1, 0.0)],
        # the swing leg up to heel strike
        (f"{w}_tibia", "Z"): [
            (0, now(f"{w}_tibia", "Z")),
            ((st + 1) // 2, -SWING_KNEE_DEG + 5.0),  # it folds at once: the toes clear
            (st, -SWING_KNEE_DEG),
            (2 * st, -25.0),
            (ic, -IC_KNEE_DEG),
        ],
        (f"{w}_foot", "Z"): [(0, az_now), (st, SWING_ANKLE_DEG[0]), (2 * st, SWING_ANKLE_DEG[1])],
    }
    for side in "lr":  # no sideways lean in this gait
        first[(f"{side}_femur", "X")] = [(0, now(f"{side}_femur", "X")), (st, 0.0)]
        first[(f"{side}_foot", "X")] = [(0, now(f"{side}_foot", "X")), (st, 0.0)]
    got = _ramps(n, K, list(first.values()) + [[(0, 0.0), (st, turn)]])
    at = np.array([lg.col(*d) for d in first], dtype=np.intp)  # (R, 2): each ramp's DOF
    a[:, :, at[:, 0], at[:, 1]] = got[:, : len(first)].transpose(0, 2, 1)
    turned = got[:, -1]  # the body turns by the turn over stage 1

    # -- pelvis and the yaws ---------------------------------------------------------------
    # support: the femur takes the pelvis's yaw
    pel = dof("pelvis", "Y")
    fy_s = dof(f"{s}_femur", "Y")
    fy_lo, fy_hi = figure.limits[lg.col(f"{s}_femur", "Y")]
    fy_s[:] = np.clip(yaw0 - turned - pel, fy_lo, fy_hi)
    pel[:] = yaw0 - turned - fy_s  # where the femur is at its limit the pelvis turns less
    # swing: once down the foot takes the pelvis's yaw
    dof(f"{w}_femur", "Y")[:, ic:] = -pel[:, ic:]

    # -- the support leg: upright over the fixed contact: femur + tibia + foot + (toe or
    # heel) Z = 0
    fz_s, tz_s, az_s = (dof(f"{s}_{p}", "Z") for p in _SAG)
    az_s[:] = -(fz_s + tz_s + dof(f"{s}_toe", "Z") + dof(f"{s}_heel", "Z"))

    # -- the swing leg ---------------------------------------------------------------------
    fz_w, tz_w, az_w = (dof(f"{w}_{p}", "Z") for p in _SAG)
    toe_w, heel_w = dof(f"{w}_toe", "Z"), dof(f"{w}_heel", "Z")
    hip1 = 16.0 + 8.0 * f  # the swing hip flexes far at any stride: the foot clears
    # the hip flexion at heel strike that puts the heel on the floor (closed form)
    f_ic, parts = _heel_strike_flexions(figure, lg, a[:, ic], w, 18.0 * f)
    # a short stride's foot reaches forward toes up too (it would point them into the floor):
    # at the end of stage 2 the sole is at least level, and the strike solved again with it
    lo_a, hi_a = figure.limits[lg.col(f"{w}_foot", "Z")]
    az2 = np.minimum(hi_a, np.maximum(SWING_ANKLE_DEG[1], 25.0 - 3.0 - f_ic))
    again = np.flatnonzero(az2 != SWING_ANKLE_DEG[1])
    if again.size:
        keys = [(0, az_now), (st, SWING_ANKLE_DEG[0]), (2 * st, az2[again])]
        az_w[again] = _ramps(n, again.size, [keys])[:, 0]
        # only the swing foot changed: the support's chain and the swing hip are the same
        f_ic[again] = _heel_strike_flexions(
            figure, lg, a[again, ic], w, f_ic[again], parts and tuple(x[again] for x in parts)
        )[0]
    h_ic = -(f_ic - IC_KNEE_DEG + az_w[:, ic])  # the heel limb level at the strike
    flat = (
        abs(now(f"{w}_toe", "Z")) < 1e-6
        and abs(now(f"{w}_femur", "Z") + now(f"{w}_tibia", "Z") + now(f"{w}_foot", "Z")) < 1.0
    )
    fz_now = now(f"{w}_femur", "Z")
    got = _ramps(
        n,
        K,
        [
            [(0, fz_now), (st, hip1), (2 * st, f_ic + 3.0), (ic, f_ic)],
            [(0, now(f"{w}_heel", "Z")), (2 * st, 0.0), (ic, h_ic)],
            # loading: the landing leg rolls flat about its heel
            [(ic, f_ic), (n, f_ic - LOAD_SWEEP_DEG * f)],
            [(ic, -IC_KNEE_DEG), (n, -LOAD_KNEE_DEG)],
            # the roll ends at the next swing's frame 1 (``ROLL_END``): it lasts about a tenth
            # of the cycle, at least 2 frames
            [(ic, h_ic), (n + ROLL_END, 0.0)],
            [(0, fz_now), (st, hip1)],
        ],
    )
    if flat:  # a first step from standing: the foot rises level (its toes cannot dip)
        lvl = np.clip(-(got[:, 5] + tz_w), lo_a, hi_a)
        az_w[:, : st + 1] = np.maximum(az_w[:, : st + 1], lvl[:, : st + 1])
    fz_w[:] = got[:, 0]
    heel_w[:] = got[:, 1]
    # the toes kept level while the foot points down (they leave the floor last), then in line
    lo, hi = figure.limits[lg.col(f"{w}_toe", "Z")]
    level = np.clip(-(fz_w + tz_w + az_w), max(lo, 0.0), hi)
    toe_w[:, : 2 * st + 1] = level[:, : 2 * st + 1]
    toe_w[:, 2 * st :] = _ramps(n, K, [[(2 * st, level[:, 2 * st]), (ic, 0.0)]])[:, 0, 2 * st :]
    fz_w[:, ic:] = got[:, 2, ic:]
    tz_w[:, ic:] = got[:, 3, ic:]
    heel_w[:, ic:] = got[:, 4, ic:]
    az_w[:, ic:] = -(fz_w[:, ic:] + tz_w[:, ic:] + heel_w[:, ic:])

    # -- pre-swing: the trailing leg keeps its toe where it is ------------------------------
    if solve_trailing:
        for one in a:
            _solve_trailing(figure, lg, one, s, w, ic, n)
    else:  # a prediction: the swing chosen among these is planned again to be made
        _PREDICTED.put_all(_plan_keys(figure, cur, swings, stage), [(a, k) for k in range(K)])
    return a, ho, ic


def _plan_keys(figure, angles: np.ndarray, swings: list[HumanSwing], stage: int) -> list:
    """What the plan of each of ``swings`` from the pose ``angles`` depends on, to the bit."""
    pose = (figure, int(stage), np.ascontiguousarray(angles, dtype=float).tobytes())
    ft = np.array([[sw.forward, sw.turn] for sw in swings], dtype=float).tobytes()
    return [(pose, sw.side, ft[16 * k : 16 * k + 16]) for k, sw in enumerate(swings)]


#: The predictions' last plans (:func:`plan_batch` without the trailing solve) and the swings
#: made (with it): a swing made is one the walker predicted just before (its row, to the bit
#: the plan of the swing alone), and in a crowd others make the same swing from the same pose.
_PREDICTED, _MADE = Memo(8), Memo(32)


def _made_plan(figure, angles: np.ndarray, swing: HumanSwing, stage: int) -> tuple:
    """:func:`plan_batch` of ``swing`` alone, with the trailing solve: ``(angles (1, N + 1,
    L, 3), read-only, ho, ic)``. From the same swing made from the same pose before, or from
    its predicted plan (a row of a batch is the plan alone, to the bit: every operation of
    :func:`plan_batch` is row by row) with the trailing leg solved; else planned."""
    (key,) = _plan_keys(figure, angles, [swing], stage)
    n, ho, ic = frames_of(stage)
    got = _MADE.get(key)
    if got is not None:
        return got, ho, ic
    row = _PREDICTED.get(key)
    if row is None:
        a, ho, ic = plan_batch(figure, angles, [swing], stage, solve_trailing=True)
    else:
        a = row[0][row[1]][None].copy()
        w = swing.side
        _solve_trailing(figure, legs_of(figure), a[0], _other(w), w, ic, n)
    _MADE.put_all([key], [a])  # read-only from here on (Memo.put_all)
    return a, ho, ic


def _heel_strike_flexions(
    figure, lg: _Legs, poses: np.ndarray, w: str, guesses: np.ndarray, parts=None
) -> tuple[np.ndarray, tuple | None]:
    """The swing femur Z that puts the swing heel on the floor at heel strike, with the body
    placed by the support's fixed toe, for each pose of ``poses`` (K, L, 3) (the swing femur Z
    unknown), on the branch nearest its guess (K,): (K,) degrees.

    The body is upright and every rotation above the swing femur's Z is a yaw, so the heel's
    height is ``hip_y + sin(F) v_x + cos(F) v_y``, ``v`` the heel in the femur's frame at F = 0:
    ``F = asin(-hip_y / r) - atan2(v_y, v_x)`` on the branch nearest ``guess``.

    Also returns the parts that do not depend on the swing foot's angles (the floor frame,
    the hip's frame inverted, the hip's height, the swing tibia's pose: (K, 4, 4), (K, 4, 4),
    (K,), (K, 4, 4)); given those ``parts`` of an earlier call, for poses that differ from
    its poses only in the swing foot (an ankle solved again), only the foot and the heel are
    posed again, in the same products as a whole chain's: the same numbers. None (and never
    taken) for a figure whose heel does not hang from the foot and the foot from the tibia."""
    s = _other(w)
    p = np.array(poses, dtype=float)
    fi, fj = lg.col(f"{w}_femur", "Z")
    p[:, fi, fj] = 0.0
    ix, parents = figure.index, figure.parents
    foot, heel_i, tibia_i = ix[f"{w}_foot"], ix[f"{w}_heel"], ix[f"{w}_tibia"]
    chained = parents[heel_i] == foot and parents[foot] == tibia_i
    if parts is None or not chained:
        limbs = (f"{s}_toe", f"{w}_femur", f"{w}_tibia", f"{w}_heel")
        rel = rel_poses(figure, p, limbs)
        base = rigid_inverses(rel[f"{s}_toe"])  # the floor frame, the support toe at its origin
        hip = base @ rel[f"{w}_femur"]  # the femur's frame at F = 0
        hip_inv = rigid_inverses(hip)
        hys = hip[:, 1, 3] - toe_floor_height(figure, lg, s)  # the hip joint over the toe
        heel = base @ rel[f"{w}_heel"]
        parts = (base, hip_inv, hys, rel[f"{w}_tibia"]) if chained else None
    else:
        base, hip_inv, hys, tibia = parts
        both = np.array([foot, heel_i])
        loc = local_poses(figure, p[:, both].reshape(-1, 3), tiled(both, len(p)))
        loc = loc.reshape(len(p), 2, 4, 4)
        heel = base @ (tibia @ loc[:, 0] @ loc[:, 1])  # rel_poses's products, parents first
    # the heel in the femur's frame at F = 0
    vs = (hip_inv @ heel)[:, :3, 3]
    xs, betas = [], []  # libm's asin and atan2, as the scalar solve has them
    for (vx, vy), hy in zip(vs[:, :2].tolist(), hys.tolist()):
        r = math.hypot(vx, vy)
        betas.append(math.atan2(vy, vx))
        xs.append(math.asin(max(-1.0, min(1.0, -hy / r))))
    x, beta = np.array(xs), np.array(betas)
    cands = np.degrees(np.array([x - beta, math.pi - x - beta]))
    cands = ((cands + 180.0) % 360.0) - 180.0
    guess = np.asarray(guesses, dtype=float)
    # the nearer branch; the first on a tie
    return np.where(np.abs(cands[1] - guess) < np.abs(cands[0] - guess), cands[1], cands[0]), parts


def toe_floor_height(figure, lg: _Legs, s: str) -> float:
    """0: the toe limb's joint (the ball) lies on the sole; kept as a function so a figure with
    a ball above its sole would say so."""
    return 0.0
