"""The gait of one swing: the joint angles of the three stages (seed 4.3.8.1, Figures 4-16
and 4-19), and the step length and speed they give (docs/walking.md)."""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from bas.errors import SkillError
from bas.geometry import rigid_inverses, rotations3_x, rotations3_y, rotations3_z
from bas.skills.walking._chains import rel_poses
from bas.skills.walking._phases import MIN_FORWARD, HumanSwing, plan_batch

#: Largest change of direction in one swing (seed Figure 4-19), degrees.
MAX_TURN_DEG = 70.0
#: Angle between the legs at a full forward stride (seed Figure 4-20), degrees.
MAX_STRIDE_DEG = 44.0
#: Longest forward swing with human phases, fractions of a full stride (a fast walk's step).
MAX_HUMAN_FORWARD = 1.4
#: Angle between the legs at a full sideways step, degrees.
MAX_SIDE_DEG = 24.0
#: Knee flexion of the lifted swing leg (stage 1), forward / backward steps, degrees.
LIFT_KNEE_DEG = (40.0, 36.0)
#: Knee flexion of the retracted trailing leg (end of stage 3), degrees.
RETRACT_KNEE_DEG = 32.0
#: Margin (degrees of hip flexion) that keeps the swing foot descending at heel strike and the
#: trailing foot rising at toe-off (docs/walking.md, "Clearance").
_HIP_MARGIN_DEG = 4.0
#: Half the distance between the hips over the leg (hip to ankle) of the human figure:
#: 0.055 / 0.86. A turn in place lands its foot where the feet-together stance about the point
#: it started from puts it (:func:`recentred_stride`), so it ends where it began; the angles
#: depend on the figure only through this ratio.
HIP_OVER_LEG = 0.055 / 0.86


#: The walk ratio: step length over cadence, metres per (step a minute). It is nearly the same
#: at every walking speed (Sekiya and Nagasaki 1998, docs/walking.md "Speed"), so step length and
#: cadence each grow as the square root of the speed. This one is the human figure's own: its
#: full stride (0.637 m measured) at the default 100 steps a minute, for its 0.86 m leg.
WALK_RATIO_M = 0.0064
#: The leg (hip to ankle, m) ``WALK_RATIO_M`` is for; a figure's walk ratio scales with its leg.
WALK_RATIO_LEG_M = 0.86
#: The speeds ``walk_to(speed=)`` takes, m/s (slow to fast walking).
SPEED_RANGE_MPS = (0.6, 1.8)
#: The speed of ``walk_to`` when neither ``speed`` nor ``stage`` is given, m/s: a normal adult's
#: walk, the middle of the issue's human row (105-115 steps a minute of 0.63-0.67 m: 1.10 to
#: 1.28 m/s; Perry, "Gait Analysis"; Winter, "Biomechanics and Motor Control of Human
#: Movement"), a little under the comfortable speed of adults aged 20-59 (1.27-1.47 m/s,
#: Bohannon, "Comfortable and maximum walking speed of adults aged 20-79 years", Age and Ageing
#: 26, 1997). Made as any ``speed`` is (:func:`pace_for`; docs/walking.md "Speed").
DEFAULT_SPEED_MPS = 1.2


@dataclass(frozen=True)
class Pace:
    """How a walk at a requested speed is made (:func:`pace_for`).

    ``speed`` (m/s) asked; ``step_m`` and ``cadence`` (steps a minute) the walk ratio's for it
    (the relation: ``step_m * cadence / 60 = speed``); ``stage`` the frames a stage of the walk's
    swings (an integer: a swing lasts ``3 * stage`` frames, so the cadence made is
    ``60 fps / (3 stage)``, the nearest to the relation's), and ``stride`` the fraction of a
    full stride whose step, made at that cadence, walks at ``speed``."""

    speed: float
    step_m: float
    cadence: float
    stage: int
    stride: float

    def made_cadence(self, fps: int) -> float:
        """The cadence the walk makes at ``fps``, steps a minute."""
        return 60.0 * fps / (3 * self.stage)


