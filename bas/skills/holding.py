"""Pick up, put down, give and receive (seed 4.3.7) as procedural skills.

``pick_up`` reaches a prop's centre, grasps it at the frame the hand arrives (``ctx.at`` calling
:meth:`bas.cast.Cast.grasp`, equation 5) and brings it to a carrying pose in front of the body
that keeps it upright; ``put_down`` sets a held prop's base on the top of a table or counter
and releases it (equation 4 once); ``give`` hands a held prop to another actor, who reaches for
it at the same time and takes it when both hands meet. While a prop is held the cast moves it
with the hand every frame (equation 4) and the walker does not swing that arm
(``actor.holding``).

They plan the reach and approach the goal with :mod:`bas.skills.approach`.

Angles in degrees, lengths in metres, times in frames; world Y up, heading 0 faces +x.
"""

from __future__ import annotations

import math

import numpy as np

from bas.errors import CastError, SkillError
from bas.geometry import rigid_inverse, rotation_y, translation
from bas.procedural import SkillContext
from bas.reach import ArmChain, arm_dofs, arm_forward, solve_reach
from bas.skills.approach import (
    Approach,
    ReachPlan,
    arm_side,
    footprint_local,
    grasp_point,
    parent_pose_leaning,
    parse_point,
    plan_reach,
    prop_named,
    reach_frames,
    schedule_reach,
    stand_point,
    walk_target_for,
)
from bas.skills.claims import lean_claim
from bas.skills.registry import ARM, procedure

__all__ = ["pick_up", "put_down", "give", "receive", "CARRY_POINT"]

#: Where a carried prop's grasp point is held, in the body's heading frame (x forward, y up
#: from the floor, z to the right; z is mirrored for the left hand), metres.
CARRY_POINT = (0.32, 1.05, 0.20)
#: Two actors farther apart than this (root to root) walk together before a hand-over, metres.
GIVE_DISTANCE_M = 0.9
#: Keep a placed prop this far inside the surface's edge, beyond its own radius, metres.
_EDGE_MARGIN_M = 0.03


def _heading_frame(actor) -> np.ndarray:
    p = actor.position()
    return translation((p[0], 0.0, p[1])) @ rotation_y(actor.heading_deg())


def _carry_plan(actor, side: str, grasp: ReachPlan, prop) -> ReachPlan | None:
    """The carrying pose after a grasp: the grasp point in front of the body at
    :data:`CARRY_POINT`, the prop upright (its up axis kept on world +Y), torso upright."""
    x, y, z = CARRY_POINT
    goal = (_heading_frame(actor) @ np.array([x, y, z if side == "r" else -z, 1.0]))[:3]
    up_in_hand = grasp.hand2world[:3, :3].T @ prop.prop2world[:3, 1]
    tool = (rigid_inverse(grasp.hand2world) @ np.append(grasp.tip, 1.0))[:3]
    fig = actor.figure
    chain = ArmChain.from_figure(fig, side)
    p2w = parent_pose_leaning(actor, chain, "torso", [grasp.torso_deg])[0]
    sol = solve_reach(
        fig, p2w, goal, side, grasp.angles, tool=tool, align=(up_in_hand, (0.0, 1.0, 0.0))
    )
    if not sol.ok:
        return None
    vec = sol.vector(side)
    fk = arm_forward(chain, p2w, vec, tool)
    return ReachPlan(side, vec, None, grasp.torso_deg, p2w, fk["hand"], fk["tip"])


def place_on(surface, near_xz, prop_radius: float) -> np.ndarray:
    """Where to set a prop's base on ``surface``: the point of its top, kept
    ``prop_radius + 3 cm`` inside the footprint, nearest to ``near_xz``; world (3,)."""
    u, w = footprint_local(surface, near_xz)
    m = prop_radius + _EDGE_MARGIN_M
    hx, hz = surface.size[0] / 2.0 - m, surface.size[2] / 2.0 - m
    if hx < 0 or hz < 0:
        raise SkillError(
            f"{surface.name!r} is too small to put a prop of radius {prop_radius:.2f} m on"
        )
    if surface.shape == "rect":
        u, w = float(np.clip(u, -hx, hx)), float(np.clip(w, -hz, hz))
    else:
        r = min(hx, hz)
        n = math.hypot(u, w)
        if n > r:
            u, w = u / n * r, w / n * r
    p = surface.prop2world @ np.array([u, surface.size[1], w, 1.0])
    return p[:3]


