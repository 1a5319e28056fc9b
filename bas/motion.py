"""The structure of executing motion (seed 4.3.4, Figure 4-11).

Every actor holds a :class:`MotionStructure`: the list of scheduled *moves* (each a bend, pivot,
fix or timed action with its absolute start frame, duration and target) and the list of
*callbacks*, the process numbers of the skill invocations still running with the frame at which
each ends. When the last move of an invocation ends, its sender is notified with a
:class:`Completion` (process number, frame).

Skills build moves through a :class:`SkillContext`, the procedural API of seed 4.2.6.2 (Figure 4-8):
``start`` opens a keyframe at a frame relative to the invocation, ``bend``/``pivot``/``fix`` add
operations to it (at most one fix per keyframe), ``save_callback`` sets when the process ends and,
optionally, a continuation that runs then and may schedule more (this is how a walk chains its
swings as a finite-state machine).

Timing within one frame ``f`` (the order :class:`bas.simulate.World` runs them in):

1. bends and pivots starting at or before ``f`` take their start angle (the DOF's angle at
   ``f - 1``); a bend of duration N started at ``s`` reaches its target exactly at ``s + N``;
2. every DOF is interpolated to ``f``; forward kinematics and the fix correction run;
3. fixes, the fixed limb of a pivot, grasps and other timed actions due at ``f`` take effect on
   the pose of frame ``f`` (so a fix made at the keyframe boundary holds the pose of that frame);
4. held props follow their hands; callbacks due at ``f`` fire.
"""

from __future__ import annotations

import heapq
import itertools
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from bas.figure import AXES, axis_index

if TYPE_CHECKING:  # pragma: no cover
    from bas.cast import Actor
    from bas.simulate import World

__all__ = [
    "SkillError",
    "Move",
    "Completion",
    "Process",
    "MotionStructure",
    "SkillContext",
    "BendResult",
]


class SkillError(ValueError):
    """A skill could not be scheduled: unknown skill, limb or axis, two fixes in a keyframe,
    bad parameters. The message says what and what would be right."""


_seq = itertools.count()


@dataclass(order=True)
class Move:
    """One scheduled operation of an actor.

    ``kind`` is "bend", "pivot", "fix" or "call". ``start`` is an absolute frame; ``target`` is
    in degrees (clamped when scheduled); ``fn`` is the action of a "call" move.
    """

    start: int
    seq: int
    kind: str = field(compare=False)
    process: int = field(compare=False)
    limb: int = field(default=-1, compare=False)
    axis: int = field(default=-1, compare=False)
    target: float = field(default=0.0, compare=False)
    duration: int = field(default=0, compare=False)
    fn: Callable[[], None] | None = field(default=None, compare=False)


@dataclass(frozen=True)
class Completion:
    """The notification sent when a skill invocation ends (seed 4.3.4 callbacks)."""

    process: int
    actor: str
    skill: str
    frame: int
    ok: bool = True
    reason: str = ""
    start: int = 0  # the frame the skill was invoked at


@dataclass(frozen=True)
class BendResult:
    """What a bend was scheduled with: the target after clamping, and whether it was clamped."""

    limb: str
    axis: str
    requested_deg: float
    target_deg: float
    clamped: bool


@dataclass
class Process:
    """A running skill invocation."""

    number: int
    skill: str
    actor: str
    invoked: int
    callback_frame: int | None = None
    then: Callable[[SkillContext], None] | None = None
    last_move_end: int = 0
    warnings: list[str] = field(default_factory=list)
    done: bool = False
    parent: Process | None = None  # set for a sub-skill started with SkillContext.call
    waiting: bool = False  # a parent waiting for a sub-skill


