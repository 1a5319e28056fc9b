"""Figure files: the shipped figure definitions and a loader for user ones.

This module reads YAML (the simulation core itself needs numpy only and takes a
:class:`bas.figure.Figure` built from plain data).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

from bas.figure import Figure, FigureError

__all__ = ["FIGURE_DIR", "load_figure", "builtin_figure", "builtin_names"]

FIGURE_DIR = Path(__file__).resolve().parent


def load_figure(path: str | Path) -> Figure:
    """Read a figure file (YAML) and build the figure.

    Raises
    ------
    FigureError
        With the file name, on invalid YAML or an invalid definition.
    """
    path = Path(path)
    from bas.scene._yaml import SceneError, load_located

    try:  # the one reader and loader of users' files (no tags, bounded)
        data = load_located(path).data
    except SceneError as e:
        raise FigureError(str(e)) from None
    try:
        return Figure.from_mapping(data)
    except FigureError as e:
        raise FigureError(f"{path}: {e}") from e


def builtin_names() -> list[str]:
    """Names of the shipped figures ("human", "stick")."""
    return sorted(p.stem for p in FIGURE_DIR.glob("*.yaml"))


@cache
def builtin_figure(name: str = "human") -> Figure:
    """One of the shipped figures, loaded once per process."""
    path = FIGURE_DIR / f"{name}.yaml"
    if not path.is_file():
        raise FigureError(f"no built-in figure {name!r}; known: {', '.join(builtin_names())}")
    return load_figure(path)
