"""Claims: which skill owns which joints of an actor, and what happens when two meet.

Every skill invocation (a *process*, seed 4.3.4) claims the DOFs it drives before it runs: a
:class:`Claim` is a set of ``(limb, axis)`` DOFs, plus, optionally, the actor's *fix* (the
support: which limb is fixed, and the body standing still on it). A claim may also carry
*gestures*, the weakest claims: a gesture (the arm swing of a walk) drives a few DOFs of an arm
only while no other skill uses that arm; a skill whose DOFs meet a gesture's *cover* takes the
gesture over, without any policy, and gives it back when it ends.

Strong claims are exclusive. Each actor has a :class:`ClaimTable` of the processes holding
claims and those waiting for one. When a new claim overlaps claims held by other processes,
the *policy* of its command decides (:meth:`ClaimTable.decide`):

``queue`` (the default)
    The new process waits until the overlapping ones end, then starts; requests that wait for
    the same DOFs start in the order they were made, so callbacks come in the order of the
    motion structure (seed 4.3.4).
``replace``
    The processes holding the overlap (the commands that started them, with their sub-skills)
    are cancelled, with the failure reason ``replaced by process N (skill)``, and the new one
    starts at once.
``reject``
    The new process fails at once, its reason naming the DOFs and their owner.

A process that starts a sub-skill (``SkillContext.call``) widens its claim with the
sub-skill's: the sub-skill's claim never conflicts with the processes it descends from, nor
with the other processes of the same command; against the rest the command's policy applies.
A sub-skill does not queue behind top-level requests that wait (it belongs to a skill that is
already running), and a wait that would close a circle of processes waiting for each other is
refused with the reason, so every queue drains.

This module is plain data and logic: it imports nothing of numpy and only :mod:`bas.errors` of
bas. The helpers at the end build claims from a :class:`bas.figure.Figure`'s limbs.
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

from bas.errors import SkillError, did_you_mean

__all__ = [
    "DOF",
    "FIX",
    "POLICIES",
    "DEFAULT_POLICY",
    "ClaimError",
    "Gesture",
    "Claim",
    "Holder",
    "Decision",
    "ClaimTable",
    "check_policy",
    "describe",
    "limb_dofs",
    "subtree_limbs",
    "whole_figure",
]

#: One degree of freedom: ``(limb name, axis)``, the axis "X", "Y" or "Z".
DOF = tuple[str, str]
#: The token of the actor's fix (its support) in a claim's tokens.
FIX: DOF = ("fix", "")
#: The policies a command may choose when its claim overlaps claims held.
POLICIES = ("queue", "replace", "reject")
#: The policy of a command that names none.
DEFAULT_POLICY = "queue"


class ClaimError(SkillError):
    """A policy that does not exist, or a claim that cannot be built (a limb the figure lacks,
    a bad ``arm``): a :class:`bas.errors.SkillError`, as scheduling the skill would raise."""


def check_policy(word: str) -> str:
    """``word`` if it names a policy, else :class:`ClaimError` with the nearest names."""
    if word not in POLICIES:
        raise ClaimError(
            f"unknown policy {word!r}{did_you_mean(str(word), POLICIES)} "
            f"(policies: {', '.join(POLICIES)})"
        )
    return word


def describe(tokens: Iterable[DOF]) -> str:
    """``"r_arm X, r_biceps Z and the fix"``: claim tokens as a phrase, in a fixed order."""
    parts = [f"{limb} {axis}" for limb, axis in sorted(t for t in tokens if t != FIX)]
    if FIX in tokens:
        parts.append("the fix")
    if not parts:
        return "nothing"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


@dataclass(frozen=True)
class Gesture:
    """The weakest claim: ``drives`` are the DOFs the gesture bends; any other skill claiming
    a DOF of ``cover`` (which holds ``drives``: the whole arm of an arm swing) takes it over."""

    name: str
    drives: frozenset[DOF]
    cover: frozenset[DOF]

    def __post_init__(self):
        if not self.drives <= self.cover:
            raise ClaimError(f"gesture {self.name!r}: its cover must hold the DOFs it drives")


@dataclass(frozen=True)
class Claim:
    """What one process claims: ``dofs`` (exclusive), the ``fix`` (exclusive) and
    ``gestures`` (the weakest, taken over by any other claim on their cover)."""

    dofs: frozenset[DOF] = frozenset()
    fix: bool = False
    gestures: frozenset[Gesture] = frozenset()

    @classmethod
    def of(
        cls, dofs: Iterable[DOF] = (), fix: bool = False, gestures: Iterable[Gesture] = ()
    ) -> Claim:
        """A claim from any iterables; axes are upper-cased."""
        return cls(
            frozenset((str(limb), str(axis).upper()) for limb, axis in dofs),
            bool(fix),
            frozenset(gestures),
        )

    @property
    def tokens(self) -> frozenset[DOF]:
        """The exclusive part: the DOFs, and :data:`FIX` when the fix is claimed."""
        return self.dofs | {FIX} if self.fix else self.dofs

    def __or__(self, other: Claim) -> Claim:
        return Claim(self.dofs | other.dofs, self.fix or other.fix, self.gestures | other.gestures)

    def overlap(self, other: Claim) -> frozenset[DOF]:
        """The exclusive tokens both claim."""
        return self.tokens & other.tokens

    def __str__(self) -> str:
        text = describe(self.tokens)
        if self.gestures:
            text += " (gestures: " + ", ".join(sorted(g.name for g in self.gestures)) + ")"
        return text


@dataclass
class Holder:
    """A process in a :class:`ClaimTable`, holding its claim or waiting for it.

    ``parent`` is the process number of the skill that started this one as a sub-skill.
    ``payload`` is the caller's: what to do when a waiting request is granted.
    """

    number: int
    skill: str
    claim: Claim
    policy: str = DEFAULT_POLICY
    parent: int | None = None
    payload: Any = None
    widening: bool = False  # a held process asking for more (its claim is ``claim`` on top)


@dataclass(frozen=True)
class Decision:
    """What :meth:`ClaimTable.decide` says to do with a request.

    ``action`` is "start", "wait" or "reject". ``cancel``: for ``replace``, the processes to
    cancel before starting (each a command's top process; its sub-skills go with it).
    ``blockers``: what the request waits for, or what rejected it. ``reason``: for "reject",
    the failure reason naming the owner. ``taken``: the gestures a start takes over, as
    ``(gesture name, process holding it)``.
    """

    action: str
    cancel: tuple[int, ...] = ()
    blockers: tuple[int, ...] = ()
    reason: str = ""
    taken: tuple[tuple[str, int], ...] = ()


@dataclass
class ClaimTable:
    """One actor's claims: the processes holding them (``held``) and the requests waiting,
    in the order they were made (``waiting``)."""

    held: dict[int, Holder] = field(default_factory=dict)
    waiting: list[Holder] = field(default_factory=list)

    # -- the relations between processes -------------------------------------------------
    def lineage(self, number: int | None) -> list[int]:
        """``number`` and the processes it descends from, nearest first (held ones only)."""
        out: list[int] = []
        while number is not None and number in self.held and number not in out:
            out.append(number)
            number = self.held[number].parent
        return out

    def root(self, number: int) -> int:
        """The top process of ``number``'s command."""
        line = self.lineage(number)
        return line[-1] if line else number

    def _family(self, number: int, parent: int | None) -> tuple[set[int], int]:
        """The processes a request of ``number`` (child of ``parent``) never conflicts with:
        its own command's (same top process); and that top process."""
        top = self.root(parent) if parent is not None else number
        if number in self.held:
            top = self.root(number)
        fam = {h for h in self.held if self.root(h) == top}
        fam.add(number)
        return fam, top

    def clashes(self, number: int, claim: Claim, parent: int | None = None) -> list[Holder]:
        """The held processes of other commands whose exclusive tokens meet ``claim``'s."""
        fam, _ = self._family(number, parent)
        return [h for n, h in self.held.items() if n not in fam and h.claim.tokens & claim.tokens]

    def _ahead(self, number: int, claim: Claim, parent: int | None, upto: int | None = None):
        """Top-level requests waiting before this one whose claims meet it (FIFO among
        overlapping requests). Sub-skill requests and widenings queue behind nobody."""
        if parent is not None or number in self.held:
            return []
        out = []
        for w in self.waiting[:upto]:
            if w.number == number:
                break
            if w.parent is None and not w.widening and w.claim.tokens & claim.tokens:
                out.append(w)
        return out

    def takeovers(
        self, number: int, claim: Claim, parent: int | None = None
    ) -> tuple[tuple[str, int], ...]:
        """The gestures of other commands that ``claim`` would take over if granted now:
        ``(gesture name, holder)`` for each gesture active now whose cover meets its DOFs."""
        fam, _ = self._family(number, parent)
        out = []
        for n, h in self.held.items():
            if n in fam:
                continue
            for g in sorted(h.claim.gestures, key=lambda g: g.name):
                if g.cover & claim.dofs and self.gesture_active(g.name, n):
                    out.append((g.name, n))
        return tuple(out)

    # -- deciding -------------------------------------------------------------------------
    def _waits_for(self, top: int) -> set[int]:
        """The top processes that the waiting requests of ``top``'s command wait for."""
        out: set[int] = set()
        for w in self.waiting:
            anchor = w.number if w.widening else w.parent
            if anchor is None or self.root(anchor) != top:
                continue
            out |= {self.root(h.number) for h in self.clashes(w.number, w.claim, w.parent)}
        return out

    def _circle(self, top: int, blockers: Iterable[int]) -> int | None:
        """A blocker from which a chain of waits leads back to ``top`` (a deadlock), or None."""
        for b in blockers:
            seen, todo = set(), [b]
            while todo:
                t = todo.pop()
                if t == top:
                    return b
                if t in seen:
                    continue
                seen.add(t)
                todo.extend(self._waits_for(t))
        return None

    def decide(
        self,
        number: int,
        skill: str,
        claim: Claim,
        policy: str = DEFAULT_POLICY,
        parent: int | None = None,
    ) -> Decision:
        """What to do with a request of process ``number`` (running ``skill``) for ``claim``.

        ``parent`` is the process that starts it as a sub-skill; a ``number`` already held is
        a widening of that process's claim. Changes nothing: the caller cancels, then
        :meth:`grant`s, :meth:`enqueue`s, or fails the process.
        """
        check_policy(policy)
        clash = self.clashes(number, claim, parent)
        if policy == "replace":
            tops = tuple(dict.fromkeys(self.root(h.number) for h in clash))
            taken = self._after_cancel(number, claim, parent, tops)
            return Decision("start", cancel=tops, taken=taken)
        if clash and policy == "reject":
            h = clash[0]
            return Decision(
                "reject",
                blockers=tuple(h.number for h in clash),
                reason=f"{describe(h.claim.tokens & claim.tokens)} "
                f"{'is' if len(h.claim.tokens & claim.tokens) == 1 else 'are'} claimed by "
                f"process {h.number} ({h.skill}) (policy reject)",
            )
        ahead = [] if policy == "reject" else self._ahead(number, claim, parent)
        if clash or ahead:
            _, top = self._family(number, parent)
            if number in self.held or parent is not None:
                b = self._circle(top, {self.root(h.number) for h in clash})
                if b is not None:
                    return Decision(
                        "reject",
                        blockers=(b,),
                        reason=f"waiting for process {b} ({self.held[b].skill}) would deadlock: "
                        f"it waits for this command's process {top}",
                    )
            return Decision(
                "wait", blockers=tuple(h.number for h in clash) + tuple(w.number for w in ahead)
            )
        return Decision("start", taken=self.takeovers(number, claim, parent))

    def _after_cancel(self, number, claim, parent, tops) -> tuple[tuple[str, int], ...]:
        cancelled = {n for n in self.held if self.root(n) in tops}
        return tuple(t for t in self.takeovers(number, claim, parent) if t[1] not in cancelled)

    # -- changing the table ---------------------------------------------------------------
    def grant(
        self,
        number: int,
        skill: str,
        claim: Claim,
        policy: str = DEFAULT_POLICY,
        parent: int | None = None,
    ) -> None:
        """Record ``number`` as holding ``claim`` (added to its claim if it holds one)."""
        if number in self.held:
            h = self.held[number]
            h.claim = h.claim | claim
        else:
            self.held[number] = Holder(number, skill, claim, policy, parent)

    def enqueue(self, holder: Holder) -> None:
        """Put a request at the end of the queue (``holder.widening`` for a held process)."""
        self.waiting.append(holder)

    def release(self, number: int) -> Holder | None:
        """Forget ``number``: its claim (its sub-skills keep theirs until they are released)
        and its waiting requests. Returns what it held."""
        self.waiting = [w for w in self.waiting if w.number != number]
        return self.held.pop(number, None)

    def next_ready(self) -> tuple[Holder, tuple[tuple[str, int], ...]] | None:
        """The first waiting request that can start now, taken off the queue and granted,
        with the gestures it takes over; None when none can. Call until None after a
        release: a granted request may widen nothing else, so the order is the queue's."""
        for i, w in enumerate(self.waiting):
            if w.parent is not None and w.parent not in self.held:
                continue  # its parent is gone; the caller withdraws it
            if self.clashes(w.number, w.claim, w.parent):
                continue
            if self._ahead(w.number, w.claim, w.parent, upto=i):
                continue
            taken = self.takeovers(w.number, w.claim, w.parent)
            del self.waiting[i]
            self.grant(w.number, w.skill, w.claim, w.policy, w.parent)
            return w, taken
        return None

    # -- reading the table ----------------------------------------------------------------
    def owner(self, token: DOF) -> int | None:
        """The process that holds ``token`` exclusively (the innermost sub-skill), or None."""
        best, depth = None, -1
        for n, h in self.held.items():
            if token in h.claim.tokens and len(self.lineage(n)) > depth:
                best, depth = n, len(self.lineage(n))
        return best

    def gesture_active(self, name: str, number: int | None = None) -> bool:
        """Whether gesture ``name`` (of process ``number``, or of any) is held and not taken
        over: no process of another command claims a DOF of its cover."""
        for n, h in self.held.items():
            if number is not None and n != number:
                continue
            for g in h.claim.gestures:
                if g.name != name:
                    continue
                fam, _ = self._family(n, h.parent)
                if not any(g.cover & o.claim.dofs for m, o in self.held.items() if m not in fam):
                    return True
        return False

    def may_drive(self, number: int, dof: DOF) -> bool:
        """Whether process ``number`` may bend ``dof`` now: it claims it, or it drives it as a
        gesture that is not taken over."""
        h = self.held.get(number)
        if h is None:
            return False
        if dof in h.claim.dofs:
            return True
        return any(
            dof in g.drives and self.gesture_active(g.name, number) for g in h.claim.gestures
        )

    def may_fix(self, number: int) -> bool:
        """Whether process ``number`` holds the fix (may FIX, UNFIX or PIVOT)."""
        h = self.held.get(number)
        return h is not None and h.claim.fix


# -- claims from a figure --------------------------------------------------------------------
def limb_dofs(figure, limbs: Iterable[str]) -> frozenset[DOF]:
    """Every DOF the ``figure`` has on ``limbs`` (names).

    Raises
    ------
    ClaimError
        A limb the figure lacks.
    """
    out = []
    for limb in limbs:
        if limb not in figure.index:
            raise ClaimError(figure.unknown_limb_message(limb))
        out += [(limb, axis) for axis in figure.dof_axes(limb)]
    return frozenset(out)


def subtree_limbs(figure, limb: str) -> list[str]:
    """``limb`` and every limb below it, in the figure's order (parents before children)."""
    if limb not in figure.index:
        raise ClaimError(figure.unknown_limb_message(limb))
    below = {figure.index[limb]}
    for i, p in enumerate(figure.parents):
        if int(p) in below:
            below.add(i)
    return [figure.names[i] for i in sorted(below)]


def whole_figure(figure) -> Claim:
    """Every DOF of ``figure`` and the fix: the claim of a procedure that declares none."""
    return Claim.of(limb_dofs(figure, figure.names), fix=True)
