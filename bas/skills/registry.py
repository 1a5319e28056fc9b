"""The table of procedural skills (seed 4.2.6.2): Python functions registered by name.

A procedure takes a :class:`bas.procedural.SkillContext` first, then its parameters, and calls
``ctx.start``, ``ctx.bend``, ``ctx.fix`` and ``ctx.save_callback`` as the seed's C++ methods do
(Figure 4-8)::

    @procedure("wave", choices={"arm": OneOf("left", "right", ignore_case=True)})
    def wave(ctx, times: int = 3, arm: str = "right"):
        ...

Parameter annotations (int, float, str, bool) tell the command interface how to convert the
words of a command string. ``choices`` names the parameters that take one of a few words: the
command interface and the scene check (``bas-render --check``) refuse any other word before
the skill runs, with the words it takes and the nearest of them
(:func:`bas.skills.library.convert_args`).
"""

from __future__ import annotations

import difflib
import inspect
from collections.abc import Callable, Iterable, Mapping
from dataclasses import dataclass

__all__ = ["ARM", "AXIS", "PROCEDURES", "OneOf", "choices_of", "declare_choices", "procedure"]

PROCEDURES: dict[str, Callable] = {}


@dataclass(frozen=True, init=False)
class OneOf:
    """The words a parameter takes: ``OneOf("plan", "orca")``; with ``ignore_case`` in any
    case (``"Left"`` for ``"left"``). The first words are the ones a message lists; ``aliases``
    are taken too but not offered (``"r"`` for ``"right"``)."""

    words: tuple[str, ...]
    aliases: tuple[str, ...]
    ignore_case: bool

    def __init__(self, *words: str, aliases: Iterable[str] = (), ignore_case: bool = False):
        if not words or not all(isinstance(w, str) and w for w in words):
            raise ValueError(f"OneOf needs one or more non-empty words, got {words!r}")
        object.__setattr__(self, "words", tuple(words))
        object.__setattr__(self, "aliases", tuple(aliases))
        object.__setattr__(self, "ignore_case", bool(ignore_case))

    def allows(self, value: object) -> bool:
        if not isinstance(value, str):
            return False
        taken = self.words + self.aliases
        if self.ignore_case:
            return value.lower() in {w.lower() for w in taken}
        return value in taken

    def refusal(self, skill: str, parameter: str, value: object) -> str:
        """``walk_to: avoid must be one of plan, orca, got 'orka'; did you mean orca?``"""
        fold = str.lower if self.ignore_case else str  # compared folded, offered as declared
        by_fold = {fold(w): w for w in self.words}
        near = difflib.get_close_matches(fold(str(value)), list(by_fold), n=2, cutoff=0.6)
        hint = f"; did you mean {', '.join(by_fold[w] for w in near)}?" if near else ""
        return f"{skill}: {parameter} must be one of {', '.join(self.words)}, got {value!r}{hint}"


#: The words of the shipped skills' ``arm`` parameters (bas.skills.approach.arm_side).
ARM = OneOf("left", "right", aliases=("l", "r"), ignore_case=True)
#: A DOF's axis (bas.figure.axis_index).
AXIS = OneOf("X", "Y", "Z", ignore_case=True)


def procedure(
    name: str, *, choices: Mapping[str, OneOf | Iterable[str]] | None = None
) -> Callable[[Callable], Callable]:
    """Register ``fn`` as the procedural skill ``name`` in the default table; ``choices``: the
    words that parameters of it take (a :class:`OneOf`, or the words themselves)."""

    def deco(fn: Callable) -> Callable:
        if name in PROCEDURES and PROCEDURES[name] is not fn:
            raise ValueError(f"procedural skill {name!r} is already registered")
        declare_choices(fn, choices or {})
        PROCEDURES[name] = fn
        fn.skill_name = name
        return fn

    return deco


def declare_choices(fn: Callable, choices: Mapping[str, OneOf | Iterable[str]]) -> None:
    """Record on ``fn`` the words its parameters take (see :func:`procedure`), checked against
    its signature: each names a parameter, whose default (if any) it takes."""
    params = inspect.signature(fn).parameters
    made = {}
    for pname, spec in choices.items():
        one = spec if isinstance(spec, OneOf) else OneOf(*spec)
        p = params.get(pname)
        if p is None:
            raise ValueError(f"{fn.__name__} has no parameter {pname!r} to take choices")
        if p.default is not inspect.Parameter.empty and not one.allows(p.default):
            raise ValueError(f"{fn.__name__}: the default {p.default!r} of {pname} is no choice")
        made[pname] = one
    fn.skill_choices = made


def choices_of(fn: Callable) -> Mapping[str, OneOf]:
    """The words the parameters of procedure ``fn`` take, by parameter name (may be empty)."""
    return getattr(fn, "skill_choices", {})