def check_speed(speed, who: str = "walk_to") -> float:
    """``speed`` as a float: 0 (the default pace) or within ``SPEED_RANGE_MPS``; else a
    :class:`SkillError` that says what is allowed."""
    lo, hi = SPEED_RANGE_MPS
    try:
        v = float(speed)
    except (TypeError, ValueError):
        v = math.nan
    if isinstance(speed, bool) or not (v == 0.0 or lo <= v <= hi):
        raise SkillError(
            f"{who}: speed must be a walking speed in m/s from {lo:g} to {hi:g} (0: the default"
            f" pace), got {speed!r}"
        )
    return v


def pace_for(speed: float, fps: int, leg_m: float = WALK_RATIO_LEG_M) -> Pace:
    """The stage and stride of a walk at ``speed`` m/s (within ``SPEED_RANGE_MPS``) at ``fps``.

    The relation (constant walk ratio ``r = WALK_RATIO_M * leg_m / WALK_RATIO_LEG_M``):
    ``step = sqrt(r * 60 v)`` metres, ``cadence = sqrt(60 v / r)`` steps a minute. The swing
    lasts a whole number of frames, ``3 * stage``: the stage is the one whose cadence is
    nearest the relation's (on a log scale), of those at which the step stays within
    ``MAX_HUMAN_FORWARD`` of a stride; the stride is then the one whose step (``2 L sin(22 f)``,
    :func:`step_length_m`) makes the speed at that cadence exactly."""
    v = float(speed)
    ratio = WALK_RATIO_M * leg_m / WALK_RATIO_LEG_M
    step = math.sqrt(ratio * 60.0 * v)
    cadence = math.sqrt(60.0 * v / ratio)
    ideal = 20.0 * fps / cadence  # frames a stage at the relation's cadence
    stages = sorted(
        {max(3, math.floor(ideal)), max(3, math.ceil(ideal))},
        key=lambda st: abs(math.log(st / ideal)),
    )
    for st in stages + [st - 1 for st in stages if st > 3]:
        made = v * 3 * st / fps
        sin_a = made / (2.0 * leg_m)
        if sin_a < 1.0:
            f = math.degrees(math.asin(sin_a)) / (MAX_STRIDE_DEG / 2.0)
            if f <= MAX_HUMAN_FORWARD:
                return Pace(v, step, cadence, st, f)
    raise SkillError(f"no pace walks at {v:g} m/s at {fps} frames a second")


def has_human_swing(figure) -> bool:
    """Whether ``figure`` swings forward with human phases: a pelvis, and legs with a heel and
    a toe limb (:mod:`._phases`)."""
    need = ["pelvis"] + [
        f"{s}_{p}" for s in "lr" for p in ("femur", "tibia", "foot", "heel", "toe")
    ]
    return all(n in figure.index for n in need)


def human_step_m(figure, forward) -> np.ndarray:
    """The step (m) of a steady straight walk of swings with human phases at each of the
    forward fractions ``forward`` (K,): the body's travel in one swing, which in a walk that
    repeats itself is the distance along the heading from one heel strike to the next.

    Exact, from the planned heel-strike pose (:func:`plan_batch`; it does not depend on the
    pose a steady swing starts from nor on its stage): the swing heel, where it strikes,
    relative to the support ball, which has held since heel off (the heel rise rolls the foot
    about it), plus the ball's distance ahead of the support heel where that struck (the foot
    flat: 0.19 m for the human figure). So it counts everything the swing does to the step:
    the heel rise of the trailing foot, the stance knee, the pelvis's rotation, the heel
    strike solved for the floor."""
    f = np.atleast_1d(np.asarray(forward, dtype=float))
    a0 = np.zeros((len(figure.names), 3))
    a0[figure.index["l_femur"], 2] = -MID_STEP_HIP_DEG  # mid-walk: the support leg not upright
    a, _, ic = plan_batch(
        figure, a0, [HumanSwing("r", float(x), 0.0) for x in f], 3, solve_trailing=False
    )
    r = rel_poses(figure, a[:, ic], ("l_toe", "r_heel"))
    heel = (rigid_inverses(r["l_toe"]) @ r["r_heel"])[:, 0, 3]
    r0 = rel_poses(figure, a0, ("l_heel", "l_toe"))
    ball = (rigid_inverses(r0["l_heel"]) @ r0["l_toe"])[0, 3]
    return heel + ball


