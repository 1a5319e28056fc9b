"""The interface (seed 4.3): command strings decoded into calls on the controllers.

An external task controller (any language, through ``bas-session``) or the scene timeline
drives a session with one command a line; every command returns one reply line, and the
completion callbacks of the motion structure come back as their own lines.

Commands (words are separated by blanks; ``key=value`` words are named parameters; quote a
word with blanks in it)::

    init [fps=25]                       start a session (the decor, cast and camera)
    finish                              end it
    area NAME X0 Z0 X1 Z1 [colour=R,G,B]
    create actor NAME [figure=human] [x=0] [z=0] [facing=0] [colour=R,G,B]
    create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0] [facing=0] [colour=R,G,B]
    destroy NAME                        remove an actor or a prop
    skill ACTOR SKILL [ARG ...] [NAME=VALUE ...] [process=N]
    bend ACTOR LIMB AXIS DEGREES FRAMES [process=N]
    cancel ACTOR [process=N]
    gesture ACTOR NAME on|off           e.g. gesture ann r_arm_swing off
    camera NAME                         switch the active camera
    advance [N=1]                       compute N frames
    where ACTOR                         -> ok X Z HEADING_DEG
    near ACTOR TARGET DISTANCE          -> ok yes|no   (proximity to an actor or prop)
    who X0 Z0 X1 Z1 [margin=0]          -> ok NAME ...  (actors within the segment)
    skills                              -> ok NAME ...
    help

Replies: ``ok [values...]`` or ``error MESSAGE``. Callbacks:
``callback PROCESS ACTOR SKILL FRAME ok`` or ``callback PROCESS ACTOR SKILL FRAME failed REASON``.
"""

from __future__ import annotations

import shlex
from collections.abc import Callable
from dataclasses import dataclass, field

from bas.cast import CastError
from bas.figure import FigureError
from bas.limits import (
    MAX_ADVANCE,
    MAX_FPS,
    MAX_FRAMES,
    MAX_INT_DIGITS,
    MAX_LINE,
    check_count,
    check_number,
)
from bas.motion import Completion, SkillError
from bas.skills.library import convert_args
from bas.state import FrameState

__all__ = ["Interface", "CommandError", "Reply", "format_callback", "split_command", "verbs"]


class CommandError(ValueError):
    """A command string that cannot be decoded or executed; the message says why."""


@dataclass
class Reply:
    """The result of one command: ``ok`` and its values, or the error; plus the callbacks and
    frame states produced while it ran (``advance``)."""

    ok: bool
    values: list[str] = field(default_factory=list)
    error: str = ""
    callbacks: list[Completion] = field(default_factory=list)
    states: list[FrameState] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def line(self) -> str:
        if not self.ok:
            return f"error {self.error}"
        return " ".join(["ok", *self.values])


def format_callback(c: Completion) -> str:
    head = f"callback {c.process} {c.actor} {c.skill} {c.frame}"
    return f"{head} ok" if c.ok else f"{head} failed {c.reason}"


def _real(text: str, what: str) -> float:
    """A finite number within ±MAX_COORD written as ``text``; else CommandError."""
    try:
        v = float(text)
    except ValueError:
        raise CommandError(f"{what} must be a number, got {text!r}") from None
    try:
        return check_number(v, what)
    except ValueError as e:
        raise CommandError(str(e)) from None


def _int(text: str, what: str, limit: int, low: int = 0) -> int:
    """A whole number ``low`` .. ``limit`` written as ``text`` (at most MAX_INT_DIGITS digits)."""
    t = text.strip()
    if len(t.lstrip("+-").lstrip("0")) > MAX_INT_DIGITS:
        raise CommandError(f"{what} must be at most {limit:,}, got a number of {len(t)} digits")
    try:
        n = int(t)
    except ValueError:
        raise CommandError(f"{what} must be a whole number, got {text!r}") from None
    try:
        return check_count(n, what, limit, low)
    except ValueError as e:
        raise CommandError(str(e)) from None


def _floats(text: str, n: int, what: str) -> tuple[float, ...]:
    parts = text.split(",")
    if len(parts) != n:
        raise CommandError(f"{what} must be {n} numbers separated by commas, got {text!r}")
    return tuple(_real(x, what) for x in parts)


def verbs() -> list[str]:
    """The command words the interface knows, sorted."""
    return sorted(n[5:] for n in dir(Interface) if n.startswith("_cmd_"))


def split_command(command: str) -> tuple[str, list[str], dict[str, str]] | None:
    """``(verb, positional words, named words)`` of a command, or None for a blank one.

    Raises
    ------
    CommandError
        Unbalanced quotes, an unknown verb (with the nearest known one).
    """
    try:
        words = shlex.split(command, comments=True)
    except ValueError as e:
        raise CommandError(f"cannot split the command: {e}") from None
    if not words:
        return None
    verb, rest = words[0].lower(), words[1:]
    if not hasattr(Interface, f"_cmd_{verb}"):
        import difflib

        near = difflib.get_close_matches(verb, verbs(), n=1)
        hint = f"; did you mean {near[0]}?" if near else ""
        raise CommandError(f"unknown command {verb!r}{hint} (try: help)")
    pos = [w for w in rest if "=" not in w or w.startswith("=")]
    named = dict(w.split("=", 1) for w in rest if "=" in w and not w.startswith("="))
    return verb, pos, named


