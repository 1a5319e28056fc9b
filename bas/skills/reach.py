"""Reach (seed 4.3.6) as a procedural skill, and the approach the holding skills share.

``reach`` puts a hand on a goal with the analytic solution of :mod:`bas.reach`, executed as
bends of the arm's six DOFs over ``frames`` frames so the motion is visible. When the goal is
out of reach it first *approaches* it (4.3.6 step i):

1. a goal that no lean could bring within the arm from here makes the actor walk
   (``walk_to``) at once, whichever way it faces, to a free place in front of it (clear of the
   other props and actors), arriving facing it (the walk's ``face``: no turn in place there),
   and try again;
2. a nearer goal outside the front half-space (behind the plane through the shoulder joint
   facing the body's heading) makes the actor turn towards it (``turn_to``);
3. a goal just beyond the arm is reached by leaning forward (torso Z, at most
   :data:`MAX_LEAN_DEG`), the lean bent together with the arm; one still beyond a shallow lean
   is walked to as in 1; a goal too close to the shoulder makes it step back;
4. when nothing works the skill fails with the reason (``ctx.fail``).

The approach and the reach plans are in :mod:`bas.skills.approach`, which ``pick_up``,
``put_down``, ``give`` and ``receive`` (seed 4.3.7, :mod:`bas.skills.holding`) use too.

Angles in degrees, lengths in metres, times in frames; world Y up, heading 0 faces +x.
"""

from __future__ import annotations

import numpy as np

from bas.procedural import SkillContext
from bas.skills.approach import (
    ALIGN_OK_DEG,
    LEAN_BEFORE_WALK_DEG,
    MAX_LEAN_DEG,
    Approach,
    ReachPlan,
    arm_side,
    grasp_point,
    parse_point,
    plan_reach,
    prop_named,
    reach_frames,
    schedule_reach,
    walk_target_for,
)
from bas.skills.registry import ARM, procedure

__all__ = [
    "reach",
    "plan_reach",
    "ReachPlan",
    "MAX_LEAN_DEG",
    "LEAN_BEFORE_WALK_DEG",
    "ALIGN_OK_DEG",
]


# -- the skills ------------------------------------------------------------------------------
@procedure("reach", choices={"arm": ARM})
def reach(ctx: SkillContext, target: str, arm: str = "right", frames: int = 0):
    """Reach ``target`` with one hand's tip: a prop (its centre) or a point "x,y,z" (world
    metres). Turns, leans or walks first when it is out of reach (seed 4.3.6 step i); fails
    with the reason when no approach works. The arm stays where it arrives.

    ``frames`` is the duration of the reach (0: 0.8 s)."""
    s = arm_side(arm)
    n = reach_frames(ctx, frames)
    point = parse_point(target)
    if point is None:
        prop = prop_named(ctx, target)
        goal = lambda c: grasp_point(prop)  # noqa: E731
        walk = walk_target_for(ctx, prop)
        face = prop.name
    else:
        goal = lambda c: point  # noqa: E731
        walk = lambda c: _short_of(c, point)  # noqa: E731
        face = (point[0], point[2])

    def on_plan(c: SkillContext, plan: ReachPlan) -> None:
        c.start(0)
        schedule_reach(c, plan, n)
        c.save_callback(n)

    Approach(f"reach {target}", s, goal, on_plan, walk=walk, face=face).attempt(ctx)


def _short_of(ctx: SkillContext, point) -> tuple[float, float]:
    """A floor point 0.45 m short of ``point`` on the way from the actor."""
    p = np.array([point[0], point[2]])
    d = p - ctx.actor.position()
    n = float(np.hypot(*d)) or 1.0
    q = p - d / n * 0.45
    return float(q[0]), float(q[1])