class MotionStructure:
    """One actor's scheduled moves and running processes (seed Figure 4-11)."""

    def __init__(self):
        self._moves: list[Move] = []  # a heap ordered by (start, seq)
        self.processes: dict[int, Process] = {}

    @property
    def next_frame(self) -> float:
        """The earliest frame at which something is due (inf when idle)."""
        nxt = self._moves[0].start if self._moves else np.inf
        for p in self.processes.values():
            if p.callback_frame is not None and p.callback_frame < nxt:
                nxt = p.callback_frame
        return nxt

    @property
    def moves(self) -> list[Move]:
        """The pending moves in start order (a copy)."""
        return sorted(self._moves)

    def schedule(self, move: Move) -> None:
        heapq.heappush(self._moves, move)

    def pop_due(self, frame: int) -> list[Move]:
        """Remove and return the moves starting at or before ``frame``, in order."""
        out = []
        while self._moves and self._moves[0].start <= frame:
            out.append(heapq.heappop(self._moves))
        return out

    def due_processes(self, frame: int) -> list[Process]:
        return sorted(
            (
                p
                for p in self.processes.values()
                if p.callback_frame is not None and p.callback_frame <= frame
            ),
            key=lambda p: (p.callback_frame, p.number),
        )

    def drop_process(self, number: int) -> None:
        """Forget a process and its pending moves."""
        self.processes.pop(number, None)
        self._moves = [m for m in self._moves if m.process != number]
        heapq.heapify(self._moves)

    def is_idle(self) -> bool:
        return not self._moves and not self.processes


