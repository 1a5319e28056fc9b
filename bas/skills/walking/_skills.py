"""``turn_to`` and ``step``: small compositions of the swings."""

from __future__ import annotations

import numpy as np

from bas.errors import SkillError
from bas.procedural import SkillContext
from bas.skills.registry import OneOf, procedure
from bas.skills.walking._fsm import FACE_TOL_DEG
from bas.skills.walking._gait import _turn_to_deg
from bas.skills.walking._targets import _Target
from bas.skills.walking._walker import Swing, _Walker

# ---------------------------------------------------------------------------------------------
# turn_to and step: each drives a walker, one decision a swing.


class _TurnTo:
    def __init__(self, ctx, point, stage):
        self.body = _Walker(ctx, stage, 0.0, 12)
        self.point = point

    def decide(self, ctx: SkillContext) -> None:
        body = self.body
        pos, heading = body.rest()
        d = self.point - pos
        err = _turn_to_deg(d, heading) if np.hypot(*d) > 1e-6 else 0.0
        if abs(err) <= FACE_TOL_DEG or body.swings >= body.max_swings:
            body.stop(ctx)
            return
        body.turn_swing(ctx, err, 45.0, then=self.decide)


@procedure("turn_to")
def turn_to(ctx: SkillContext, target: str, stage: int = 0):
    """Turn in place to face ``target`` (a point "x,z", prop, area or actor) in steps of at
    most 45 degrees, then close the feet."""
    t = _Target(ctx.world, ctx.actor.name, str(target))
    ctx.actor.planned_path = []
    _TurnTo(ctx, t.facing_point(ctx.actor.position(), t.centre()), stage).decide(ctx)


class _Step:
    def __init__(self, ctx, direction, fraction, stage):
        self.body = _Walker(ctx, stage, 1.0, 3)
        self.direction = direction
        self.fraction = fraction

    def decide(self, ctx: SkillContext) -> None:
        body = self.body
        forced = body.forced_side()
        d, f = self.direction, self.fraction
        if d in ("left", "right"):
            side = d[0]
            if forced is not None and forced != side:
                body.stop(ctx, then=self.decide)  # close the feet first, then step
                return
            body.swing(ctx, Swing(side, 0.0, 0.0, sideways=f), then=lambda c: body.stop(c))
        else:
            side = forced or "r"
            forward = f if d == "forward" else -f
            body.swing(ctx, Swing(side, forward, 0.0), then=lambda c: body.stop(c))


#: The directions of ``step``, in any case.
STEP_DIRECTIONS = OneOf(
    "forward",
    "back",
    "left",
    "right",
    aliases=("forwards", "ahead", "backward", "backwards"),
    ignore_case=True,
)


@procedure("step", choices={"direction": STEP_DIRECTIONS})
def step(ctx: SkillContext, direction: str = "forward", fraction: float = 0.5, stage: int = 0):
    """One step ``forward``, ``back``, ``left`` or ``right``, ``fraction`` of a full one (a
    forward step of 1 moves 0.70 m, a sideways one 0.39 m), then close the feet."""
    d = str(direction).lower()
    aliases = {
        "forward": "forward",
        "forwards": "forward",
        "ahead": "forward",
        "back": "back",
        "backward": "back",
        "backwards": "back",
        "left": "left",
        "right": "right",
    }
    if d not in aliases:
        raise SkillError(f"step: direction must be forward, back, left or right, got {direction!r}")
    f = float(fraction)
    if not 0.0 <= f <= 1.0:
        raise SkillError(f"step: fraction must be in [0, 1], got {fraction!r}")
    ctx.actor.planned_path = []
    _Step(ctx, aliases[d], f, stage).decide(ctx)
