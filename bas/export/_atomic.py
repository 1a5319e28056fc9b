"""Atomic file output: written under a hidden partial name, renamed into place when complete.

An interrupted or failed export leaves no file that looks complete, and never half of one
under the final name.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_file", "write_bytes_atomic"]


@contextmanager
def atomic_file(path: str | Path) -> Iterator[BinaryIO]:
    """Open ``.NAME.*.partial`` beside ``path`` for binary writing; on a clean exit it becomes
    ``path`` (mode 0644), on an exception it is removed."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            yield fh
        os.chmod(tmp, 0o644)  # mkstemp makes it 0600; an export is for others to read
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def write_bytes_atomic(path: str | Path, data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically; returns the path."""
    with atomic_file(path) as fh:
        fh.write(data)
    return Path(path)
