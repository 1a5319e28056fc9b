"""The structure of executing motion (seed 4.3.4, Figure 4-11): plain data.

Every actor holds a :class:`MotionStructure`: the list of scheduled *moves* (each a bend, pivot,
fix or timed action with its absolute start frame, duration and target) and the list of
*callbacks*, the process numbers of the skill invocations still running with the frame at which
each ends. When the last move of an invocation ends, its sender is notified with a
:class:`Completion` (process number, frame).

Skills build moves through :class:`bas.procedural.SkillContext`, the procedural API of seed
4.2.6.2 (Figure 4-8); this module only holds what they build, and the claims of the running
processes (:mod:`bas.claims`, the only part of bas it imports besides :mod:`bas.errors`).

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
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np

from bas.claims import DEFAULT_POLICY, ClaimTable
from bas.errors import SkillError

__all__ = [
    "SkillError",  # defined in bas.errors; here for the callers that knew it here
    "Move",
    "Completion",
    "Process",
    "Invocation",
    "MotionStructure",
    "BendResult",
    "next_seq",
]

_seq = itertools.count()


def next_seq() -> int:
    """The next tie-breaking number of a :class:`Move`: moves due at the same frame run in the
    order they were scheduled."""
    return next(_seq)


@dataclass(order=True)
class Move:
    """One scheduled operation of an actor.

    ``kind`` is "bend", "pivot", "fix", "call" or "bends". ``start`` is an absolute frame;
    ``target`` is in degrees (clamped when scheduled); ``fn`` is the action of a "call" move. A
    "bends" move is that many "bend" moves of the same start and duration scheduled one after
    the other, on different DOFs (:meth:`bas.procedural.SkillContext.bends`): ``dofs`` holds
    their limbs, axes and targets, (D,) arrays each.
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
    dofs: tuple[np.ndarray, np.ndarray, np.ndarray] | None = field(default=None, compare=False)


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
class Invocation:
    """What scheduling a skill returned: its process number, the frame it ends at (if known
    when scheduled) and any warnings (clamped bends)."""

    process: int
    actor: str
    skill: str
    start: int
    end: int | None
    warnings: tuple[str, ...] = ()

    @property
    def duration(self) -> int:
        return 0 if self.end is None else self.end - self.start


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
    # the continuation: called with a fresh bas.procedural.SkillContext at callback_frame
    then: Callable[[Any], None] | None = None
    last_move_end: int = 0
    warnings: list[str] = field(default_factory=list)
    done: bool = False
    parent: Process | None = None  # set for a sub-skill started with SkillContext.call
    waiting: bool = False  # a parent waiting for a sub-skill, or a process waiting for DOFs
    policy: str = DEFAULT_POLICY  # when its claim overlaps others (bas.claims)
    queued: bool = False  # waiting for its claim: nothing of it is scheduled yet

    @property
    def top(self) -> Process:
        """The process of the command this one belongs to (itself, unless a sub-skill)."""
        p = self
        while p.parent is not None:
            p = p.parent
        return p


class MotionStructure:
    """One actor's scheduled moves and running processes (seed Figure 4-11), the claims of
    those processes (:class:`bas.claims.ClaimTable`), and which process drives each DOF's
    running bend (``driving``: ``(limb, axis)`` indices -> process number)."""

    def __init__(self):
        # a heap of (start, seq, move): ordered by (start, seq) as the moves themselves are
        # (seq is unique, so the move is never compared), with tuple comparisons
        self._moves: list[tuple[int, int, Move]] = []
        self.processes: dict[int, Process] = {}
        self.claims = ClaimTable()
        self.driving: dict[tuple[int, int], int] = {}

    @property
    def next_frame(self) -> float:
        """The earliest frame at which something is due (inf when idle)."""
        nxt = self._moves[0][0] if self._moves else np.inf
        for p in self.processes.values():
            if p.callback_frame is not None and p.callback_frame < nxt:
                nxt = p.callback_frame
        return nxt

    @property
    def moves(self) -> list[Move]:
        """The pending moves in start order (a copy)."""
        return [m for _, _, m in sorted(self._moves)]

    def schedule(self, move: Move) -> None:
        heapq.heappush(self._moves, (move.start, move.seq, move))

    def pop_due(self, frame: int) -> list[Move]:
        """Remove and return the moves starting at or before ``frame``, in order."""
        out = []
        moves = self._moves
        while moves and moves[0][0] <= frame:
            out.append(heapq.heappop(moves)[2])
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
        self._moves = [e for e in self._moves if e[2].process != number]
        heapq.heapify(self._moves)

    def drop_moves(self, number: int, limb: int, axis: int) -> None:
        """Forget the pending bends of process ``number`` on one DOF."""
        kept = []
        for e in self._moves:
            m = e[2]
            if m.process != number:
                kept.append(e)
            elif m.kind == "bend":
                if not (m.limb == limb and m.axis == axis):
                    kept.append(e)
            elif m.kind == "bends":
                li, ai, targets = m.dofs
                keep = ~((li == limb) & (ai == axis))
                if keep.all():
                    kept.append(e)
                elif keep.any():  # the others of its bends go on
                    dofs = (li[keep], ai[keep], targets[keep])
                    kept.append((e[0], e[1], replace(m, dofs=dofs)))
            else:
                kept.append(e)
        self._moves = kept
        heapq.heapify(self._moves)

    def is_idle(self) -> bool:
        return not self._moves and not self.processes