@procedure("pick_up", choices={"arm": ARM})
def pick_up(ctx: SkillContext, prop: str, arm: str = "right", frames: int = 0):
    """Pick up ``prop`` with one hand: approach it if needed, reach its centre, grasp it at the
    frame the hand arrives (equation 5: ``prop2hand = inv(hand2world) @ prop2world``), then
    bring it to the carrying pose (upright in front of the body) over the same time."""
    s = arm_side(arm)
    hand = f"{s}_hand"
    n = reach_frames(ctx, frames)
    p = prop_named(ctx, prop)
    if p.held_by is not None:
        raise SkillError(f"pick_up: {prop!r} is already held by {'/'.join(p.held_by)}")
    if hand in ctx.actor.holding:
        raise SkillError(
            f"pick_up: {ctx.actor.name!r} already holds {ctx.actor.holding[hand]!r} in {hand}"
        )
    world, name = ctx.world, ctx.actor.name

    def on_plan(c: SkillContext, plan: ReachPlan) -> None:
        carry = _carry_plan(c.actor, s, plan, p)
        proc = c.process

        def grasp() -> None:
            try:
                world.cast.grasp(name, hand, prop)
            except CastError as e:
                world.end_process(
                    world.cast.actor(name), proc, ok=False, reason=f"pick_up {prop}: {e}"
                )

        c.start(0)
        schedule_reach(c, plan, n)
        c.at(n, grasp)
        c.start(n)
        if carry is None:
            c.warn(f"pick_up {prop}: no upright carrying pose; holding it where it was taken")
        else:
            schedule_reach(c, carry, n)
        if plan.lean_deg is not None:
            c.bend("torso", "Z", plan.torso_deg, n)
        c.save_callback(2 * n)

    Approach(
        f"pick_up {prop}",
        s,
        lambda c: grasp_point(p),
        on_plan,
        walk=walk_target_for(ctx, p),
        face=p.name,
    ).attempt(ctx)


def _held(ctx: SkillContext, prop: str, what: str):
    p = prop_named(ctx, prop)
    if p.held_by is None or p.held_by[0] != ctx.actor.name:
        who = "nobody" if p.held_by is None else "/".join(p.held_by)
        raise SkillError(f"{what}: {ctx.actor.name!r} does not hold {prop!r} (held by {who})")
    hand = p.held_by[1]
    if not hand.endswith("_hand"):
        raise SkillError(f"{what}: {prop!r} is held by {hand}, not a hand")
    return p, hand[0]


def _rest(ctx: SkillContext, side: str, frames: int, plan: ReachPlan) -> None:
    """Let the arm hang again (every arm DOF to 0) and undo a lean, from the keyframe start."""
    for limb, axis in arm_dofs(side):
        ctx.bend(limb, axis, 0.0, frames)
    if plan.lean_deg is not None:
        ctx.bend("torso", "Z", plan.torso_deg, frames)


@procedure("put_down")
def put_down(ctx: SkillContext, prop: str, on: str, frames: int = 0):
    """Put a held ``prop`` down on the top of ``on`` (a table, counter or stool): walk there if
    needed, set the prop's base on the top within the footprint, nearest the actor, keeping it
    upright as far as the hand allows, release it at the frame it arrives (equation 4 once: it
    stays there) and let the arm hang."""
    p, s = _held(ctx, prop, "put_down")
    n = reach_frames(ctx, frames)
    surface = prop_named(ctx, on)
    if not surface.surface:
        raise SkillError(f"put_down: {on!r} is a {surface.kind}, not a table, counter or stool")
    world = ctx.world
    radius = 0.5 * max(p.size[0], p.size[2])
    chain = ArmChain.from_figure(ctx.actor.figure, s)

    def goal(c: SkillContext) -> np.ndarray:
        j = c.actor.limb2world(c.actor.figure.names[chain.parent]) @ np.append(
            chain.joint_offset, 1.0
        )
        return place_on(surface, j[[0, 2]], radius)

    def on_plan(c: SkillContext, plan: ReachPlan) -> None:
        c.start(0)
        schedule_reach(c, plan, n)
        c.at(n, lambda: world.cast.release(prop))
        c.start(n)
        _rest(c, s, n, plan)
        c.save_callback(2 * n)

    Approach(
        f"put_down {prop} on {on}",
        s,
        goal,
        on_plan,
        walk=lambda c: tuple(stand_point(c, surface, c.actor.position())),
        face=on,
        tool=lambda c: p.prop2hand[:3, 3].copy(),
        align=lambda c: (p.prop2hand[:3, 1].copy(), (0.0, 1.0, 0.0)),
    ).attempt(ctx)


