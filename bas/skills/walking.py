"""Walking (seed 4.3.8.1), arm swing (4.3.9) and goal-directed locomotion (4.4).

A walk is a chain of *swings*. ``walk_right_swing`` / ``walk_left_swing`` are the seed's
Figure 4-16: ``save_callback(3 * stage)`` and three keyframes at 0, ``stage`` and
``2 * stage``:

1. **lift and turn** - the support foot is fixed; the swing leg lifts (hip and knee flex) and
   the body turns by ``turn`` (clamped to +-70 degrees): body Y by +turn and the support femur Y
   by -turn, "rotations of the supporting leg and the body by the same amount but in opposite
   directions" (Figure 4-19). The support leg starts to lean (body forward by a third of the
   support leg's stride).
2. **stride** - the legs open like a pair of dividers (Figure 4-20) to ``fraction_forward`` of
   44 degrees between them at the femurs' Z DOF, the swing heel strikes the floor with the foot
   flat; or a sideways step at the femurs' X DOF (``fraction_sideways`` of 24 degrees).
3. **weight transfer** - the fix passes to the front foot, the body rises over it and the
   trailing leg retracts under the body, its foot off the floor.

Every keyframe ends in an exact pose: each foot's ankle compensates its leg (foot Z = -(femur Z
+ tibia Z) in the plain case, :func:`leg_angles` in general) so the body stays upright and the
swing foot lands flat at floor height. The body only moves forward through the fix operator.
``walk_stop`` puts the lifted foot down beside the support foot (feet together, body upright,
one foot fixed). See ``docs/walking.md`` for the angles and the step length and speed formulas.

``walk_to`` plans a path with :func:`bas.planning.plan_path` and walks it as a finite-state
machine of swings chained with ``save_callback(then=)``; ``turn_to`` and ``step`` are small
compositions of the same swings.

World conventions: right-handed, Y up, floor = x-z plane; heading 0 faces +x, a positive
heading change turns left (towards -z), as :func:`bas.geometry.yaw_deg_of`.
"""

from __future__ import annotations

import difflib
import math
import re
import weakref
from collections.abc import Callable
from itertools import pairwise

import numpy as np

from bas.geometry import rigid_inverse, rotations3_x, rotations3_y, rotations3_z, yaw_deg_of
from bas.motion import SkillContext, SkillError
from bas.planning import Circle, Rect, plan_path, segment_is_free
from bas.skeleton import SkeletonPool
from bas.skills.registry import procedure

__all__ = ["walk_right_swing", "walk_left_swing", "walk_stop", "walk_to", "turn_to", "step",
           "leg_angles", "swing_targets", "default_stage", "step_length_m", "walking_speed_mps",
           "MAX_TURN_DEG", "MAX_STRIDE_DEG", "MAX_SIDE_DEG", "ARM_SWING_DEG"]

#: Largest change of direction in one swing (seed Figure 4-19), degrees.
MAX_TURN_DEG = 70.0
#: Angle between the legs at a full forward stride (seed Figure 4-20), degrees.
MAX_STRIDE_DEG = 44.0
#: Angle between the legs at a full sideways step, degrees.
MAX_SIDE_DEG = 24.0
#: Arm Z amplitude at a full stride, degrees (seed 4.3.9).
ARM_SWING_DEG = 20.0
#: Knee flexion of the lifted swing leg (stage 1), forward / backward steps, degrees.
LIFT_KNEE_DEG = (40.0, 36.0)
#: Knee flexion of the retracted trailing leg (end of stage 3), degrees.
RETRACT_KNEE_DEG = 32.0
#: Margin (degrees of hip flexion) that keeps the swing foot descending at heel strike and the
#: trailing foot rising at toe-off (docs/walking.md, "Clearance").
_HIP_MARGIN_DEG = 4.0
#: Paths keep this far (m) outside the obstacles grown by the walker's radius.
PATH_MARGIN_M = 0.1
#: Extra gap (m) the walker keeps from other actors' bounding circles.
PERSONAL_M = 0.05
#: Gap (m) between the walker's bounding circle and a prop or actor it walks to.
STAND_GAP_M = 0.15
#: A goal is reached when the body would stand this close (m) to it.
ARRIVE_M = 0.06
#: At a prop or actor the walker turns until it faces it within this, degrees.
FACE_TOL_DEG = 4.0
_LOOKAHEAD_M = 3.0  # how much of the path ahead is checked for other actors
_MAX_REPLANS = 60  # bounds on the work of one walk_to (with its max_swings)
_MAX_WAITS = 16
_FEET_DOWN_M = 0.005
_SAMPLES_PER_STAGE = 4  # poses checked per stage of a candidate swing
_SWEEP_SWINGS = 2  # how far ahead (in swings) a walking actor is kept out of the path
_PURSUIT_M = 1.5  # the walker steers at the planned line this far ahead
_PROGRESS_M = 0.05  # progress along the path that counts (m) ...
_IDLE_SWINGS = 8  # ... within this many swings (re-plan), or twice as many (fail)
_TURN_COST_M = 0.002  # landing error (m) worth one degree less turning
_EXACT_M = 0.015  # a waypoint this close is reached whatever lies beyond
_HUG_WEIGHT = 5.0  # metres of landing error worth one metre less room inside the margin
_SAFE_M = 0.003  # the body keeps this far out of an obstacle grown by the walker's radius

# What each walking actor will do during its current swing: (frames, (N, 2) floor points).
_INTENTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


def default_stage(fps: int) -> int:
    """Frames per walking stage for a human pace: ``round(fps / 5)`` (5 at 25 fps: a swing of
    0.6 s, 100 steps a minute)."""
    return max(1, round(fps / 5.0))


def _wrap(angle_deg: float) -> float:
    return (angle_deg + 180.0) % 360.0 - 180.0


def _other(side: str) -> str:
    return "l" if side == "r" else "r"


# ---------------------------------------------------------------------------------------------
# The joint angles of one leg.


def leg_angles(abduct_deg: float, flex_deg: float, knee_deg: float = 0.0,
               twist_deg: float = 0.0) -> tuple[float, float, float, float, float, float]:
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
    rho = min((phi + delta, phi - delta),
              key=lambda v: abs(_wrap(math.degrees(v) - t)))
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


