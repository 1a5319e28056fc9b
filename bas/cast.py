"""The cast controller (seed 4.3.2): active objects (actors) and static objects (props).

The cast creates and destroys actors and props, ticks them all each frame (through
:class:`bas.simulate.World`) and answers broadcast queries ("who is within this segment?"),
the "smart table" of the seed.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from bas.errors import CastError, did_you_mean
from bas.figure import Figure
from bas.geometry import rigid_inverse, rotation_y, translation, yaw_deg_of
from bas.motion import MotionStructure
from bas.skeleton import SkeletonPool

__all__ = [
    "CastError",
    "Actor",
    "Prop",
    "Cast",
    "PROP_KINDS",
    "PROP_SHAPES",
    "DEFAULT_PROP_SIZE",
    "DEFAULT_PROP_COLOUR",
    "segment_point_distance",
]


# Bounding shape of each prop kind on the floor (seed 4.4.1): small things are circles,
# large ones rectangles.
PROP_SHAPES = {
    "table": "circle",
    "chair": "circle",
    "stool": "circle",
    "counter": "rect",
    "glass": "circle",
    "door": "rect",
    "box": "rect",
    "wall": "rect",
}
#: The kinds of prop there are (the renderer has a model of each).
PROP_KINDS = tuple(PROP_SHAPES)
#: Size (x, y up, z; metres) and colour (RGB 0..1) of a prop of each kind when none is given,
#: in a scene file and in a session alike.
DEFAULT_PROP_SIZE = {
    "table": (0.9, 0.75, 0.9),
    "chair": (0.45, 0.9, 0.45),
    "stool": (0.38, 0.75, 0.38),
    "counter": (3.0, 1.05, 0.6),
    "glass": (0.07, 0.12, 0.07),
    "door": (1.0, 2.1, 0.1),
    "box": (0.5, 0.5, 0.5),
    "wall": (3.0, 2.5, 0.1),  # a thin box: length along its x, 10 cm thick
}
DEFAULT_PROP_COLOUR = {
    "table": (0.55, 0.35, 0.2),
    "chair": (0.45, 0.3, 0.2),
    "stool": (0.35, 0.35, 0.4),
    "counter": (0.4, 0.25, 0.15),
    "glass": (0.7, 0.85, 0.95),
    "door": (0.5, 0.3, 0.15),
    "box": (0.6, 0.5, 0.3),
    "wall": (0.78, 0.76, 0.72),
}


def _nearest(name: str, names) -> str:
    return did_you_mean(name, names)


def segment_point_distance(a, b, p) -> np.ndarray:
    """Distance on the floor from points ``p`` (N, 2) to the segment a-b ((2,) each), metres."""
    a, b, p = (np.asarray(v, dtype=float) for v in (a, b, p))
    d = b - a
    dd = float(d @ d)
    t = np.zeros(len(p)) if dd == 0.0 else np.clip((p - a) @ d / dd, 0.0, 1.0)
    return np.linalg.norm(a + t[:, None] * d - p, axis=1)


class Actor:
    """A synthetic actor: a figure's pose (a row of a :class:`SkeletonPool`) and its
    :class:`MotionStructure`.

    Attributes
    ----------
    name : str
    figure : Figure
    colour : (3,) float
    motion : MotionStructure
    holding : dict of limb name -> prop name
    gestures : dict of gesture name -> bool (e.g. "r_arm_swing")
    """

    def __init__(
        self, name: str, figure: Figure, pool: SkeletonPool, row: int, colour=(0.8, 0.8, 0.8)
    ):
        self.name = name
        self.figure = figure
        self.pool = pool
        self.row = row
        self.colour = tuple(float(c) for c in colour)
        self.motion = MotionStructure()
        self.holding: dict[str, str] = {}
        self.gestures: dict[str, bool] = {"l_arm_swing": True, "r_arm_swing": True}
        self.planned_path: list[tuple[float, float]] = []

    @property
    def angles(self) -> np.ndarray:
        """(L, 3) degrees, a view into the pool."""
        return self.pool.angles[self.row]

    @property
    def radius(self) -> float:
        return self.figure.radius

    def limb2world(self, limb: str) -> np.ndarray:
        """World transform (4, 4) of a limb at the last solved frame (a view)."""
        return self.pool.limb2world[self.row, self.figure.limb_index(limb)]

    def tip(self, limb: str) -> np.ndarray:
        """World position (3,) of a limb's distal end."""
        return self.pool.tip[self.row, self.figure.limb_index(limb)]

    @property
    def fixed_limb(self) -> str | None:
        i = int(self.pool.fixed_limb[self.row])
        return None if i < 0 else self.figure.names[i]

    def position(self) -> np.ndarray:
        """Floor position (x, z) of the root (``body``), metres."""
        p = self.pool.limb2world[self.row, self.figure.root, :3, 3]
        return np.array([p[0], p[2]])

    def heading_deg(self) -> float:
        """Direction the root faces, degrees about +Y (0 = +x, 90 = -z)."""
        return yaw_deg_of(self.pool.limb2world[self.row, self.figure.root])


