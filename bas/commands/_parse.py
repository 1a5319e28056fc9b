"""Reading: the words of a command line into a command value (:func:`parse_words`)."""

from __future__ import annotations

import math
import shlex

from bas.claims import POLICIES
from bas.commands._values import (
    _BARE,
    MAX_PROCESS,
    VERBS,
    Advance,
    Area,
    Bend,
    Cancel,
    Command,
    CreateActor,
    CreateCamera,
    CreateProp,
    Destroy,
    Gesture,
    Holding,
    Init,
    Load,
    Near,
    Params,
    ProcessState,
    PropInfo,
    Skill,
    SwitchCamera,
    Vec3,
    Where,
    Who,
)
from bas.errors import CommandError, did_you_mean
from bas.limits import MAX_ADVANCE, MAX_COORD, MAX_FPS, MAX_FRAMES, MAX_INT_DIGITS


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