#: The support hip (femur Z, degrees of extension) of the pose :func:`human_step_m` plans a
#: swing from: any but 0 (a first step from standing reaches further back).
MID_STEP_HIP_DEG = 5.0


#: The forward fractions of the table :func:`gait_forward` inverts: every 0.0025 of a stride
#: from ``MIN_FORWARD`` to 1.6 (past the planned fraction of ``MAX_HUMAN_FORWARD``, 1.41).
_TABLE_FORWARD = np.linspace(MIN_FORWARD, 1.6, 521)


class _Geometry:
    """A figure, hashed and compared by what :func:`human_step_m` reads of it (its limbs,
    offsets, limits and orders): figures of one geometry share one table."""

    def __init__(self, figure):
        self.figure = figure
        self.key = (
            figure.names,
            figure.parents.tobytes(),
            figure.offsets.tobytes(),
            figure.limits.tobytes(),
            figure.orders.tobytes(),
        )

    def __hash__(self) -> int:
        return hash(self.key)

    def __eq__(self, other) -> bool:
        return isinstance(other, _Geometry) and self.key == other.key


@functools.lru_cache(maxsize=16)
def _table(geometry: _Geometry) -> np.ndarray:
    got = human_step_m(geometry.figure, _TABLE_FORWARD)
    bad = np.flatnonzero(np.diff(got) <= 0.0)
    if bad.size:  # np.interp needs a step that grows with the stride to invert it
        at = float(_TABLE_FORWARD[bad[0]])
        raise SkillError(
            f"figure {geometry.figure.name!r}: its swing with human phases steps no further at"
            f" {at + 0.0025:.4f} of a stride than at {at:.4f} ({got[bad[0] + 1]:.4f} against"
            f" {got[bad[0]]:.4f} m), so a stride cannot be planned from its step; legs of"
            " other proportions (the human figure's step grows from 0.27 to 0.99 m)"
        )
    got.flags.writeable = False
    return got


def _step_table(figure) -> np.ndarray:
    """:func:`human_step_m` at ``_TABLE_FORWARD`` for ``figure`` (made once per figure
    geometry)."""
    return _table(_Geometry(figure))


def gait_forward(figure, forward):
    """The forward fraction a swing with human phases is planned at (:class:`HumanSwing`'s
    ``forward``, which its angles scale with) for a stride of ``forward`` (a fraction of a full
    stride, as every swing takes it): the one whose steady step (:func:`human_step_m`) is the
    compass swing's, ``2 L sin(22 forward)`` (:func:`step_length_m`). So a fraction of a stride
    is one distance in both gaits, whatever the human phases do to the step (the trailing
    heel's rise lifts the body at heel strike and the leading heel reaches less far: 0.600 m
    at a full stride planned as 1.0, 7 % short), and the speed of a pace (:func:`pace_for`)
    and of the stride the walker chooses follow the compass formula. Inverted from a table of
    :func:`human_step_m` (linear between fractions 0.0025 apart): within 6e-7 m of the step,
    3e-5 m about 0.984 planned, where the step has a kink (the heel strike's hip flexion passes
    18 deg: shorter strides reach with the swing ankle toes up further, 25 - 3 - flexion).
    Never below ``forward``: a stride shorter than the one where both gaits step alike (~0.55)
    is planned as asked and steps further than the compass formula (at ``MIN_FORWARD`` 0.272
    against 0.198 m); every pace's stride (0.77 and up, :func:`pace_for`) is above it.
    ``forward`` a float or an array; the same for a figure without the human phases'
    limbs (:func:`has_human_swing`)."""
    if not has_human_swing(figure):
        return forward
    half = np.asarray(forward, float) * (MAX_STRIDE_DEG / 2.0)
    compass = 2.0 * leg_length_m(figure) * np.sin(np.radians(half))
    got = np.interp(compass, _step_table(figure), _TABLE_FORWARD)
    # Short strides (below ~0.55, where the human swing already steps further than the compass
    # formula) are planned as asked: their steps stay distinct and growing with the stride (the
    # table's floor, MIN_FORWARD's step 0.272 m, would make every stride of 0.30-0.41 one step).
    got = np.maximum(got, forward)
    return float(got) if np.ndim(got) == 0 else got


