"""The procedural skill API of seed 4.2.6.2 (Figure 4-8): what a skill procedure calls.

Skills build moves through a :class:`SkillContext`: ``start`` opens a keyframe at a frame
relative to the invocation, ``bend``/``pivot``/``fix`` add operations to it (at most one fix per
keyframe), ``save_callback`` sets when the process ends and, optionally, a continuation that runs
then and may schedule more (this is how a walk chains its swings as a finite-state machine).

The context needs a small part of the world, written down as the :class:`SkillHost` protocol
(:class:`bas.simulate.World` is one): the clock, the cast and decor to read, the walkers' shared
table (``traffic``), the warnings to append to, the skill library to expand sub-skills with,
and ``run_skill``/``end_process`` to start and end processes. This module imports the motion
data and the cast's types, never the world, so skills and the world do not import each other.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from bas.claims import Claim
from bas.errors import SkillError
from bas.figure import AXES, axis_index
from bas.motion import BendResult, Invocation, Move, Process, next_seq

if TYPE_CHECKING:  # pragma: no cover
    from bas.cast import Actor, Cast
    from bas.decor import Decor
    from bas.traffic import Traffic

__all__ = ["SkillContext", "SkillHost", "SkillExpander"]


class SkillExpander(Protocol):
    """What a context needs of a skill library (:class:`bas.skills.SkillLibrary` is one)."""

    def expand(self, name: str, ctx: SkillContext, *args: Any, **kwargs: Any) -> None:
        """Expand skill ``name`` into moves of ``ctx``'s actor and process."""

    def __contains__(self, name: str) -> bool:
        """Whether a skill of this name exists."""

    def claim_of(self, name: str, actor: Actor, args=(), kwargs=None) -> Claim:
        """What invoking ``name`` on ``actor`` with these arguments claims."""


class SkillHost(Protocol):
    """What a :class:`SkillContext` (and so a skill) needs of the world it runs in."""

    fps: int
    time: int
    cast: Cast
    decor: Decor
    warnings: list[str]
    library: SkillExpander
    traffic: Traffic  # what the walkers publish to each other (bas.traffic)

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
        """Schedule ``skill`` on ``actor`` (as a sub-process of ``parent``, from frame ``at``)."""

    def end_process(self, actor: Actor, proc: Process, ok: bool, reason: str = "") -> None:
        """End a process and send its completion."""

    def widen_claim(
        self,
        actor: Actor,
        proc: Process,
        claim: Claim,
        then: Callable[[SkillContext], None] | None = None,
    ) -> bool:
        """Add ``claim`` to a running process's claim (see :meth:`SkillContext.widen`)."""


