"""The interface (seed 4.3): commands decoded into calls on the controllers.

A command is a value of :mod:`bas.commands`; :meth:`Interface.execute` reads one from a line of
text, :meth:`Interface.run` executes one (the scene timeline calls it directly).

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

from collections.abc import Callable
from dataclasses import dataclass, field

from bas import commands as cmd
from bas.errors import BasError, CommandError, did_you_mean
from bas.limits import MAX_LINE
from bas.motion import Completion
from bas.skills.library import convert_args
from bas.state import FrameState

__all__ = ["Interface", "CommandError", "Reply", "format_callback"]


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


class Interface:
    """Executes commands (:mod:`bas.commands`) on a :class:`bas.simulate.World`.

    Parameters
    ----------
    make_world : callable(fps) -> World
        Builds the world on ``init`` (so the figures and skill library are chosen by the caller).

    Errors a command's user can mend (every :class:`bas.errors.BasError`) become ``error``
    replies; any other exception is a bug and propagates with its traceback.
    """

    def __init__(self, make_world: Callable[[int], object]):
        self._make_world = make_world
        self.world = None
        self.cameras: set[str] = set()
        self._pending: list[Completion] = []

    # -- entry points ---------------------------------------------------------------------
    def execute(self, command: str) -> Reply:
        """Read one command line and run it; a bad command gives an error reply.

        A command is at most :data:`bas.limits.MAX_LINE` characters; its numbers must be
        finite and within the limits of :mod:`bas.limits` (:func:`bas.commands.parse_words`)."""
        if len(command) > MAX_LINE:
            return Reply(
                False, error=f"the command is {len(command):,} characters; at most {MAX_LINE:,}"
            )
        try:
            words = cmd.split(command)
        except CommandError as e:
            return Reply(False, error=str(e))
        if not words:
            return Reply(True)
        verb = words[0].lower()
        if verb not in cmd.VERBS:
            hint = did_you_mean(verb, cmd.VERBS, n=1, cutoff=0.6)
            return Reply(False, error=f"unknown command {verb!r}{hint} (try: help)")
        if verb not in ("init", "help") and self.world is None:
            return Reply(False, error="no session: send 'init' first")
        try:
            value = cmd.parse_words(verb, words[1:])
        except CommandError as e:
            return Reply(False, error=str(e))
        return self.run(value)

    def run(self, command: cmd.Command) -> Reply:
        """Execute one command value; a :class:`bas.errors.BasError` gives an error reply."""
        if not isinstance(command, (cmd.Init, cmd.Help)) and self.world is None:
            return Reply(False, error="no session: send 'init' first")
        handler = getattr(self, f"_run_{type(command).__name__}")
        try:
            reply = handler(command)
        except BasError as e:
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

    # -- session --------------------------------------------------------------------------
    def _run_Init(self, c: cmd.Init) -> Reply:
        self.world = self._make_world(c.fps)
        self.world.listeners.append(self._completions)
        return Reply(True, [str(self.world.fps)])

    def _run_Finish(self, c: cmd.Finish) -> Reply:
        frame = self.world.time
        self.world = None
        return Reply(True, [str(frame)])

    def _run_Help(self, c: cmd.Help) -> Reply:
        return Reply(True, [" ".join(cmd.VERBS)])

    # -- decor and cast -------------------------------------------------------------------
    def _run_Area(self, c: cmd.Area) -> Reply:
        self.world.decor.add_area(c.name, c.rect, c.colour)
        return Reply(True)

    def _run_CreateActor(self, c: cmd.CreateActor) -> Reply:
        self.world.create_actor(c.name, c.figure, c.position, c.facing, c.colour)
        return Reply(True)

    def _run_CreateProp(self, c: cmd.CreateProp) -> Reply:
        if min(c.size) <= 0:
            size = ",".join(cmd.format_number(v) for v in c.size)
            raise CommandError(f"size must be positive, got {size}")
        self.world.cast.create_prop(
            c.name, c.kind, c.size, c.colour, c.position, c.height, c.facing
        )
        return Reply(True)

    def _run_Destroy(self, c: cmd.Destroy) -> Reply:
        if c.name in self.world.cast.actors:
            self.world.destroy_actor(c.name)
        else:
            self.world.cast.destroy_prop(c.name)
        return Reply(True, callbacks=self._take_callbacks())

    # -- motion ---------------------------------------------------------------------------
    def _run_Skill(self, c: cmd.Skill) -> Reply:
        w = self.world
        w.cast.actor(c.actor)
        skill = w.library.lookup(c.skill)
        if callable(skill):
            args, kwargs = convert_args(skill, list(c.args), dict(c.params))
        elif c.args or c.params:
            raise CommandError(f"skill {c.skill!r} is interpreted and takes no parameters")
        else:
            args, kwargs = [], {}
        inv = w.run_skill(c.actor, c.skill, *args, process=c.process, **kwargs)
        values = ["process", str(inv.process)]
        if inv.end is not None:
            values += ["end", str(inv.end)]
        return Reply(True, values, callbacks=self._take_callbacks())

    def _run_Bend(self, c: cmd.Bend) -> Reply:
        inv = self.world.run_skill(
            c.actor, "bend_dof", c.limb, c.axis, float(c.degrees), int(c.frames), process=c.process
        )
        return Reply(True, ["process", str(inv.process), "end", str(inv.end)])

    def _run_Cancel(self, c: cmd.Cancel) -> Reply:
        self.world.cancel(c.actor, c.process)
        return Reply(True, callbacks=self._take_callbacks())

    def _run_Gesture(self, c: cmd.Gesture) -> Reply:
        actor = self.world.cast.actor(c.actor)
        if c.name not in actor.gestures:
            raise CommandError(f"unknown gesture {c.name!r}; known: {', '.join(actor.gestures)}")
        actor.gestures[c.name] = bool(c.on)
        return Reply(True)

    def _run_SwitchCamera(self, c: cmd.SwitchCamera) -> Reply:
        if self.cameras and c.name not in self.cameras:
            hint = did_you_mean(c.name, self.cameras, n=1, cutoff=0.6)
            raise CommandError(f"unknown camera {c.name!r}{hint}")
        self.world.camera = c.name
        return Reply(True)

    def _run_Advance(self, c: cmd.Advance) -> Reply:
        if c.frames < 0:
            raise CommandError(f"advance: N must be >= 0, got {c.frames}")
        states = [self.world.step() for _ in range(c.frames)]
        return Reply(
            True, [str(self.world.time - 1)], callbacks=self._take_callbacks(), states=states
        )

    # -- queries --------------------------------------------------------------------------
    def _run_Where(self, c: cmd.Where) -> Reply:
        a = self.world.cast.actor(c.actor)
        x, z = a.position()
        return Reply(True, [f"{x:.4f}", f"{z:.4f}", f"{a.heading_deg():.2f}"])

    def _run_Near(self, c: cmd.Near) -> Reply:
        near = self.world.cast.within(c.actor, c.target, float(c.distance))
        return Reply(True, ["yes" if near else "no"])

    def _run_Who(self, c: cmd.Who) -> Reply:
        return Reply(True, self.world.cast.actors_near_segment(c.start, c.end, float(c.margin)))

    def _run_Skills(self, c: cmd.Skills) -> Reply:
        return Reply(True, self.world.library.names())