def planned_swings(figure, swings: list[HumanSwing]) -> list[HumanSwing]:
    """``swings`` (their ``forward`` a stride, as asked) as they are planned: each at its
    :func:`gait_forward`. The swing skills and the walker's prediction both plan these, so
    the prediction stays the swing made."""
    fs = gait_forward(figure, np.array([sw.forward for sw in swings]))
    return [HumanSwing(sw.side, float(f), sw.turn) for sw, f in zip(swings, fs)]


def walk_pace(speed, stage, fps: int, leg_m: float = WALK_RATIO_LEG_M, who: str = "walk_to"):
    """The :class:`Pace` of a walk asked for ``speed`` (m/s, 0 = none given) and ``stage``
    (frames, 0 = none given) at ``fps``: ``speed``'s (:func:`pace_for`); None for a ``stage``
    alone (full strides at that stage, the seed's parameter); ``DEFAULT_SPEED_MPS``'s when
    neither is given, or None (full strides at :func:`default_stage`) at a frame rate too low
    for it (under 13 fps: a stage is at least 3 frames, and 1.2 m/s at 3 frames a stage would
    take strides past ``MAX_HUMAN_FORWARD``). Both given, or a speed out of range, is a
    :class:`SkillError`."""
    v = check_speed(speed, who)
    if v and int(stage):
        raise SkillError(f"{who}: give speed or stage, not both (speed {speed!r}, stage {stage!r})")
    if int(stage):
        return None
    if v:
        return pace_for(v, fps, leg_m)
    try:
        return pace_for(DEFAULT_SPEED_MPS, fps, leg_m)
    except SkillError:
        return None


def default_stage(fps: int) -> int:
    """Frames per walking stage for a human pace: ``round(fps / 5)`` (5 at 25 fps: a swing of
    0.6 s, 100 steps a minute)."""
    return max(1, round(fps / 5.0))


def _wrap(angle_deg: float) -> float:
    return (angle_deg + 180.0) % 360.0 - 180.0


def _turn_to_deg(d, heading_deg: float) -> float:
    """The turn, degrees in -180..180, from ``heading_deg`` to the floor direction ``d``
    (x, z); a heading turns +x towards -z, as ``geometry.yaw_deg_of``."""
    return _wrap(math.degrees(math.atan2(-d[1], d[0])) - heading_deg)


def _other(side: str) -> str:
    return "l" if side == "r" else "r"


# ---------------------------------------------------------------------------------------------
# The joint angles of one leg.


