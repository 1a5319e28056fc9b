"""Figure files: the shipped figure definitions and a loader for user ones.

This module reads YAML (the simulation core itself needs numpy only and takes a
:class:`bas.figure.Figure` built from plain data).
"""

from __future__ import annotations

from functools import cache
from importlib import resources
from importlib.resources.abc import Traversable
from pathlib import Path

from bas.errors import FigureError, FigureFileError
from bas.figure import Figure

__all__ = ["FIGURE_DIR", "load_figure", "builtin_figure", "builtin_names"]

# The shipped figure files, package data of bas.figures (read through importlib.resources, so
# they are found in a wheel, a zip or a source checkout alike).
FIGURE_DIR = resources.files(__name__)


def load_figure(path: str | Path | Traversable) -> Figure:
    """Read a figure file (YAML) and build the figure.

    Raises
    ------
    FigureFileError
        ``file:line:col: message`` (a :class:`bas.errors.LocatedError` and a
        :class:`bas.figure.FigureError`), on invalid YAML (at the offending text) or an invalid
        definition (at the top of the file: the message names the limb and the field).
    """
    from bas.errors import SceneError
    from bas.yamlfile import load_located

    if not isinstance(path, Traversable):
        path = Path(path)
    try:  # the one reader and loader of users' files (no tags, bounded)
        text = None if isinstance(path, Path) else path.read_text(encoding="utf-8")
        data = load_located(path, text).data
    except SceneError as e:
        raise FigureFileError(e.file, e.line, e.col, e.message, e.key_path) from None
    try:
        return Figure.from_mapping(data)
    except FigureError as e:
        raise FigureFileError(str(path), 1, 1, str(e)) from None


def builtin_names() -> list[str]:
    """Names of the shipped figures ("human", "stick")."""
    return sorted(p.name[: -len(".yaml")] for p in FIGURE_DIR.iterdir() if p.name.endswith(".yaml"))


@cache
def builtin_figure(name: str = "human") -> Figure:
    """One of the shipped figures, loaded once per process."""
    path = FIGURE_DIR.joinpath(f"{name}.yaml")
    if not path.is_file():
        raise FigureError(f"no built-in figure {name!r}; known: {', '.join(builtin_names())}")
    return load_figure(path)
