"""The world as the planner and the swing checks see it: the props and actors in the way as
planning obstacles, and the clearance of floor points from them."""

from __future__ import annotations

import math

import numpy as np

from bas.geometry import yaw_deg_of
from bas.planning import Circle, Rect


def prop_obstacles(world, exclude: tuple[str, ...] = ()) -> list:
    """The props in the way on the floor (``obstacle=True``, not held) as planning obstacles:
    circles, or rectangles from their size and orientation (seed 4.4.1)."""
    out = []
    for p in world.cast.props.values():
        if not p.obstacle or p.held_by is not None or p.name in exclude:
            continue
        if p.shape == "rect":
            out.append(prop_rect(p))
        else:
            out.append(Circle(p.position, max(p.radius, 1e-3), name=p.name))
    return out


def prop_rect(p) -> Rect:
    """A prop's floor rectangle: its x and z size about its position, turned as it is."""
    return Rect(
        p.position, (p.size[0] / 2.0, p.size[2] / 2.0), yaw_deg_of(p.prop2world), name=p.name
    )


def _actor_circle(actor) -> Circle:
    return Circle(tuple(actor.position()), actor.radius, name=actor.name)


class _Clearance:
    """Signed distance (N,) from floor points (N, 2) to the nearest of fixed ``obstacles``,
    negative inside: the obstacles are packed once into arrays (circles and rectangles apart),
    so each call costs a few numpy operations however many there are. A rectangle with a
    ``corner_radius`` (a prop grown by the walker's radius) has rounded corners, as the
    planner plans round them: the distance to its core (half sizes less the radius) less the
    radius. (Read as square, the corner's room made the planner's path round it look like it
    entered the prop, and the walker stepped in place there.)"""

    def __init__(self, obstacles):
        circ = [o for o in obstacles if isinstance(o, Circle)]
        rect = [o for o in obstacles if not isinstance(o, Circle)]
        self.cc = np.array([o.center for o in circ], dtype=float).reshape(-1, 2)
        self.cr = np.array([o.radius for o in circ], dtype=float)
        self.rc = np.array([o.center for o in rect], dtype=float).reshape(-1, 2)
        self.rr = np.array([o.corner_radius for o in rect], dtype=float)
        self.rh = np.array([o.half_size for o in rect], dtype=float).reshape(-1, 2)
        self.rh = self.rh - self.rr[:, None]  # the core
        self.rcos = np.array([math.cos(math.radians(o.angle_deg)) for o in rect], dtype=float)
        self.rsin = np.array([math.sin(math.radians(o.angle_deg)) for o in rect], dtype=float)

    def __call__(self, points: np.ndarray) -> np.ndarray:
        out = np.full(len(points), np.inf)
        px, pz = points[:, 0, None], points[:, 1, None]
        if self.cr.size:
            d = np.hypot(px - self.cc[:, 0], pz - self.cc[:, 1]) - self.cr
            out = np.minimum(out, d.min(axis=1))
        if self.rh.size:
            dx, dz = px - self.rc[:, 0], pz - self.rc[:, 1]
            qu = np.abs(self.rcos * dx - self.rsin * dz) - self.rh[:, 0]
            qw = np.abs(self.rsin * dx + self.rcos * dz) - self.rh[:, 1]
            d = np.hypot(np.maximum(qu, 0.0), np.maximum(qw, 0.0)) + np.minimum(
                np.maximum(qu, qw), 0.0
            )
            out = np.minimum(out, (d - self.rr).min(axis=1))
        return out


def _inside_any(p, obstacles, margin: float) -> bool:
    return any(ob.grown(margin).contains(p) for ob in obstacles)
