"""Commands as data: one typed value per command of the interface (seed 4.3).

The text protocol (``bas-session``, :meth:`bas.interface.Interface.execute`) and the scene
timeline (:class:`bas.scene.Session`) both produce these values, and one executor
(:meth:`bas.interface.Interface.run`) runs them, so a scene runs exactly as a controller's
commands do. Numbers are carried as Python floats and ints, never printed and read back.

- :func:`parse_words` turns the words of one command line into a value (raising
  :class:`bas.errors.CommandError` with the reply's message);
- :func:`format_command` writes a value back as a command line (for messages and logs; floats
  print as ``:g`` where that is exact, else in full), and ``parse_words(split(format(c)))``
  gives ``c`` back.

Adding a command: a frozen dataclass here (its ``verb``), a branch in :func:`parse_words` and
:func:`format_command`, and a ``_run_<class>`` method on :class:`bas.interface.Interface`.

Units: metres for positions and sizes (floor ``x, z``), degrees for angles, frames for time.
"""

from __future__ import annotations

import math
import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from bas.claims import POLICIES
from bas.errors import CommandError, did_you_mean
from bas.limits import (
    MAX_ADVANCE,
    MAX_COORD,
    MAX_FPS,
    MAX_FRAMES,
    MAX_INT_DIGITS,
)

__all__ = [
    "Command",
    "Init",
    "Finish",
    "Help",
    "Area",
    "CreateActor",
    "CreateProp",
    "Destroy",
    "Skill",
    "Bend",
    "Cancel",
    "Gesture",
    "SwitchCamera",
    "Advance",
    "Where",
    "Near",
    "Who",
    "Skills",
    "Version",
    "Frame",
    "Load",
    "CreateCamera",
    "PropInfo",
    "Holding",
    "ProcessState",
    "Actors",
    "Props",
    "Areas",
    "Cameras",
    "Params",
    "VERBS",
    "split",
    "parse_words",
    "parse_line",
    "format_command",
    "format_number",
]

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


# -- reading ------------------------------------------------------------------------------
def split(line: str) -> list[str]:
    """The words of a command line (shell-like quoting, ``#`` comments).

    Raises
    ------
    CommandError
        Unbalanced quotes.
    """
    try:
        return shlex.split(line, comments=True)
    except ValueError as e:
        raise CommandError(f"cannot split the command: {e}") from None


def _int(word: str | int, name: str, limit: int, low: int = 0) -> int:
    """A whole number ``low`` .. ``limit`` written as ``word`` (at most
    :data:`bas.limits.MAX_INT_DIGITS` digits, so that a huge number is refused before it is
    read)."""
    t = str(word).strip()
    if len(t.lstrip("+-").lstrip("0")) > MAX_INT_DIGITS:
        raise CommandError(f"{name}: at most {limit:,}, got a number of {len(t)} digits")
    try:
        n = int(t)
    except ValueError:
        raise CommandError(f"{name}: expected an integer, got {str(word)!r}") from None
    if n < low:
        wanted = "a positive integer" if low == 1 else f"an integer >= {low}"
        raise CommandError(f"{name}: expected {wanted}, got {n}")
    if n > limit:
        raise CommandError(f"{name}: at most {limit:,} (bas's limit), got {n:,}")
    return n


def _finite(v: float, name: str, word: object) -> float:
    """``v`` if it is finite and within ±:data:`bas.limits.MAX_COORD`."""
    if not math.isfinite(v):
        raise CommandError(f"{name}: expected a finite number, got {word!r}")
    if abs(v) > MAX_COORD:
        raise CommandError(f"{name}: expected a number within ±{MAX_COORD:g}, got {word!r}")
    return v


def _float(word: str | float, name: str) -> float:
    """A finite number within ±:data:`bas.limits.MAX_COORD` written as ``word``."""
    try:
        v = float(word)
    except ValueError:
        raise CommandError(f"{name}: expected a number, got {str(word)!r}") from None
    return _finite(v, name, str(word))


def _floats(text: str, n: int, name: str, form: str) -> tuple[float, ...]:
    """``n`` finite numbers written ``a,b,c`` (``form`` names them in the message)."""
    parts = text.split(",")
    try:
        v = tuple(float(x) for x in parts)
    except ValueError:
        v = ()
    if len(v) != n:
        raise CommandError(
            f"{name}: expected {n} numbers separated by commas ({form}), got {text!r}"
        )
    return tuple(_finite(x, name, text) for x in v)