class SkillContext:
    """The procedural skill API of seed 4.2.6.2: what a skill procedure calls.

    Angles are degrees, times frames. ``curr_time`` is the frame the invocation (or the
    continuation) runs at; ``start(rel)`` places the following operations at
    ``curr_time + rel``.
    """

    def __init__(self, world: World, actor: Actor, process: Process, now: int):
        self.world = world
        self.actor = actor
        self.process = process
        self.curr_time = now
        self._kf_start = 0
        self._kf_has_fix = False
        self.fps = world.fps

    # -- the seed's operational procedures -------------------------------------------------
    def start(self, rel_frame: int) -> None:
        """Open a keyframe at ``curr_time + rel_frame`` (seed ``start(Start)``)."""
        rel = int(rel_frame)
        if rel < 0:
            raise SkillError(f"start({rel_frame}): a keyframe cannot start before the skill")
        self._kf_start = rel
        self._kf_has_fix = False

    def _limb_axis(self, limb: str, axis: str) -> tuple[int, int]:
        fig = self.actor.figure
        if limb not in fig.index:
            raise SkillError(fig.unknown_limb_message(limb))
        li = fig.index[limb]
        try:
            ai = axis_index(axis)
        except ValueError as e:
            raise SkillError(str(e)) from None
        if not fig.has_dof[li, ai]:
            have = fig.dof_axes(li) or "none"
            raise SkillError(f"limb {limb!r} has no {AXES[ai]} DOF (it has: {have})")
        return li, ai

    def _schedule_bend(
        self, kind: str, limb: str, axis: str, angle_deg: float, duration: int
    ) -> BendResult:
        li, ai = self._limb_axis(limb, axis)
        duration = int(duration)
        if duration < 0:
            raise SkillError(f"{kind} {limb} {axis}: duration must be >= 0 frames, got {duration}")
        target, clamped = self.actor.figure.clamp(li, ai, float(angle_deg))
        if clamped:
            lo, hi = self.actor.figure.limits[li, ai]
            self.warn(
                f"{kind} {limb} {AXES[ai]} {float(angle_deg):g} clamped to {target:g} "
                f"(limits [{lo:g}, {hi:g}])"
            )
        start = self.curr_time + self._kf_start
        self.actor.motion.schedule(
            Move(start, next(_seq), kind, self.process.number, li, ai, target, duration)
        )
        self.process.last_move_end = max(self.process.last_move_end, start + duration)
        return BendResult(limb, AXES[ai], float(angle_deg), target, clamped)

    def bend(self, limb: str, axis: str, angle_deg: float, duration: int) -> BendResult:
        """Bend one DOF to ``angle_deg`` over ``duration`` frames from the keyframe start.

        A target outside the joint limits is clamped; the result and the process's warnings
        say so.

        Raises
        ------
        SkillError
            Unknown limb, or a DOF the limb lacks.
        """
        return self._schedule_bend("bend", limb, axis, angle_deg, duration)

    def pivot(self, limb: str, axis: str, angle_deg: float, duration: int) -> BendResult:
        """Like :meth:`bend`, but ``limb`` and everything below it stay still while the rest of
        the figure rotates about the joint (seed 4.2.3, Figure 4-4b)."""
        return self._schedule_bend("pivot", limb, axis, angle_deg, duration)

    def fix(self, limb: str | None) -> None:
        """Fix ``limb`` at its world pose from the keyframe start on (``None`` releases it).

        Raises
        ------
        SkillError
            A second fix in the same keyframe (seed 4.2.6.1), or an unknown limb.
        """
        if self._kf_has_fix:
            raise SkillError("at most one fix per keyframe (seed 4.2.6.1)")
        fig = self.actor.figure
        if limb is not None and limb not in fig.index:
            raise SkillError(fig.unknown_limb_message(limb))
        li = -1 if limb is None else fig.index[limb]
        self._kf_has_fix = True
        start = self.curr_time + self._kf_start
        self.actor.motion.schedule(Move(start, next(_seq), "fix", self.process.number, li))
        self.process.last_move_end = max(self.process.last_move_end, start)

    def at(self, rel_frame: int, fn: Callable[[], None]) -> None:
        """Run ``fn()`` at ``curr_time + rel_frame``, after that frame's kinematics."""
        start = self.curr_time + int(rel_frame)
        self.actor.motion.schedule(Move(start, next(_seq), "call", self.process.number, fn=fn))
        self.process.last_move_end = max(self.process.last_move_end, start)

    def save_callback(
        self, rel_frame: int, then: Callable[[SkillContext], None] | None = None
    ) -> None:
        """Set the frame ``curr_time + rel_frame`` at which this process ends (seed
        ``SaveCallBack``). With ``then``, the process does not end there: ``then(ctx)`` runs at
        that frame with a fresh context and may schedule more and save a new callback; if it
        saves none, the process ends at that frame."""
        rel = int(rel_frame)
        if rel < 0:
            raise SkillError("save_callback: the end cannot lie before the invocation")
        self.process.callback_frame = self.curr_time + rel
        self.process.then = then

    def fail(self, reason: str) -> None:
        """End this process now with a failure callback that carries ``reason``."""
        self.world.end_process(self.actor, self.process, ok=False, reason=reason)

    def warn(self, message: str) -> None:
        """Record a warning for the caller (returned with the invocation and in the session)."""
        self.process.warnings.append(message)
        self.world.warnings.append(f"{self.actor.name}: {message}")

    # -- reading the actor's state --------------------------------------------------------
    def angle(self, limb: str, axis: str) -> float:
        """The current angle of a DOF, degrees (e.g. ``angle("body", "Y")``)."""
        li, ai = self._limb_axis(limb, axis)
        return float(self.actor.angles[li, ai])

    def limb2world(self, limb: str) -> np.ndarray:
        """Current world transform (4, 4) of a limb (a copy)."""
        return self.actor.limb2world(limb).copy()

    def call(
        self,
        skill: str,
        *args: Any,
        then: Callable[[SkillContext], None] | None = None,
        **kwargs: Any,
    ) -> int:
        """Start ``skill`` as a sub-process of this one, from this keyframe's start.

        This process waits: when the sub-skill ends well, ``then(ctx)`` runs (at that frame,
        with a fresh context) and may schedule more; without ``then`` this process ends too.
        When the sub-skill fails, this process fails with the same reason. A sub-skill's own
        continuations (a walk's swings) run inside it, so any skill can be composed this way.
        Returns the sub-process number.
        """
        inv = self.world.run_skill(
            self.actor.name,
            skill,
            *args,
            parent=self.process,
            at=self.curr_time + self._kf_start,
            **kwargs,
        )
        self.process.callback_frame = None
        self.process.then = then
        self.process.waiting = True
        return inv.process

    def run(self, skill: str, *args: Any, **kwargs: Any) -> None:
        """Expand another skill into this process, from this keyframe's start (its own
        save_callback does not end this process: only this one's does)."""
        saved = (
            self.process.callback_frame,
            self.process.then,
            self.curr_time,
            self._kf_start,
            self._kf_has_fix,
        )
        self.curr_time += self._kf_start
        self._kf_start, self._kf_has_fix = 0, False
        try:
            self.world.library.expand(skill, self, *args, **kwargs)
        finally:
            (
                self.process.callback_frame,
                self.process.then,
                self.curr_time,
                self._kf_start,
                self._kf_has_fix,
            ) = saved