def leg_angles(
    abduct_deg: float, flex_deg: float, knee_deg: float = 0.0, twist_deg: float = 0.0
) -> tuple[float, float, float, float, float, float]:
    """Angles of a leg whose foot is flat and turned ``twist_deg`` about the vertical from the
    body, the thigh pointing ``Rx(abduct) @ Rz(flex) @ (0, -1, 0)`` in the body frame.

    Without abduction the femur is ``Ry(twist) @ Rz(flex)`` (the figure's XYZ order: the stride
    is in the plane of the foot) and the foot is compensated at the ankle:
    ``foot Z = -(flex + knee)``. With abduction the femur is ``Rx(abduct) @ Rz(flex) @ Ry(rho)``,
    the spin ``rho`` about the thigh solved in closed form so that the foot rotation
    ``(femur @ Rz(knee)).T @ Ry(twist)`` has no Y part (the foot has X and Z only), then
    written as the femur's X, Y, Z angles.

    Returns
    -------
    (femur X, femur Y, femur Z, tibia Z, foot X, foot Z), degrees
    """
    x, z, k, t = float(abduct_deg), float(flex_deg), float(knee_deg), float(twist_deg)
    if x == 0.0:
        return (0.0, t, z, k, 0.0, -(z + k))
    p = rotations3_x(x) @ rotations3_z(z)
    m = p.T @ rotations3_y(t)
    kr = math.radians(k)
    # foot Y = 0  <=>  A cos(rho) + B sin(rho) + C = 0
    a_, b_, c_ = math.cos(kr) * m[0, 2], -math.cos(kr) * m[2, 2], math.sin(kr) * m[1, 2]
    r = math.hypot(a_, b_)
    phi = math.atan2(b_, a_)
    delta = math.acos(max(-1.0, min(1.0, -c_ / r)))
    rho = min((phi + delta, phi - delta), key=lambda v: abs(_wrap(math.degrees(v) - t)))
    femur = p @ rotations3_y(math.degrees(rho))
    fx = math.degrees(math.atan2(-femur[1, 2], femur[2, 2]))
    fy = math.degrees(math.asin(max(-1.0, min(1.0, femur[0, 2]))))
    fz = math.degrees(math.atan2(-femur[0, 1], femur[0, 0]))
    foot = (femur @ rotations3_z(k)).T @ rotations3_y(t)
    ax = math.degrees(math.atan2(-foot[1, 2], foot[2, 2]))
    az = math.degrees(math.atan2(-foot[0, 1], foot[0, 0]))
    return (fx, fy, fz, k, ax, az)


def _put(targets: dict, side: str, leg: tuple) -> None:
    fx, fy, fz, kz, ax, az = leg
    targets[(f"{side}_femur", "X")] = fx
    targets[(f"{side}_femur", "Y")] = fy
    targets[(f"{side}_femur", "Z")] = fz
    targets[(f"{side}_tibia", "Z")] = kz
    targets[(f"{side}_foot", "X")] = ax
    targets[(f"{side}_foot", "Z")] = az


@dataclass(frozen=True)
class BallTurn:
    """A turn in place on the ball of the support foot (:mod:`._ballturn`): the swing leg
    (``"r"``/``"l"``) and the turn, degrees (+ = left); ``twist_deg`` and ``body_y_deg`` are
    what :func:`compass_targets` takes for a figure without a ball to turn on
    (:meth:`compass`)."""

    side: str
    turn: float
    twist_deg: float = 0.0
    body_y_deg: float = 0.0

    def compass(self) -> list[dict]:
        """The compass swing's turn in place (about the ankle, landing re-centred)."""
        return compass_targets(self.side, 0.0, 0.0, self.turn, self.twist_deg, self.body_y_deg)


def swing_targets(
    side: str,
    forward: float,
    sideways: float,
    turn_deg: float,
    twist_deg: float = 0.0,
    body_y_deg: float = 0.0,
):
    """What one swing does: for a forward swing with human phases (``forward`` at least
    ``MIN_FORWARD``, not sideways) its :class:`HumanSwing` (the frames are planned from the pose
    when it starts, :func:`plan_swing`); for a turn in place (no stride, a turn) its
    :class:`BallTurn` (on the ball of the support foot, planned from the pose too); for the
    others the compass swing's three keyframes, :func:`compass_targets`."""
    if is_human(forward, sideways):
        return HumanSwing(side, float(forward), float(turn_deg))
    if is_turn_in_place(forward, sideways, turn_deg):
        return BallTurn(side, float(turn_deg), float(twist_deg), float(body_y_deg))
    return compass_targets(side, forward, sideways, turn_deg, twist_deg, body_y_deg)


