"""The session runner: a checked scene's set-up and timeline as commands on the interface.

The scene's areas, props and actors, and each timeline entry, become command values
(:mod:`bas.commands`) that :meth:`bas.interface.Interface.run` executes, exactly as a
controller's commands are; the numbers of the scene reach the world as they were read (no
printing into command text). A ``command:`` entry is a line of text and is read as
``bas-session`` reads one.
"""

from __future__ import annotations

from collections.abc import Iterator

from bas import commands as cmd
from bas.defaults import default_figures
from bas.errors import BasError, CommandError
from bas.interface import Interface, Reply
from bas.scene.check import floor_rect
from bas.scene.loaded import LoadedScene
from bas.scene.model import ActorSpec, Command, PropSpec
from bas.simulate import World
from bas.state import FrameState

__all__ = ["Session"]

# What a timeline entry runs: command values, or lines of text (a ``command:`` entry).
Step = cmd.Command | str


def _floats(values) -> tuple[float, ...]:
    return tuple(float(v) for v in values)


def _bend(actor: str, bend: dict, policy: str | None = None) -> Step:
    """A ``bend:`` entry's command: its angle and frames read as a command line's words
    would; an entry whose numbers do not read stays text, so that it fails at its frame with
    the reply a controller would get."""
    words = [actor] + [str(bend[k]) for k in ("limb", "axis", "angle", "frames")]
    if policy is not None:
        words.append(f"policy={policy}")
    try:
        return cmd.parse_words("bend", words)
    except CommandError:
        return " ".join(["bend", *words])


class Session:
    """A scene being run: the world, driven frame by frame through the interface."""

    def __init__(self, scene: LoadedScene):
        self.scene = scene
        spec = scene.spec
        figures = default_figures("human")
        self.interface = Interface(lambda fps: World(fps, figures, scene.library))
        self.interface.cameras = dict(scene.cameras)
        self.callbacks: list = []
        self._run([cmd.Init(spec.fps)], ())
        self.world.floor = floor_rect(spec.floor)  # bounds every planned walk
        for i, a in enumerate(spec.areas):
            self._run([cmd.Area(a.name, _floats(a.rect), _floats(a.colour))], ("areas", i))
        tops: dict[str, float] = {}
        for i, p in enumerate(spec.props):
            self._run([self._prop_command(p, tops)], ("props", i))
        for i, a in enumerate(spec.actors):
            self._run([self._actor_command(a)], ("actors", i))
        first = spec.camera or (
            spec.cameras[0].name if spec.cameras else next(iter(scene.cameras), None)
        )
        if first:  # the scene's own first camera, else the first view
            self._run([cmd.SwitchCamera(first)], ("camera",))
        self._tops = tops
        self._by_frame: dict[int, list[tuple[int, list[Step]]]] = {}
        self._after: dict[str, list[int]] = {}  # id -> entries waiting for its skill
        self._process_of: dict[int, str] = {}  # process number -> id of its entry
        self.skipped: list[str] = []  # entries not run because what they waited for failed
        for k, c in enumerate(spec.timeline):
            if c.at is not None:
                self._by_frame.setdefault(c.at, []).append((k, self._commands(c)))
            else:
                self._after.setdefault(c.after, []).append(k)

    @property
    def world(self) -> World:
        return self.interface.world

    def _prop_command(self, p: PropSpec, tops: dict[str, float]) -> cmd.CreateProp:
        """``p``'s creation; a prop ``on`` another stands on that one's top (``tops``: the top
        height of each prop created so far, metres)."""
        height = float(p.height)
        if p.on is not None:
            base = next(q for q in self.scene.spec.props if q.name == p.on)
            height = tops.get(base.name, base.height + base.resolved_size[1])
        tops[p.name] = height + p.resolved_size[1]
        return cmd.CreateProp(
            p.name,
            p.kind,
            _floats(p.resolved_size),
            _floats(p.resolved_colour),
            _floats(p.position),
            float(height),
            float(p.facing),
        )

    @staticmethod
    def _actor_command(a: ActorSpec) -> cmd.CreateActor:
        return cmd.CreateActor(
            a.name, a.figure, _floats(a.position), float(a.facing), _floats(a.colour)
        )

    def _commands(self, c: Command) -> list[Step]:
        act = c.action
        if act == "skill":
            return [cmd.Skill(c.actor, c.skill, tuple(c.args), dict(c.params), policy=c.policy)]
        if act == "bend":
            return [_bend(c.actor, c.bend, c.policy)]
        if act == "gesture":
            return [cmd.Gesture(c.actor, k, bool(v)) for k, v in c.gesture.items()]
        if act == "create_actor":
            return [self._actor_command(c.create_actor)]
        if act == "create_prop":
            return [self._prop_command(c.create_prop, self._tops)]
        if act == "remove":
            return [cmd.Destroy(c.remove)]
        if act == "camera":
            return [cmd.SwitchCamera(c.camera)]
        return c.command.split("; ")

    def _run(self, steps: list[Step], path) -> None:
        for step in steps:
            if isinstance(step, str):
                reply, text = self.interface.execute(step), step
            else:
                reply, text = self.interface.run(step), None
            if not reply.ok:
                text = cmd.format_command(step) if text is None else text
                raise self.scene.error(path, f"{reply.error} (command: {text})")
            self._completed(reply.callbacks)
            if len(path) == 2 and path[0] == "timeline" and reply.values[:1] == ["process"]:
                entry = self.scene.spec.timeline[path[1]]
                if entry.id is not None:
                    self._process_of[int(reply.values[1])] = entry.id

    def _completed(self, callbacks) -> None:
        """Record callbacks; schedule the entries chained after the skills that ended."""
        self.callbacks += callbacks
        for c in callbacks:
            ident = self._process_of.pop(c.process, None)
            for k in self._after.pop(ident, ()) if ident else ():
                entry = self.scene.spec.timeline[k]
                if not c.ok:
                    self.skipped.append(f"timeline[{k}] not run: {ident!r} failed: {c.reason}")
                    self._after.pop(entry.id, None) if entry.id else None
                    continue
                self._by_frame.setdefault(c.frame + 1 + entry.wait, []).append(
                    (k, self._commands(entry))
                )

    def frames(self, stop: int | None = None) -> Iterator[FrameState]:
        """Run the timeline and yield the state of frames 0 .. ``stop``-1 (default: length)."""
        stop = self.scene.spec.length if stop is None else min(stop, self.scene.spec.length)
        for f in range(stop):
            for k, steps in self._by_frame.get(f, ()):
                self._run(steps, ("timeline", k))
            reply: Reply = self.interface.run(cmd.Advance(1))
            if not reply.ok:
                raise BasError(reply.error)
            self._completed(reply.callbacks)
            yield reply.states[0]
