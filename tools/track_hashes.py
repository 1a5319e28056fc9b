"""Hashes of the crowd suite's pose tracks, to check that a change to the simulation's cost leaves
every track the same to the bit (issues 17 and 22).

For each scenario named (default: ``circle_16 lane_10 door_20 room_30 lane_25:150``), the
walks of ``tools/crowd_suite.py`` are run and every actor's ``limb2world`` (L, 4, 4) float64
of every frame, actors in name order, goes into one SHA-256; a scenario runs until every walk
has ended and nobody is making way any more, or for the frames given after a colon
(``lane_25:150``: its first 150 frames). One line per scenario::

    NAME FRAMES HASH SECONDS

    .venv/bin/python tools/track_hashes.py [NAME[:FRAMES] ...]

``BAS_ROOT=/path/to/checkout`` hashes that checkout's tracks (run it there and here, then
``diff`` the first three columns).
"""

from __future__ import annotations

import hashlib
import importlib.util
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = os.path.abspath(os.environ.get("BAS_ROOT", str(Path(__file__).resolve().parents[1])))
DEFAULT = ("circle_16", "lane_10", "door_20", "room_30", "lane_25:150")


def _suite():
    """tools/crowd_suite.py of ``ROOT`` (which measures ``ROOT``'s ``bas``)."""
    os.environ["BAS_ROOT"] = ROOT
    path = Path(ROOT) / "tools" / "crowd_suite.py"
    spec = importlib.util.spec_from_file_location("crowd_suite", path)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("crowd_suite", mod)  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def track_hash(cs, name: str, frames: int | None = None) -> tuple[int, str]:
    """(frames run, hex SHA-256 of every actor's limb2world in every frame) of scenario
    ``name``, for ``frames`` frames or (None) until every walk has ended."""
    sc = cs.scenario(name)
    world = cs.build(sc)
    moves = [(n, f"{g[0]:.4f},{g[1]:.4f}") for n, _, _, g in sc.walkers]
    procs = {m.invocation.process for m in cs.walk_crowd(world, moves)}
    ended: set = set()
    world.listeners.append(lambda c: ended.add(c.process))
    clock = frames if frames is not None else cs.clock_of(world)
    h = hashlib.sha256()
    f = 0
    for f in range(1, clock + 1):  # noqa: B007 (the frames it took)
        state = world.step()
        for n in sorted(state.actors):
            h.update(np.ascontiguousarray(state.actors[n].limb2world).tobytes())
        if (
            frames is None
            and procs <= ended
            and all(a.motion.is_idle() for a in world.cast.actors.values())
        ):
            break
    return f, h.hexdigest()[:16]


def main(argv) -> None:
    cs = _suite()
    for arg in argv or DEFAULT:
        name, _, frames = arg.partition(":")
        t0 = time.perf_counter()
        n, digest = track_hash(cs, name, int(frames) if frames else None)
        print(f"{name} {n} {digest} {time.perf_counter() - t0:.1f}s", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
