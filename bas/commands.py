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

import shlex
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

from bas.errors import CommandError, did_you_mean
from bas.limits import (
    MAX_ADVANCE,
    MAX_FPS,
    MAX_FRAMES,
    MAX_INT_DIGITS,
    check_count,
    check_number,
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
    """``init [fps=25]``: start a session."""

    verb: ClassVar[str] = "init"
    fps: int = 25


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
    """``create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0] [facing=0] [colour=R,G,B]``:
    ``height`` is the base's height above the floor (metres)."""

    verb: ClassVar[str] = "create"
    name: str
    kind: str
    size: Vec3 = (0.5, 0.5, 0.5)
    colour: Vec3 = (0.6, 0.45, 0.3)
    position: tuple[float, float] = (0.0, 0.0)
    height: float = 0.0
    facing: float = 0.0


@dataclass(frozen=True)
class Destroy:
    """``destroy NAME``: remove an actor or a prop."""

    verb: ClassVar[str] = "destroy"
    name: str


@dataclass(frozen=True)
class Skill:
    """``skill ACTOR SKILL [ARG ...] [NAME=VALUE ...] [process=N]``.

    ``args`` and ``params`` are converted to the procedure's annotated types when it runs
    (words of a command line and values of a scene file alike).
    """

    verb: ClassVar[str] = "skill"
    actor: str
    skill: str
    args: tuple[SkillValue, ...] = ()
    params: Mapping[str, SkillValue] = field(default_factory=dict)
    process: int | None = None


@dataclass(frozen=True)
class Bend:
    """``bend ACTOR LIMB AXIS DEGREES FRAMES [process=N]``: one DOF, as the ``bend_dof``
    skill."""

    verb: ClassVar[str] = "bend"
    actor: str
    limb: str
    axis: str
    degrees: float
    frames: int
    process: int | None = None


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
)

