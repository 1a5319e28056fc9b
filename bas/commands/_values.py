"""The command values (frozen dataclasses, one per verb), :data:`Command` and :data:`VERBS`."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import ClassVar

Vec3 = tuple[float, float, float]
# A skill's argument before the skill converts it: a word of a command line, or a value of a
# scene file. See bas.skills.library.convert_args.
SkillValue = str | float | int | bool
# The largest process number a command may name (processes are numbered from 1 per actor).
MAX_PROCESS = 10**9


@dataclass(frozen=True)
class Init:
    """``init [fps=25] [reset=no]``: start a session; on an open one only with ``reset``."""

    verb: ClassVar[str] = "init"
    fps: int = 25
    reset: bool = False


@dataclass(frozen=True)
class Finish:
    """``finish``: end the session."""

    verb: ClassVar[str] = "finish"


@dataclass(frozen=True)
class Help:
    """``help``: the known verbs."""

    verb: ClassVar[str] = "help"


@dataclass(frozen=True)
class Area:
    """``area NAME X0 Z0 X1 Z1 [colour=R,G,B]``: a named floor rectangle (metres)."""

    verb: ClassVar[str] = "area"
    name: str
    rect: tuple[float, float, float, float]
    colour: Vec3 = (0.5, 0.5, 0.5)


@dataclass(frozen=True)
class CreateActor:
    """``create actor NAME [figure=F] [x=0] [z=0] [facing=0] [colour=R,G,B]``; ``figure``
    None is the world's default figure; ``facing`` in degrees."""

    verb: ClassVar[str] = "create"
    name: str
    figure: str | None = None
    position: tuple[float, float] = (0.0, 0.0)
    facing: float = 0.0
    colour: Vec3 = (0.8, 0.8, 0.8)


@dataclass(frozen=True)
class CreateProp:
    """``create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0 | on=PROP] [facing=0]
    [colour=R,G,B]``: ``height`` is the base's height above the floor (metres), ``on`` the prop
    whose top it stands on instead; ``size`` and ``colour`` None are the kind's defaults
    (:data:`bas.cast.DEFAULT_PROP_SIZE`), as in scene files."""

    verb: ClassVar[str] = "create"
    name: str
    kind: str
    size: Vec3 | None = None
    colour: Vec3 | None = None
    position: tuple[float, float] = (0.0, 0.0)
    height: float | None = None
    facing: float = 0.0
    on: str | None = None


@dataclass(frozen=True)
class CreateCamera:
    """``create camera NAME eye=X,Y,Z [target=0,0,0] [up=0,1,0] [projection=perspective]
    [fov=50] [scale=5]``: a virtual camera (:class:`bas.camera.Camera`), metres and degrees."""

    verb: ClassVar[str] = "create"
    name: str
    eye: Vec3
    target: Vec3 = (0.0, 0.0, 0.0)
    up: Vec3 = (0.0, 1.0, 0.0)
    projection: str = "perspective"
    fov: float = 50.0
    scale: float = 5.0


@dataclass(frozen=True)
class Destroy:
    """``destroy NAME``: remove an actor or a prop."""

    verb: ClassVar[str] = "destroy"
    name: str


@dataclass(frozen=True)
class Skill:
    """``skill ACTOR SKILL [ARG ...] [NAME=VALUE ...] [process=N] [policy=queue]``.

    ``args`` and ``params`` are converted to the procedure's annotated types when it runs
    (words of a command line and values of a scene file alike). ``policy`` says what happens
    when the skill's claim overlaps skills running on the actor (``queue``, ``replace``,
    ``reject``; None: the default, ``queue``; docs/skill-language.md, "Claims").
    """

    verb: ClassVar[str] = "skill"
    actor: str
    skill: str
    args: tuple[SkillValue, ...] = ()
    params: Mapping[str, SkillValue] = field(default_factory=dict)
    process: int | None = None
    policy: str | None = None


@dataclass(frozen=True)
class Bend:
    """``bend ACTOR LIMB AXIS DEGREES FRAMES [process=N] [policy=queue]``: one DOF, as the
    ``bend_dof`` skill."""

    verb: ClassVar[str] = "bend"
    actor: str
    limb: str
    axis: str
    degrees: float
    frames: int
    process: int | None = None
    policy: str | None = None


@dataclass(frozen=True)
class Cancel:
    """``cancel ACTOR [process=N]``: stop one process, or all of the actor's."""

    verb: ClassVar[str] = "cancel"
    actor: str
    process: int | None = None


