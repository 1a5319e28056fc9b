"""What a walk aims at: a point, a prop, an area or an actor, and where to stand at it."""

from __future__ import annotations

import math
import re

import numpy as np

from bas.errors import SkillError, did_you_mean
from bas.skills.walking._obstacles import prop_rect

#: Gap (m) between the walker's bounding circle and a prop or actor it walks to.
STAND_GAP_M = 0.15


# ---------------------------------------------------------------------------------------------
# Targets and obstacles.

_POINT = re.compile(
    r"^\s*(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|-?\.\d+)\s*,\s*"
    r"(-?\d+(?:\.\d*)?(?:[eE][-+]?\d+)?|-?\.\d+)\s*$"
)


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
            names = (
                list(cast.props)
                + list(world.decor.areas)
                + [n for n in cast.actors if n != walker_name]
            )
            hint = did_you_mean(text, names)
            raise SkillError(
                f"walk target {text!r} is neither a point 'x,z' nor a prop, area or "
                f"other actor{hint}"
            )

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
            r = prop_rect(self.prop)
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
                r = prop_rect(self.prop)
                hx, hz = r.half_size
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
