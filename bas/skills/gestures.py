"""Procedural gestures (seed 4.2.6.2, 4.3.9): skills whose motion depends on parameters."""

from __future__ import annotations

from bas.errors import SkillError
from bas.procedural import SkillContext
from bas.skills.registry import ARM, AXIS, procedure

__all__ = ["bend_dof", "wave_hand", "nod_times", "turn_head", "point_at_height"]


def _side(arm: str) -> str:
    a = arm.lower()
    if a in ("r", "right"):
        return "r"
    if a in ("l", "left"):
        return "l"
    raise SkillError(f"arm must be 'left' or 'right', got {arm!r}")


@procedure("bend_dof", choices={"axis": AXIS})
def bend_dof(ctx: SkillContext, limb: str, axis: str, angle_deg: float, frames: int = 10):
    """One bend as a skill: ``limb``'s ``axis`` DOF to ``angle_deg`` over ``frames``."""
    ctx.bend(limb, axis, angle_deg, frames)
    ctx.save_callback(frames)


@procedure("wave_hand", choices={"arm": ARM})
def wave_hand(ctx: SkillContext, times: int = 3, arm: str = "right", stage: int = 5):
    """Raise one arm, forearm up, and wave the forearm ``times`` times, then lower it.

    ``stage`` is the duration of each half wave in frames."""
    s = _side(arm)
    sign = -1.0 if s == "r" else 1.0  # abduction is -X for the right arm, +X for the left
    if times < 1:
        raise SkillError(f"wave_hand: times must be >= 1, got {times}")
    up = 2 * stage
    ctx.start(0)
    ctx.bend(f"{s}_arm", "X", sign * 80, up)
    ctx.bend(f"{s}_arm", "Y", sign * 90, up)
    ctx.bend(f"{s}_biceps", "Z", 100, up)
    t = up
    for _ in range(times):
        ctx.start(t)
        ctx.bend(f"{s}_biceps", "Z", 70, stage)
        ctx.start(t + stage)
        ctx.bend(f"{s}_biceps", "Z", 110, stage)
        t += 2 * stage
    ctx.start(t)
    for limb, axis in ((f"{s}_arm", "X"), (f"{s}_arm", "Y"), (f"{s}_biceps", "Z")):
        ctx.bend(limb, axis, 0, up)
    ctx.save_callback(t + up)


@procedure("nod_times")
def nod_times(ctx: SkillContext, times: int = 2, depth_deg: float = 25.0, stage: int = 5):
    """Nod ``times`` times, the head going ``depth_deg`` down each time."""
    if times < 1:
        raise SkillError(f"nod_times: times must be >= 1, got {times}")
    t = 0
    for _ in range(times):
        ctx.start(t)
        ctx.bend("head", "Z", -abs(depth_deg), stage)
        ctx.bend("neck", "Z", -abs(depth_deg) / 3, stage)
        ctx.start(t + stage)
        ctx.bend("head", "Z", 0, stage)
        ctx.bend("neck", "Z", 0, stage)
        t += 2 * stage
    ctx.save_callback(t)


@procedure("turn_head")
def turn_head(ctx: SkillContext, angle_deg: float = 45.0, frames: int = 10):
    """Turn the head (and a little the neck) to ``angle_deg`` (+ = left) and hold."""
    ctx.start(0)
    ctx.bend("neck", "Y", angle_deg * 0.3, frames)
    ctx.bend("head", "Y", angle_deg * 0.7, frames)
    ctx.save_callback(frames)


@procedure("point_at_height", choices={"arm": ARM})
def point_at_height(
    ctx: SkillContext, elevation_deg: float = 0.0, arm: str = "right", frames: int = 12
):
    """Point straight ahead with one arm, raised ``elevation_deg`` above the horizontal."""
    s = _side(arm)
    ctx.start(0)
    ctx.bend(f"{s}_arm", "Z", 90 + elevation_deg, frames)
    ctx.bend(f"{s}_biceps", "Z", 0, frames)
    ctx.save_callback(frames)
