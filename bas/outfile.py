"""Atomic file output: written under a hidden partial name, renamed into place when complete;
the one writer of bas's output files (the exporters' and the frame writers').

An interrupted or failed export leaves no file that looks complete, and never half of one
under the final name; nor the folders it created for it (:func:`make_parents`,
:func:`remove_created`). Files and folders are created with the user's umask.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

__all__ = [
    "atomic_file",
    "write_bytes_atomic",
    "make_parents",
    "remove_created",
    "file_mode",
    "folder_mode",
]


def _umask() -> int:
    """The process's umask (read by setting it and setting it back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def file_mode() -> int:
    """The mode a new file gets under the user's umask (0644 under umask 022)."""
    return 0o666 & ~_umask()


def folder_mode() -> int:
    """The mode a new folder gets under the user's umask (0755 under umask 022)."""
    return 0o777 & ~_umask()


def make_parents(path: str | Path) -> list[Path]:
    """Create the missing folders above ``path``; return them, outermost first, for
    :func:`remove_created` to take away if the output fails.

    Raises
    ------
    OSError
        As :meth:`pathlib.Path.mkdir`, with ``filename`` the output ``path`` (the folders
        created before the failure are removed).
    """
    missing = []
    p = Path(path).parent
    while not p.exists() and p != p.parent:
        missing.append(p)
        p = p.parent
    missing.reverse()
    made: list[Path] = []
    try:
        for d in missing:
            try:
                d.mkdir()
            except FileExistsError:
                continue
            made.append(d)
    except OSError as exc:
        remove_created(made)
        raise OSError(exc.errno, exc.strerror or str(exc), str(path)) from exc
    except BaseException:
        remove_created(made)
        raise
    return made


def remove_created(folders: list[Path]) -> None:
    """Remove the folders :func:`make_parents` created, innermost first, if they are empty."""
    for d in reversed(folders):
        try:
            d.rmdir()
        except OSError:
            pass


@contextmanager
def atomic_file(path: str | Path) -> Iterator[BinaryIO]:
    """Open ``.NAME.*.partial`` beside ``path`` for binary writing; on a clean exit it becomes
    ``path`` (mode 0666 less the umask), on an exception it is removed, with the folders
    created for it."""
    path = Path(path)
    made = make_parents(path)
    try:
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    except BaseException:
        remove_created(made)
        raise
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
        os.chmod(tmp, file_mode())  # mkstemp makes it 0600; an export is for others to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        remove_created(made)
        raise


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_file(path) as fh:
        fh.write(data)
    return Path(path)
