"""The swing skills: ``walk_right_swing``, ``walk_left_swing`` (seed Figure 4-16) and
``walk_stop``."""

from __future__ import annotations

import math

import numpy as np

from bas.errors import SkillError
from bas.geometry import yaw_deg_of
from bas.procedural import SkillContext
from bas.skills.registry import procedure
from bas.skills.walking._arms import _arm_targets, swinging_arms
from bas.skills.walking._ballturn import has_ball, planned_ball_turn, roll_frames
from bas.skills.walking._gait import (
    MAX_HUMAN_FORWARD,
    MAX_TURN_DEG,
    BallTurn,
    _other,
    _put,
    _wrap,
    compass_targets,
    default_stage,
    is_human,
    is_turn_in_place,
    leg_angles,
    planned_swings,
    roll_flat,
    rolled,
)
from bas.skills.walking._phases import HumanSwing, plan_swing

#: A lifted foot lower than this (m) is lifted before it is put down (walk_stop).
LIFT_CLEAR_M = 0.03
#: The part of its swing an arm keeps from heel strike to toe off.
ARM_EASE = 0.85
#: Knee flexion a foot on the floor is picked up with, degrees.
PICK_UP_KNEE_DEG = 60.0

# ---------------------------------------------------------------------------------------------
# The swings (seed Figures 4-16 and 4-19).


def _stage_of(ctx: SkillContext, stage: int) -> int:
    stage = int(stage)
    if stage < 0:
        raise SkillError(f"stage must be >= 1 frame (0 = the human pace), got {stage}")
    return stage or default_stage(ctx.fps)


def _yaw_of(ctx: SkillContext, limb: str) -> float:
    return yaw_deg_of(ctx.actor.limb2world(limb))


def _support_twist(ctx: SkillContext, support_side: str) -> float:
    return _wrap(_yaw_of(ctx, f"{support_side}_foot") - _yaw_of(ctx, "body"))


