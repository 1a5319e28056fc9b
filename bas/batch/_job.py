"""A batch's jobs and their completion markers.

Every variant is one :class:`Job` (picklable: it travels to a pool worker or a Dask worker),
rendered into ``OUT/<variant>/``; the completion marker ``.complete.json`` is written there
last, atomically. :func:`is_complete` says whether a folder's marker matches its job (same
overrides and base scene digests, every output present with its recorded size).
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
import traceback
from dataclasses import dataclass
from pathlib import Path

from bas.batch.variants import Batch, Override, variant_digest

MARKER = ".complete.json"
TRACK = "track.npz"


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to render one variant (picklable; the base scene travels as
    text, its views and skill folders are read from ``base``'s folder on the worker)."""

    name: str
    index: int
    folder: str
    base: str
    base_text: str
    variants_file: str
    overrides: tuple[Override, ...]  # the file's render defaults first
    digest: str
    scene_digest: str
    platform: str | None = None
    simulation: str | None = None  # a stored simulation of its group (simulate once)


@dataclass
class VariantResult:
    name: str
    status: str  # "done", "skipped" or "failed"
    frames: int = 0
    seconds: float = 0.0
    error: str = ""
    traceback: str = ""  # for failures that are bugs rather than invalid input
    note: str = ""  # e.g. rendered again after a worker of its pool died


def failed(job: Job, exc: BaseException) -> VariantResult:
    """The result of a job that a worker could not run (it died on it, or it never arrived)."""
    return VariantResult(
        job.name,
        "failed",
        error=f"{type(exc).__name__}: {exc}",
        traceback="".join(traceback.format_exception(exc)),
    )


def jobs_for(batch: Batch, platform: str | None = None, antialias: int | None = None) -> list[Job]:
    """One job per variant. ``antialias`` (``bas-batch --antialias``), when given, sets
    ``render.antialias`` for every variant after its own overrides (it wins over the file's
    ``render:`` and matrix) and is part of each variant's digest."""
    scene_digest = hashlib.sha256(batch.base_text.encode("utf-8")).hexdigest()
    extra = (
        ()
        if antialias is None
        else (Override("--antialias", ("render", "antialias"), antialias, 0, 0, "command line"),)
    )
    return [
        Job(
            v.name,
            v.index,
            str(batch.out / v.name),
            str(batch.base),
            batch.base_text,
            str(batch.file),
            batch.defaults + v.overrides + extra,
            variant_digest(batch.defaults + extra, v),
            scene_digest,
            platform,
        )
        for v in batch.variants
    ]


# -- completion markers ------------------------------------------------------------------------


def _read_marker(folder: Path) -> dict | None:
    try:
        return json.loads((folder / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def is_complete(job: Job) -> dict | None:
    """The marker of ``job``'s folder if its outputs are complete and current, else None."""
    folder = Path(job.folder)
    m = _read_marker(folder)
    if (
        not isinstance(m, dict)
        or m.get("overrides_sha256") != job.digest
        or m.get("scene_sha256") != job.scene_digest
    ):
        return None
    try:
        for rel, size in m["outputs"].items():
            if (folder / rel).stat().st_size != size:
                return None
        if m["format"] == "png" and len(list(folder.glob("frame_*.png"))) != m["frames"]:
            return None
    except (OSError, KeyError, TypeError, AttributeError):
        return None
    return m


def write_json(path: Path, data: dict) -> None:
    """Atomically: a hidden temporary file in the same folder renamed into place."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=2)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
