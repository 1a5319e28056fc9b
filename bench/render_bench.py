"""Render figures at 640x480: ms per frame per style, scaling with the cast, update overhead.

``run(frames_factory)`` returns ``(name, value, unit)`` rows; ``frames_factory(n_actors)``
returns a list of FrameState (the lead wires it to the simulation; ``synthetic_frames`` stands
in for standalone runs: ``python -m bench.render_bench``).

Figures (names as the issues use them):

* ``render_ms_per_frame_640x480_wireframe`` / ``_shaded``: ``Renderer.render`` (static scene
  kept, props posed, cast vertices rewritten, colour read back) with 10 actors;
  ``..._<n>`` for 1, 10, 50.
* ``render_scaling_50_over_1``: wireframe time per frame with 50 actors over 1 (goal <= 3).
* ``render_draw_overhead_ratio_<style>``: ``Renderer.render`` over :func:`static_redraw_ms`,
  pyrender alone drawing the same frames already built, 10 actors: what the scene updates add.
  (The goal's ``render_overhead_ratio``, the whole pipeline with simulation and MP4 encoding,
  is ``bench/pipeline_bench.py``'s.)
"""

from __future__ import annotations

import time
from types import MappingProxyType

import numpy as np

from bas import geometry as g
from bas.camera import Camera, default_camera
from bas.render.synthetic import STAND, stick_actor, swung
from bas.state import ActorState, AreaState, FrameState, PropState

WIDTH, HEIGHT = 640, 480
N_FRAMES = 30
REPEATS = 4
COUNTS = (1, 10, 50)


def _actor(i: int, t: float, position, heading_deg: float) -> ActorState:
    """A figure swinging its legs and arms (rotation about the hip / shoulder height)."""
    hue = (i * 0.61803) % 1.0
    colour = tuple(float(0.25 + 0.6 * abs(np.sin(np.pi * (hue + k / 3)))) for k in range(3))
    return stick_actor(f"actor{i}", colour, position, heading_deg, swung(STAND, 25 * np.sin(t)))