def swing_targets(side: str, forward: float, sideways: float, turn_deg: float,
                  twist_deg: float = 0.0, body_y_deg: float = 0.0) -> list[dict]:
    """The leg and body targets at the end of the three stages of one swing.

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
    # The support leg sweeps uniformly from +a to -a over the three stages (compass gait):
    # +c at the end of stage 3 (body behind the new support foot), -c at the end of stage 1.
    c = math.degrees(math.asin(math.sin(math.radians(a)) / 3.0))
    sg = 1.0 if a >= 0.0 else -1.0
    knee = LIFT_KNEE_DEG[0] if a >= 0.0 else LIFT_KNEE_DEG[1]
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


def _arm_targets(side: str, forward: float) -> list[dict]:
    """Arm Z at the three stage ends: each arm swings opposite to its leg (seed 4.3.9)."""
    a = forward * MAX_STRIDE_DEG / 2.0
    c = math.degrees(math.asin(math.sin(math.radians(a)) / 3.0))
    k = ARM_SWING_DEG / (MAX_STRIDE_DEG / 2.0)
    out = []
    for v in (c, a, c):
        out.append({f"{side}_arm": -k * v, f"{_other(side)}_arm": k * v})
    return out


def swinging_arms(actor) -> list[str]:
    """The arms that swing while ``actor`` walks: the gesture is on (``actor.gestures``) and the
    hand holds nothing (``actor.holding``)."""
    out = []
    for s in ("l", "r"):
        busy = any(h.startswith(f"{s}_") for h in actor.holding)
        if actor.gestures.get(f"{s}_arm_swing", True) and not busy:
            out.append(f"{s}_arm")
    return out


def leg_length_m(figure) -> float:
    """Hip to ankle of a straight leg (femur + tibia), metres."""
    return figure.limbs[figure.limb_index("r_femur")].length + \
        figure.limbs[figure.limb_index("r_tibia")].length


def step_length_m(forward: float = 1.0, leg_m: float = 0.94) -> float:
    """How far one swing moves the body: ``2 L sin(forward * 22 deg)`` (0.704 m at a full
    stride for the 0.94 m leg of the human figure)."""
    return 2.0 * leg_m * math.sin(math.radians(forward * MAX_STRIDE_DEG / 2.0))


def walking_speed_mps(fps: int, forward: float = 1.0, stage: int = 0,
                      leg_m: float = 0.94) -> float:
    """Steady walking speed: one step length per ``3 * stage`` frames."""
    stage = stage or default_stage(fps)
    return step_length_m(forward, leg_m) * fps / (3.0 * stage)


# ---------------------------------------------------------------------------------------------
# The swings (seed Figures 4-16 and 4-19).


def turn_stride_cap(turn_deg: float) -> float:
    """Largest stride fraction with a turn: 1 up to 20 degrees, none from 55 (a sharp turn is
    made in place, so the body does not drift along the old heading: docs/walking.md)."""
    return min(1.0, max(0.0, (55.0 - abs(turn_deg)) / 35.0))


def _stage_of(ctx: SkillContext, stage: int) -> int:
    stage = int(stage)
    if stage < 0:
        raise SkillError(f"stage must be >= 1 frame (0 = the human pace), got {stage}")
    return stage or default_stage(ctx.fps)


def _yaw_of(ctx: SkillContext, limb: str) -> float:
    return yaw_deg_of(ctx.actor.limb2world(limb))


def _support_twist(ctx: SkillContext, support_side: str) -> float:
    return _wrap(_yaw_of(ctx, f"{support_side}_foot") - _yaw_of(ctx, "body"))


def _schedule_swing(ctx: SkillContext, side: str, fraction_forward: float,
                    fraction_sideways: float, turn: float, stage: int) -> None:
    stage = _stage_of(ctx, stage)
    name = f"walk_{'right' if side == 'r' else 'left'}_swing"
    f, sw, t = float(fraction_forward), float(fraction_sideways), float(turn)
    if not all(math.isfinite(v) for v in (f, sw, t)):
        raise SkillError(f"{name}: fractions and turn must be finite numbers")
    if abs(t) > MAX_TURN_DEG:
        clamped = math.copysign(MAX_TURN_DEG, t)
        ctx.warn(f"{name}: turn {t:g} clamped to {clamped:g} (at most {MAX_TURN_DEG:g} degrees "
                 "a swing)")
        t = clamped
    if not -1.0 <= f <= 1.0:
        ctx.warn(f"{name}: fraction_forward {f:g} clamped to [-1, 1]")
        f = min(max(f, -1.0), 1.0)
    if not 0.0 <= sw <= 1.0:
        ctx.warn(f"{name}: fraction_sideways {sw:g} clamped to [0, 1] (a sideways step goes "
                 "towards the swing leg's side)")
        sw = min(max(sw, 0.0), 1.0)
    if sw > 0.0 and t != 0.0:
        ctx.warn(f"{name}: a sideways step does not turn; turn {t:g} ignored")
        t = 0.0
    s = _other(side)
    kfs = swing_targets(side, f, sw, t, _support_twist(ctx, s), ctx.angle("body", "Y"))
    arms = swinging_arms(ctx.actor)
    arm_kfs = _arm_targets(side, f)
    ctx.save_callback(3 * stage)
    for k, kf in enumerate(kfs):
        ctx.start(k * stage)
        if k == 0:
            ctx.fix(f"{s}_foot")  # the supporting leg (Figure 4-19)
        elif k == 2:
            ctx.fix(f"{side}_foot")  # the weight passes to the front foot
        for (limb, axis), v in kf.items():
            ctx.bend(limb, axis, v, stage)
        for arm in arms:
            ctx.bend(arm, "Z", arm_kfs[k][arm], stage)


@procedure("walk_right_swing")
def walk_right_swing(ctx: SkillContext, fraction_forward: float = 1.0,
                     fraction_sideways: float = 0.0, turn: float = 0.0, stage: int = 0):
    """Swing the right leg with the left foot fixed (seed Figure 4-16).

    ``fraction_forward`` of a full stride (44 degrees between the legs; negative steps back),
    ``fraction_sideways`` of a full sideways step to the right, ``turn`` degrees (+ = left,
    clamped to +-70), ``stage`` frames per stage (0 = the human pace at the world's fps). Ends
    with the body upright over the right foot (fixed) and the left foot lifted under the body.
    """
    _schedule_swing(ctx, "r", fraction_forward, fraction_sideways, turn, stage)


@procedure("walk_left_swing")
def walk_left_swing(ctx: SkillContext, fraction_forward: float = 1.0,
                    fraction_sideways: float = 0.0, turn: float = 0.0, stage: int = 0):
    """Swing the left leg with the right foot fixed; the mirror of :func:`walk_right_swing`."""
    _schedule_swing(ctx, "l", fraction_forward, fraction_sideways, turn, stage)


def _support_side(actor) -> str | None:
    fixed = actor.fixed_limb
    return fixed[0] if fixed in ("l_foot", "r_foot") else None


@procedure("walk_stop")
def walk_stop(ctx: SkillContext, stage: int = 0):
    """Put the lifted foot down beside the fixed one and stand upright (feet together).

    The fixed foot stays fixed (the left one is fixed if none is); free arms return to 0."""
    stage = _stage_of(ctx, stage)
    s = _support_side(ctx.actor) or "l"
    k: dict = {}
    _put(k, s, leg_angles(0.0, 0.0, 0.0, _support_twist(ctx, s)))
    _put(k, _other(s), leg_angles(0.0, 0.0, 0.0, 0.0))
    ctx.start(0)
    ctx.fix(f"{s}_foot")
    for (limb, axis), v in k.items():
        ctx.bend(limb, axis, v, stage)
    for arm in swinging_arms(ctx.actor):
        ctx.bend(arm, "Z", 0.0, stage)
    ctx.save_callback(stage)


# ---------------------------------------------------------------------------------------------
# Where a swing will leave the walker: exact forward kinematics of the keyframe poses.


class _Kinematics:
    """Relative limb poses (floor frame = identity) of hypothetical poses of one figure, in a
    scratch :class:`SkeletonPool` so that a batch of candidates costs one traversal."""

    def __init__(self, figure, rows: int = 3 * 4 * 9):
        self.figure = figure
        self.pool = SkeletonPool(figure)
        for _ in range(rows):
            self.pool.add(np.eye(4))
        self.rows = rows
        zero = self.rel(np.zeros((1, len(figure.limbs), 3)))[0]
        body = zero[figure.root]
        # foot2body of the feet-together stance: the rest position over each foot.
        self.rest_of = {s: rigid_inverse(zero[figure.index[f"{s}_foot"]]) @ body for s in "lr"}

    def rel(self, angles: np.ndarray) -> np.ndarray:
        """``limb2floor`` (K, L, 4, 4) of each pose of ``angles`` (K, L, 3), degrees."""
        out = np.empty(angles.shape[:2] + (4, 4))
        for k0 in range(0, angles.shape[0], self.rows):
            chunk = angles[k0:k0 + self.rows]
            k = chunk.shape[0]
            self.pool.angles[:k] = chunk
            self.pool.solve(rows=np.arange(k))
            out[k0:k0 + k] = self.pool.limb2world[:k]
        return out

    def apply(self, base_angles: np.ndarray, targets: dict) -> np.ndarray:
        out = base_angles.copy()
        fig = self.figure
        for (limb, axis), v in targets.items():
            li = fig.index[limb]
            ai = "XYZ".index(axis)
            lo, hi = fig.limits[li, ai]
            out[li, ai] = min(max(v, lo), hi)
        return out


class _Walker:
    """The finite-state machine of ``walk_to``, ``turn_to`` and ``step``: one decision per swing.

    State between swings: the support foot (fixed), the path and the index of the waypoint
    aimed at, counters that bound the work (swings, re-plans, waits).
    """

    def __init__(self, ctx: SkillContext, stage: int, stride: float, max_swings: int):
        self.world = ctx.world
        self.actor = ctx.actor
        self.name = ctx.actor.name
        self.stage = _stage_of(ctx, stage)
        self.stride = min(max(float(stride), 0.05), 1.0)
        self.max_swings = int(max_swings)
        self.radius = ctx.actor.radius
        self.clearance = self.radius + PATH_MARGIN_M
        self.kin = _Kinematics(ctx.actor.figure)
        self.swings = 0
        self.replans = 0
        self.waits = 0
        self.face_swings = 0
        self.stalls = 0
        self.seen: dict[str, tuple[int, np.ndarray]] = {}  # other actors at the last look
        self.velocity: dict[str, np.ndarray] = {}  # their floor velocity, metres per frame
        self.on_done: Callable[[SkillContext], None] | None = None

    # -- the walker's state --------------------------------------------------------------
    def feet_down(self) -> bool:
        a = self.actor
        return all(abs(a.limb2world(f"{s}_foot")[1, 3]) < _FEET_DOWN_M
                   and abs(a.tip(f"{s}_foot")[1]) < _FEET_DOWN_M for s in "lr")

    def rest(self) -> tuple[np.ndarray, float]:
        """Where the body stands once the feet close (over the support foot), and its heading."""
        s = _support_side(self.actor)
        if s is None or self.feet_down():
            return self.actor.position().copy(), self.actor.heading_deg()
        body = self.actor.limb2world(f"{s}_foot") @ self.kin.rest_of[s]
        return body[[0, 2], 3].copy(), yaw_deg_of(body)

    def forced_side(self) -> str | None:
        """The leg that must swing next: the lifted one (None when both feet are down)."""
        if self.feet_down():
            return None
        s = _support_side(self.actor)
        return None if s is None else _other(s)

    def simulate(self, side: str, candidates) -> tuple[np.ndarray, np.ndarray]:
        """Where a swing of ``side`` with each ``(forward, turn)`` candidate takes the body.

        Exact forward kinematics of the keyframe poses and of poses within each stage (the
        angles interpolate linearly), with the fix on the support foot for stages 1-2 and
        on the landing foot for stage 3.

        Returns
        -------
        rest : (K, 2) float
            The rest position (over the landing foot, feet together) after each candidate.
        track : (K, 3 * _SAMPLES_PER_STAGE, 2) float
            The body's floor positions at evenly spaced instants of each stage.
        """
        a = self.actor
        fig = a.figure
        s = _other(side)
        si, wi, root = fig.index[f"{s}_foot"], fig.index[f"{side}_foot"], fig.root
        support2world = a.limb2world(f"{s}_foot").copy()
        twist = _wrap(yaw_deg_of(support2world) - a.heading_deg())
        now = a.angles.copy()
        n = _SAMPLES_PER_STAGE
        us = np.arange(1, n + 1)[:, None, None] / n
        rows = []
        for f, t in candidates:
            k1, k2, k3 = swing_targets(side, f, 0.0, t, twist)
            a1 = self.kin.apply(now, k1)
            a2 = self.kin.apply(a1, k2)
            a3 = self.kin.apply(a2, k3)
            for p, q in ((now, a1), (a1, a2), (a2, a3)):
                rows.extend(p + us * (q - p))
        m = 3 * n
        rel = self.kin.rel(np.stack(rows)).reshape(len(candidates), m, len(fig.limbs), 4, 4)
        rest = np.empty((len(candidates), 2))
        track = np.empty((len(candidates), m, 2))
        for k, r in enumerate(rel):
            landing = support2world @ rigid_inverse(r[2 * n - 1, si]) @ r[2 * n - 1, wi]
            for j in range(m):
                fixed, limb = (support2world, si) if j < 2 * n else (landing, wi)
                track[k, j] = (fixed @ rigid_inverse(r[j, limb]) @ r[j, root])[[0, 2], 3]
            rest[k] = (landing @ self.kin.rest_of[side])[[0, 2], 3]
        return rest, track

    def look(self) -> None:
        """Estimate the other actors' velocities from where they were at the last look."""
        now = self.world.time
        for n, o in self.world.cast.actors.items():
            if n == self.name:
                continue
            p = o.position().copy()
            v = np.zeros(2)
            if n in self.seen:
                f0, p0 = self.seen[n]
                if 0 < now - f0 <= 12 * self.stage:
                    v = (p - p0) / (now - f0)
            self.velocity[n] = v
            self.seen[n] = (now, p)

    def actor_obstacle(self, name: str):
        """Another actor as a planning obstacle: its bounding circle, or, while it walks, the
        rectangle it sweeps over the next two swings (``_SWEEP_SWINGS``)."""
        o = self.world.cast.actors[name]
        v = self.velocity.get(name, np.zeros(2))
        horizon = _SWEEP_SWINGS * 3 * self.stage
        reach = float(np.hypot(*v)) * horizon
        if reach < 0.1:
            return _actor_circle(o)
        centre = o.position() + v * horizon / 2.0
        return Rect(tuple(centre), (reach / 2.0 + o.radius, o.radius),
                    math.degrees(math.atan2(-v[1], v[0])), name=name)

    # -- scheduling ----------------------------------------------------------------------
    def publish(self, frames_ahead: np.ndarray, points: np.ndarray) -> None:
        """Tell the other walkers where this body will be (the "smart table" of seed 4.3.2):
        ``points`` (N, 2) at ``frames_ahead`` (N,) from now."""
        now = self.world.time
        _INTENTS[self.actor] = (np.concatenate([[now], now + np.asarray(frames_ahead, float)]),
                                np.vstack([self.actor.position()[None], points]))

    def swing(self, ctx: SkillContext, side: str, forward: float, turn: float,
              sideways: float = 0.0, then: Callable | None = None) -> None:
        self.swings += 1
        if sideways == 0.0:
            _, track = self.simulate(side, [(forward, turn)])
            n = _SAMPLES_PER_STAGE
            self.publish(np.arange(1, 3 * n + 1) * self.stage / n, track[0])
        else:
            self.publish(np.zeros(1), self.actor.position()[None])
        ctx.run(f"walk_{'right' if side == 'r' else 'left'}_swing", forward, sideways, turn,
                self.stage)
        ctx.save_callback(3 * self.stage, then=then or self.decide)

    def stop(self, ctx: SkillContext, fail: str | None = None) -> None:
        """Close the feet, then end (ok) or fail with ``fail``."""
        if self.feet_down() and _support_side(self.actor) is not None:
            self.publish(np.zeros(1), self.actor.position()[None])
            if fail:
                ctx.fail(fail)
            return
        self.publish(np.array([float(self.stage)]), self.rest()[0][None])
        ctx.run("walk_stop", self.stage)
        if fail:
            ctx.save_callback(self.stage, then=lambda c: c.fail(fail))
        else:
            ctx.save_callback(self.stage, then=self.on_done)

    def wait(self, ctx: SkillContext, why: str) -> None:
        """Stand still for one swing's time (bounded), then decide again."""
        self.waits += 1
        if self.waits > _MAX_WAITS:
            self.stop(ctx, fail=f"{why}; gave up after waiting {_MAX_WAITS} times")
            return
        self.publish(np.array([float(self.stage)]), self.rest()[0][None])
        if not self.feet_down():
            ctx.run("walk_stop", self.stage)
        ctx.save_callback(3 * self.stage, then=self.decide)

    def turn_swing(self, ctx: SkillContext, error_deg: float, max_turn: float,
                   then: Callable) -> None:
        t = max(-max_turn, min(max_turn, error_deg))
        side = self.forced_side() or ("r" if t >= 0 else "l")
        self.swing(ctx, side, 0.0, t, then=then)

    def decide(self, ctx: SkillContext) -> None:  # pragma: no cover - overridden
        raise NotImplementedError


# ---------------------------------------------------------------------------------------------
# Targets and obstacles.

_POINT = re.compile(r"^\s*(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|-?\.\d+)\s*,\s*"
                    r"(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|-?\.\d+)\s*$")


class _Target:
    """What a walk aims at: a point, a prop, an area or an actor, by the name in a command."""

    def __init__(self, world, walker_name: str, text: str):
        self.text = text
        m = _POINT.match(text)
        cast = world.cast
        if m:
            self.kind, self.point = "point", np.array([float(m[1]), float(m[2])])
        elif text in cast.props:
            self.kind, self.prop = "prop", cast.props[text]
        elif text in world.decor.areas:
            self.kind, self.point = "area", np.asarray(world.decor.areas[text].centre, float)
        elif text in cast.actors and text != walker_name:
            self.kind, self.other = "actor", cast.actors[text]
        else:
            names = list(cast.props) + list(world.decor.areas) + \
                [n for n in cast.actors if n != walker_name]
            near = difflib.get_close_matches(text, names, n=3, cutoff=0.5)
            hint = f"; did you mean {', '.join(near)}?" if near else ""
            raise SkillError(f"walk target {text!r} is neither a point 'x,z' nor a prop, area or "
                             f"other actor{hint}")

    @property
    def is_point(self) -> bool:
        return self.kind in ("point", "area")

    def centre(self) -> np.ndarray:
        if self.kind == "prop":
            return self.prop.position
        if self.kind == "actor":
            return self.other.position()
        return self.point

    def facing_point(self, pos: np.ndarray, default: np.ndarray) -> np.ndarray:
        """What a walker standing at ``pos`` in front of the target looks at: the nearest point
        of a rectangular prop (square to its side), else ``default`` (the centre)."""
        if self.kind == "prop" and self.prop.shape == "rect":
            p = self.prop
            r = Rect(p.position, (p.size[0] / 2.0, p.size[2] / 2.0), yaw_deg_of(p.prop2world))
            u, w = r.to_local(pos)
            hx, hz = r.half_size
            return np.asarray(r.to_world((min(max(u, -hx), hx), min(max(w, -hz), hz))))
        return np.asarray(default, float)

    def stand_points(self, near: np.ndarray, radius: float):
        """Candidate places to stand in front of the target, each with the point to face, the
        nearest to ``near`` first, at ``target edge + radius + STAND_GAP_M`` and further out."""
        gap = radius + STAND_GAP_M
        for extra in np.arange(0.0, 1.55, 0.1):
            cands = []
            if self.kind == "prop" and self.prop.shape == "rect":
                p = self.prop
                hx, hz = p.size[0] / 2.0, p.size[2] / 2.0
                r = Rect(p.position, (hx, hz), yaw_deg_of(p.prop2world))
                d = gap + extra
                ix, iz = max(hx - 0.1, 0.0), max(hz - 0.1, 0.0)  # not at the very corners
                for u in np.linspace(-ix, ix, max(2, int(2 * ix / 0.25) + 1)):
                    cands.append((r.to_world((u, hz + d)), r.to_world((u, hz))))
                    cands.append((r.to_world((u, -hz - d)), r.to_world((u, -hz))))
                for w in np.linspace(-iz, iz, max(2, int(2 * iz / 0.25) + 1)):
                    cands.append((r.to_world((hx + d, w)), r.to_world((hx, w))))
                    cands.append((r.to_world((-hx - d, w)), r.to_world((-hx, w))))
            else:
                c = self.centre()
                edge = self.prop.radius if self.kind == "prop" else self.other.radius
                rr = edge + gap + extra
                for k in range(36):
                    th = 2 * math.pi * k / 36
                    cands.append((c + rr * np.array([math.cos(th), math.sin(th)]), tuple(c)))
            cands.sort(key=lambda pf: float(np.hypot(*(np.asarray(pf[0]) - near))))
            for p, f in cands:
                yield np.asarray(p, float), np.asarray(f, float)


def prop_obstacles(world, exclude: tuple[str, ...] = ()) -> list:
    """The props in the way on the floor (``obstacle=True``, not held) as planning obstacles:
    circles, or rectangles from their size and orientation (seed 4.4.1)."""
    out = []
    for p in world.cast.props.values():
        if not p.obstacle or p.held_by is not None or p.name in exclude:
            continue
        if p.shape == "rect":
            out.append(Rect(p.position, (p.size[0] / 2.0, p.size[2] / 2.0),
                            yaw_deg_of(p.prop2world), name=p.name))
        else:
            out.append(Circle(p.position, max(p.radius, 1e-3), name=p.name))
    return out


def _actor_circle(actor) -> Circle:
    return Circle(tuple(actor.position()), actor.radius, name=actor.name)


def _signed_clearance(points: np.ndarray, obstacles) -> np.ndarray:
    """Distance (N,) from each floor point (N, 2) to the nearest obstacle, negative inside."""
    out = np.full(len(points), np.inf)
    for o in obstacles:
        if isinstance(o, Circle):
            d = np.hypot(*(points - np.asarray(o.center)).T) - o.radius
        else:
            c, sn = math.cos(math.radians(o.angle_deg)), math.sin(math.radians(o.angle_deg))
            dx, dz = points[:, 0] - o.center[0], points[:, 1] - o.center[1]
            q = np.abs(np.stack([c * dx - sn * dz, sn * dx + c * dz], axis=1)) - o.half_size
            d = np.hypot(*np.maximum(q, 0.0).T) + np.minimum(q.max(axis=1), 0.0)
        out = np.minimum(out, d)
    return out


def _pursuit_point(a: np.ndarray, b: np.ndarray, p: np.ndarray, ahead: float) -> np.ndarray:
    """The point ``ahead`` metres along the segment a-b beyond the foot of ``p`` on it (b at
    most): steering at it brings a walker that drifted off the planned line back onto it."""
    d = b - a
    n = float(np.hypot(*d))
    if n < 1e-9:
        return b
    t = float(np.clip((p - a) @ d / n, 0.0, n))
    return a + d * min(n, t + ahead) / n


def _inside_any(p, obstacles, margin: float) -> bool:
    return any(ob.grown(margin).contains(p) for ob in obstacles)


# ---------------------------------------------------------------------------------------------
# walk_to: the finite-state machine.


class _WalkTo(_Walker):
    """Plan, then per swing: look for actors in the way (re-plan), aim at the next waypoint,
    choose the leg, the turn and the stride so that the swing lands on the waypoint; at the
    goal turn to face a prop or actor target and close the feet."""

    def __init__(self, ctx, target: _Target, stage, stride, max_swings):
        super().__init__(ctx, stage, stride, max_swings)
        self.target = target
        self.path: list[np.ndarray] = []
        self.i = 0
        self.goal = None
        self.face = None
        self.known: set[str] = set()  # actors that the current plan goes round
        self.occupants: set[str] = set()  # actors standing on the goal
        self.target_seen = None  # where an actor target was when the goal was chosen
        self.best_left = math.inf  # the least path length still to go so far, metres
        self.idle_swings = 0  # swings since that last improved
        # a target that is not in the way (a glass on a counter) is not an obstacle either
        self.exclude_props: tuple[str, ...] = (
            (target.prop.name,) if target.kind == "prop" and not target.prop.obstacle else ())

    def fail_now(self, ctx, reason: str) -> None:
        msg = f"walk_to {self.target.text!r}: {reason}"
        if self.swings == 0 and self.feet_down():
            ctx.fail(msg)
        else:
            self.stop(ctx, fail=msg)

    # -- planning ------------------------------------------------------------------------
    def plan(self, pos: np.ndarray) -> str | None:
        """Choose the goal and plan a path to it; returns a failure reason or None."""
        self.replans += 1
        world, cast = self.world, self.world.cast
        props = prop_obstacles(world, self.exclude_props)
        nearby = set(cast.actors_near_segment(pos, self.target.centre(), margin=2.0,
                                              exclude=(self.name,)))
        if self.target.kind == "actor":
            nearby.add(self.target.other.name)
        goals = self.goals(pos, props + [_actor_circle(cast.actors[n]) for n in nearby])
        last = None
        for goal, face in goals:
            known, occupants = set(), set()
            if self.target.kind == "actor":
                known.add(self.target.other.name)
            for ob in props:  # the body must fit at the goal; the margin is for the way there
                if ob.grown(self.radius).contains(goal):
                    return (f"goal ({goal[0]:.3f}, {goal[1]:.3f}) is inside obstacle "
                            f"{ob.name!r} (grown by the walker's radius of {self.radius:.2f} m)")
            for _ in range(5):  # plan, ask who is on the way, plan round them too
                known &= set(cast.actors)  # an actor may have left the scene
                obs = props + [self.actor_obstacle(n) for n in sorted(known)]
                res = plan_path(tuple(pos), tuple(goal), [self.grow(o, goal) for o in obs])
                if not res.ok:
                    break
                pts = [tuple(pos)] + list(res.waypoints)
                near = set()
                for a, b in pairwise(pts):
                    near |= set(cast.actors_near_segment(a, b, margin=self.clearance,
                                                         exclude=(self.name,)))
                for n in list(near):  # standing on the goal: wait for them later
                    o = cast.actors[n]
                    if np.hypot(*(o.position() - goal)) < o.radius + self.clearance:
                        occupants.add(n)
                        near.discard(n)
                if near <= known:
                    break
                known |= near
            last = res
            if res.ok:
                self.goal, self.face = np.asarray(goal, float), face
                self.path = [np.asarray(w, float) for w in res.waypoints]
                self.i = 0
                self.known, self.occupants = known, occupants
                if self.target.kind == "actor":
                    self.target_seen = self.target.other.position().copy()
                self.actor.planned_path = [tuple(map(float, pos))] + \
                    [tuple(map(float, w)) for w in res.waypoints]
                return None
            if res.blocking in cast.actors:
                return f"actor:{res.blocking}:{res.reason}"
        if last is None:
            return f"no free place to stand near {self.target.text!r}"
        why = last.reason
        if last.blocking and repr(last.blocking) not in why:
            why += f"; the way is blocked by {last.blocking!r}"
        return why

    def grow(self, ob, goal):
        """An obstacle grown for planning: by the walker's radius and the margin, or by the
        radius alone when the goal lies in its margin (a place near a table is reachable)."""
        grown = ob.grown(self.clearance)
        if grown.contains(goal):
            return ob.grown(self.radius + _SAFE_M)
        return grown

    def goals(self, pos, obstacles):
        if self.target.is_point:
            yield self.target.point, None
            return
        tried = 0
        for p, f in self.target.stand_points(pos, self.radius):
            if _inside_any(p, obstacles, self.clearance):
                continue
            yield p, f
            tried += 1
            if tried >= 6:
                return

    # -- the state machine ---------------------------------------------------------------
    def start(self, ctx: SkillContext) -> None:
        pos, _ = self.rest()
        why = self.plan(pos)
        if why is not None:
            if why.startswith("actor:"):
                self.wait(ctx, why.split(":", 2)[2])
                return
            self.fail_now(ctx, why)
            return
        self.decide(ctx)

    def need_replan(self, pos) -> bool:
        """Whether another actor (or the area it is about to sweep) is on the path ahead: the
        cast's broadcast query finds who is near each segment, then each one's obstacle is
        tested against the segment."""
        cast = self.world.cast
        if self.target.kind == "actor" and self.target_seen is not None and np.hypot(
                *(self.target.other.position() - self.target_seen)) > 0.25:
            return True  # the actor walked to has moved: choose where to stand afresh
        sweep = max([float(np.hypot(*v)) for v in self.velocity.values()] + [0.0])
        sweep *= _SWEEP_SWINGS * 3 * self.stage
        pts = [pos] + self.path[self.i:]
        run = 0.0
        for a, b in pairwise(pts):
            near = set(cast.actors_near_segment(a, b, margin=self.radius + sweep,
                                                exclude=(self.name,))) - self.occupants
            if self.target.kind == "actor":
                near.discard(self.target.other.name)
            for n in near:
                if not segment_is_free(tuple(a), tuple(b),
                                       (self.actor_obstacle(n).grown(self.radius),)):
                    return True
            run += float(np.hypot(*(b - a)))
            if run > _LOOKAHEAD_M:
                break
        return False

    def decide(self, ctx: SkillContext) -> None:
        if self.swings >= self.max_swings:
            self.fail_now(ctx, f"gave up after {self.max_swings} swings")
            return
        pos, heading = self.rest()
        self.look()
        if self.replans < _MAX_REPLANS and self.need_replan(pos):
            why = self.plan(pos)
            if why is not None:
                if why.startswith("actor:"):
                    self.wait(ctx, why.split(":", 2)[2])
                else:
                    self.fail_now(ctx, why)
                return
        # someone standing on the goal: wait near it rather than walk into them
        for n in sorted(self.occupants):
            o = self.world.cast.actors.get(n)
            if o is None:
                continue
            if np.hypot(*(o.position() - self.goal)) < o.radius + self.clearance:
                if np.hypot(*(pos - self.goal)) < o.radius + self.radius + 1.0:
                    self.wait(ctx, f"the goal is occupied by {n!r}")
                    return
            else:
                self.occupants.discard(n)
        step_m = step_length_m(self.stride, leg_length_m(self.actor.figure))
        while True:
            w = self.path[self.i]
            last = self.i == len(self.path) - 1
            d = w - pos
            dist = float(np.hypot(*d))
            if dist < ARRIVE_M and last:
                self.arrive(ctx)
                return
            if not last:
                # reached, or a gentle bend within a step: aim past it, if the way on from here
                # keeps the planning clearance (else land on the waypoint first)
                reached = dist < ARRIVE_M or (dist < step_m and self.corner_deg(self.i) < 20.0)
                if reached and (dist < _EXACT_M or self.free_to(pos, self.path[self.i + 1])):
                    self.i += 1
                    continue
            break
        left = float(np.hypot(*d)) + sum(float(np.hypot(*(b - a)))
                                         for a, b in pairwise(self.path[self.i:]))
        if left < self.best_left - _PROGRESS_M:
            self.best_left, self.idle_swings = left, 0
        else:
            self.idle_swings += 1
            if self.idle_swings > 2 * _IDLE_SWINGS:
                self.fail_now(ctx, f"no progress from ({pos[0]:.2f}, {pos[1]:.2f}) in "
                                   f"{self.idle_swings} swings")
                return
            if self.idle_swings % _IDLE_SWINGS == 0:
                self.best_left = math.inf  # a fresh plan is measured afresh
                why = self.plan(pos)
                if why is not None:
                    self.fail_now(ctx, why)
                    return
                self.decide_on(ctx, pos, heading)
                return
        self.decide_on(ctx, pos, heading)

    def decide_on(self, ctx: SkillContext, pos, heading) -> None:
        """Choose and schedule the next swing towards waypoint ``self.i``."""
        w = self.path[self.i]
        prev = self.path[self.i - 1] if self.i > 0 else np.asarray(self.actor.planned_path[0])
        aim = _pursuit_point(prev, w, pos, _PURSUIT_M)
        e = aim - pos
        err = _wrap(math.degrees(math.atan2(-e[1], e[0])) - heading)
        t_want = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, err))
        pick = self.choose(t_want, w, prev, pos)
        if pick is None or (pick[1] < 1e-6 and abs(pick[2]) < 1.0):
            pick = self.escape(pos) or pick
        if pick is None or (pick[1] < 1e-6 and abs(pick[2]) < 1.0):
            # no safe move, or one that goes nowhere (changing the support foot in place)
            self.stalls += 1
            if self.stalls > 6:
                self.fail_now(ctx, f"cannot move on from ({pos[0]:.2f}, {pos[1]:.2f}) without "
                                   "entering an obstacle")
                return
            if pick is None or self.stalls % 3 == 0:
                why = self.plan(pos)  # plan afresh from here
                if why is not None:
                    if why.startswith("actor:"):
                        self.wait(ctx, why.split(":", 2)[2])
                    else:
                        self.fail_now(ctx, why)
                    return
            if pick is None:
                self.wait(ctx, "no safe step")
                return
        else:
            self.stalls = 0
        self.swing(ctx, *pick)

    def choose(self, t_want, w, prev, pos) -> tuple[str, float, float] | None:
        """The swing (leg, forward, turn) whose landing is nearest ``w`` (and the line prev-w),
        among those whose body track keeps out of the obstacles grown by the walker's radius and
        of the other actors. The wanted turn is tried first, then turns steering 10, 20, 35
        degrees either way, half of it and none; with both feet down either leg may swing.
        ``None`` when no candidate is safe."""
        here = np.array([pos, self.actor.position()])
        need = min(float(self.room(here, np.zeros(2)).min()), _SAFE_M) - 1e-9
        n = _SAMPLES_PER_STAGE
        times = np.append(np.arange(1, 3 * n + 1) * self.stage / n, 4.0 * self.stage)
        seg = w - prev
        seg_len = float(np.hypot(*seg))
        normal = np.array([-seg[1], seg[0]]) / seg_len if seg_len > 1e-9 else np.zeros(2)
        forced = self.forced_side()
        sides = [forced] if forced else (["r", "l"] if t_want >= 0 else ["l", "r"])
        # the wanted turn first, then steering round it, then less turning
        turns = [t_want]
        for t in (t_want + 10, t_want - 10, t_want / 2.0, t_want + 20, t_want - 20, 0.0,
                  t_want + 35, t_want - 35):
            t = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, t))
            if all(abs(t - u) > 2.0 for u in turns):
                turns.append(t)
        # a small wanted turn competes with half of it and none, at a small cost a degree
        pooled = [t_want, t_want / 2.0, 0.0] if 2.0 < abs(t_want) < 20.0 else [t_want]
        pool = []
        for t in pooled:
            for side in sides:
                got = self.best_swing(side, t, w, normal, need, times)
                if got is not None:
                    pool.append((got[1] + _TURN_COST_M * abs(t), side, got[0], t))
        if pool:
            _, side, f, t = min(pool)
            return (side, f, t)
        for t in turns[1:]:
            for side in sides:
                got = self.best_swing(side, t, w, normal, need, times)
                if got is not None:
                    return (side, got[0], t)
        return None

    def escape(self, pos) -> tuple[str, float, float] | None:
        """A swing away from an obstacle the walker is pressed against (no other move was
        safe): any turn, a short stride, whose track never enters an obstacle and whose end has
        more room than now; the one with the most room. None when there is none."""
        here = np.array([pos, self.actor.position()])
        now = float(self.room(here, np.zeros(2)).min())
        n = _SAMPLES_PER_STAGE
        times = np.append(np.arange(1, 3 * n + 1) * self.stage / n, 4.0 * self.stage)
        forced = self.forced_side()
        best, best_room = None, now + 0.005
        for side in [forced] if forced else ["r", "l"]:
            cands = [(f * turn_stride_cap(t), float(t)) for t in np.linspace(-70, 70, 15)
                     for f in (0.0, 0.15, 0.3)]
            rest, track = self.simulate(side, cands)
            track = np.concatenate([track, rest[:, None]], axis=1)
            room = self.room(track.reshape(-1, 2), np.tile(times, len(cands)))
            room = room.reshape(track.shape[:2])
            for k in np.argsort(-room[:, -1]):
                if room[k, -1] <= best_room:
                    break
                if room[k].min() >= min(now, 0.0) and self.track_is_free(track[k], 0.0):
                    best, best_room = (side, cands[k][0], cands[k][1]), float(room[k, -1])
                    break
        return best

    def best_swing(self, side, t, w, normal, need, times) -> tuple[float, float] | None:
        """The best stride (and its score) for a swing of ``side`` turning ``t``, among those
        whose track is safe; None when none is."""
        cap = self.stride * turn_stride_cap(t)
        grid = np.linspace(0.0, cap, 9)
        best = None
        margin = min(PATH_MARGIN_M, float(self.room(w[None], np.zeros(1))[0]))
        for _ in range(2):  # a coarse grid, then a finer one round its best
            cands = [(float(f), t) for f in grid]
            rest, track = self.simulate(side, cands)
            track = np.concatenate([track, rest[:, None]], axis=1)  # closing the feet
            room = self.room(track.reshape(-1, 2), np.tile(times, len(cands)))
            room = room.reshape(track.shape[:2]).min(axis=1)
            ok = room >= need
            if not ok.any():
                break
            # land near w, on the line to it, and keep out of the planning margin (as far as
            # w itself is out of it)
            score = (np.hypot(*(rest - w).T) + np.abs((rest - w) @ normal)
                     + _HUG_WEIGHT * np.maximum(margin - room, 0.0))
            score = np.where(ok, score, np.inf)
            found = None
            for k in np.argsort(score)[:4]:  # the best whose track passes exactly
                if np.isfinite(score[k]) and self.track_is_free(track[k], need):
                    found = (cands[int(k)][0], float(score[k]))
                    break
            if found is None:
                break
            best = found
            if cap == 0.0:
                break
            h = cap / 8.0
            grid = np.linspace(max(0.0, best[0] - h), min(cap, best[0] + h), 9)
        return best

    def track_is_free(self, track: np.ndarray, need: float) -> bool:
        """The body's track (from where it is now) as a polyline against the props grown by
        the walker's radius, exactly (sampled points can miss a corner between them); skipped
        while the walker is already inside (``need`` < 0)."""
        if need < 0.0:
            return True
        props = [o.grown(self.radius) for o in prop_obstacles(self.world, self.exclude_props)]
        if not props:
            return True
        pts = np.vstack([self.actor.position()[None], track])
        return all(segment_is_free(tuple(a), tuple(b), props) for a, b in pairwise(pts))

    def free_to(self, a, b) -> bool:
        """Whether the straight way a-b keeps the planning clearance from the props."""
        props = prop_obstacles(self.world, self.exclude_props)
        return segment_is_free(tuple(a), tuple(b), [o.grown(self.clearance) for o in props])

    def corner_deg(self, i: int) -> float:
        """How sharply the path bends at waypoint ``i``, degrees (180 at the goal)."""
        if i + 1 >= len(self.path):
            return 180.0
        prev = self.path[i - 1] if i > 0 else np.asarray(self.actor.planned_path[0])
        a, b = self.path[i] - prev, self.path[i + 1] - self.path[i]
        return abs(math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], float(a @ b))))

    def room(self, points: np.ndarray, frames_ahead: np.ndarray) -> np.ndarray:
        """How far (N,) each floor point (N, 2) is, ``frames_ahead`` (N,) from now, from the
        props in the way (grown by the walker's radius) and from the other actors where they
        will be then (grown by both radii and ``PERSONAL_M``); negative inside."""
        props = [o.grown(self.radius) for o in prop_obstacles(self.world, self.exclude_props)]
        out = _signed_clearance(points, props)
        for n, o in self.world.cast.actors.items():
            if n == self.name:
                continue
            gap = o.radius + self.radius + PERSONAL_M
            for there in self.predict_other(n, frames_ahead):
                out = np.minimum(out, np.hypot(*(points - there).T) - gap)
        return out

    def predict_other(self, name: str, frames_ahead: np.ndarray) -> tuple[np.ndarray, ...]:
        """Where another actor may be (N, 2) ``frames_ahead`` (N,) from now: along the track it
        published for its current swing, then either on at its present velocity or standing
        where that track ends (both are returned, the walker keeps clear of both)."""
        o = self.world.cast.actors[name]
        now = self.world.time
        v = self.velocity.get(name, np.zeros(2))
        f = now + np.asarray(frames_ahead, float)
        intent = _INTENTS.get(o)
        if intent is not None and intent[0][-1] > now:
            fr, pts = intent
            at = np.stack([np.interp(f, fr, pts[:, 0]), np.interp(f, fr, pts[:, 1])], axis=1)
            beyond = np.maximum(f - fr[-1], 0.0)[:, None]
        else:
            at = np.broadcast_to(o.position(), (len(f), 2))
            beyond = (f - now)[:, None]
        if not np.any(v):
            return (at,)
        return (at, at + beyond * v)

    def arrive(self, ctx: SkillContext) -> None:
        if self.face is not None and self.face_swings < 8:
            pos, heading = self.rest()
            if self.target.kind == "prop" and self.target.prop.shape == "rect":
                d = self.face - self.goal  # square to the side it stands at
            else:
                d = self.face - pos  # at the centre
            err = _wrap(math.degrees(math.atan2(-d[1], d[0])) - heading)
            if abs(err) > FACE_TOL_DEG:
                self.face_swings += 1
                self.turn_swing(ctx, err, 45.0, then=lambda c: self.arrive(c))
                return
        self.stop(ctx)


