"""The interface (seed 4.3): commands decoded into calls on the controllers.

A command is a value of :mod:`bas.commands`; :meth:`Interface.execute` reads one from a line of
text, :meth:`Interface.run` executes one (the scene timeline calls it directly). Every command
gets one :class:`Reply`: ``ok`` and its values, or an error, with the warnings and the
completion callbacks it caused; :mod:`bas.protocol` writes it as lines (events first, then one
final ``ok``/``error`` line). The protocol, every command and its reply: docs/protocol.md.

Frames: :attr:`World.time <bas.simulate.World.time>`, *now*, is the frame the next ``advance``
computes; every frame number of a reply names that frame of the animation (``advance`` and
``finish`` reply *now*, a skill's ``end`` is the frame of its callback).

A skill claims the DOFs it drives; ``policy`` says what happens when skills running on the
actor hold some of them (docs/skill-language.md, "Claims"): ``queue`` (the default) starts it
when they end (the reply has no ``end`` then), ``replace`` cancels them (their callbacks say
``failed replaced by process N (skill)``), ``reject`` fails it at once (its callback names the
owner).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import bas
from bas import commands as cmd
from bas import protocol
from bas.camera import Camera
from bas.cast import DEFAULT_PROP_COLOUR, DEFAULT_PROP_SIZE
from bas.errors import BasError, CommandError, did_you_mean
from bas.limits import MAX_LINE
from bas.motion import Completion
from bas.skills.library import convert_args
from bas.state import FrameState

__all__ = ["Interface", "CommandError", "Reply", "format_callback"]


@dataclass
class Reply:
    """The result of one command: ``ok`` and its values, or the error; plus the callbacks and
    frame states produced while it ran (``advance``) and the warnings it raised."""

    ok: bool
    values: list[str] = field(default_factory=list)
    error: str = ""
    callbacks: list[Completion] = field(default_factory=list)
    states: list[FrameState] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)

    def line(self) -> str:
        """The final line: ``ok WORD ...`` (words quoted as input needs) or ``error ...``."""
        return protocol.final_line(self.ok, self.values, self.error)

    def lines(self) -> list[str]:
        """Every line of the reply, in protocol order (:func:`bas.protocol.reply_lines`)."""
        return protocol.reply_lines(self)


def format_callback(c: Completion) -> str:
    """``callback PROCESS ACTOR SKILL FRAME ok|failed [REASON]``, the actor quoted."""
    return protocol.callback_line(c.process, c.actor, c.skill, c.frame, c.ok, c.reason)


def _f4(v: float) -> str:
    """Metres with 4 decimals; no ``-0.0000``."""
    text = f"{float(v):.4f}"
    return "0.0000" if text == "-0.0000" else text


def _deg(v: float) -> str:
    """Degrees with 2 decimals; no ``-0.00``."""
    text = f"{float(v):.2f}"
    return "0.00" if text == "-0.00" else text


class Interface:
    """Executes commands (:mod:`bas.commands`) on a :class:`bas.simulate.World`.

    Parameters
    ----------
    make_world : callable(fps) -> World
        Builds the world on ``init`` (so the figures and skill library are chosen by the caller).

    Attributes
    ----------
    cameras : dict of name -> Camera
        The cameras ``camera NAME`` may switch to: a scene's, and those made by ``create
        camera``.

    Errors a command's user can mend (every :class:`bas.errors.BasError`) become ``error``
    replies; any other exception is a bug and propagates with its traceback.
    """

    def __init__(self, make_world: Callable[[int], object]):
        self._make_world = make_world
        self.world = None
        self.cameras: dict[str, Camera] = {}
        self._made_cameras: set[str] = set()  # by create camera: they go with their session
        self._pending: list[Completion] = []
        self._ended: dict[tuple[str, int], Completion] = {}  # (actor, process) -> its callback

    # -- entry points ---------------------------------------------------------------------
    def execute(self, command: str) -> Reply:
        """Read one command line and run it; a bad command gives an error reply, a blank line
        or a comment an empty ``ok``.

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
        if verb not in _WITHOUT_SESSION and self.world is None:
            return Reply(False, error="no session: send 'init' first")
        try:
            value = cmd.parse_words(verb, words[1:])
        except CommandError as e:
            return Reply(False, error=str(e))
        return self.run(value)

    def run(self, command: cmd.Command) -> Reply:
        """Execute one command value; a :class:`bas.errors.BasError` gives an error reply."""
        if command.verb not in _WITHOUT_SESSION and self.world is None:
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
        self._ended[(c.actor, c.process)] = c

    def _take_callbacks(self) -> list[Completion]:
        out, self._pending = self._pending, []
        return out

    # -- session --------------------------------------------------------------------------
    def _run_Init(self, c: cmd.Init) -> Reply:
        if self.world is not None and not c.reset:
            raise CommandError(
                f"a session is open (at frame {self.world.time}): send 'init reset=yes' to "
                "throw it away and start again, or 'finish' it first"
            )
        self.world = self._make_world(c.fps)
        self.world.listeners.append(self._completions)
        self._pending, self._ended = [], {}
        for name in self._made_cameras:
            self.cameras.pop(name, None)
        self._made_cameras = set()
        return Reply(True, [str(self.world.fps)])

    def _run_Finish(self, c: cmd.Finish) -> Reply:
        frame = self.world.time
        self.world = None
        return Reply(True, [str(frame)])

    def _run_Help(self, c: cmd.Help) -> Reply:
        return Reply(True, list(cmd.VERBS))

    def _run_Version(self, c: cmd.Version) -> Reply:
        return Reply(True, [str(protocol.PROTOCOL_VERSION), bas.__version__])

    def _run_Frame(self, c: cmd.Frame) -> Reply:
        return Reply(True, [str(self.world.time)])

    def _run_Load(self, c: cmd.Load) -> Reply:
        try:
            names = self.world.library.load_file(c.path)
        except OSError as e:
            raise CommandError(f"load: cannot read {c.path!r}: {e.strerror or e}") from None
        return Reply(True, names)

    # -- decor and cast -------------------------------------------------------------------
    def _run_Area(self, c: cmd.Area) -> Reply:
        self.world.decor.add_area(c.name, c.rect, c.colour)
        return Reply(True)

    def _run_CreateActor(self, c: cmd.CreateActor) -> Reply:
        self.world.create_actor(c.name, c.figure, c.position, c.facing, c.colour)
        return Reply(True)

    def _run_CreateProp(self, c: cmd.CreateProp) -> Reply:
        cast = self.world.cast
        size = c.size if c.size is not None else DEFAULT_PROP_SIZE.get(c.kind, (0.5, 0.5, 0.5))
        colour = c.colour if c.colour is not None else DEFAULT_PROP_COLOUR.get(c.kind)
        if min(size) <= 0:
            text = ",".join(cmd.format_number(v) for v in size)
            raise CommandError(f"size must be positive, got {text}")
        if c.on is not None and c.height is not None:
            raise CommandError("height= and on= exclude each other: on=PROP sets the height")
        height = cast.prop(c.on).top_height if c.on is not None else (c.height or 0.0)
        cast.create_prop(
            c.name, c.kind, size, colour or (0.6, 0.45, 0.3), c.position, height, c.facing
        )
        return Reply(True)

    def _run_CreateCamera(self, c: cmd.CreateCamera) -> Reply:
        if c.name in self.cameras:
            raise CommandError(f"the camera name {c.name!r} is already taken")
        try:
            camera = Camera(c.name, c.projection, c.eye, c.target, c.up, c.fov, c.scale)
        except ValueError as e:
            raise CommandError(str(e)) from None
        self.cameras[c.name] = camera
        self._made_cameras.add(c.name)
        if not self.world.camera:  # the first camera is the active one
            self.world.camera = c.name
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
        inv = w.run_skill(c.actor, c.skill, *args, process=c.process, policy=c.policy, **kwargs)
        values = ["process", str(inv.process)]
        end = self._known_end(c.actor, inv.process)
        if end is not None:
            values += ["end", str(end)]
        return Reply(True, values, callbacks=self._take_callbacks())

    def _known_end(self, actor: str, number: int) -> int | None:
        """The frame a running process will end at, if that is fixed already: it has a
        callback frame and nothing after it (no continuation, no sub-skill it waits for)."""
        a = self.world.cast.actors.get(actor)
        p = None if a is None else a.motion.processes.get(number)
        if p is None or p.done or p.waiting or p.then is not None:
            return None
        return None if p.callback_frame is None else int(p.callback_frame)

    def _run_Bend(self, c: cmd.Bend) -> Reply:
        inv = self.world.run_skill(
            c.actor,
            "bend_dof",
            c.limb,
            c.axis,
            float(c.degrees),
            int(c.frames),
            process=c.process,
            policy=c.policy,
        )
        values = ["process", str(inv.process)]
        end = self._known_end(c.actor, inv.process)
        if end is not None:
            values += ["end", str(end)]
        return Reply(True, values, callbacks=self._take_callbacks())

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
        if c.name not in self.cameras:
            known = ", ".join(self.cameras) or "none (create camera NAME eye=X,Y,Z)"
            hint = did_you_mean(c.name, self.cameras, n=1, cutoff=0.6)
            raise CommandError(f"no camera {c.name!r}{hint} (cameras: {known})")
        self.world.camera = c.name
        return Reply(True)

    def _run_Advance(self, c: cmd.Advance) -> Reply:
        if c.frames < 0:
            raise CommandError(f"N: expected an integer >= 0, got {c.frames}")
        states = [self.world.step() for _ in range(c.frames)]
        return Reply(True, [str(self.world.time)], callbacks=self._take_callbacks(), states=states)

    # -- queries --------------------------------------------------------------------------
    def _run_Where(self, c: cmd.Where) -> Reply:
        cast = self.world.cast
        if c.actor in cast.actors:
            a = cast.actors[c.actor]
            x, z = a.position()
            return Reply(True, [_f4(x), _f4(z), _deg(a.heading_deg())])
        if c.actor in cast.props:
            p = cast.props[c.actor]
            x, z = p.position
            return Reply(True, [_f4(x), _f4(z), _deg(_heading_deg(p.prop2world))])
        hint = did_you_mean(c.actor, [*cast.actors, *cast.props])
        raise CommandError(f"no actor or prop {c.actor!r}{hint}")

    def _run_PropInfo(self, c: cmd.PropInfo) -> Reply:
        p = self.world.cast.prop(c.name)
        x, y, z = (float(v) for v in p.prop2world[:3, 3])
        holder, hand = p.held_by or ("", "")
        return Reply(
            True,
            [
                f"kind={p.kind}",
                f"x={_f4(x)}",
                f"y={_f4(y)}",
                f"z={_f4(z)}",
                f"facing={_deg(_heading_deg(p.prop2world))}",
                "size=" + ",".join(f"{v:g}" for v in p.size),
                f"held_by={holder}",
                f"hand={hand}",
            ],
        )

    def _run_Holding(self, c: cmd.Holding) -> Reply:
        a = self.world.cast.actor(c.actor)
        return Reply(True, [f"{limb}={prop}" for limb, prop in a.holding.items()])

    def _run_ProcessState(self, c: cmd.ProcessState) -> Reply:
        a = self.world.cast.actors.get(c.actor)
        running = None if a is None else a.motion.processes.get(c.number)
        if running is not None and not running.done:
            end = self._known_end(c.actor, c.number)
            return Reply(
                True,
                [
                    "state=queued" if running.queued else "state=running",
                    f"skill={running.skill}",
                    f"start={running.invoked}",
                    f"end={'' if end is None else end}",
                ],
            )
        ended = self._ended.get((c.actor, c.number))
        if ended is None:
            self.world.cast.actor(c.actor)  # an unknown actor says so first
            raise CommandError(f"actor {c.actor!r} has no process {c.number}")
        values = [
            f"state={'ok' if ended.ok else 'failed'}",
            f"skill={ended.skill}",
            f"start={ended.start}",
            f"end={ended.frame}",
        ]
        if not ended.ok:
            values.append(f"reason={protocol.one_line(ended.reason)}")
        return Reply(True, values)

    def _run_Near(self, c: cmd.Near) -> Reply:
        near = self.world.cast.within(c.actor, c.target, float(c.distance))
        return Reply(True, ["yes" if near else "no"])

    def _run_Who(self, c: cmd.Who) -> Reply:
        return Reply(True, self.world.cast.actors_near_segment(c.start, c.end, float(c.margin)))

    def _run_Actors(self, c: cmd.Actors) -> Reply:
        return Reply(True, list(self.world.cast.actors))

    def _run_Props(self, c: cmd.Props) -> Reply:
        return Reply(True, list(self.world.cast.props))

    def _run_Areas(self, c: cmd.Areas) -> Reply:
        return Reply(True, list(self.world.decor.areas))

    def _run_Cameras(self, c: cmd.Cameras) -> Reply:
        return Reply(True, list(self.cameras))

    def _run_Skills(self, c: cmd.Skills) -> Reply:
        return Reply(True, self.world.library.names())

    def _run_Params(self, c: cmd.Params) -> Reply:
        skill = self.world.library.lookup(c.skill)
        return Reply(True, protocol.parameter_words(skill) if callable(skill) else [])


# Verbs that need no open session.
_WITHOUT_SESSION = {"init", "help", "version"}


def _heading_deg(m) -> float:
    """Which way a transform's +x points on the floor, degrees (0: +x, 90: -z)."""
    import math

    return math.degrees(math.atan2(-float(m[2, 0]), float(m[0, 0])))