VERBS = tuple(
    sorted(
        {
            c.verb
            for c in (Init, Finish, Help, Area, CreateActor, Destroy, Skill, Bend, Cancel)
            + (Gesture, SwitchCamera, Advance, Where, Near, Who, Skills)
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


def _int(word: str | int, what: str, limit: int, low: int = 0) -> int:
    """A whole number ``low`` .. ``limit`` written as ``word`` (at most
    :data:`bas.limits.MAX_INT_DIGITS` digits, so that a huge number is refused before it is
    read)."""
    t = str(word).strip()
    if len(t.lstrip("+-").lstrip("0")) > MAX_INT_DIGITS:
        raise CommandError(f"{what} must be at most {limit:,}, got a number of {len(t)} digits")
    try:
        n = int(t)
    except ValueError:
        raise CommandError(f"{what} must be a whole number, got {str(word)!r}") from None
    try:
        return check_count(n, what, limit, low)
    except ValueError as e:
        raise CommandError(str(e)) from None


def _float(word: str | float, what: str) -> float:
    """A finite number within ±:data:`bas.limits.MAX_COORD` written as ``word``."""
    try:
        v = float(word)
    except ValueError:
        raise CommandError(f"{what} must be a number, got {str(word)!r}") from None
    try:
        return check_number(v, what)
    except ValueError as e:
        raise CommandError(str(e)) from None


def _floats(text: str, n: int, what: str) -> tuple[float, ...]:
    parts = text.split(",")
    if len(parts) != n:
        raise CommandError(f"{what} must be {n} numbers separated by commas, got {text!r}")
    try:
        v = tuple(float(x) for x in parts)
    except ValueError:
        raise CommandError(
            f"{what} must be {n} numbers separated by commas, got {text!r}"
        ) from None
    try:
        return tuple(check_number(x, what) for x in v)
    except ValueError as e:
        raise CommandError(str(e)) from None


def _need(pos: list[str], n: int, usage: str) -> None:
    if len(pos) < n:
        raise CommandError(f"missing operand: usage: {usage}")
    if len(pos) > n:
        raise CommandError(f"unexpected {pos[n]!r}: usage: {usage}")


def _only(named: dict, allowed: set[str], usage: str) -> None:
    extra = set(named) - allowed
    if extra:
        raise CommandError(f"unknown parameter {sorted(extra)[0]!r}: usage: {usage}")


def _process(named: dict) -> int | None:
    return None if "process" not in named else _int(named["process"], "process", MAX_PROCESS)


def parse_words(verb: str, rest: list[str]) -> Command:
    """The command value of one line's words: ``verb`` (lower case) and the words after it.

    Words with ``=`` (not first) are named parameters, the others positional; a verb ignores
    the named parameters it does not take unless its usage lists the ones it takes.

    Raises
    ------
    CommandError
        Unknown verb, wrong operands or parameters, a number that does not read; the message
        is the ``error`` reply of the interface.
    """
    pos = [w for w in rest if "=" not in w or w.startswith("=")]
    named = dict(w.split("=", 1) for w in rest if "=" in w and not w.startswith("="))
    if verb == "init":
        _only(named, {"fps"}, "init [fps=25]")
        _need(pos, 0, "init [fps=25]")
        return Init(_int(named.get("fps", 25), "fps", MAX_FPS, 1))
    if verb == "finish":
        return Finish()
    if verb == "help":
        return Help()
    if verb == "area":
        usage = "area NAME X0 Z0 X1 Z1 [colour=R,G,B]"
        _need(pos, 5, usage)
        _only(named, {"colour"}, usage)
        rect = tuple(_float(v, "the area's corner") for v in pos[1:5])
        colour = _floats(named["colour"], 3, "colour") if "colour" in named else (0.5, 0.5, 0.5)
        return Area(pos[0], rect, colour)
    if verb == "create":
        return _parse_create(pos, named)
    if verb == "destroy":
        _need(pos, 1, "destroy NAME")
        return Destroy(pos[0])
    if verb == "skill":
        if len(pos) < 2:
            raise CommandError("usage: skill ACTOR SKILL [ARG ...] [NAME=VALUE ...] [process=N]")
        process = _process(named)
        named.pop("process", None)
        return Skill(pos[0], pos[1], tuple(pos[2:]), named, process)
    if verb == "bend":
        usage = "bend ACTOR LIMB AXIS DEGREES FRAMES [process=N]"
        _need(pos, 5, usage)
        _only(named, {"process"}, usage)
        actor, limb, axis, deg, frames = pos
        return Bend(
            actor,
            limb,
            axis,
            _float(deg, "degrees"),
            _int(frames, "frames", MAX_FRAMES),
            _process(named),
        )
    if verb == "cancel":
        _need(pos, 1, "cancel ACTOR [process=N]")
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
        if len(pos) > 1:
            raise CommandError("usage: advance [N]")
        return Advance(_int(pos[0], "advance N", MAX_ADVANCE) if pos else 1)
    if verb == "where":
        _need(pos, 1, "where ACTOR")
        return Where(pos[0])
    if verb == "near":
        _need(pos, 3, "near ACTOR TARGET DISTANCE")
        return Near(pos[0], pos[1], _float(pos[2], "distance"))
    if verb == "who":
        _need(pos, 4, "who X0 Z0 X1 Z1 [margin=0]")
        x0, z0, x1, z1 = (_float(v, "a corner") for v in pos)
        return Who((x0, z0), (x1, z1), _float(named.get("margin", 0.0), "margin"))
    if verb == "skills":
        return Skills()
    hint = did_you_mean(verb, VERBS, n=1, cutoff=0.6)
    raise CommandError(f"unknown command {verb!r}{hint} (try: help)")


def _parse_create(pos: list[str], named: dict) -> CreateActor | CreateProp:
    if not pos or pos[0] not in ("actor", "prop"):
        raise CommandError("usage: create actor NAME ... | create prop NAME KIND ...")
    if pos[0] == "actor":
        usage = "create actor NAME [figure=human] [x=0] [z=0] [facing=0] [colour=R,G,B]"
        _need(pos, 2, usage)
        _only(named, {"figure", "x", "z", "facing", "colour"}, usage)
        position = (_float(named.get("x", 0), "x"), _float(named.get("z", 0), "z"))
        facing = _float(named.get("facing", 0), "facing")
        colour = _floats(named["colour"], 3, "colour") if "colour" in named else (0.8, 0.8, 0.8)
        return CreateActor(pos[1], named.get("figure"), position, facing, colour)
    usage = "create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0] [facing=0] [colour=R,G,B]"
    _need(pos, 3, usage)
    _only(named, {"size", "x", "z", "height", "facing", "colour"}, usage)
    size = _floats(named.get("size", "0.5,0.5,0.5"), 3, "size")
    if min(size) <= 0:
        raise CommandError(f"size must be positive, got {named.get('size')}")
    colour = _floats(named["colour"], 3, "colour") if "colour" in named else (0.6, 0.45, 0.3)
    position = (_float(named.get("x", 0), "x"), _float(named.get("z", 0), "z"))
    height = _float(named.get("height", 0), "height")
    facing = _float(named.get("facing", 0), "facing")
    return CreateProp(pos[1], pos[2], size, colour, position, height, facing)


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
        return f"init fps={c.fps}"
    if isinstance(c, (Finish, Help, Skills)):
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
        return (
            f"create prop {q(c.name)} {q(c.kind)} size={_nums(c.size)} "
            f"x={format_number(c.position[0])} z={format_number(c.position[1])} "
            f"height={format_number(c.height)} facing={format_number(c.facing)} "
            f"colour={_nums(c.colour)}"
        )
    if isinstance(c, Destroy):
        return f"destroy {q(c.name)}"
    process = "" if getattr(c, "process", None) is None else f" process={c.process}"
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
    raise TypeError(f"not a command: {c!r}")