@procedure("give")
def give(ctx: SkillContext, prop: str, to: str, frames: int = 0):
    """Hand a held ``prop`` to actor ``to``: walk up to them if needed, both reach for a point
    between them (the receiver with a free hand, right first), the receiver takes it when the
    hands meet (``receive``), and the giver's arm comes back to rest."""
    p, s = _held(ctx, prop, "give")
    n = reach_frames(ctx, frames)
    world = ctx.world
    try:
        other = world.cast.actor(to)
    except CastError as e:
        raise SkillError(str(e)) from None
    if other is ctx.actor:
        raise SkillError("give: an actor cannot give a prop to itself")
    free = [x for x in ("r", "l") if f"{x}_hand" not in other.holding]
    if not free:
        raise SkillError(f"give: {to!r} has no free hand")
    rs = free[0]  # the receiver's hand; the meeting point lies between it and the giver's
    centre_in_hand = (p.prop2hand @ np.array([0.0, p.size[1] / 2.0, 0.0, 1.0]))[:3]
    up_in_hand = p.prop2hand[:3, 1].copy()

    def meeting(c: SkillContext) -> np.ndarray:
        a = ArmChain.from_figure(c.actor.figure, s)
        b = ArmChain.from_figure(other.figure, rs)
        ja = (c.actor.limb2world(c.actor.figure.names[a.parent]) @ np.append(a.joint_offset, 1.0))[
            :3
        ]
        jb = (other.limb2world(other.figure.names[b.parent]) @ np.append(b.joint_offset, 1.0))[:3]
        m = 0.5 * (ja + jb)
        m[1] -= 0.3
        return m

    def on_plan(c: SkillContext, plan: ReachPlan) -> None:
        glass_at = (plan.hand2world @ np.append(centre_in_hand, 1.0))[:3]
        rside, why = None, ""
        for x in free:
            rplan, _, why = plan_reach(other, glass_at, x)
            if rplan is not None:
                rside = x
                break
        if rside is None:
            c.fail(f"give {prop} to {to}: {to} cannot reach it: {why}")
            return
        if not other.motion.is_idle():
            c.fail(f"give {prop} to {to}: {to} is busy")
            return
        c.start(0)
        schedule_reach(c, plan, n)
        world.run_skill(
            to,
            "receive",
            prop,
            ctx.actor.name,
            f"{glass_at[0]:.9f},{glass_at[1]:.9f},{glass_at[2]:.9f}",
            "right" if rside == "r" else "left",
            n,
            at=c.curr_time,
        )
        c.start(n)
        _rest(c, s, n, plan)
        c.save_callback(2 * n)

    def too_far(c: SkillContext) -> bool:
        return float(np.hypot(*(c.actor.position() - other.position()))) > GIVE_DISTANCE_M

    Approach(
        f"give {prop} to {to}",
        s,
        meeting,
        on_plan,
        walk=to,
        face=to,
        tool=lambda c: centre_in_hand,
        align=lambda c: (up_in_hand, (0.0, 1.0, 0.0)),
        too_far=too_far,
    ).attempt(ctx)


@procedure("receive", choices={"arm": ARM})
def receive(
    ctx: SkillContext, prop: str, giver: str, point: str, arm: str = "right", frames: int = 0
):
    """The receiving half of ``give``: reach ``point`` ("x,y,z") with a free hand, take
    ``prop`` from ``giver`` at the frame the hand arrives (release, then grasp, in that frame)
    and bring it to the carrying pose."""
    s = arm_side(arm)
    hand = f"{s}_hand"
    n = reach_frames(ctx, frames)
    p = prop_named(ctx, prop)
    goal = parse_point(point)
    if goal is None:
        raise SkillError(f"receive: point must be 'x,y,z' in metres, got {point!r}")
    plan, _, why = plan_reach(ctx.actor, goal, s)
    if plan is None:
        ctx.fail(f"receive {prop}: {why}")
        return
    if plan.lean_deg is not None:
        ctx.widen(lean_claim(ctx.actor.figure))  # the torso too (the giver checked it is idle)
    world, name, proc = ctx.world, ctx.actor.name, ctx.process

    def take() -> None:
        if p.held_by is None or p.held_by[0] != giver:
            world.end_process(
                world.cast.actor(name),
                proc,
                ok=False,
                reason=f"receive {prop}: {giver!r} no longer holds it",
            )
            return
        world.cast.release(prop)
        world.cast.grasp(name, hand, prop)

    ctx.start(0)
    schedule_reach(ctx, plan, n)
    ctx.at(n, take)
    carry = _carry_plan(ctx.actor, s, plan, p)
    ctx.start(n)
    if carry is not None:
        schedule_reach(ctx, carry, n)
    if plan.lean_deg is not None:
        ctx.bend("torso", "Z", plan.torso_deg, n)
    ctx.save_callback(2 * n)
