"""The table of procedural skills (seed 4.2.6.2): Python functions registered by name.

A procedure takes a :class:`bas.procedural.SkillContext` first, then its parameters, and calls
``ctx.start``, ``ctx.bend``, ``ctx.fix`` and ``ctx.save_callback`` as the seed's C++ methods do
(Figure 4-8)::

    @procedure("wave")
    def wave(ctx, times: int = 3, arm: str = "right"):
        ...

Parameter annotations (int, float, str, bool) tell the command interface how to convert the
words of a command string.
"""

from __future__ import annotations

from collections.abc import Callable

__all__ = ["PROCEDURES", "procedure"]

PROCEDURES: dict[str, Callable] = {}


def procedure(name: str) -> Callable[[Callable], Callable]:
    """Register ``fn`` as the procedural skill ``name`` in the default table."""

    def deco(fn: Callable) -> Callable:
        if name in PROCEDURES and PROCEDURES[name] is not fn:
            raise ValueError(f"procedural skill {name!r} is already registered")
        PROCEDURES[name] = fn
        fn.skill_name = name
        return fn

    return deco
