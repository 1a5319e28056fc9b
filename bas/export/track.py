"""The pose track: every frame's limb and prop transforms in one ``.npz`` file.

Keys (other tools and the tests read exactly these):

* ``fps`` scalar int, ``frames`` (F,) int
* per actor NAME: ``actor/NAME/limbs`` (L,) str; ``actor/NAME/world`` (F, L, 4, 4) float64;
  ``actor/NAME/tip`` (F, L, 3) float64; ``actor/NAME/fixed`` (F, L) bool;
  ``actor/NAME/angles`` (F, L, 3) float64, degrees, X/Y/Z (0 where a limb lacks that DOF)
* per prop NAME: ``prop/NAME/world`` (F, 4, 4) float64; ``prop/NAME/held_by`` (F,) str
  (``"actor/limb"`` while held, ``""`` when free)

An actor or prop that does not exist at a frame (created later, removed earlier) has NaN
transforms, tips and angles there, ``fixed`` False and ``held_by`` "".
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np

from bas.outfile import atomic_file
from bas.state import FrameState

__all__ = ["PoseTrack", "write_track", "read_track"]


class PoseTrack:
    """Collects frame states; :meth:`write` stores them as the pose track."""

    def __init__(self, fps: int):
        self.fps = int(fps)
        self.frames: list[int] = []
        self._actors: dict[str, dict] = {}
        self._props: dict[str, dict] = {}

    def add(self, state: FrameState) -> None:
        k = len(self.frames)
        self.frames.append(state.frame)
        for name, a in state.actors.items():
            rec = self._actors.setdefault(name, {"limbs": a.limbs, "rows": {}})
            rec["rows"][k] = (a.limb2world, a.tip, a.fixed, a.angles)
        for name, p in state.props.items():
            self._props.setdefault(name, {})[k] = (p.prop2world, p.held_by)

    def arrays(self) -> dict[str, np.ndarray]:
        """The track as the mapping of arrays written to the file."""
        F = len(self.frames)
        out: dict[str, np.ndarray] = {
            "fps": np.array(self.fps, dtype=np.int64),
            "frames": np.array(self.frames, dtype=np.int64),
        }
        for name, rec in self._actors.items():
            L = len(rec["limbs"])
            world = np.full((F, L, 4, 4), np.nan)
            tip = np.full((F, L, 3), np.nan)
            fixed = np.zeros((F, L), dtype=bool)
            angles = np.full((F, L, 3), np.nan)
            for k, (w, t, f, a) in rec["rows"].items():
                world[k], tip[k], fixed[k], angles[k] = w, t, f, a
            key = f"actor/{name}/"
            out[key + "limbs"] = np.array(rec["limbs"], dtype=str)
            out[key + "world"], out[key + "tip"] = world, tip
            out[key + "fixed"], out[key + "angles"] = fixed, angles
        for name, rows in self._props.items():
            world = np.full((F, 4, 4), np.nan)
            held = np.full(F, "", dtype=object)
            for k, (w, h) in rows.items():
                world[k], held[k] = w, h
            out[f"prop/{name}/world"] = world
            out[f"prop/{name}/held_by"] = held.astype(str)
        return out

    def write(self, path: str | Path) -> Path:
        """Write the ``.npz`` atomically (a hidden partial file renamed into place)."""
        return write_track(path, self.arrays())


def write_track(path: str | Path, arrays: dict[str, np.ndarray]) -> Path:
    """Write arrays as an ``.npz`` atomically (a hidden partial file renamed into place).

    The file is byte-for-byte reproducible: the same arrays give the same bytes whatever the
    time or the machine (``np.savez_compressed`` stamps every member with the current time,
    so the members are written here with a fixed date), which lets a batch compare the tracks
    of two runs as files.
    """
    path = Path(path)
    with atomic_file(path) as fh, zipfile.ZipFile(fh, "w", zipfile.ZIP_DEFLATED) as z:
        for key, value in arrays.items():
            info = zipfile.ZipInfo(f"{key}.npy", date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            buf = io.BytesIO()
            np.lib.format.write_array(buf, np.asanyarray(value), allow_pickle=False)
            z.writestr(info, buf.getvalue())
    return path


def read_track(path: str | Path) -> dict[str, np.ndarray]:
    """Load a pose track into a plain dict of arrays."""
    with np.load(path, allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


def track_from_states(states: Iterable[FrameState], fps: int) -> PoseTrack:
    t = PoseTrack(fps)
    for s in states:
        t.add(s)
    return t
