"""The scene file's data model (pydantic), from which the JSON Schema is generated.

``docs/scene-format.md`` describes every field with a full example. Units: metres, degrees,
frames; colours are RGB in 0..1; floor points are ``[x, z]``.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import (
    BaseModel,
    ConfigDict,
    Field,
    PositiveInt,
    field_validator,
    model_validator,
)

from bas.cast import DEFAULT_PROP_COLOUR, DEFAULT_PROP_SIZE, PROP_KINDS
from bas.limits import MAX_COORD, MAX_FPS, MAX_FRAMES, MAX_LINE, MAX_PIXELS, MAX_TIMELINE

__all__ = [
    "Scene",
    "Floor",
    "AreaSpec",
    "PropSpec",
    "ActorSpec",
    "CameraSpec",
    "Command",
    "RenderSpec",
    "Views",
    "PROP_KINDS",
    "DEFAULT_PROP_SIZE",
]

Name = Annotated[
    str,
    Field(
        pattern=r"^[A-Za-z_][A-Za-z0-9_.-]*$",
        min_length=1,
        max_length=128,
        description="a name: letters, digits, _ . -, not starting with a digit",
    ),
]
Unit = Annotated[float, Field(ge=0.0, le=1.0)]
Colour = tuple[Unit, Unit, Unit]
#: A coordinate, an angle or another real number: finite and within ±MAX_COORD (bas.limits).
Real = Annotated[float, Field(ge=-MAX_COORD, le=MAX_COORD)]
#: A size or a distance: > 0 and at most MAX_COORD.
Extent = Annotated[float, Field(gt=0.0, le=MAX_COORD)]
Point = tuple[Real, Real]
Vec3 = tuple[Real, Real, Real]
#: A frame number or a count of frames (at most MAX_FRAMES).
Frame = Annotated[int, Field(ge=0, le=MAX_FRAMES)]


class _Strict(BaseModel):
    # NaN and infinities are refused everywhere a number is read
    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)


class Floor(_Strict):
    """The floor: a rectangle centred at ``centre``."""

    size: tuple[Extent, Extent] = Field((10.0, 10.0), description="x and z extent, m")
    centre: Point = (0.0, 0.0)
    colour: Colour = (0.82, 0.82, 0.78)


class AreaSpec(_Strict):
    """A named coloured rectangle on the floor (the decor controller's areas, seed 4.3.1)."""

    name: Name
    rect: tuple[Real, Real, Real, Real] = Field(description="[x_min, z_min, x_max, z_max], m")
    colour: Colour = (0.6, 0.6, 0.6)

    @field_validator("rect")
    @classmethod
    def _ordered(cls, r):
        if not (r[0] < r[2] and r[1] < r[3]):
            raise ValueError(
                f"rect must be [x_min, z_min, x_max, z_max] with min < max, got {list(r)}"
            )
        return r


class PropSpec(_Strict):
    """A static object: kind, size, colour, location and orientation (seed 4.3.2.2)."""

    name: Name
    kind: Literal[PROP_KINDS]  # type: ignore[valid-type]
    size: tuple[Extent, Extent, Extent] | None = Field(
        None, description="extent along its own x, y (up), z, m; default per kind"
    )
    colour: Colour | None = None
    position: Point = Field((0.0, 0.0), description="[x, z] of the centre of its base, m")
    height: Annotated[float, Field(ge=0.0, le=MAX_COORD)] = Field(
        0.0, description="base height above the floor, m"
    )
    on: Name | None = Field(None, description="stand on top of this prop (sets height)")
    facing: Real = Field(0.0, description="rotation about +Y, degrees")

    @property
    def resolved_size(self) -> tuple[float, float, float]:
        return self.size or DEFAULT_PROP_SIZE[self.kind]

    @property
    def resolved_colour(self) -> tuple[float, float, float]:
        return self.colour or DEFAULT_PROP_COLOUR[self.kind]


class ActorSpec(_Strict):
    """A synthetic actor."""

    name: Name
    figure: str = "human"
    position: Point = (0.0, 0.0)
    facing: Real = Field(0.0, description="degrees; 0 faces +x, 90 faces -z")
    colour: Colour = (0.85, 0.85, 0.85)


class CameraSpec(_Strict):
    """A virtual camera (seed 4.3.3): parallel or perspective."""

    name: Name
    projection: Literal["perspective", "parallel"] = "perspective"
    eye: Vec3 = Field(description="the centre of projection, m")
    target: Vec3 = Field((0.0, 0.0, 0.0), description="the reference point looked at, m")
    up: Vec3 = Field((0.0, 1.0, 0.0), description="the view-up vector")
    fov: Annotated[float, Field(gt=0.0, lt=180.0)] = Field(
        50.0, description="vertical field of view, degrees (perspective)"
    )
    scale: Extent = Field(5.0, description="half the visible height, m (parallel)")


class Views(_Strict):
    """A views file: named preset cameras kept apart from the scene."""

    views: list[CameraSpec]


class Command(_Strict):
    """One timeline entry, executed at frame ``at`` through the command interface.

    Exactly one of: ``skill`` (with ``actor``, optional ``args`` and ``params``), ``bend``
    (with ``actor``), ``gesture`` (with ``actor``), ``create_actor``, ``create_prop``,
    ``remove``, ``camera``, ``command`` (a raw interface command string).

    It runs at frame ``at``, or (``after``) when the skill of the entry with that ``id`` has
    ended, ``wait`` frames later: the way an external controller chains commands on the
    motion structure's callbacks. An entry after a failed skill does not run (the session
    records why).
    """

    at: Frame | None = Field(None, description="frame (or use after)")
    id: Name | None = Field(None, description="a name for this entry, for 'after'")
    after: Name | None = Field(None, description="run when the skill of entry ID has ended")
    wait: Frame = Field(0, description="frames to wait after 'after'")
    actor: Name | None = None
    skill: Name | None = None
    args: list[str | Real | int] = Field(default_factory=list, max_length=64)
    params: dict[str, str | Real | int | bool] = Field(default_factory=dict, max_length=64)
    bend: dict[str, str | Real | int] | None = Field(
        None, description="{limb, axis, angle, frames}"
    )
    policy: Literal["queue", "replace", "reject"] | None = Field(
        None,
        description="when the skill's claim overlaps skills running on the actor: queue "
        "(default: start when they end), replace (cancel them), reject (fail at once)",
    )
    gesture: dict[str, bool] | None = Field(None, description="e.g. {r_arm_swing: false}")
    create_actor: ActorSpec | None = None
    create_prop: PropSpec | None = None
    remove: Name | None = None
    camera: Name | None = None
    command: Annotated[str, Field(max_length=MAX_LINE)] | None = None

    @model_validator(mode="after")
    def _one_action(self):
        if (self.at is None) == (self.after is None):
            raise ValueError(
                "a timeline entry needs exactly one of 'at' (a frame) and "
                "'after' (the id of an earlier skill entry)"
            )
        if self.wait and self.after is None:
            raise ValueError("'wait' goes with 'after'")
        actions = [
            k
            for k in (
                "skill",
                "bend",
                "gesture",
                "create_actor",
                "create_prop",
                "remove",
                "camera",
                "command",
            )
            if getattr(self, k) is not None
        ]
        if len(actions) != 1:
            raise ValueError(
                "a timeline entry needs exactly one of skill, bend, gesture, "
                "create_actor, create_prop, remove, camera, command; got "
                f"{actions or 'none'}"
            )
        needs_actor = actions[0] in ("skill", "bend", "gesture")
        if needs_actor and self.actor is None:
            raise ValueError(f"'{actions[0]}' needs 'actor'")
        if not needs_actor and self.actor is not None:
            raise ValueError(f"'actor' does not go with '{actions[0]}'")
        if (self.args or self.params) and actions[0] != "skill":
            raise ValueError("'args' and 'params' go with 'skill' only")
        if self.policy is not None and actions[0] not in ("skill", "bend"):
            raise ValueError("'policy' goes with 'skill' or 'bend' only")
        if self.bend is not None and set(self.bend) != {"limb", "axis", "angle", "frames"}:
            raise ValueError(
                f"bend needs exactly limb, axis, angle, frames; got {sorted(self.bend)}"
            )
        if self.bend is not None:
            angle, frames = self.bend["angle"], self.bend["frames"]
            if isinstance(angle, bool) or not isinstance(angle, (int, float)):
                raise ValueError(f"bend angle must be a number of degrees, got {angle!r}")
            if isinstance(frames, bool) or not isinstance(frames, int) or frames < 0:
                raise ValueError(f"bend frames must be a whole number >= 0, got {frames!r}")
            if frames > MAX_FRAMES:
                raise ValueError(f"bend frames must be at most {MAX_FRAMES:,}, got {frames:,}")
        return self

    @property
    def action(self) -> str:
        return next(
            k
            for k in (
                "skill",
                "bend",
                "gesture",
                "create_actor",
                "create_prop",
                "remove",
                "camera",
                "command",
            )
            if getattr(self, k) is not None
        )


class RenderSpec(_Strict):
    """Defaults for bas-render (the command line overrides them)."""

    size: tuple[PositiveInt, PositiveInt] = (640, 480)

    @field_validator("size")
    @classmethod
    def _pixels(cls, s):
        if s[0] * s[1] > MAX_PIXELS:
            raise ValueError(f"an image of at most {MAX_PIXELS:,} pixels, got {s[0]}x{s[1]}")
        return s

    style: Literal["wireframe", "shaded"] = "wireframe"
    format: Literal["png", "mp4"] = "png"
    background: Colour = (0.12, 0.12, 0.14)
    antialias: Literal[0, 2, 4, 8] = Field(
        4,
        description="multisample antialiasing, samples a pixel: 0 none (aliased lines, "
        "fastest), 4 smooth (docs/rendering.md)",
    )


class Scene(_Strict):
    """A scene file: the floor and its areas, props, actors, cameras and a timeline."""

    name: Name | None = Field(None, description="default: the file name without .yaml")
    fps: Annotated[int, Field(gt=0, le=MAX_FPS)] = 25
    length: Annotated[int, Field(gt=0, le=MAX_FRAMES)] = Field(description="number of frames")
    render: RenderSpec = RenderSpec()
    floor: Floor = Floor()
    areas: list[AreaSpec] = Field(default_factory=list)
    props: list[PropSpec] = Field(default_factory=list)
    actors: list[ActorSpec] = Field(default_factory=list)
    cameras: list[CameraSpec] = Field(default_factory=list)
    views: str | None = Field(
        None, description="a views file of preset cameras, relative to the scene file"
    )
    camera: Name | None = Field(None, description="the camera active at frame 0")
    skills: list[str] = Field(
        default_factory=list,
        max_length=64,
        description="extra folders of .skill files, relative to the scene",
    )
    timeline: list[Command] = Field(default_factory=list, max_length=MAX_TIMELINE)