class Interface:
    """Decodes command strings into calls on a :class:`bas.simulate.World`.

    Parameters
    ----------
    make_world : callable(fps) -> World
        Builds the world on ``init`` (so the figures and skill library are chosen by the caller).
    """

    def __init__(self, make_world: Callable[[int], object]):
        self._make_world = make_world
        self.world = None
        self.cameras: set[str] = set()
        self._pending: list[Completion] = []

    # -- entry point ----------------------------------------------------------------------
    def execute(self, command: str) -> Reply:
        """Run one command; never raises for a bad command (the reply carries the error).

        A command is at most :data:`bas.limits.MAX_LINE` characters; its numbers must be
        finite and within the limits of :mod:`bas.limits`."""
        if len(command) > MAX_LINE:
            return Reply(
                False, error=f"the command is {len(command):,} characters; at most {MAX_LINE:,}"
            )
        try:
            parts = split_command(command)
        except CommandError as e:
            return Reply(False, error=str(e))
        if parts is None:
            return Reply(True)
        verb, pos, named = parts
        handler = getattr(self, f"_cmd_{verb}")
        if verb not in ("init", "help") and self.world is None:
            return Reply(False, error="no session: send 'init' first")
        try:
            reply = handler(pos, named)
        except (CommandError, SkillError, CastError, FigureError, ValueError) as e:
            return Reply(False, error=str(e))
        if self.world is not None:
            reply.warnings = self.world.warnings[:]
            self.world.warnings.clear()
        return reply

    def _completions(self, c: Completion) -> None:
        self._pending.append(c)

    def _take_callbacks(self) -> list[Completion]:
        out, self._pending = self._pending, []
        return out

    @staticmethod
    def _need(pos: list[str], n: int, usage: str) -> None:
        if len(pos) < n:
            raise CommandError(f"missing operand: usage: {usage}")
        if len(pos) > n:
            raise CommandError(f"unexpected {pos[n]!r}: usage: {usage}")

    @staticmethod
    def _only(named: dict, allowed: set[str], usage: str) -> None:
        extra = set(named) - allowed
        if extra:
            raise CommandError(f"unknown parameter {sorted(extra)[0]!r}: usage: {usage}")

    # -- session --------------------------------------------------------------------------
    def _cmd_init(self, pos, named):
        self._only(named, {"fps"}, "init [fps=25]")
        self._need(pos, 0, "init [fps=25]")
        self.world = self._make_world(_int(named.get("fps", "25"), "fps", MAX_FPS, 1))
        self.world.listeners.append(self._completions)
        return Reply(True, [str(self.world.fps)])

    def _cmd_finish(self, pos, named):
        frame = self.world.time
        self.world = None
        return Reply(True, [str(frame)])

    def _cmd_help(self, pos, named):
        return Reply(True, [" ".join(sorted(n[5:] for n in dir(self) if n.startswith("_cmd_")))])

    # -- decor and cast -------------------------------------------------------------------
    def _cmd_area(self, pos, named):
        usage = "area NAME X0 Z0 X1 Z1 [colour=R,G,B]"
        self._need(pos, 5, usage)
        self._only(named, {"colour"}, usage)
        rect = tuple(_real(v, "the area's corner") for v in pos[1:5])
        colour = _floats(named["colour"], 3, "colour") if "colour" in named else (0.5, 0.5, 0.5)
        self.world.decor.add_area(pos[0], rect, colour)
        return Reply(True)

    def _cmd_create(self, pos, named):
        if not pos or pos[0] not in ("actor", "prop"):
            raise CommandError("usage: create actor NAME ... | create prop NAME KIND ...")
        w = self.world
        if pos[0] == "actor":
            usage = "create actor NAME [figure=human] [x=0] [z=0] [facing=0] [colour=R,G,B]"
            self._need(pos, 2, usage)
            self._only(named, {"figure", "x", "z", "facing", "colour"}, usage)
            w.create_actor(
                pos[1],
                named.get("figure"),
                (_real(named.get("x", "0"), "x"), _real(named.get("z", "0"), "z")),
                _real(named.get("facing", "0"), "facing"),
                _floats(named["colour"], 3, "colour") if "colour" in named else (0.8, 0.8, 0.8),
            )
        else:
            usage = (
                "create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0] [facing=0] "
                "[colour=R,G,B]"
            )
            self._need(pos, 3, usage)
            self._only(named, {"size", "x", "z", "height", "facing", "colour"}, usage)
            size = _floats(named.get("size", "0.5,0.5,0.5"), 3, "size")
            if min(size) <= 0:
                raise CommandError(f"size must be positive, got {named.get('size')}")
            w.cast.create_prop(
                pos[1],
                pos[2],
                size,
                _floats(named["colour"], 3, "colour") if "colour" in named else (0.6, 0.45, 0.3),
                (_real(named.get("x", "0"), "x"), _real(named.get("z", "0"), "z")),
                _real(named.get("height", "0"), "height"),
                _real(named.get("facing", "0"), "facing"),
            )
        return Reply(True)

    def _cmd_destroy(self, pos, named):
        self._need(pos, 1, "destroy NAME")
        name = pos[0]
        if name in self.world.cast.actors:
            self.world.destroy_actor(name)
        else:
            self.world.cast.destroy_prop(name)
        return Reply(True, callbacks=self._take_callbacks())

    # -- motion ---------------------------------------------------------------------------
    def _cmd_skill(self, pos, named):
        if len(pos) < 2:
            raise CommandError("usage: skill ACTOR SKILL [ARG ...] [NAME=VALUE ...] [process=N]")
        actor, name, words = pos[0], pos[1], pos[2:]
        process = named.pop("process", None)
        w = self.world
        w.cast.actor(actor)
        skill = w.library.lookup(name)
        if callable(skill):
            args, kwargs = convert_args(skill, words, named)
        elif words or named:
            raise CommandError(f"skill {name!r} is interpreted and takes no parameters")
        else:
            args, kwargs = [], {}
        inv = w.run_skill(
            actor,
            name,
            *args,
            process=None if process is None else _int(process, "process", 10**9),
            **kwargs,
        )
        values = ["process", str(inv.process)]
        if inv.end is not None:
            values += ["end", str(inv.end)]
        return Reply(True, values, callbacks=self._take_callbacks())

    def _cmd_bend(self, pos, named):
        usage = "bend ACTOR LIMB AXIS DEGREES FRAMES [process=N]"
        self._need(pos, 5, usage)
        self._only(named, {"process"}, usage)
        actor, limb, axis, deg, frames = pos
        inv = self.world.run_skill(
            actor,
            "bend_dof",
            limb,
            axis,
            _real(deg, "degrees"),
            _int(frames, "frames", MAX_FRAMES),
            process=None if "process" not in named else _int(named["process"], "process", 10**9),
        )
        return Reply(True, ["process", str(inv.process), "end", str(inv.end)])

    def _cmd_cancel(self, pos, named):
        self._need(pos, 1, "cancel ACTOR [process=N]")
        self.world.cancel(
            pos[0], None if "process" not in named else _int(named["process"], "process", 10**9)
        )
        return Reply(True, callbacks=self._take_callbacks())

    def _cmd_gesture(self, pos, named):
        self._need(pos, 3, "gesture ACTOR NAME on|off")
        actor = self.world.cast.actor(pos[0])
        if pos[1] not in actor.gestures:
            raise CommandError(f"unknown gesture {pos[1]!r}; known: {', '.join(actor.gestures)}")
        if pos[2] not in ("on", "off"):
            raise CommandError(f"gesture state must be on or off, got {pos[2]!r}")
        actor.gestures[pos[1]] = pos[2] == "on"
        return Reply(True)

    def _cmd_camera(self, pos, named):
        self._need(pos, 1, "camera NAME")
        if self.cameras and pos[0] not in self.cameras:
            import difflib

            near = difflib.get_close_matches(pos[0], sorted(self.cameras), n=1)
            hint = f"; did you mean {near[0]}?" if near else ""
            raise CommandError(f"unknown camera {pos[0]!r}{hint}")
        self.world.camera = pos[0]
        return Reply(True)

    def _cmd_advance(self, pos, named):
        if len(pos) > 1:
            raise CommandError("usage: advance [N]")
        n = _int(pos[0], "advance N", MAX_ADVANCE) if pos else 1
        states = [self.world.step() for _ in range(n)]
        return Reply(
            True, [str(self.world.time - 1)], callbacks=self._take_callbacks(), states=states
        )

    # -- queries --------------------------------------------------------------------------
    def _cmd_where(self, pos, named):
        self._need(pos, 1, "where ACTOR")
        a = self.world.cast.actor(pos[0])
        x, z = a.position()
        return Reply(True, [f"{x:.4f}", f"{z:.4f}", f"{a.heading_deg():.2f}"])

    def _cmd_near(self, pos, named):
        self._need(pos, 3, "near ACTOR TARGET DISTANCE")
        return Reply(
            True,
            ["yes" if self.world.cast.within(pos[0], pos[1], _real(pos[2], "distance")) else "no"],
        )

    def _cmd_who(self, pos, named):
        self._need(pos, 4, "who X0 Z0 X1 Z1 [margin=0]")
        x0, z0, x1, z1 = (_real(v, "a corner") for v in pos)
        return Reply(
            True,
            self.world.cast.actors_near_segment(
                (x0, z0), (x1, z1), _real(named.get("margin", "0"), "margin")
            ),
        )

    def _cmd_skills(self, pos, named):
        return Reply(True, self.world.library.names())
