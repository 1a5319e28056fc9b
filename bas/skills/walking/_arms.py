"""The arm swing layered on the walking swings (seed 4.3.9)."""

from __future__ import annotations

import math

from bas.skills.walking._gait import MAX_STRIDE_DEG, _other

#: Arm Z amplitude at a full stride, degrees (seed 4.3.9).
ARM_SWING_DEG = 20.0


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
    """The arms that swing while ``actor`` walks: the gesture is on (``actor.gestures``), no
    other skill has taken it over (it claims a DOF of that arm, ``bas.claims``), and the hand
    holds nothing (``actor.holding``)."""
    out = []
    claims = actor.motion.claims
    for s in ("l", "r"):
        busy = any(h.startswith(f"{s}_") for h in actor.holding)
        name = f"{s}_arm_swing"
        if actor.gestures.get(name, True) and not busy and claims.gesture_active(name):
            out.append(f"{s}_arm")
    return out