def _bool(word: str, name: str) -> bool:
    w = word.lower()
    if w in ("yes", "true", "on", "1"):
        return True
    if w in ("no", "false", "off", "0"):
        return False
    raise CommandError(f"{name}: expected yes or no, got {word!r}")


def _bool(word: str, name: str) -> bool:
    w = word.lower()
    if w in ("yes", "true", "on", "1"):
        return True
    if w in ("no", "false", "off", "0"):
        return False
    raise CommandError(f"{name}: expected yes or no, got {word!r}")


def _need(pos: list[str], n: int, usage: str) -> None:
    if len(pos) < n:
        raise CommandError(f"missing operand: usage: {usage}")
    if len(pos) > n:
        raise CommandError(f"unexpected {pos[n]!r}: usage: {usage}")


def _only(named: dict, allowed: set[str], usage: str) -> None:
    extra = set(named) - allowed
    if extra:
        raise CommandError(f"unknown parameter {sorted(extra)[0]!r}: usage: {usage}")


def _bare(pos: list[str], named: dict, verb: str) -> None:
    """A verb that takes no operand and no parameter."""
    _need(pos, 0, verb)
    _only(named, set(), verb)


def _process(named: dict) -> int | None:
    return None if "process" not in named else _int(named["process"], "process", MAX_PROCESS)


def _colour(named: dict) -> Vec3 | None:
    return _floats(named["colour"], 3, "colour", "R,G,B") if "colour" in named else None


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


def _policy(named: dict) -> str | None:
    if "policy" not in named:
        return None
    if named["policy"] not in POLICIES:
        raise CommandError(
            f"unknown policy {named['policy']!r}{did_you_mean(named['policy'], POLICIES)} "
            f"(policies: {', '.join(POLICIES)})"
        )
    return named["policy"]


def parse_words(verb: str, rest: list[str]) -> Command:
    """The command value of one line's words: ``verb`` (lower case) and the words after it.

    Words with ``=`` (not first) are named parameters, the others positional. A bad number
    names its parameter and the type expected (``x: expected a number, got 'one'``).

    Raises
    ------
    CommandError
        Unknown verb, wrong operands or parameters, a number that does not read; the message
        is the ``error`` reply of the interface.
    """
    pos = [w for w in rest if "=" not in w or w.startswith("=")]
    named = dict(w.split("=", 1) for w in rest if "=" in w and not w.startswith("="))
    if verb in _BARE:
        _bare(pos, named, verb)
        return _BARE[verb]()
    if verb == "init":
        usage = "init [fps=25] [reset=no]"
        _only(named, {"fps", "reset"}, usage)
        _need(pos, 0, usage)
        fps = _int(named.get("fps", "25"), "fps", MAX_FPS, 1)
        return Init(fps, _bool(named.get("reset", "no"), "reset"))
    if verb == "area":
        usage = "area NAME X0 Z0 X1 Z1 [colour=R,G,B]"
        _need(pos, 5, usage)
        _only(named, {"colour"}, usage)
        rect = tuple(_float(v, k) for v, k in zip(pos[1:5], ("X0", "Z0", "X1", "Z1")))
        return Area(pos[0], rect, _colour(named) or (0.5, 0.5, 0.5))
    if verb == "create":
        return _parse_create(pos, named)
    if verb == "destroy":
        _need(pos, 1, "destroy NAME")
        return Destroy(pos[0])
    if verb == "skill":
        if len(pos) < 2:
            raise CommandError(
                "missing operand: usage: skill ACTOR SKILL [ARG ...] [NAME=VALUE ...] "
                "[process=N] [policy=queue]"
            )
        process, policy = _process(named), _policy(named)
        named.pop("process", None)
        named.pop("policy", None)
        return Skill(pos[0], pos[1], tuple(pos[2:]), named, process, policy)
    if verb == "bend":
        usage = "bend ACTOR LIMB AXIS DEGREES FRAMES [process=N] [policy=queue]"
        _need(pos, 5, usage)
        _only(named, {"process", "policy"}, usage)
        actor, limb, axis, deg, frames = pos
        return Bend(
            actor,
            limb,
            axis,
            _float(deg, "DEGREES"),
            _int(frames, "FRAMES", MAX_FRAMES),
            _process(named),
            _policy(named),
        )
    if verb == "cancel":
        usage = "cancel ACTOR [process=N]"
        _need(pos, 1, usage)
        _only(named, {"process"}, usage)
        return Cancel(pos[0], _process(named))
    if verb == "gesture":
        _need(pos, 3, "gesture ACTOR NAME on|off")
        if pos[2] not in ("on", "off"):
            raise CommandError(f"gesture state must be on or off, got {pos[2]!r}")
        return Gesture(pos[0], pos[1], pos[2] == "on")
    if verb == "camera":
        _need(pos, 1, "camera NAME")
        return SwitchCamera(pos[0])
    if verb == "advance":
        usage = "advance [N=1]"
        if len(pos) > 1:
            raise CommandError(f"unexpected {pos[1]!r}: usage: {usage}")
        _only(named, set(), usage)
        return Advance(_int(pos[0], "N", MAX_ADVANCE) if pos else 1)
    if verb == "where":
        _need(pos, 1, "where NAME")
        return Where(pos[0])
    if verb == "near":
        _need(pos, 3, "near ACTOR TARGET DISTANCE")
        return Near(pos[0], pos[1], _float(pos[2], "DISTANCE"))
    if verb == "who":
        usage = "who X0 Z0 X1 Z1 [margin=0]"
        _need(pos, 4, usage)
        _only(named, {"margin"}, usage)
        x0, z0, x1, z1 = (_float(v, k) for v, k in zip(pos, ("X0", "Z0", "X1", "Z1")))
        return Who((x0, z0), (x1, z1), _float(named.get("margin", "0"), "margin"))
    if verb == "load":
        _need(pos, 1, "load PATH")
        return Load(pos[0])
    if verb == "prop":
        _need(pos, 1, "prop NAME")
        return PropInfo(pos[0])
    if verb == "holding":
        _need(pos, 1, "holding ACTOR")
        return Holding(pos[0])
    if verb == "process":
        _need(pos, 2, "process ACTOR N")
        return ProcessState(pos[0], _int(pos[1], "N", MAX_PROCESS))
    if verb == "params":
        _need(pos, 1, "params SKILL")
        return Params(pos[0])
    hint = did_you_mean(verb, VERBS, n=1, cutoff=0.6)
    raise CommandError(f"unknown command {verb!r}{hint} (try: help)")