def _schedule_swing(
    ctx: SkillContext,
    side: str,
    fraction_forward: float,
    fraction_sideways: float,
    turn: float,
    stage: int,
) -> None:
    stage = _stage_of(ctx, stage)
    name = f"walk_{'right' if side == 'r' else 'left'}_swing"
    f, sw, t = float(fraction_forward), float(fraction_sideways), float(turn)
    if not all(math.isfinite(v) for v in (f, sw, t)):
        raise SkillError(f"{name}: fractions and turn must be finite numbers")
    if abs(t) > MAX_TURN_DEG:
        clamped = math.copysign(MAX_TURN_DEG, t)
        ctx.warn(
            f"{name}: turn {t:g} clamped to {clamped:g} (at most {MAX_TURN_DEG:g} degrees a swing)"
        )
        t = clamped
    # a forward swing with human phases may lengthen past a full stride (a fast walk)
    hi = MAX_HUMAN_FORWARD if sw == 0.0 and f > 1.0 else 1.0
    if not -1.0 <= f <= hi:
        ctx.warn(f"{name}: fraction_forward {f:g} clamped to [-1, {hi:g}]")
        f = min(max(f, -1.0), hi)
    if not 0.0 <= sw <= 1.0:
        ctx.warn(
            f"{name}: fraction_sideways {sw:g} clamped to [0, 1] (a sideways step goes "
            "towards the swing leg's side)"
        )
        sw = min(max(sw, 0.0), 1.0)
    if sw > 0.0 and t != 0.0:
        ctx.warn(f"{name}: a sideways step does not turn; turn {t:g} ignored")
        t = 0.0
    s = _other(side)
    arms = swinging_arms(ctx.actor)
    arm_kfs = _arm_targets(side, f)
    if is_human(f, sw):
        ic = _schedule_human(ctx, HumanSwing(side, f, t), stage)
        # the arms swing furthest at heel strike, and ease a little by toe off
        for start, end, scale in ((0, ic, 1.0), (ic, 3 * stage, ARM_EASE)):
            ctx.start(start)
            ctx.bends(
                [(arm, "Z") for arm in arms], [scale * arm_kfs[1][arm] for arm in arms], end - start
            )
        return
    if is_turn_in_place(f, sw, t) and has_ball(ctx.actor.figure, s):
        _schedule_ball(ctx, BallTurn(side, t), stage, arms, arm_kfs)
        return
    kfs = compass_targets(side, f, sw, t, _support_twist(ctx, s), ctx.angle("body", "Y"))
    ctx.save_callback(3 * stage)
    # the other foot holds the body now: the support's fix, due now, takes the pose of the next
    # frame, so nothing moves in it (stage 1 runs one frame shorter)
    fixed = ctx.actor.fixed_limb
    # a support foot still rolling flat about its fixed heel (after a swing with human phases)
    # finishes the roll in frame 1, and is fixed then
    roll = rolled(ctx.actor.figure, ctx.actor.angles, s) if fixed == f"{s}_heel" else 0.0
    roll = roll if stage > 1 else 0.0
    d0 = 1 if stage > 1 and (roll != 0.0 or (fixed is not None and fixed[0] != s)) else 0
    # the foot behind is picked up at once while the support rolls flat (the body moves)
    picked = _pick_up(ctx, side, kfs[0], stage, 0 if roll != 0.0 else d0)
    for k, kf in enumerate(kfs):
        ctx.start(k * stage)
        if k == 0:
            if roll != 0.0:
                flat = roll_flat(ctx.actor.figure, ctx.actor.angles, s)
                foot = ctx.actor.figure.index[f"{s}_foot"]
                ctx.bend(f"{s}_heel", "Z", 0.0, 1)
                ctx.bend(f"{s}_foot", "Z", float(flat[foot, 2]), 1)
                ctx.start(1)
            ctx.fix(f"{s}_foot")  # the supporting leg (Figure 4-19)
            if d0:
                ctx.start(d0)
        elif k == 2:
            ctx.fix(f"{side}_foot")  # the weight passes to the front foot
        span = stage - d0 if k == 0 else stage
        bends = {dof: v for dof, v in kf.items() if not (k == 0 and dof in picked)}
        if k == 0:  # the contact limbs level with the foot (a human swing may leave them rolled)
            for limb in (f"{side}_heel", f"{side}_toe", f"{s}_heel", f"{s}_toe"):
                if limb == f"{s}_heel" and roll != 0.0:
                    continue  # rolled flat in frame 1
                if limb in ctx.actor.figure.index and (limb, "Z") not in picked:
                    _bend(ctx, bends, limb, "Z", 0.0, span)
            if "pelvis" in ctx.actor.figure.index:
                # the pelvis square again: the support twist (foot to body) counts its turn, so
                # the femur's Y target takes it over, and the landing foot lines up with the body
                _bend(ctx, bends, "pelvis", "Y", 0.0, span)
        for arm in arms:
            _bend(ctx, bends, arm, "Z", arm_kfs[k][arm], span)
        ctx.bends(list(bends), list(bends.values()), span)


def _bend(ctx: SkillContext, bends: dict, limb: str, axis: str, value: float, span: int) -> None:
    """Add a bend to a keyframe's ``bends`` (``{(limb, axis): degrees}``, made together with
    :meth:`SkillContext.bends`); a DOF already there is bent on its own, after them, as one
    more :meth:`SkillContext.bend` in that order would."""
    if (limb, axis) in bends:
        ctx.bends(list(bends), list(bends.values()), span)
        bends.clear()
    bends[(limb, axis)] = value