def is_turn_in_place(forward: float, sideways: float, turn_deg: float) -> bool:
    """Whether a swing is a turn in place: no stride forward, back or sideways, a turn."""
    return sideways == 0.0 and forward == 0.0 and turn_deg != 0.0


def is_human(forward: float, sideways: float) -> bool:
    """Whether a swing takes the human phases (forward, not sideways, at least
    ``MIN_FORWARD`` of a stride); the others are the seed's compass swing."""
    return sideways == 0.0 and forward >= MIN_FORWARD


def sole_flat(actor, side: str, tol_m: float = 0.005) -> bool:
    """Whether the foot of ``side`` stands flat on the floor: its heel and ball (or, for a
    figure without a heel limb, its ankle and tip) within ``tol_m`` of it."""
    fig = actor.figure
    heel = f"{side}_heel" if f"{side}_heel" in fig.index else f"{side}_foot"
    return abs(actor.limb2world(heel)[1, 3]) < tol_m and abs(actor.tip(f"{side}_foot")[1]) < tol_m


def rolled(figure, angles, side: str) -> float:
    """How far the foot of ``side`` is still rolled about its heel (its heel Z, degrees; - =
    toes up): what is left of the landing roll when a swing with human phases ends
    (``_phases.ROLL_END``); 0 for a figure without a heel limb."""
    i = figure.index.get(f"{side}_heel")
    return 0.0 if i is None else float(angles[i, 2])


def roll_flat(figure, angles, side: str):
    """``angles`` (L, 3) with the landing roll of foot ``side`` finished: heel Z 0 and the foot
    Z taking it over (clamped to its limits, as a bend is), so the sagittal angles from the
    body down to the heel keep their sum: the body stays upright while the foot rolls flat
    about the fixed heel. A copy."""
    out = angles.copy()
    h, f = figure.index[f"{side}_heel"], figure.index[f"{side}_foot"]
    lo, hi = figure.limits[f, 2]
    out[f, 2] = min(max(out[f, 2] + out[h, 2], lo), hi)
    out[h, 2] = 0.0
    return out


def recentred_stride(side: str, forward: float, turn_deg: float) -> tuple[float, float]:
    """Stage 2's half-angles (forward ``a``, abduction ``b``, degrees) of a compass swing of
    ``side`` with ``forward`` (fraction of a full stride) and a turn of ``turn_deg``, not
    sideways, re-centred: the swing foot lands where the rest point (over the feet closed)
    is ``2 L sin(22 forward)`` ahead of the rest point the swing started from, along the new
    heading (a turn in place, ``forward`` 0, ends where it began).

    Why: the turn of stage 1 pivots the body about the support ankle, which is ``r`` (half the
    hips' distance) to the side of the rest point, so the body ends ``2 r sin(T / 2)`` from
    where it stood. The two legs of stage 2 are mirror images in the body's frame (the new
    heading), so the swing ankle lands ``2 L sin a`` ahead of the support ankle and
    ``2 r + 2 L cos a sin b`` to the side; the rest point is then ``r`` back towards the
    support side. Asking that it be the old one, moved ``2 L sin(22 f)`` on, gives in closed
    form (``sigma`` +1 for the right leg, -1 for the left; ``h = r / L``)::

        sin a = sin(22 f) - sigma h sin(T) / 2
        sin b = -h (1 - cos T) / (2 cos a)         (b < 0: towards the support foot)
    """
    h = HIP_OVER_LEG
    t = math.radians(turn_deg)
    sigma = 1.0 if side == "r" else -1.0
    sin_a = math.sin(math.radians(forward * MAX_STRIDE_DEG / 2.0)) - sigma * h * math.sin(t) / 2
    a = math.asin(max(-1.0, min(1.0, sin_a)))
    b = math.asin(-h * (1.0 - math.cos(t)) / (2.0 * math.cos(a)))
    return math.degrees(a), math.degrees(b)


