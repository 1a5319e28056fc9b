"""Core figures: microseconds per actor per frame, with a skill running on every actor.

``fk_floor_us_per_actor_frame_100``: the kinematics floor, what the frame's forward kinematics
costs in batched numpy for 100 actors of the human figure (every limb): each frame's angles
(degrees, changing every frame) to each limb's rotation (composed in its own order, one batch
per order), to local transforms (joint offset and rotation), to world transforms level by level
of the tree (one batched matrix product per level), and the limbs' tips. No skills, no
motion structure, no frame state. ``core_over_fk_floor_ratio``: ``core_us_per_actor_frame_100``
over it, timed in turns in the same run (the best of each): what the core spends beyond the
arithmetic that the pose itself needs.
"""

from __future__ import annotations

import time

import numpy as np

from bas import geometry as g
from bas.defaults import default_world
from bas.figures import builtin_figure

SKILLS = ("wave", "nod", "bow", "look_around", "shrug", "wave_hand", "raise_right_arm")


def us_per_actor_frame(n_actors: int, frames: int = 200, repeats: int = 3) -> float:
    best = float("inf")
    for _ in range(repeats):
        w = default_world(25)
        for i in range(n_actors):
            w.create_actor(f"a{i}", position=(i % 10, i // 10))
        t0 = time.perf_counter()
        for f in range(frames):
            for i in range(n_actors):  # keep a skill running on every actor
                a = w.cast.actors[f"a{i}"]
                if a.motion.is_idle():
                    w.run_skill(a.name, SKILLS[(i + f) % len(SKILLS)])
            w.step()
        best = min(best, (time.perf_counter() - t0) / (frames * n_actors) * 1e6)
    return best


def fk_floor_us_per_actor_frame(n_actors: int = 100, frames: int = 100) -> float:
    """One pass of the batched-numpy kinematics floor (see the module), us per actor-frame."""
    fig = builtin_figure("human")
    L = len(fig.names)
    rng = np.random.default_rng(0)
    base = rng.uniform(-30.0, 30.0, (n_actors, L, 3)) * fig.has_dof
    place = np.repeat(np.eye(4)[None], n_actors, axis=0)
    place[:, 0, 3] = np.arange(n_actors) % 10
    place[:, 2, 3] = np.arange(n_actors) // 10
    offsets, tips = fig.offsets, fig.tips
    t0 = time.perf_counter()
    for f in range(frames):
        t = np.radians(base * np.cos(0.1 * f))
        c, s = np.cos(t), np.sin(t)
        rot = np.empty((n_actors, L, 3, 3))
        for order, limbs in fig.order_groups:
            r = None
            for axis in order:
                m = g.rotations3_from_cos_sin(axis, c[:, limbs, axis], s[:, limbs, axis])
                r = m if r is None else r @ m
            rot[:, limbs] = r
        local = np.zeros((n_actors, L, 4, 4))
        local[..., :3, :3] = rot
        local[..., :3, 3] = offsets
        local[..., 3, 3] = 1.0
        world = np.empty_like(local)
        world[:, fig.levels[0]] = place[:, None] @ local[:, fig.levels[0]]
        for level in fig.levels[1:]:
            world[:, level] = world[:, fig.parents[level]] @ local[:, level]
        _tip = np.einsum("alij,lj->ali", world[..., :3, :3], tips) + world[..., :3, 3]
    return (time.perf_counter() - t0) / (frames * n_actors) * 1e6


def run() -> list[tuple[str, float, str]]:
    core = floor = float("inf")
    for _ in range(3):  # in turns: load from other processes hits both alike
        core = min(core, us_per_actor_frame(100, 100, repeats=1))
        floor = min(floor, fk_floor_us_per_actor_frame(100, 100))
    return [
        ("core_us_per_actor_frame_1", us_per_actor_frame(1, 400), "us"),
        ("core_us_per_actor_frame_100", core, "us"),
        ("fk_floor_us_per_actor_frame_100", floor, "us"),
        ("core_over_fk_floor_ratio", core / floor, "ratio"),
    ]


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.3f} {unit}")