@procedure("walk_to")
def walk_to(ctx: SkillContext, target: str, stage: int = 0, stride: float = 1.0,
            max_swings: int = 300):
    """Walk to ``target`` round the obstacles (seed 4.3.8, 4.4).

    ``target`` is a point ``"x,z"`` (metres), an area (its centre), a prop or another actor; for
    a prop or an actor the walker stops in front of it (its edge + the walker's radius +
    ``STAND_GAP_M``) and turns to face it. The path is planned round the props with
    ``obstacle=True`` and the actors on the way (circles, or the area a walking one sweeps; the
    cast's broadcast query), grown by the walker's radius + ``PATH_MARGIN_M``, and re-planned
    whenever another actor steps onto it. Each swing chooses the leg,
    the turn (at most 70 degrees) and the stride (at most ``stride`` of a full one) so that the
    last step lands on the goal. The planned waypoints are kept in ``actor.planned_path`` (the
    start first). Fails (``ctx.fail``) when the goal is inside an obstacle, no path exists, or
    after ``max_swings`` swings; the feet are closed first.
    """
    t = _Target(ctx.world, ctx.actor.name, str(target))
    w = _WalkTo(ctx, t, stage, stride, max_swings)
    w.start(ctx)


# ---------------------------------------------------------------------------------------------
# turn_to and step.