def compass_targets(
    side: str,
    forward: float,
    sideways: float,
    turn_deg: float,
    twist_deg: float = 0.0,
    body_y_deg: float = 0.0,
) -> list[dict]:
    """The leg and body targets at the end of the three stages of one compass swing (the
    seed's, Figure 4-16: side steps, back steps, short steps and turns in place). A turn in
    place (``forward`` and ``sideways`` 0) lands re-centred (:func:`recentred_stride`): it ends
    where it began.

    Parameters
    ----------
    side : "r" or "l"
        The swing leg; the other one supports.
    forward : float in [-1, 1]
        Fraction of the full stride (44 degrees between the legs); negative steps back.
    sideways : float in [0, 1]
        Fraction of the full sideways step (24 degrees), towards the swing leg's side.
    turn_deg : float
        Change of direction in stage 1 (already clamped), + = left.
    twist_deg : float
        Current yaw of the support foot relative to the body (0 after a swing).
    body_y_deg : float
        Current body Y angle.

    Returns
    -------
    list of 3 dicts ``{(limb, axis): degrees}``
    """
    w, s = side, _other(side)
    sx = -1.0 if w == "r" else 1.0  # abduction: -X for the right leg, +X for the left
    a = forward * MAX_STRIDE_DEG / 2.0
    b = sideways * MAX_SIDE_DEG / 2.0
    if is_turn_in_place(forward, sideways, turn_deg):
        # a turn in place lands where the turn about the support ankle does not carry it
        a, b = recentred_stride(side, forward, turn_deg)
    # The support leg sweeps uniformly from +a to -a over the three stages (compass gait):
    # +c at the end of stage 3 (body behind the new support foot), -c at the end of stage 1.
    c = math.degrees(math.asin(math.sin(math.radians(a)) / 3.0))
    # the lift and retract poses of the step asked for (a turn in place lifts as a forward one)
    sg = 1.0 if forward >= 0.0 else -1.0
    knee = LIFT_KNEE_DEG[0] if forward >= 0.0 else LIFT_KNEE_DEG[1]
    lift_hip = c + 0.52 * knee + _HIP_MARGIN_DEG * sg
    retract_hip = 0.52 * RETRACT_KNEE_DEG - c - _HIP_MARGIN_DEG * sg
    twist1 = twist_deg - turn_deg

    k1: dict = {("body", "Y"): body_y_deg + turn_deg}
    _put(k1, s, leg_angles(0.0, -c, 0.0, twist1))
    _put(k1, w, leg_angles(sx * b, lift_hip, -knee, 0.0))

    k2: dict = {}
    support = leg_angles(-sx * b, -a, 0.0, twist1)
    _put(k2, s, support)
    # Mirror images of one another, so both ankles are at the floor's height exactly.
    swing = leg_angles(sx * b, a, 0.0, 0.0)
    _put(k2, w, swing)

    k3: dict = {}
    _put(k3, w, leg_angles(0.0, c, 0.0, 0.0))
    _put(k3, s, leg_angles(0.0, retract_hip, -RETRACT_KNEE_DEG, 0.0))
    return [k1, k2, k3]


def leg_length_m(figure) -> float:
    """Hip to ankle of a straight leg (femur + tibia), metres (0.86 for the human figure)."""
    return (
        figure.limbs[figure.limb_index("r_femur")].length
        + figure.limbs[figure.limb_index("r_tibia")].length
    )


def step_length_m(forward: float = 1.0, leg_m: float = 0.86) -> float:
    """How far one compass swing moves the body: ``2 L sin(forward * 22 deg)`` (0.644 m at a
    full stride for the 0.86 m leg of the human figure; a swing with human phases goes about
    as far: 0.645 m measured at a full stride)."""
    return 2.0 * leg_m * math.sin(math.radians(forward * MAX_STRIDE_DEG / 2.0))


def walking_speed_mps(fps: int, forward: float = 1.0, stage: int = 0, leg_m: float = 0.86) -> float:
    """Steady walking speed: one step length per ``3 * stage`` frames."""
    stage = stage or default_stage(fps)
    return step_length_m(forward, leg_m) * fps / (3.0 * stage)