def _parse_create(pos: list[str], named: dict) -> CreateActor | CreateProp | CreateCamera:
    if not pos or pos[0] not in ("actor", "prop", "camera"):
        raise CommandError(
            "usage: create actor NAME ... | create prop NAME KIND ... | create camera NAME ..."
        )
    if pos[0] == "actor":
        usage = "create actor NAME [figure=human] [x=0] [z=0] [facing=0] [colour=R,G,B]"
        _need(pos, 2, usage)
        _only(named, {"figure", "x", "z", "facing", "colour"}, usage)
        position = (_float(named.get("x", "0"), "x"), _float(named.get("z", "0"), "z"))
        facing = _float(named.get("facing", "0"), "facing")
        colour = _colour(named) or (0.8, 0.8, 0.8)
        return CreateActor(pos[1], named.get("figure"), position, facing, colour)
    if pos[0] == "camera":
        usage = (
            "create camera NAME eye=X,Y,Z [target=0,0,0] [up=0,1,0] "
            "[projection=perspective|parallel] [fov=50] [scale=5]"
        )
        _need(pos, 2, usage)
        _only(named, {"eye", "target", "up", "projection", "fov", "scale"}, usage)
        if "eye" not in named:
            raise CommandError(f"missing eye=X,Y,Z: usage: {usage}")
        projection = named.get("projection", "perspective")
        if projection not in ("perspective", "parallel"):
            raise CommandError(f"projection: expected perspective or parallel, got {projection!r}")
        return CreateCamera(
            pos[1],
            _floats(named["eye"], 3, "eye", "X,Y,Z"),
            _floats(named.get("target", "0,0,0"), 3, "target", "X,Y,Z"),
            _floats(named.get("up", "0,1,0"), 3, "up", "X,Y,Z"),
            projection,
            _float(named.get("fov", "50"), "fov"),
            _float(named.get("scale", "5"), "scale"),
        )
    usage = (
        "create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0 | on=PROP] [facing=0] "
        "[colour=R,G,B]"
    )
    _need(pos, 3, usage)
    _only(named, {"size", "x", "z", "height", "on", "facing", "colour"}, usage)
    size = _floats(named["size"], 3, "size", "W,H,D") if "size" in named else None
    if size is not None and min(size) <= 0:
        raise CommandError(f"size must be positive, got {named['size']!r}")
    if "height" in named and "on" in named:
        raise CommandError("height= and on= exclude each other: on=PROP sets the height")
    position = (_float(named.get("x", "0"), "x"), _float(named.get("z", "0"), "z"))
    height = _float(named["height"], "height") if "height" in named else None
    facing = _float(named.get("facing", "0"), "facing")
    return CreateProp(
        pos[1], pos[2], size, _colour(named), position, height, facing, named.get("on")
    )