@dataclass(frozen=True)
class Gesture:
    """``gesture ACTOR NAME on|off``: switch a gesture (e.g. ``r_arm_swing``)."""

    verb: ClassVar[str] = "gesture"
    actor: str
    name: str
    on: bool


@dataclass(frozen=True)
class SwitchCamera:
    """``camera NAME``: switch the active camera."""

    verb: ClassVar[str] = "camera"
    name: str


@dataclass(frozen=True)
class Advance:
    """``advance [N=1]``: compute N frames."""

    verb: ClassVar[str] = "advance"
    frames: int = 1


@dataclass(frozen=True)
class Where:
    """``where ACTOR`` -> ``ok X Z HEADING_DEG``."""

    verb: ClassVar[str] = "where"
    actor: str


@dataclass(frozen=True)
class Near:
    """``near ACTOR TARGET DISTANCE`` -> ``ok yes|no``."""

    verb: ClassVar[str] = "near"
    actor: str
    target: str
    distance: float


@dataclass(frozen=True)
class Who:
    """``who X0 Z0 X1 Z1 [margin=0]`` -> ``ok NAME ...``: actors within ``margin`` metres of
    the segment."""

    verb: ClassVar[str] = "who"
    start: tuple[float, float]
    end: tuple[float, float]
    margin: float = 0.0


@dataclass(frozen=True)
class Skills:
    """``skills`` -> ``ok NAME ...``."""

    verb: ClassVar[str] = "skills"


@dataclass(frozen=True)
class Version:
    """``version`` -> ``ok PROTOCOL BAS_VERSION``."""

    verb: ClassVar[str] = "version"


@dataclass(frozen=True)
class Frame:
    """``frame`` -> ``ok NOW``: the frame the next ``advance`` computes."""

    verb: ClassVar[str] = "frame"


@dataclass(frozen=True)
class Load:
    """``load PATH`` -> ``ok SKILL ...``: read a skill file into the session's skills."""

    verb: ClassVar[str] = "load"
    path: str


@dataclass(frozen=True)
class PropInfo:
    """``prop NAME`` -> ``ok kind=K x=X y=Y z=Z facing=DEG size=W,H,D held_by=A hand=L``."""

    verb: ClassVar[str] = "prop"
    name: str


@dataclass(frozen=True)
class Holding:
    """``holding ACTOR`` -> ``ok LIMB=PROP ...``."""

    verb: ClassVar[str] = "holding"
    actor: str


@dataclass(frozen=True)
class ProcessState:
    """``process ACTOR N`` -> ``ok state=running|ok|failed skill=S start=F end=E [reason=R]``."""

    verb: ClassVar[str] = "process"
    actor: str
    number: int


@dataclass(frozen=True)
class Actors:
    """``actors`` -> ``ok NAME ...``."""

    verb: ClassVar[str] = "actors"


@dataclass(frozen=True)
class Props:
    """``props`` -> ``ok NAME ...``."""

    verb: ClassVar[str] = "props"


@dataclass(frozen=True)
class Areas:
    """``areas`` -> ``ok NAME ...``."""

    verb: ClassVar[str] = "areas"


@dataclass(frozen=True)
class Cameras:
    """``cameras`` -> ``ok NAME ...``."""

    verb: ClassVar[str] = "cameras"


@dataclass(frozen=True)
class Params:
    """``params SKILL`` -> ``ok NAME:TYPE[=DEFAULT] ...``."""

    verb: ClassVar[str] = "params"
    skill: str


Command = (
    Init
    | Finish
    | Help
    | Area
    | CreateActor
    | CreateProp
    | Destroy
    | Skill
    | Bend
    | Cancel
    | Gesture
    | SwitchCamera
    | Advance
    | Where
    | Near
    | Who
    | Skills
    | Version
    | Frame
    | Load
    | CreateCamera
    | PropInfo
    | Holding
    | ProcessState
    | Actors
    | Props
    | Areas
    | Cameras
    | Params
)

VERBS = tuple(
    sorted(
        {
            c.verb
            for c in (Init, Finish, Help, Area, CreateActor, Destroy, Skill, Bend, Cancel)
            + (Gesture, SwitchCamera, Advance, Where, Near, Who, Skills, Version, Frame, Load)
            + (PropInfo, Holding, ProcessState, Actors, Props, Areas, Cameras, Params)
        }
    )
)


# Verbs that take no operand, and their values.
_BARE = {
    "finish": Finish,
    "help": Help,
    "skills": Skills,
    "version": Version,
    "frame": Frame,
    "actors": Actors,
    "props": Props,
    "areas": Areas,
    "cameras": Cameras,
}
