"""Writing: a command value back as its command line (:func:`format_command`)."""

from __future__ import annotations

import shlex
from typing import Any

from bas.commands._values import (
    _BARE,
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
    Where,
    Who,
)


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