class SkillContext:
    """The procedural skill API of seed 4.2.6.2: what a skill procedure calls.

    Angles are degrees, times frames. ``curr_time`` is the frame the invocation (or the
    continuation) runs at; ``start(rel)`` places the following operations at
    ``curr_time + rel``.
    """

    def __init__(self, world: SkillHost, actor: Actor, process: Process, now: int):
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
        if not self.actor.motion.claims.may_drive(self.process.number, (limb, AXES[ai])):
            raise SkillError(
                f"{self._who()} {kind}s {limb} {AXES[ai]} outside its claim "
                f"({self._claim_text()}); declare it with bas.skills.claims.claims"
            )
        if kind == "pivot":
            self._need_fix(f"pivots {limb} {AXES[ai]}")
        target, clamped = self.actor.figure.clamp(li, ai, float(angle_deg))
        if clamped:
            lo, hi = self.actor.figure.limits[li, ai]
            self.warn(
                f"{kind} {limb} {AXES[ai]} {float(angle_deg):g} clamped to {target:g} "
                f"(limits [{lo:g}, {hi:g}])"
            )
        start = self.curr_time + self._kf_start
        self.actor.motion.schedule(
            Move(start, next_seq(), kind, self.process.number, li, ai, target, duration)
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

    def bends(self, dofs, angles_deg, duration: int) -> None:
        """:meth:`bend` of each DOF of ``dofs`` (``(limb, axis)`` names, each once) to its
        angle of ``angles_deg`` (degrees, one each), all over ``duration`` frames from the
        keyframe start: the same checks, clamps and warnings as that many :meth:`bend` calls
        in that order, and the same motion, checked, clamped and scheduled in one step (a swing
        with human phases bends some twenty DOFs in every frame): one "bends" move
        (:class:`bas.motion.Move`; "bend" moves where a DOF is named twice).

        Raises
        ------
        SkillError
            As :meth:`bend` would for the first DOF it refuses, or when ``angles_deg`` does
            not hold one angle for each DOF; nothing is scheduled then (where a DOF is
            refused after another was clamped, not even that clamp's warning is given).
        """
        dofs = tuple((str(limb), str(axis)) for limb, axis in dofs)
        angles_deg = [float(v) for v in angles_deg]
        if len(angles_deg) != len(dofs):
            raise SkillError(
                f"bends: {len(dofs)} DOF(s) but {len(angles_deg)} angle(s); give one angle "
                "(degrees) for each (limb, axis)"
            )
        if not dofs:
            return
        fig = self.actor.figure
        li, ai, lims, unique = _dof_layout(fig, dofs)
        if li is None:  # an unknown limb or axis, or a DOF the limb lacks: bend's error
            for limb, axis in dofs:
                self._limb_axis(limb, axis)
        duration = int(duration)
        if duration < 0:
            limb, axis = dofs[0]
            raise SkillError(
                f"bend {limb} {AXES[ai[0]]}: duration must be >= 0 frames, got {duration}"
            )
        claims, number = self.actor.motion.claims, self.process.number
        for limb, axis in dofs:
            if not claims.may_drive(number, (limb, axis.upper())):
                raise SkillError(
                    f"{self._who()} bends {limb} {axis.upper()} outside its claim "
                    f"({self._claim_text()}); declare it with bas.skills.claims.claims"
                )
        # Figure.clamp's scalar min and max, so a signed zero comes out as it does there
        targets = []
        for k, (v, lo, hi) in enumerate(zip(angles_deg, *lims)):
            t = min(max(v, lo), hi)
            if t != v:
                self.warn(
                    f"bend {dofs[k][0]} {AXES[ai[k]]} {v:g} clamped to {t:g} "
                    f"(limits [{lo:g}, {hi:g}])"
                )
            targets.append(t)
        start = self.curr_time + self._kf_start
        if unique:  # one move: its bends commute (different DOFs), as a block of the order
            dofs = (_ro(np.array(li, np.intp)), _ro(np.array(ai, np.intp)), _ro(np.array(targets)))
            self.actor.motion.schedule(
                Move(start, next_seq(), "bends", number, duration=duration, dofs=dofs)
            )
        else:
            for limb_i, axis_i, t in zip(li, ai, targets):
                self.actor.motion.schedule(
                    Move(start, next_seq(), "bend", number, limb_i, axis_i, t, duration)
                )
        self.process.last_move_end = max(self.process.last_move_end, start + duration)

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
        self._need_fix(f"fixes {limb}" if limb is not None else "unfixes")
        li = -1 if limb is None else fig.index[limb]
        self._kf_has_fix = True
        start = self.curr_time + self._kf_start
        self.actor.motion.schedule(Move(start, next_seq(), "fix", self.process.number, li))
        self.process.last_move_end = max(self.process.last_move_end, start)

    def _who(self) -> str:
        return f"skill {self.process.skill!r} (process {self.process.number})"

    def _claim_text(self) -> str:
        h = self.actor.motion.claims.held.get(self.process.number)
        return "nothing" if h is None else str(h.claim)

    def _need_fix(self, what: str) -> None:
        if not self.actor.motion.claims.may_fix(self.process.number):
            raise SkillError(
                f"{self._who()} {what}: the fix is outside its claim ({self._claim_text()}); "
                "a skill that fixes or pivots claims the fix"
            )

    def widen(self, claim: Claim, then: Callable[[SkillContext], None] | None = None) -> bool:
        """Add ``claim`` to this process's claim (docs/skill-language.md, "Claims").

        Returns True when it is granted now (under ``replace``, after cancelling the commands
        that held it). Under ``queue``, when others hold part of it, returns False: this
        process then waits and ``then(ctx)`` runs, with a fresh context, when it is granted
        (the caller returns at once).

        Raises
        ------
        SkillError
            Under ``reject`` when others hold part of it, naming the owner; under ``queue``
            without ``then``; or a wait that would deadlock.
        """
        return self.world.widen_claim(self.actor, self.process, claim, then)

    def at(self, rel_frame: int, fn: Callable[[], None]) -> None:
        """Run ``fn()`` at ``curr_time + rel_frame``, after that frame's kinematics."""
        start = self.curr_time + int(rel_frame)
        self.actor.motion.schedule(Move(start, next_seq(), "call", self.process.number, fn=fn))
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


@functools.lru_cache(maxsize=256)
def _dof_layout(fig, dofs: tuple) -> tuple:
    """For :meth:`SkillContext.bends`: the limb and axis indices of ``dofs`` (``(limb, axis)``
    names) in ``fig`` and their limits, as lists (``(li, ai, (lo, hi))``), or Nones when one
    of them is not a DOF of the figure. A memo: a swing bends the same DOFs every frame."""
    li, ai = [], []
    for limb, axis in dofs:
        i = fig.index.get(limb)
        try:
            j = axis_index(axis)
        except ValueError:
            return None, None, None, False
        if i is None or not fig.has_dof[i, j]:
            return None, None, None, False
        li.append(i)
        ai.append(j)
    lims = fig.limits[li, ai]
    unique = len(set(zip(li, ai))) == len(li)
    return li, ai, (lims[:, 0].tolist(), lims[:, 1].tolist()), unique


def _ro(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a
