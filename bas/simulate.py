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
from bas.claims import DEFAULT_POLICY, Claim, Holder, check_policy, describe, whole_figure
from bas.decor import Decor
from bas.errors import BasError, CastError, SkillError
from bas.figure import Figure
from bas.motion import Completion, Invocation, Move, Process, next_seq
from bas.procedural import SkillContext, SkillExpander
from bas.state import AreaState, FrameState, PropState, actor_state, readonly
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
        # the props' states of the last snapshot, with their poses' bytes: a prop that has
        # not changed keeps its (immutable) state object from frame to frame
        self._prop_states: dict[str, tuple[bytes, PropState]] = {}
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
        actor.motion.claims.waiting.clear()  # nothing starts on an actor going away
        self.cancel(name, reason=f"actor {name!r} was removed")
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
        policy: str | None = None,
        **kwargs: Any,
    ) -> Invocation:
        """Schedule ``skill`` on ``actor`` from frame :attr:`time` on.

        The skill first claims the DOFs it drives (docs/skill-language.md, "Claims"). When
        other skills of the actor hold some of them, ``policy`` decides: ``"queue"`` (the
        default) starts it when they have ended, ``"replace"`` cancels them and starts it now,
        ``"reject"`` fails it at once (its failed completion names the owner). A sub-skill
        (``parent``) takes its command's policy.

        Returns
        -------
        Invocation
            The process number; its :class:`Completion` comes through :attr:`listeners` and
            :meth:`step`'s completions when the skill's last move ends. ``end`` is None while
            the skill waits for its claim (or when it continues in steps not known yet).

        Raises
        ------
        SkillError
            Unknown skill (with the nearest names), limb, axis or bad parameters; nothing is
            scheduled then.
        ClaimError
            An unknown policy, or a claim naming a limb the figure lacks.
        CastError
            Unknown actor.
        """
        a = self.cast.actor(actor)
        number = self._next_process if process is None else int(process)
        if number in a.motion.processes:
            raise SkillError(f"process {number} is already running on {actor!r}")
        pol = parent.top.policy if parent is not None else check_policy(policy or DEFAULT_POLICY)
        claim = self._claim_of(a, skill, args, kwargs)
        self._next_process = max(self._next_process, number + 1)
        now = self.time if at is None else int(at)
        proc = Process(number, skill, actor, now, parent=parent, policy=pol)
        a.motion.processes[number] = proc
        table = a.motion.claims
        up = None if parent is None else parent.number
        d = table.decide(number, skill, claim, pol, up)
        if d.action == "reject":
            self.end_process(a, proc, ok=False, reason=d.reason)
            return Invocation(number, actor, skill, now, None)
        if d.action == "wait":
            proc.queued = True
            table.enqueue(Holder(number, skill, claim, pol, up, payload=(args, kwargs)))
            return Invocation(number, actor, skill, now, None)
        table.grant(number, skill, claim, pol, up)  # before the cancels: nothing jumps in
        for top in d.cancel:
            self.cancel(actor, top, reason=f"replaced by process {number} ({skill})")
        self._take_over(a, d.taken)
        try:
            self._expand(a, proc, now, args, kwargs)
        except Exception:
            table.release(number)
            a.motion.drop_process(number)  # all or nothing
            self._drain(a)
            raise
        return Invocation(number, actor, skill, now, proc.callback_frame, tuple(proc.warnings))

    def _claim_of(self, a: Actor, skill: str, args, kwargs) -> Claim:
        claim_of = getattr(self.library, "claim_of", None)
        if claim_of is None:  # a library that declares no claims: each skill takes the body
            return whole_figure(a.figure)
        return claim_of(skill, a, args, kwargs)

    def _expand(self, a: Actor, proc: Process, now: int, args, kwargs) -> None:
        ctx = SkillContext(self, a, proc, now)
        self.library.expand(proc.skill, ctx, *args, **kwargs)
        if proc.callback_frame is None and not proc.done and not proc.waiting:
            # a skill that schedules nothing ends at once, not at frame 0
            proc.callback_frame = max(proc.last_move_end, now)

    def widen_claim(self, actor: Actor, proc: Process, claim: Claim, then=None) -> bool:
        """Add ``claim`` to a running process's claim (:meth:`SkillContext.widen`)."""
        table = actor.motion.claims
        pol = proc.top.policy
        d = table.decide(proc.number, proc.skill, claim, pol)
        if d.action == "reject":
            raise SkillError(f"{proc.skill}: {d.reason}")
        if d.action == "wait":
            if then is None:
                raise SkillError(
                    f"{proc.skill}: {describe(claim.tokens)} is held by process "
                    f"{d.blockers[0]} and there is no continuation to wait with"
                )
            table.enqueue(Holder(proc.number, proc.skill, claim, pol, payload=then, widening=True))
            proc.callback_frame, proc.then, proc.waiting = None, None, True
            return False
        table.grant(proc.number, proc.skill, claim, pol)
        for top in d.cancel:
            self.cancel(actor.name, top, reason=f"replaced by process {proc.number} ({proc.skill})")
        self._take_over(actor, d.taken)
        return True

    def _take_over(self, a: Actor, taken) -> None:
        """Gestures taken over: their running bends stop where they are, their pending bends on
        the DOFs they drive are dropped (the next swing leaves the arm alone)."""
        for name, owner in taken:
            h = a.motion.claims.held[owner]
            (g,) = [g for g in h.claim.gestures if g.name == name]
            for limb, axis in sorted(g.drives):
                li, ai = a.figure.index[limb], "XYZ".index(axis)
                a.motion.drop_moves(owner, li, ai)
                if a.motion.driving.get((li, ai)) == owner:
                    a.pool.stop(a.row, li, ai)
                    del a.motion.driving[(li, ai)]

    def _stop(self, a: Actor, proc: Process) -> None:
        """End the running bends of ``proc`` where they are; undo a pivot's fix it holds."""
        for (li, ai), n in list(a.motion.driving.items()):
            if n == proc.number:
                a.pool.stop(a.row, li, ai)
                del a.motion.driving[(li, ai)]
        for m in a.motion.moves:
            if m.process == proc.number and getattr(m.fn, "undoes_pivot", False):
                m.fn()

    def _drain(self, a: Actor) -> None:
        """Start every waiting request of ``a`` that can start now, in the order they came."""
        table = a.motion.claims
        while True:
            nxt = table.next_ready()
            if nxt is None:
                return
            h, taken = nxt
            proc = a.motion.processes.get(h.number)
            if proc is None or proc.done:
                table.release(h.number)
                continue
            self._take_over(a, taken)
            now = self.time
            if h.widening:
                proc.waiting = False
                self._continue(a, proc, now, h.payload)
                continue
            proc.queued = False
            proc.invoked = now
            args, kwargs = h.payload
            try:
                self._expand(a, proc, now, args, kwargs)
            except BasError as e:
                self.end_process(a, proc, ok=False, reason=str(e))

    def cancel(self, actor: str, process: int | None = None, reason: str = "cancelled") -> None:
        """Stop a process (or every process) of an actor: its running bends end where they are
        (they do not run on to their targets), its pending moves and those of its sub-skills
        are dropped, its claim is released, and a failure completion is sent. A process still
        waiting for its claim is withdrawn the same way."""
        a = self.cast.actor(actor)
        for p in list(a.motion.processes.values()):
            if p.done or (process is not None and p.number != process):
                continue
            below = [c for c in a.motion.processes.values() if c is not p and p in _ancestors(c)]
            for child in sorted(below, key=lambda c: -len(_ancestors(c))):  # deepest first
                self._stop(a, child)
                child.done = True
                a.motion.drop_process(child.number)
                a.motion.claims.release(child.number)
            self._stop(a, p)
            self.end_process(a, p, ok=False, reason=reason)

    def end_process(self, actor: Actor, proc: Process, ok: bool, reason: str = "") -> None:
        if proc.done:
            return
        proc.done = True
        actor.motion.drop_process(proc.number)
        actor.motion.claims.release(proc.number)
        frame = self.time
        if ok and proc.callback_frame is not None:
            frame = int(proc.callback_frame)
        parent = proc.parent
        if parent is not None:  # a sub-skill: tell the parent, not the outside world
            if not parent.done:
                parent.waiting = False
                if not ok:
                    self.end_process(actor, parent, ok=False, reason=reason)
                else:
                    parent.callback_frame = frame
                    self._callback(actor, parent, frame)
        else:
            c = Completion(proc.number, actor.name, proc.skill, frame, ok, reason, proc.invoked)
            self.completions.append(c)
            for fn in self.listeners:
                fn(c)
        self._drain(actor)

    # -- the frame loop -------------------------------------------------------------------
    def step(self) -> FrameState:
        """Compute frame :attr:`time`, return its state and advance the clock."""
        f = self.time
        self.completions = []
        busy = [a for a in self.cast.actors.values() if a.motion.next_frame <= f]
        post = self._start_due(busy, f)  # 1. bends start (their start angle is the angle at f - 1)
        for pool in self.cast.pools.values():  # 2. interpolate, traverse, fix
            pool.advance(f)
            pool.solve()
        self._act(post)  # 3. fixes, pivot anchors and actions act on the pose of frame f
        self.cast.update_held()  # 4. held props follow their hands (equation 4)
        for a in busy:
            for p in a.motion.due_processes(f):
                self._callback(a, p, f)
        # 5. What the callbacks and the listeners of this frame's completions scheduled from
        # frame f on (a walk's next swing) starts now, on the pose of frame f just solved: its
        # bends start at f (they move nothing before f + 1), and its fixes, pivot anchors and
        # actions act on f's pose, as if they had been scheduled before f. (Left to the next
        # frame, a fix would be applied after f + 1 was solved with the fix before it, and
        # its limb would move for a frame first.)
        late = self._start_due(self.cast.actors.values(), f)
        if late:
            self._act(late)
            self.cast.update_held()
        state = self.snapshot()
        self.last_state = state
        self.time = f + 1
        return state

    def _start_due(self, actors, f: int) -> list[tuple[Actor, Move]]:
        """Start the bends (and pivots' bends) of ``actors`` due at or before frame ``f``;
        return the moves that act on the pose of frame ``f`` (fixes, pivots, calls)."""
        post: list[tuple[Actor, Move]] = []
        for a in actors:
            for m in a.motion.pop_due(f):
                if m.kind in ("bend", "pivot"):
                    a.pool.bend(a.row, m.limb, m.axis, m.target, m.start, m.duration)
                    a.motion.driving[(m.limb, m.axis)] = m.process
                    if m.kind == "bend":
                        continue
                elif m.kind == "bends":  # bends on different DOFs, in one step
                    li, ai, targets = m.dofs
                    a.pool.bends(a.row, li, ai, targets, m.start, m.duration)
                    a.motion.driving.update(dict.fromkeys(zip(li.tolist(), ai.tolist()), m.process))
                    continue
                post.append((a, m))
        return post

    def _act(self, post: list[tuple[Actor, Move]]) -> None:
        """Fixes, pivot anchors and actions, on the pose last solved."""
        for a, m in post:
            if m.kind == "fix":
                a.pool.fix(a.row, m.limb)
            elif m.kind == "pivot":
                self._start_pivot(a, m)
            elif m.fn is not None:
                m.fn()

    def _start_pivot(self, a: Actor, m) -> None:
        previous = int(a.pool.fixed_limb[a.row])
        a.pool.fix(a.row, m.limb)

        def restore():
            if int(a.pool.fixed_limb[a.row]) == m.limb:
                a.pool.fix(a.row, previous)

        restore.undoes_pivot = True  # run too when the pivot's process is cancelled

        a.motion.schedule(Move(m.start + m.duration, next_seq(), "call", m.process, fn=restore))

    def _callback(self, a: Actor, p: Process, f: int) -> None:
        then, p.then = p.then, None
        if then is None:
            self.end_process(a, p, ok=True)
            return
        p.callback_frame = None
        self._continue(a, p, f, then)

    def _continue(self, a: Actor, p: Process, f: int, then) -> None:
        """Run the continuation ``then`` of ``p`` at frame ``f``; end ``p`` if it schedules no
        more."""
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
            actors[name] = actor_state(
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
        props, last, kept = {}, self._prop_states, {}
        for n, p in self.cast.props.items():
            held = "/".join(p.held_by) if p.held_by else ""
            pose = p.prop2world.tobytes()
            got = last.get(n)
            if got is not None:
                old = got[1]
                if not (
                    got[0] == pose
                    and old.kind == p.kind
                    and type(p.size) is tuple
                    and old.size == p.size
                    and type(p.colour) is tuple
                    and old.colour == p.colour
                    and old.held_by == held
                    and old.shape == p.shape
                ):
                    got = None
            if got is None:
                state = PropState(
                    n, p.kind, p.size, p.colour, readonly(p.prop2world.copy()), held, p.shape
                )
                got = (pose, state)
            kept[n] = got
            props[n] = got[1]
        self._prop_states = kept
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


def _ancestors(p: Process) -> list[Process]:
    out = []
    while p.parent is not None:
        p = p.parent
        out.append(p)
    return out


def _running(processes: dict[int, Process]) -> tuple[tuple[str, int], ...]:
    """The top-level skills of a motion structure's ``processes`` that run (not those still
    waiting for their claim): (skill, the frame it started)."""
    if not processes:
        return ()
    return tuple(
        [(p.skill, p.invoked) for p in processes.values() if p.parent is None and not p.queued]
    )
