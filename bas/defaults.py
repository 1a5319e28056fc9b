"""The shipped defaults in one call: the built-in figures and the shipped skills.

:class:`bas.simulate.World` is given its figures and its skill library by its caller; most
callers (the scene runner, ``bas-session``, tests, benchmarks, tools) want the shipped ones::

    from bas.defaults import default_world
    w = default_world(25)                        # the human figure, the shipped skills
    w = default_world(25, default_figures())     # every built-in figure, human first

This module reads the figure files (YAML), so it sits outside the simulation core.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping
from pathlib import Path

from bas.figure import Figure
from bas.figures import builtin_figure, builtin_names
from bas.simulate import World
from bas.skills import SkillLibrary

__all__ = ["default_figures", "default_library", "default_world"]


def default_figures(first: str = "human") -> dict[str, Figure]:
    """Every built-in figure by name, ``first`` first (a world's default figure)."""
    figures = {n: builtin_figure(n) for n in builtin_names()}
    return {first: figures.pop(first), **figures}


def default_library(figure: Figure | None = None, extra_dirs: Iterable[str | Path] = ()):
    """The shipped skills (and those of ``extra_dirs``), skill files checked against
    ``figure`` (default: the built-in human)."""
    return SkillLibrary.default(figure or builtin_figure("human"), extra_dirs)


def default_world(fps: int = 25, figures: Mapping[str, Figure] | None = None) -> World:
    """A world with ``figures`` (default: the built-in human alone; the first is the default
    figure of new actors) and the shipped skills, checked against the human figure."""
    return World(fps, figures or {"human": builtin_figure("human")}, default_library())