def synthetic_frames(n_actors: int, n_frames: int = N_FRAMES) -> list[FrameState]:
    """A bar: actors in a grid walking in place around a table, chairs, a counter, glasses
    (one held by actor0's right hand), two areas."""
    props = {
        "counter": PropState(
            "counter",
            "counter",
            (3.0, 1.1, 0.6),
            (0.45, 0.3, 0.2),
            g.translation((0.0, 0.0, -4.0)),
            shape="rect",
        ),
        "table": PropState(
            "table",
            "table",
            (1.2, 0.75, 0.8),
            (0.55, 0.35, 0.18),
            g.translation((2.0, 0.0, 2.0)),
            shape="rect",
        ),
        "chair": PropState(
            "chair",
            "chair",
            (0.45, 0.9, 0.45),
            (0.4, 0.3, 0.15),
            g.translation((3.0, 0.0, 2.0)) @ g.rotation_y(180.0),
        ),
        "stool": PropState(
            "stool", "stool", (0.35, 0.7, 0.35), (0.3, 0.3, 0.3), g.translation((0.5, 0.0, -3.2))
        ),
        "door": PropState(
            "door", "door", (0.05, 2.0, 0.9), (0.5, 0.4, 0.3), g.translation((-5.0, 0.0, 0.0))
        ),
        "glass": PropState(
            "glass", "glass", (0.08, 0.14, 0.08), (0.3, 0.6, 0.9), g.translation((2.0, 0.75, 2.0))
        ),
    }
    areas = (
        AreaState("bar", (0.9, 0.75, 0.3), (-2.0, -5.0, 2.0, -3.0)),
        AreaState("dance", (0.5, 0.8, 0.9), (-4.0, -2.0, 0.0, 2.0)),
    )
    side = max(1, int(np.ceil(np.sqrt(n_actors))))
    frames = []
    for f in range(n_frames):
        t = 2 * np.pi * f / 25.0
        actors = {}
        for i in range(n_actors):
            pos = (-4.0 + 8.0 * (i % side) / side, 0.0, -2.5 + 5.0 * (i // side) / side)
            a = _actor(i, t + i, pos, 10.0 * i)
            actors[a.name] = a
        frame_props = dict(props)
        if n_actors:
            hand = actors["actor0"].limb("hand_r")
            frame_props["glass"] = PropState(
                "glass", "glass", (0.08, 0.14, 0.08), (0.3, 0.6, 0.9), hand, held_by="actor0/hand_r"
            )
        frames.append(
            FrameState(
                frame=f,
                fps=25,
                actors=MappingProxyType(actors),
                props=MappingProxyType(frame_props),
                areas=areas,
            )
        )
    return frames


def bench_camera() -> Camera:
    return default_camera((-5.0, -5.0, 5.0, 5.0))


def _pass_ms(fn, frames) -> float:
    t0 = time.perf_counter()
    for frame in frames:
        fn(frame)
    return (time.perf_counter() - t0) / len(frames) * 1e3


def render_ms(
    frames_by_count: dict, style: str, camera: Camera | None = None, repeats: int = REPEATS
) -> dict:
    """Full pipeline, ``Renderer.render`` per frame at 640x480: {n_actors: best ms per frame}.

    The counts are timed in turns within each repeat, so that load from other processes on a
    shared machine hits them alike; the best of ``repeats`` passes is kept.
    """
    from bas.render import Renderer

    camera = camera or bench_camera()
    best = {n: float("inf") for n in frames_by_count}
    with Renderer(WIDTH, HEIGHT, style=style, reuse=False) as r:  # every frame drawn
        for frames in frames_by_count.values():
            r.render(frames[0], camera)
        for _ in range(repeats):
            for n, frames in frames_by_count.items():
                best[n] = min(best[n], _pass_ms(lambda fr: r.render(fr, camera), frames))
    return best


def static_redraw_ms(renderer, frames, camera: Camera) -> float:
    """pyrender's own time to draw and read back ``frames`` (FrameState) as already built
    static scenes, ms per frame: each frame is drawn once untimed through ``renderer`` (the
    scene now holds that frame's geometry, uploaded), then drawn and read back again by
    pyrender alone, timed. The read-back is the renderer's colour-only one (stock
    ``OffscreenRenderer.render`` also reads and linearises depth: slower)."""
    ctx = renderer._context
    flags = renderer._scene_module.pyrender.RenderFlags.FLAT  # both styles (shaded: baked)
    total = 0.0
    for frame in frames:
        renderer.render(frame, camera)
        t0 = time.perf_counter()
        ctx.render(renderer._static.scene, renderer.width, renderer.height, flags)
        total += time.perf_counter() - t0
    return total / len(frames) * 1e3


def draw_and_baseline_ms(
    frames, style: str = "wireframe", camera: Camera | None = None, repeats: int = REPEATS
) -> tuple[float, float]:
    """(``Renderer.render`` per frame, :func:`static_redraw_ms` of the same frames) ms per
    frame, timed in turns in one renderer: what the scene updates add to pyrender's draw."""
    from bas.render import Renderer

    camera = camera or bench_camera()
    with Renderer(WIDTH, HEIGHT, style=style, reuse=False) as r:  # every frame drawn
        r.render(frames[0], camera)
        full = base = float("inf")
        for _ in range(repeats):
            full = min(full, _pass_ms(lambda fr: r.render(fr, camera), frames))
            base = min(base, static_redraw_ms(r, frames, camera))
    return full, base


def run(frames_factory=None) -> list[tuple[str, float, str]]:
    """All figures; ``frames_factory(n_actors) -> list[FrameState]`` (default synthetic)."""
    frames_factory = frames_factory or synthetic_frames
    by_count = {n: frames_factory(n) for n in COUNTS}
    rows = []
    for style in ("wireframe", "shaded"):
        ms = render_ms(by_count, style)
        rows += [(f"render_ms_per_frame_640x480_{style}_{n}", ms[n], "ms") for n in COUNTS]
        rows.append((f"render_ms_per_frame_640x480_{style}", ms[10], "ms"))
        if style == "wireframe":
            rows.append(("render_scaling_50_over_1", ms[50] / ms[1], "x"))
        full, base = draw_and_baseline_ms(by_count[10], style)
        rows.append((f"pyrender_baseline_ms_640x480_{style}", base, "ms"))
        rows.append((f"render_draw_overhead_ratio_{style}", full / base, "x"))
    return rows


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.3f} {unit}", flush=True)
