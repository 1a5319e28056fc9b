"""Seeded checks of walk_to (docs/walking.md, "Measured with seeded random rooms"):

* random rooms: 3-7 tables and rotated boxes scattered round the line from the origin to a goal
  8 m away in a random direction, a random start heading; one walker;
* circle swaps: 2-4 actors on a circle of 3 m walking to the opposite side at once.

Prints how many arrived, the worst final error, the least room the body kept from the props
grown by its radius, the least distance between two bodies, and the mean frames a walk took.

    .venv/bin/python tools/walk_check.py [ROOMS [SWAPS]]      (default 300 120)

``BAS_ROOT=/path/to/another/checkout`` measures that checkout's ``bas`` instead (a before/after
comparison; the checkout must have ``bas/skills/walking/_obstacles.py``, i.e. be of 2026-12-14
or later: the clearance measure is the walker's own).
"""

import math
import os
import sys

ROOT = os.environ.get("BAS_ROOT", os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.abspath(ROOT))

import numpy as np  # noqa: E402

from bas.defaults import default_world  # noqa: E402
from bas.figures import builtin_figure  # noqa: E402
from bas.skills.walking import prop_obstacles  # noqa: E402
from bas.skills.walking._obstacles import _Clearance  # noqa: E402

SEED = 7
FIG = builtin_figure("human")


def _run(world, commands, max_frames=3000):
    got = []
    world.listeners.append(got.append)
    procs = {world.run_skill(a, s, *args).process for a, s, *args in commands}
    paths = {a: [] for a, *_ in commands}
    frames = 0
    for frames in range(max_frames):  # noqa: B007 (returned: the frames it took)
        if procs <= {c.process for c in got}:
            break
        world.step()
        for a, p in paths.items():
            p.append(world.cast.actors[a].position().copy())
    done = {c.actor: c for c in got if c.process in procs}
    return done, {a: np.array(p) for a, p in paths.items()}, frames


def rooms(n, rng):
    arrived, errors, frames, room, tried, failures = 0, [], [], math.inf, 0, []
    for k in range(n):
        world = default_world(25, {"human": FIG})
        start, a = np.zeros(2), rng.uniform(0, 2 * np.pi)
        goal = start + 8.0 * np.array([math.cos(a), math.sin(a)])
        for j in range(rng.integers(3, 8)):
            c = start + rng.uniform(0.2, 0.8) * (goal - start) + rng.normal(0, 0.8, 2)
            if rng.random() < 0.5:
                s = rng.uniform(0.4, 1.2)
                world.cast.create_prop(f"t{j}", "table", (s, 0.75, s), position=tuple(c))
            else:
                world.cast.create_prop(
                    f"b{j}",
                    "box",
                    (rng.uniform(0.5, 2.0), 0.8, rng.uniform(0.3, 1.0)),
                    position=tuple(c),
                    facing_deg=float(rng.uniform(0, 180)),
                )
        grown = [o.grown(FIG.radius) for o in prop_obstacles(world)]
        if any(o.contains(tuple(start)) or o.contains(tuple(goal)) for o in grown):
            continue  # no room to stand at the start or the goal
        tried += 1
        world.create_actor("ann", position=tuple(start), facing_deg=float(rng.uniform(-180, 180)))
        done, paths, f = _run(world, [("ann", "walk_to", f"{goal[0]:.4f},{goal[1]:.4f}")])
        c = done.get("ann")
        if c is not None and c.ok:
            arrived += 1
            errors.append(float(np.hypot(*(paths["ann"][-1] - goal))))
            frames.append(f)
        else:
            failures.append((k, None if c is None else c.reason))
        room = min(room, float(_Clearance(grown)(paths["ann"]).min()))
    if not tried:
        return
    print(
        f"rooms: {arrived}/{tried} arrived, worst error {max(errors, default=0):.3f} m, least "
        f"room {room * 1000:.1f} mm, mean {np.mean(frames):.1f} frames a walk"
    )
    for f in failures[:5]:
        print("  failed:", f)


def swaps(n, rng):
    arrived, least, frames = 0, math.inf, []
    for k in range(n):
        world, count = default_world(25, {"human": FIG}), 2 + k % 3
        phase, commands = rng.uniform(0, 2 * np.pi), []
        for i in range(count):
            a = phase + 2 * np.pi * i / count
            p = 3.0 * np.array([math.cos(a), math.sin(a)])
            world.create_actor(
                f"a{i}", position=tuple(p), facing_deg=math.degrees(math.atan2(p[1], -p[0]))
            )
            commands.append((f"a{i}", "walk_to", f"{-p[0]:.4f},{-p[1]:.4f}"))
        done, paths, f = _run(world, commands)
        if len(done) == count and all(c.ok for c in done.values()):
            arrived += 1
            frames.append(f)
        names = list(paths)
        least = min(
            [least]
            + [
                float(np.hypot(*(paths[a] - paths[b]).T).min())
                for i, a in enumerate(names)
                for b in names[i + 1 :]
            ]
        )
    if not n:
        return
    print(
        f"swaps: {arrived}/{n} scenes all arrived, bodies never closer than {least:.3f} m, "
        f"mean {np.mean(frames):.1f} frames a scene"
    )


if __name__ == "__main__":
    n_rooms = int(sys.argv[1]) if len(sys.argv) > 1 else 300
    n_swaps = int(sys.argv[2]) if len(sys.argv) > 2 else 120
    rng = np.random.default_rng(SEED)
    rooms(n_rooms, rng)
    swaps(n_swaps, rng)