def _pick_up(
    ctx: SkillContext, side: str, k1: dict, stage: int, d0: int = 0, land: bool = False
) -> set:
    """A foot still on the floor (at toe off, after a swing with human phases) is picked up
    before a compass swing or a stop moves it: over the first half of the stage the knee folds
    to ``PICK_UP_KNEE_DEG`` with the hip held, the ankle lifts the toes as far as its limit lets
    it and the toes stay level, then those DOFs go on to their
    targets ``k1`` (``{(limb, axis): degrees}``) by the end of the stage, all ``d0`` frames
    late; with ``land`` (a stop: ``k1`` puts the foot flat on the floor) the foot levels on
    the way down as soon as its limit lets it. Returns the DOFs it bends (the caller leaves
    them out of its own stage-long bends)."""
    a = ctx.actor
    fig = a.figure
    low = min(float(np.min(_sole_heights(a, side))), 1.0)
    half = (stage - d0) // 2
    if low >= LIFT_CLEAR_M or half < 1 or f"{side}_toe" not in fig.index:
        return set()
    fz = ctx.angle(f"{side}_femur", "Z")
    lo, hi = fig.limits[fig.index[f"{side}_foot"], 2]
    foot = float(np.clip(PICK_UP_KNEE_DEG - fz, lo, hi))
    tlo, thi = fig.limits[fig.index[f"{side}_toe"], 2]
    lift = {  # the hip holds while the knee folds (a thigh swinging forward lowers the foot)
        (f"{side}_femur", "Z"): fz,
        (f"{side}_tibia", "Z"): -PICK_UP_KNEE_DEG,
        (f"{side}_foot", "Z"): foot,
        (f"{side}_toe", "Z"): float(np.clip(PICK_UP_KNEE_DEG - fz - foot, max(tlo, 0.0), thi)),
    }
    ctx.start(d0)
    for (limb, axis), v in lift.items():
        ctx.bend(limb, axis, v, half)
    down = stage - d0 - half
    foot_z, toe_z = (f"{side}_foot", "Z"), (f"{side}_toe", "Z")
    fz_end, k_end = k1.get((f"{side}_femur", "Z"), 0.0), k1.get((f"{side}_tibia", "Z"), 0.0)
    foot_end = k1.get(foot_z, 0.0)
    m = None
    if land and abs(fz_end + k_end + foot_end) < 1e-9:
        # put down on a flat foot: the hip and knee go straight to their targets and the foot
        # levels (ankle = -(hip + knee), linear in the frame, so level in every frame from
        # ``m`` on) as soon as its limit lets it, the toes with it; a foot pointing down to
        # the end would dip its ball below the floor in the last frames (at 7 frames a stage)
        def level(j: int) -> float:
            u = j / down
            return -(fz + (fz_end - fz) * u - PICK_UP_KNEE_DEG + (k_end + PICK_UP_KNEE_DEG) * u)

        m = next((j for j in range(1, down) if level(j) <= hi), None)
    ctx.start(d0 + half)
    for limb, axis in lift:
        if m is not None and (limb, axis) in (foot_z, toe_z):
            continue
        ctx.bend(limb, axis, k1.get((limb, axis), 0.0), down)
    if m is not None:
        ctx.bend(*foot_z, level(m), m)
        ctx.bend(*toe_z, k1.get(toe_z, 0.0), m)
        ctx.start(d0 + half + m)
        ctx.bend(*foot_z, foot_end, down - m)
    ctx.start(0)
    return set(lift)


def _sole_heights(actor, side: str) -> np.ndarray:
    """Heights of the sole points of a foot (joints and tips of its foot, heel, toe limbs)."""
    out = []
    for p in ("foot", "heel", "toe"):
        limb = f"{side}_{p}"
        if limb in actor.figure.index:
            out += [actor.limb2world(limb)[1, 3], actor.tip(limb)[1]]
    return np.array(out)


#: The DOFs a human swing drives frame by frame.
_HUMAN_DOFS = [("body", "Y"), ("pelvis", "Y")] + [
    (f"{s}_{limb}", axis)
    for s in "lr"
    for limb, axes in (
        ("femur", "XYZ"),
        ("tibia", "Z"),
        ("foot", "XZ"),
        ("heel", "Z"),
        ("toe", "Z"),
    )
    for axis in axes
]


