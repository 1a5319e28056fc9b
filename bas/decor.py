"""The decor controller (seed 4.3.1): a table of named coloured areas on the floor."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from bas.errors import CastError

__all__ = ["Area", "Decor"]


@dataclass(frozen=True)
class Area:
    """A coloured rectangle on the floor: ``rect = (x_min, z_min, x_max, z_max)``, metres."""

    name: str
    rect: tuple[float, float, float, float]
    colour: tuple[float, float, float] = (0.5, 0.5, 0.5)

    @property
    def centre(self) -> np.ndarray:
        x0, z0, x1, z1 = self.rect
        return np.array([(x0 + x1) / 2, (z0 + z1) / 2])

    def contains(self, point) -> bool:
        x0, z0, x1, z1 = self.rect
        return bool(x0 <= point[0] <= x1 and z0 <= point[1] <= z1)


class Decor:
    """Named areas (bar, restaurant, exit door, ...) in the order they were added."""

    def __init__(self):
        self.areas: dict[str, Area] = {}

    def add_area(self, name: str, rect, colour=(0.5, 0.5, 0.5)) -> Area:
        if name in self.areas:
            raise CastError(f"area {name!r} is already defined")
        x0, z0, x1, z1 = (float(v) for v in rect)
        if x1 <= x0 or z1 <= z0:
            raise CastError(
                f"area {name!r}: rect must be (x_min, z_min, x_max, z_max) with "
                f"min < max, got {tuple(rect)}"
            )
        area = Area(name, (x0, z0, x1, z1), tuple(float(c) for c in colour))
        self.areas[name] = area
        return area

    def area_at(self, point) -> str | None:
        """Name of the first area containing floor point (x, z), or None."""
        for a in self.areas.values():
            if a.contains(point):
                return a.name
        return None
