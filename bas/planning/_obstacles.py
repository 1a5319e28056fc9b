"""The bounding areas on the floor (seed 4.4.1): :class:`Circle` and :class:`Rect`, and the
tolerances every segment test shares (see :mod:`bas.planning` for the conventions)."""

from __future__ import annotations

import math
from dataclasses import dataclass

#: Penetration (m) below which a point counts as outside an obstacle.
TOLERANCE_M = 1e-9
#: A circle's waypoint sits at ``radius * (1 + CIRCLE_PUSH) + 1e-6`` m from its centre. The
#: push keeps the new segments off the tangent and bounds the arc subdivision: a chord between
#: two waypoints at that distance is free when it spans at most ``2 acos(1 / (1 + CIRCLE_PUSH))``
#: (16 degrees for 0.01), so half a turn round a circle costs at most 16 waypoints.
CIRCLE_PUSH = 0.01
#: A rectangle's corner waypoint is pushed this far (m) out along both of its local axes.
RECT_PUSH_M = 1e-3


def _point(p, what: str) -> tuple[float, float]:
    try:
        x, z = (float(v) for v in p)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{what} must be an (x, z) pair of numbers, got {p!r}") from exc
    if not (math.isfinite(x) and math.isfinite(z)):
        raise ValueError(f"{what} must be finite, got {(x, z)!r}")
    return (x, z)


def _fmt(p) -> str:
    return f"({p[0]:.3f}, {p[1]:.3f})"


@dataclass(frozen=True)
class Circle:
    """A circular bounding area on the floor (seed 4.4.1: chairs, tables, actors).

    Attributes
    ----------
    center : (x, z) float, metres
    radius : float, metres, > 0
    name : str
        Used in failure reasons; may be empty.
    """

    center: tuple[float, float]
    radius: float
    name: str = ""

    def __post_init__(self):
        object.__setattr__(self, "center", _point(self.center, "Circle.center"))
        r = float(self.radius)
        if not (math.isfinite(r) and r > 0.0):
            raise ValueError(f"Circle.radius must be a finite number > 0 m, got {self.radius!r}")
        object.__setattr__(self, "radius", r)

    def grown(self, margin: float) -> Circle:
        """This circle grown by ``margin`` metres (>= 0): the walker's radius."""
        r = self.radius + _margin(margin)
        if r == math.inf:
            return Circle(self.center, r, self.name)  # the checks' error
        grown = object.__new__(Circle)  # of checked values: what the checks would give
        _set = object.__setattr__
        _set(grown, "center", self.center)
        _set(grown, "radius", r)
        _set(grown, "name", self.name)
        return grown

    def contains(self, p) -> bool:
        """Whether the point ``p`` (x, z) lies more than ``TOLERANCE_M`` inside."""
        x, z = _point(p, "p")
        return math.hypot(x - self.center[0], z - self.center[1]) < self.radius - TOLERANCE_M


@dataclass(frozen=True)
class Rect:
    """A rectangular bounding area on the floor (seed 4.4.1: a counter).

    Attributes
    ----------
    center : (x, z) float, metres
    half_size : (hx, hz) float, metres, > 0
        Half extents along the rectangle's local x and z axes.
    angle_deg : float, degrees
        Rotation about +Y. A positive angle turns local +x towards -z: local ``(1, 0)`` maps to
        ``(cos a, -sin a)`` and local ``(0, 1)`` to ``(sin a, cos a)`` in world ``(x, z)``.
    name : str
        Used in failure reasons; may be empty.
    """

    center: tuple[float, float]
    half_size: tuple[float, float]
    angle_deg: float = 0.0
    name: str = ""
    corner_radius: float = 0.0

    def __post_init__(self):
        object.__setattr__(self, "center", _point(self.center, "Rect.center"))
        hx, hz = _point(self.half_size, "Rect.half_size")
        if not (hx > 0.0 and hz > 0.0):
            raise ValueError(f"Rect.half_size must be > 0 m on both axes, got {(hx, hz)!r}")
        object.__setattr__(self, "half_size", (hx, hz))
        a = float(self.angle_deg)
        if not math.isfinite(a):
            raise ValueError(f"Rect.angle_deg must be finite, got {self.angle_deg!r}")
        object.__setattr__(self, "angle_deg", a)
        r = float(self.corner_radius)
        if not (math.isfinite(r) and 0.0 <= r <= min(hx, hz)):
            raise ValueError(
                f"Rect.corner_radius must be in [0, {min(hx, hz):.6g}] m (the smaller half"
                f" size), got {self.corner_radius!r}"
            )
        object.__setattr__(self, "corner_radius", r)

    def grown(self, margin: float) -> Rect:
        """The Minkowski sum of this rectangle and a disc of radius ``margin`` metres (>= 0):
        both half sizes and the corner radius grow by ``margin``, so the corners are quarter
        circles (straight sides plus arcs), the true clearance region of a walker of that
        radius."""
        m = _margin(margin)
        hx, hz = self.half_size
        # of checked values, so made as they are (what the checks would give: a corner
        # radius r <= min(hx, hz) grows to r + m <= min(hx + m, hz + m), rounding included)
        if max(hx, hz) + m == math.inf:
            return Rect(self.center, (hx + m, hz + m), self.angle_deg, self.name)  # its error
        grown = object.__new__(Rect)
        _set = object.__setattr__
        _set(grown, "center", self.center)
        _set(grown, "half_size", (hx + m, hz + m))
        _set(grown, "angle_deg", self.angle_deg)
        _set(grown, "name", self.name)
        _set(grown, "corner_radius", self.corner_radius + m)
        return grown

    def to_local(self, p) -> tuple[float, float]:
        """World ``(x, z)`` to the rectangle's local frame (metres, origin at the centre)."""
        x, z = _point(p, "p")
        c, s = _cos_sin(self.angle_deg)
        dx, dz = x - self.center[0], z - self.center[1]
        return (c * dx - s * dz, s * dx + c * dz)

    def to_world(self, q) -> tuple[float, float]:
        """Local ``(u, w)`` (metres) to world ``(x, z)``."""
        u, w = _point(q, "q")
        c, s = _cos_sin(self.angle_deg)
        return (self.center[0] + c * u + s * w, self.center[1] - s * u + c * w)

    def corners(self) -> tuple[tuple[float, float], ...]:
        """The four corners in world ``(x, z)``, counter-clockwise in the local frame."""
        hx, hz = self.half_size
        return tuple(self.to_world(q) for q in ((hx, hz), (-hx, hz), (-hx, -hz), (hx, -hz)))

    def contains(self, p) -> bool:
        """Whether the point ``p`` (x, z) lies more than ``TOLERANCE_M`` inside (the rounded
        corners included)."""
        u, w = self.to_local(p)
        hx, hz = self.half_size
        r = self.corner_radius
        qu, qw = abs(u) - (hx - r), abs(w) - (hz - r)
        sd = math.hypot(max(qu, 0.0), max(qw, 0.0)) + min(max(qu, qw), 0.0) - r
        return sd < -TOLERANCE_M


Obstacle = Circle | Rect


def _margin(margin: float, what: str = "margin") -> float:
    m = float(margin)
    if not (math.isfinite(m) and m >= 0.0):
        raise ValueError(f"{what} must be a finite number >= 0 m, got {margin!r}")
    return m


def _cos_sin(angle_deg: float) -> tuple[float, float]:
    a = math.radians(angle_deg)
    return math.cos(a), math.sin(a)