def _schedule_human(ctx: SkillContext, swing: HumanSwing, stage: int) -> int:
    """Bend every DOF of the legs, pelvis and body frame by frame to the angles of
    :func:`plan_swing`, with its fixes and its pivot about the support's ball; returns the
    frame of heel strike."""
    fig = ctx.actor.figure
    # planned at the fraction whose step is the stride's (:func:`gait_forward`), as predicted
    plan = plan_swing(fig, ctx.actor.angles, planned_swings(fig, [swing])[0], stage)
    a = plan.angles
    n = len(a) - 1
    ho, toe, span = plan.pivot
    fixes = dict(plan.fixes)
    fixed = ctx.actor.fixed_limb  # the support's fix, due now, takes the pose of now
    ctx.save_callback(n)
    for k, dofs, values in _frame_bends(fig, a, _HUMAN_DOFS, (toe, "Z"), ho, ho + span):
        ctx.start(k)
        if k in fixes and (k > 0 or fixes[k] != fixed):
            ctx.fix(fixes[k])
        if k == ho:
            ctx.pivot(toe, "Z", float(a[ho + span, fig.index[toe], 2]), span)
        ctx.bends(dofs, values, 1)
    return plan.ic


def _frame_bends(fig, a: np.ndarray, dofs: list, skip: tuple, lo: int, hi: int):
    """For each frame ``k`` of a swing planned frame by frame (``a`` (N + 1, L, 3), degrees):
    ``(k, the DOFs of dofs that change from frame k to k + 1 (all of them at k = 0), their
    angles at k + 1)``, the bends that take the pose there, leaving out the DOF ``skip`` over
    frames ``lo .. hi - 1`` (a pivot bends it)."""
    ii = np.array([fig.index[limb] for limb, _ in dofs], dtype=np.intp)
    jj = np.array(["XYZ".index(axis) for _, axis in dofs], dtype=np.intp)
    vals = a[:, ii, jj]  # (N + 1, D)
    change = vals[1:] != vals[:-1]
    change[0] = True
    if skip in dofs:
        change[lo:hi, dofs.index(skip)] = False
    for k in range(len(a) - 1):
        at = np.flatnonzero(change[k]).tolist()
        yield k, [dofs[d] for d in at], vals[k + 1, at].tolist()


def _schedule_ball(ctx: SkillContext, turn: BallTurn, stage: int, arms, arm_kfs) -> None:
    """A turn in place on the ball of the support foot (:mod:`._ballturn`): ``fix`` of the
    support toe (the ball) and ``pivot`` of its Y by the turn over stage 1, the support leg,
    body and pelvis bent frame by frame to :func:`plan_ball_turns`'s angles, the swing leg
    lifted and put down beside in stages 1 and 2 (picked up first if it is on its toe), the
    weight passed to it (``fix``) at the end of stage 2."""
    fig = ctx.actor.figure
    w, s = turn.side, _other(turn.side)
    a = planned_ball_turn(fig, ctx.actor.angles, turn, stage)
    n = len(a) - 1
    ctx.save_callback(n)
    swing_dofs = [
        (f"{w}_{limb}", axis)
        for limb, axes in (("femur", "XYZ"), ("tibia", "Z"), ("foot", "XZ"), ("heel", "Z"))
        + (("toe", "YZ"),)
        for axis in axes
        if f"{w}_{limb}" in fig.index
    ]
    k1 = {d: float(a[stage, fig.index[d[0]], "XYZ".index(d[1])]) for d in swing_dofs}
    picked = _pick_up(ctx, w, k1, stage)
    for k in (0, 1):
        ctx.start(k * stage)
        for limb, axis in swing_dofs:
            if k == 0 and (limb, axis) in picked:
                continue
            ctx.bend(
                limb, axis, float(a[(k + 1) * stage, fig.index[limb], "XYZ".index(axis)]), stage
            )
    toe = f"{s}_toe"
    planned = [("body", "Y"), ("pelvis", "Y")] + [
        (f"{s}_{limb}", axis)
        for limb, axes in (("femur", "XYZ"), ("tibia", "Z"), ("foot", "XZ"), ("heel", "Z"))
        + (("toe", "YZ"),)
        for axis in axes
    ]
    ti, tj = fig.index[toe], 1
    # a support foot still rolling flat about its fixed heel finishes the roll first
    d = roll_frames(fig, ctx.actor.angles, s, stage)
    for k, dofs, values in _frame_bends(fig, a, planned, (toe, "Y"), 0, stage):
        ctx.start(k)
        if k == d:
            ctx.fix(toe)  # the ball
            ctx.pivot(toe, "Y", float(a[stage, ti, tj]), stage - d)  # the foot turns about it
        elif k == 2 * stage:
            ctx.fix(f"{w}_foot")  # the weight passes to the foot put down
        ctx.bends(dofs, values, 1)
    for k, kf in enumerate(arm_kfs):
        ctx.start(k * stage)
        ctx.bends([(arm, "Z") for arm in arms], [kf[arm] for arm in arms], stage)


