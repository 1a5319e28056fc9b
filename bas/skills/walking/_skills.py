"""``turn_to`` and ``step``: small compositions of the swings."""

from __future__ import annotations

import numpy as np

from bas.errors import SkillError
from bas.procedural import SkillContext
from bas.skills.registry import procedure
from bas.skills.walking._fsm import FACE_TOL_DEG
from bas.skills.walking._gait import _turn_to_deg
from bas.skills.walking._targets import _Target
from bas.skills.walking._walker import _Walker

# ---------------------------------------------------------------------------------------------
# turn_to and step.


class _TurnTo(_Walker):
    def __init__(self, ctx, point, stage):
        super().__init__(ctx, stage, 0.0, 12)
        self.point = point

    def decide(self, ctx: SkillContext) -> None:
        pos, heading = self.rest()
        d = self.point - pos
        err = _turn_to_deg(d, heading) if np.hypot(*d) > 1e-6 else 0.0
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