@dataclass
class Prop:
    """A static object (seed 4.3.2.2): colour, size, location, orientation, bounding shape.

    ``prop2world`` has its origin at the centre of the prop's footprint (its base). While held,
    ``prop2hand`` is the seed's ``Glass_H`` (equation 5) and ``prop2world`` follows equation 4.
    """

    name: str
    kind: str
    size: tuple[float, float, float]
    colour: tuple[float, float, float]
    prop2world: np.ndarray
    shape: str = "circle"
    held_by: tuple[str, str] | None = None
    prop2hand: np.ndarray | None = None
    obstacle: bool = True
    surface: bool = field(default=False)

    @property
    def position(self) -> np.ndarray:
        return np.array([self.prop2world[0, 3], self.prop2world[2, 3]])

    @property
    def radius(self) -> float:
        """Radius of the bounding circle on the floor."""
        return 0.5 * float(np.hypot(self.size[0], self.size[2]))

    @property
    def top_height(self) -> float:
        """Height of the prop's top above the floor, metres."""
        return float(self.prop2world[1, 3] + self.size[1])


class Cast:
    """All actors and props of a session."""

    def __init__(self):
        self.actors: dict[str, Actor] = {}
        self.props: dict[str, Prop] = {}
        self.pools: dict[str, SkeletonPool] = {}

    # -- creation and destruction ---------------------------------------------------------
    def create_actor(
        self,
        name: str,
        figure: Figure,
        position=(0.0, 0.0),
        facing_deg: float = 0.0,
        colour=(0.8, 0.8, 0.8),
    ) -> Actor:
        """Create an actor standing at floor point ``position`` (x, z), facing ``facing_deg``
        (0 = +x, counter-clockwise seen from above), in the rest pose."""
        self._check_new(name)
        pool = self.pools.get(figure.name)
        if pool is None:
            pool = self.pools[figure.name] = SkeletonPool(figure)
        elif pool.figure is not figure:
            raise CastError(f"two different figures are both named {figure.name!r}")
        x, z = (float(v) for v in position)
        # The floor frame; the traversal adds the root's offset (its height) and rotations.
        row = pool.add(translation((x, 0.0, z)) @ rotation_y(facing_deg))
        actor = Actor(name, figure, pool, row, colour)
        self.actors[name] = actor
        return actor

    def destroy_actor(self, name: str) -> None:
        actor = self.actor(name)
        for prop in list(actor.holding.values()):
            self.release(prop)
        actor.pool.remove(actor.row)
        del self.actors[name]
        for other in self.actors.values():
            if other.pool is actor.pool and other.row > actor.row:
                other.row -= 1

    def create_prop(
        self,
        name: str,
        kind: str,
        size,
        colour=(0.6, 0.45, 0.3),
        position=(0.0, 0.0),
        height: float = 0.0,
        facing_deg: float = 0.0,
        shape: str | None = None,
        obstacle: bool | None = None,
    ) -> Prop:
        """Create a static object standing at floor point ``position`` (x, z) with its base at
        ``height`` above the floor (a glass on a counter), rotated by ``facing_deg`` about +Y.

        Raises
        ------
        CastError
            A name already taken, or a ``kind`` not in :data:`PROP_KINDS` (with the nearest).
        """
        self._check_new(name)
        if kind not in PROP_KINDS:
            raise CastError(
                f"unknown prop kind {kind!r}{did_you_mean(kind, PROP_KINDS)} "
                f"(kinds: {', '.join(PROP_KINDS)})"
            )
        x, z = (float(v) for v in position)
        m = translation((x, float(height), z)) @ rotation_y(facing_deg)
        shape = shape or PROP_SHAPES.get(kind, "circle")
        if obstacle is None:  # things standing on other things are not in the way on the floor
            obstacle = float(height) <= 0.0 and kind != "glass"
        prop = Prop(
            name,
            kind,
            tuple(float(s) for s in size),
            tuple(float(c) for c in colour),
            m,
            shape,
            obstacle=obstacle,
            surface=kind in ("table", "counter", "stool"),
        )
        self.props[name] = prop
        return prop

    def destroy_prop(self, name: str) -> None:
        prop = self.prop(name)
        if prop.held_by:
            self.release(name)
        del self.props[name]

    def _check_new(self, name: str) -> None:
        if not name or not isinstance(name, str):
            raise CastError("a name must be a non-empty string")
        if name in self.actors or name in self.props:
            raise CastError(f"the name {name!r} is already taken")

    def actor(self, name: str) -> Actor:
        try:
            return self.actors[name]
        except KeyError:
            raise CastError(f"no actor {name!r}{_nearest(name, self.actors)}") from None

    def prop(self, name: str) -> Prop:
        try:
            return self.props[name]
        except KeyError:
            raise CastError(f"no prop {name!r}{_nearest(name, self.props)}") from None

    # -- holding (seed 4.3.7) -------------------------------------------------------------
    def grasp(self, actor: str, hand: str, prop: str) -> None:
        """Start holding: ``prop2hand = inv(hand2world) @ prop2world`` (equation 5)."""
        a, p = self.actor(actor), self.prop(prop)
        if p.held_by is not None:
            raise CastError(f"{prop!r} is already held by {'/'.join(p.held_by)}")
        if hand in a.holding:
            raise CastError(f"{actor!r} already holds {a.holding[hand]!r} in {hand!r}")
        p.prop2hand = rigid_inverse(a.limb2world(hand)) @ p.prop2world
        p.held_by = (actor, hand)
        a.holding[hand] = prop

    def release(self, prop: str) -> None:
        """Stop holding: the prop keeps the world pose of this frame (equation 4, once)."""
        p = self.prop(prop)
        if p.held_by is None:
            raise CastError(f"{prop!r} is not held")
        actor, hand = p.held_by
        self.update_held()
        self.actors[actor].holding.pop(hand, None)
        p.held_by, p.prop2hand = None, None

    def update_held(self) -> None:
        """``prop2world = hand2world @ prop2hand`` (equation 4) for every held prop."""
        for p in self.props.values():
            if p.held_by is not None:
                actor, hand = p.held_by
                p.prop2world = self.actors[actor].limb2world(hand) @ p.prop2hand

    # -- broadcast queries ----------------------------------------------------------------
    def actors_near_segment(
        self, a, b, margin: float = 0.0, exclude: tuple[str, ...] = ()
    ) -> list[str]:
        """Names of the actors whose bounding circle, grown by ``margin``, meets the floor
        segment a-b (the walker's broadcast "is anyone in my path?", seed 4.3.2)."""
        names = [n for n in self.actors if n not in exclude]
        if not names:
            return []
        pts = np.array([self.actors[n].position() for n in names])
        radii = np.array([self.actors[n].radius for n in names]) + margin
        d = segment_point_distance(a, b, pts)
        return [n for n, hit in zip(names, d <= radii) if hit]

    def within(self, actor: str, target: str, distance: float) -> bool:
        """Whether ``actor``'s root is within ``distance`` metres (on the floor) of the named
        actor or prop, edge to edge for a prop's bounding shape."""
        a = self.actor(actor)
        if target in self.props:
            p = self.props[target]
            gap = np.linalg.norm(a.position() - p.position) - p.radius
        else:
            o = self.actor(target)
            gap = np.linalg.norm(a.position() - o.position()) - o.radius
        return bool(gap <= distance)