@procedure("walk_right_swing")
def walk_right_swing(
    ctx: SkillContext,
    fraction_forward: float = 1.0,
    fraction_sideways: float = 0.0,
    turn: float = 0.0,
    stage: int = 0,
):
    """Swing the right leg with the left foot fixed (seed Figure 4-16).

    ``fraction_forward`` of a full stride (44 degrees between the legs; negative steps back),
    ``fraction_sideways`` of a full sideways step to the right, ``turn`` degrees (+ = left,
    clamped to +-70), ``stage`` frames per stage (0 = the human pace at the world's fps). Ends
    with the body upright over the right foot (fixed) and the left foot lifted under the body.
    """
    _schedule_swing(ctx, "r", fraction_forward, fraction_sideways, turn, stage)


@procedure("walk_left_swing")
def walk_left_swing(
    ctx: SkillContext,
    fraction_forward: float = 1.0,
    fraction_sideways: float = 0.0,
    turn: float = 0.0,
    stage: int = 0,
):
    """Swing the left leg with the right foot fixed; the mirror of :func:`walk_right_swing`."""
    _schedule_swing(ctx, "l", fraction_forward, fraction_sideways, turn, stage)


def _support_side(actor) -> str | None:
    fixed = actor.fixed_limb
    feet = [f"{s}_{p}" for s in "lr" for p in ("foot", "heel", "toe")]
    return fixed[0] if fixed in feet else None


@procedure("walk_stop")
def walk_stop(ctx: SkillContext, stage: int = 0):
    """Put the lifted foot down beside the fixed one and stand upright (feet together).

    The fixed foot stays fixed (the left one is fixed if none is); free arms return to 0. A foot
    that is still on the floor behind (at toe off, after a swing with human phases) is lifted
    first (:func:`_pick_up`) so its toes clear the floor. A support foot still rolling flat
    about its fixed heel (the landing roll) finishes the roll in frame 1 and is fixed then; the
    other bends run from there."""
    stage = _stage_of(ctx, stage)
    s = _support_side(ctx.actor) or "l"
    w = _other(s)
    fig = ctx.actor.figure
    k: dict = {}
    _put(k, s, leg_angles(0.0, 0.0, 0.0, _support_twist(ctx, s)))
    _put(k, w, leg_angles(0.0, 0.0, 0.0, 0.0))
    for side in "lr":
        for limb in (f"{side}_heel", f"{side}_toe"):
            if limb in fig.index:
                k[(limb, "Z")] = 0.0
    if "pelvis" in fig.index:
        k[("pelvis", "Y")] = 0.0
    ctx.start(0)
    fixed = ctx.actor.fixed_limb
    if fixed not in (f"{s}_foot", f"{s}_heel", f"{s}_toe"):
        ctx.fix(f"{s}_foot")
    # a support foot still rolling flat about its fixed heel finishes the roll in frame 1
    roll = rolled(fig, ctx.actor.angles, s) if fixed == f"{s}_heel" and stage > 1 else 0.0
    picked = _pick_up(ctx, w, k, stage, land=True)
    k = {key: v for key, v in k.items() if key not in picked}
    d = 0
    if roll != 0.0:
        flat = roll_flat(fig, ctx.actor.angles, s)
        ctx.bend(f"{s}_heel", "Z", 0.0, 1)
        ctx.bend(f"{s}_foot", "Z", float(flat[fig.index[f"{s}_foot"], 2]), 1)
        k.pop((f"{s}_heel", "Z"), None)
        ctx.start(1)
        ctx.fix(f"{s}_foot")  # the foot flat
        d = 1
    ctx.bends(list(k), list(k.values()), stage - d)
    ctx.start(0)
    arms = swinging_arms(ctx.actor)
    ctx.bends([(arm, "Z") for arm in arms], [0.0] * len(arms), stage)
    ctx.save_callback(stage)
