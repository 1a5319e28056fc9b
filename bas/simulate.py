"""The headless simulation: the world of one session and its frame loop.

:class:`World` gathers the decor, the cast and the Motion Library, schedules skills on actors
and advances every actor one frame at a time, yielding an immutable :class:`bas.state.FrameState`
per frame (DESIGN.md, data flow). It imports numpy only.

Example
-------
>>> from bas.figures import builtin_figure
>>> from bas.skills import SkillLibrary
>>> human = builtin_figure("human")
>>> w = World(25, {"human": human}, SkillLibrary.default(human))

(``bas.defaults.default_world(25)`` builds the same world in one call.)
>>> _ = w.create_actor("ann")
>>> inv = w.run_skill("ann", "nod")
>>> states = list(w.run(inv.duration + 1))
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from types import MappingProxyType
from typing import Any

import numpy as np

from bas.cast import Actor, Cast
from bas.decor import Decor
from bas.errors import CastError, SkillError
from bas.figure import Figure
from bas.motion import Completion, Invocation, Move, Process, next_seq
from bas.procedural import SkillContext, SkillExpander
from bas.state import ActorState, AreaState, FrameState, PropState, readonly
from bas.traffic import Traffic

__all__ = ["World", "Invocation"]


class World:
    """One animation session: decor, cast, skills and the clock.

    Parameters
    ----------
    fps : int
        Frames per second of the animation.
    figures : mapping of name -> Figure
        The figures actors can be created with; the first is the default.
    library : bas.skills.SkillLibrary
        The skills actors can run (``SkillLibrary.default(figure)``: the shipped ones). The
        world does not pick its own: :func:`bas.defaults.default_world` builds the usual one.
        The world itself needs only :class:`bas.procedural.SkillExpander` of it.

    Attributes
    ----------
    time : int
        The frame the next :meth:`step` computes. Commands issued now act from this frame.
    traffic : bas.traffic.Traffic
        What the walking actors publish to each other (their swings, who stands waiting).
    """

    def __init__(self, fps: int, figures: Mapping[str, Figure], library: SkillExpander):
        if int(fps) <= 0:
            raise ValueError(f"fps must be a positive integer, got {fps}")
        if not figures:
            raise ValueError("a world needs at least one figure")
        self.fps = int(fps)
        self.figures = dict(figures)
        self.default_figure = next(iter(self.figures))
        self.library = library
        self.decor = Decor()
        self.cast = Cast()
        self.traffic = Traffic()  # what the walkers publish to each other (bas.traffic)
        #: The floor rectangle ``(x_min, z_min, x_max, z_max)``, metres, that bounds every
        #: planned walk (the walker's body stays on it); ``None``: an unbounded floor.
        self.floor: tuple[float, float, float, float] | None = None
        self.time = 0
        self.camera = ""
        self.warnings: list[str] = []
        self.listeners: list[Callable[[Completion], None]] = []
        self.completions: list[Completion] = []
        self._next_process = 1  # process numbers: unique per world, callers may choose them
        self.last_state: FrameState | None = None

    # -- the cast -------------------------------------------------------------------------
    def create_actor(
        self,
        name: str,
        figure: str | None = None,
        position=(0.0, 0.0),
        facing_deg: float = 0.0,
        colour=(0.8, 0.8, 0.8),
    ) -> Actor:
        fig_name = figure or self.default_figure
        if fig_name not in self.figures:
            raise CastError(f"unknown figure {fig_name!r}; known: {', '.join(self.figures)}")
        return self.cast.create_actor(name, self.figures[fig_name], position, facing_deg, colour)

    def destroy_actor(self, name: str) -> None:
        actor = self.cast.actor(name)
        for p in list(actor.motion.processes.values()):
            self.end_process(actor, p, ok=False, reason=f"actor {name!r} was removed")
        self.cast.destroy_actor(name)

    # -- skills ---------------------------------------------------------------------------
    def run_skill(
        self,
        actor: str,
        skill: str,
        *args: Any,
        process: int | None = None,
        parent: Process | None = None,
        at: int | None = None,
        **kwargs: Any,
    ) -> Invocation:
        """Schedule ``skill`` on ``actor`` from frame :attr:`time` on.

        Returns
        -------
        Invocation
            The process number; its :class:`Completion` comes through :attr:`listeners` and
            :meth:`step`'s completions when the skill's last move ends.

        Raises
        ------
        SkillError
            Unknown skill (with the nearest names), limb, axis or bad parameters; nothing is
            scheduled then.
        CastError
            Unknown actor.
        """
        a = self.cast.actor(actor)
        number = self._next_process if process is None else int(process)
        self._next_process = max(self._next_process, number + 1)
        if number in a.motion.processes:
            raise SkillError(f"process {number} is already running on {actor!r}")
        now = self.time if at is None else int(at)
        proc = Process(number, skill, actor, now, parent=parent)
        a.motion.processes[number] = proc
        ctx = SkillContext(self, a, proc, now)
        try:
            self.library.expand(skill, ctx, *args, **kwargs)
        except Exception:
            a.motion.drop_process(number)  # all or nothing
            raise
        if proc.callback_frame is None and not proc.done and not proc.waiting:
            # a skill that schedules nothing ends at once, not at frame 0
            proc.callback_frame = max(proc.last_move_end, now)
        return Invocation(number, actor, skill, now, proc.callback_frame, tuple(proc.warnings))

    def cancel(self, actor: str, process: int | None = None, reason: str = "cancelled") -> None:
        """Stop a process (or every process) of an actor: its pending moves and those of its
        sub-skills are dropped and a failure completion is sent. Bends already running
        finish."""
        a = self.cast.actor(actor)
        for p in list(a.motion.processes.values()):
            if process is None or p.number == process:
                for child in [c for c in a.motion.processes.values() if c.parent is p]:
                    child.parent = None
                    child.done = True
                    a.motion.drop_process(child.number)
                self.end_process(a, p, ok=False, reason=reason)

    def end_process(self, actor: Actor, proc: Process, ok: bool, reason: str = "") -> None:
        if proc.done:
            return
        proc.done = True
        actor.motion.drop_process(proc.number)
        frame = self.time
        if ok and proc.callback_frame is not None:
            frame = int(proc.callback_frame)
        parent = proc.parent
        if parent is not None:  # a sub-skill: tell the parent, not the outside world
            if parent.done:
                return
            parent.waiting = False
            if not ok:
                self.end_process(actor, parent, ok=False, reason=reason)
                return
            parent.callback_frame = frame
            self._callback(actor, parent, frame)
            return
        c = Completion(proc.number, actor.name, proc.skill, frame, ok, reason, proc.invoked)
        self.completions.append(c)
        for fn in self.listeners:
            fn(c)

    # -- the frame loop -------------------------------------------------------------------
    def step(self) -> FrameState:
        """Compute frame :attr:`time`, return its state and advance the clock."""
        f = self.time
        self.completions = []
        busy = [a for a in self.cast.actors.values() if a.motion.next_frame <= f]
        post: list[tuple[Actor, Any]] = []
        for a in busy:  # 1. bends start (their start angle is the angle at f - 1)
            for m in a.motion.pop_due(f):
                if m.kind in ("bend", "pivot"):
                    a.pool.bend(a.row, m.limb, m.axis, m.target, m.start, m.duration)
                if m.kind != "bend":
                    post.append((a, m))
        for pool in self.cast.pools.values():  # 2. interpolate, traverse, fix
            pool.advance(f)
            pool.solve()
        for a, m in post:  # 3. fixes, pivot anchors and actions act on the pose of frame f
            if m.kind == "fix":
                a.pool.fix(a.row, m.limb)
            elif m.kind == "pivot":
                self._start_pivot(a, m)
            elif m.fn is not None:
                m.fn()
        self.cast.update_held()  # 4. held props follow their hands (equation 4)
        for a in busy:
            for p in a.motion.due_processes(f):
                self._callback(a, p, f)
        state = self.snapshot()
        self.last_state = state
        self.time = f + 1
        return state

    def _start_pivot(self, a: Actor, m) -> None:
        previous = int(a.pool.fixed_limb[a.row])
        a.pool.fix(a.row, m.limb)

        def restore():
            if int(a.pool.fixed_limb[a.row]) == m.limb:
                a.pool.fix(a.row, previous)

        a.motion.schedule(Move(m.start + m.duration, next_seq(), "call", m.process, fn=restore))

    def _callback(self, a: Actor, p: Process, f: int) -> None:
        then, p.then = p.then, None
        if then is None:
            self.end_process(a, p, ok=True)
            return
        p.callback_frame = None
        ctx = SkillContext(self, a, p, f)
        try:
            then(ctx)
        except SkillError as e:
            self.end_process(a, p, ok=False, reason=str(e))
            return
        if not p.done and not p.waiting and (p.callback_frame is None or p.callback_frame <= f):
            p.callback_frame = f
            self.end_process(a, p, ok=True)

    def run(self, frames: int) -> Iterator[FrameState]:
        """Step ``frames`` times, yielding each frame's state."""
        for _ in range(int(frames)):
            yield self.step()

    # -- the frame state ------------------------------------------------------------------
    def snapshot(self) -> FrameState:
        """The immutable state of the last computed frame."""
        frozen = {}  # one read-only copy per pool; every actor's arrays are views into it
        for fig_name, pool in self.cast.pools.items():
            n = len(pool)
            fixed = np.zeros((n, pool.L), dtype=bool)
            has = pool.fixed_limb >= 0
            fixed[np.flatnonzero(has), pool.fixed_limb[has]] = True
            frozen[fig_name] = tuple(
                readonly(x)
                for x in (pool.limb2world.copy(), pool.tip.copy(), fixed, pool.angles.copy())
            )
        actors = {}
        for name, a in self.cast.actors.items():
            fig, r = a.figure, a.row
            w, t, fx, ang = frozen[fig.name]
            actors[name] = ActorState(
                name,
                fig.name,
                a.colour,
                fig.names,
                fig.parents,
                w[r],
                t[r],
                fx[r],
                ang[r],
                fig.widths,
                fig.radius,
                tuple(a.planned_path),
                _running(a.motion.processes),
            )
        props = {
            n: PropState(
                n,
                p.kind,
                p.size,
                p.colour,
                readonly(p.prop2world.copy()),
                "/".join(p.held_by) if p.held_by else "",
                p.shape,
            )
            for n, p in self.cast.props.items()
        }
        areas = tuple(AreaState(a.name, a.colour, a.rect) for a in self.decor.areas.values())
        return FrameState(
            self.time,
            self.fps,
            MappingProxyType(actors),
            MappingProxyType(props),
            areas,
            self.camera,
            MappingProxyType({n: pool.figure for n, pool in self.cast.pools.items()}),
        )


def _running(processes: dict[int, Process]) -> tuple[tuple[str, int], ...]:
    """The top-level skills of a motion structure's ``processes``: (skill, invoked frame)."""
    if not processes:
        return ()
    return tuple([(p.skill, p.invoked) for p in processes.values() if p.parent is None])
