"""Core figures: microseconds per actor per frame, with a skill running on every actor."""

from __future__ import annotations

import time

from bas.defaults import default_world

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


def run() -> list[tuple[str, float, str]]:
    return [
        ("core_us_per_actor_frame_1", us_per_actor_frame(1, 400), "us"),
        ("core_us_per_actor_frame_100", us_per_actor_frame(100, 100), "us"),
    ]


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.3f} {unit}")