class _TurnTo(_Walker):
    def __init__(self, ctx, point, stage):
        super().__init__(ctx, stage, 0.0, 12)
        self.point = point

    def decide(self, ctx: SkillContext) -> None:
        pos, heading = self.rest()
        d = self.point - pos
        err = _wrap(math.degrees(math.atan2(-d[1], d[0])) - heading) \
            if np.hypot(*d) > 1e-6 else 0.0
        if abs(err) <= FACE_TOL_DEG or self.swings >= self.max_swings:
            self.stop(ctx)
            return
        self.turn_swing(ctx, err, 45.0, then=self.decide)


@procedure("turn_to")
def turn_to(ctx: SkillContext, target: str, stage: int = 0):
    """Turn in place to face ``target`` (a point "x,z", prop, area or actor) in steps of at
    most 45 degrees, then close the feet."""
    t = _Target(ctx.world, ctx.actor.name, str(target))
    ctx.actor.planned_path = []
    _TurnTo(ctx, t.facing_point(ctx.actor.position(), t.centre()), stage).decide(ctx)


class _Step(_Walker):
    def __init__(self, ctx, direction, fraction, stage):
        super().__init__(ctx, stage, 1.0, 3)
        self.direction = direction
        self.fraction = fraction

    def decide(self, ctx: SkillContext) -> None:
        forced = self.forced_side()
        d, f = self.direction, self.fraction
        if d in ("left", "right"):
            side = d[0]
            if forced is not None and forced != side:
                self.on_done = self.decide  # close the feet first, then step
                self.stop(ctx)
                return
            self.on_done = None
            self.swing(ctx, side, 0.0, 0.0, sideways=f, then=lambda c: self.stop(c))
        else:
            side = forced or "r"
            self.swing(ctx, side, f if d == "forward" else -f, 0.0, then=lambda c: self.stop(c))


@procedure("step")
def step(ctx: SkillContext, direction: str = "forward", fraction: float = 0.5, stage: int = 0):
    """One step ``forward``, ``back``, ``left`` or ``right``, ``fraction`` of a full one (a
    forward step of 1 moves 0.70 m, a sideways one 0.39 m), then close the feet."""
    d = str(direction).lower()
    aliases = {"forward": "forward", "forwards": "forward", "ahead": "forward",
               "back": "back", "backward": "back", "backwards": "back",
               "left": "left", "right": "right"}
    if d not in aliases:
        raise SkillError(f"step: direction must be forward, back, left or right, got "
                         f"{direction!r}")
    f = float(fraction)
    if not 0.0 <= f <= 1.0:
        raise SkillError(f"step: fraction must be in [0, 1], got {fraction!r}")
    ctx.actor.planned_path = []
    _Step(ctx, aliases[d], f, stage).decide(ctx)