def parse_line(line: str) -> Command | None:
    """The command value of one line, or None for a blank line or a comment.

    Raises
    ------
    CommandError
    """
    words = split(line)
    if not words:
        return None
    return parse_words(words[0].lower(), words[1:])


# -- writing ------------------------------------------------------------------------------
def format_number(v: float) -> str:
    """``v`` as ``:g`` writes it when that reads back to the same float, else in full."""
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        return str(v)
    short = f"{v:g}"
    return short if float(short) == v else repr(float(v))


def _nums(values) -> str:
    return ",".join(format_number(v) for v in values)


def _value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return format_number(v) if isinstance(v, (int, float)) else str(v)


def format_command(c: Command) -> str:
    """The command line of ``c`` (names quoted as needed; numbers as :func:`format_number`)."""
    q = shlex.quote
    if isinstance(c, Init):
        return f"init fps={c.fps}" + (" reset=yes" if c.reset else "")
    if isinstance(c, tuple(_BARE.values())):
        return c.verb
    if isinstance(c, Area):
        rect = " ".join(format_number(v) for v in c.rect)
        return f"area {q(c.name)} {rect} colour={_nums(c.colour)}"
    if isinstance(c, CreateActor):
        figure = "" if c.figure is None else f" figure={q(c.figure)}"
        return (
            f"create actor {q(c.name)}{figure} x={format_number(c.position[0])} "
            f"z={format_number(c.position[1])} facing={format_number(c.facing)} "
            f"colour={_nums(c.colour)}"
        )
    if isinstance(c, CreateProp):
        words = [f"create prop {q(c.name)} {q(c.kind)}"]
        words += [] if c.size is None else [f"size={_nums(c.size)}"]
        words += [f"x={format_number(c.position[0])} z={format_number(c.position[1])}"]
        words += [] if c.height is None else [f"height={format_number(c.height)}"]
        words += [] if c.on is None else [f"on={q(c.on)}"]
        words += [f"facing={format_number(c.facing)}"]
        words += [] if c.colour is None else [f"colour={_nums(c.colour)}"]
        return " ".join(words)
    if isinstance(c, CreateCamera):
        return (
            f"create camera {q(c.name)} eye={_nums(c.eye)} target={_nums(c.target)} "
            f"up={_nums(c.up)} projection={c.projection} fov={format_number(c.fov)} "
            f"scale={format_number(c.scale)}"
        )
    if isinstance(c, Destroy):
        return f"destroy {q(c.name)}"
    process = "" if getattr(c, "process", None) is None else f" process={c.process}"
    if getattr(c, "policy", None) is not None:
        process += f" policy={c.policy}"
    if isinstance(c, Skill):
        words = [q(_value(a)) for a in c.args] + [
            f"{k}={q(_value(v))}" for k, v in c.params.items()
        ]
        return " ".join(["skill", q(c.actor), q(c.skill), *words]) + process
    if isinstance(c, Bend):
        return (
            f"bend {q(c.actor)} {q(c.limb)} {q(c.axis)} {format_number(c.degrees)} "
            f"{c.frames}{process}"
        )
    if isinstance(c, Cancel):
        return f"cancel {q(c.actor)}{process}"
    if isinstance(c, Gesture):
        return f"gesture {q(c.actor)} {q(c.name)} {'on' if c.on else 'off'}"
    if isinstance(c, SwitchCamera):
        return f"camera {q(c.name)}"
    if isinstance(c, Advance):
        return f"advance {c.frames}"
    if isinstance(c, Where):
        return f"where {q(c.actor)}"
    if isinstance(c, Near):
        return f"near {q(c.actor)} {q(c.target)} {format_number(c.distance)}"
    if isinstance(c, Who):
        ends = " ".join(format_number(v) for v in (*c.start, *c.end))
        return f"who {ends} margin={format_number(c.margin)}"
    if isinstance(c, Load):
        return f"load {q(c.path)}"
    if isinstance(c, PropInfo):
        return f"prop {q(c.name)}"
    if isinstance(c, Holding):
        return f"holding {q(c.actor)}"
    if isinstance(c, ProcessState):
        return f"process {q(c.actor)} {c.number}"
    if isinstance(c, Params):
        return f"params {q(c.skill)}"
    raise TypeError(f"not a command: {c!r}")
