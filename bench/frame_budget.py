"""The budget of one frame of ``make demo`` (the bar scene to MP4, 640x480, wireframe), piece by
piece, each timed alone over the whole scene in the same rounds: ``python -m bench.frame_budget``.

Rows (ms a frame; ``_cpu`` the CPU time of this process with its llvmpipe threads, and of
ffmpeg; the wall time of each piece waits for the cores as much as it works on a shared
machine, so the CPU figures are the budget and the wall ones its price that day):

* ``budget_simulation_ms`` / ``_cpu``: ``Session(scene).frames`` alone, frame 0 to the end;
  ``budget_frame_state_copies_ms``: of that, ``World.snapshot`` (the copies into the frame
  state).
* ``budget_static_key_ms``, ``budget_scene_update_ms``, ``budget_cast_vertices_ms``: the
  renderer's per-frame Python before it draws (the static scene's key, the scene update with
  the cast's vertices, and the cast's vertices alone: ``_scene.write_cast``, what the update
  runs).
* ``budget_draw_ms_aa<n>`` / ``_cpu``: ``Renderer.render`` of every frame into one RGBA
  buffer, as the pipeline reads the MP4's pictures (all of the above, the lean pass or its
  kept plan, GL drawing and read-back); ``budget_floor_ms_aa<n>`` /
  ``_cpu``: the bare-OpenGL floor of the same frames (bench.render_floor);
  ``budget_readback_ms_aa<n>``: the read-back alone (the last picture read again from its
  framebuffer).
* ``budget_encoder_ms`` / ``_cpu``: ``Mp4Writer`` fed the scene's pictures (drawn
  beforehand as RGBA, every tenth frame repeated ten times), ffmpeg's CPU included.
* ``budget_pipeline_ms_aa<n>`` / ``_cpu``: ``render_scene`` to MP4 (what ``make demo``
  does, the renderer kept), and ``budget_pipeline_loop_ms_aa<n>``: the same with the
  simulation in the render loop's thread (``RenderOptions(simulate_on_thread=False)``);
  ``budget_thread_over_loop_aa<n>`` the median of the rounds' ratios, with ``_min``/``_max``.
"""

from __future__ import annotations

import resource
import tempfile
import time
from pathlib import Path
from statistics import median

import numpy as np

from bas.camera import default_camera
from bas.pipeline import MP4_CHANNELS, RenderOptions, render_scene, scene_floor_rect
from bas.scene import Session, load_scene

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "bar.yaml"
SIZE = (640, 480)
ROUNDS = 3
SAMPLES = (0, 4)


def _cpu() -> float:
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _timed(fn, frames: int) -> tuple[float, float]:
    """(wall, CPU) ms a frame of ``fn()``, which does ``frames`` frames' work."""
    cpu, t0 = _cpu(), time.perf_counter()
    fn()
    return (time.perf_counter() - t0) / frames * 1e3, (_cpu() - cpu) / frames * 1e3


def budget_rounds(rounds: int = ROUNDS) -> dict[str, list[float]]:
    """Every piece of the budget timed once a round; ``{row name: [value a round]}``."""
    import bas.simulate
    from bas.render import Mp4Writer, Renderer
    from bas.render import _scene as sc
    from bench.render_floor import FloorRun

    scene = load_scene(SCENE)
    states = list(Session(scene).frames(scene.spec.length))
    n = len(states)
    fallback = default_camera(scene_floor_rect(scene))
    cams = [scene.cameras.get(s.camera, fallback) for s in states]
    view = cams[0]
    r = Renderer(
        *SIZE,
        floor=scene_floor_rect(scene),
        background=scene.spec.render.background,
        reuse=False,
    )
    # RGBA, as render_scene reads the MP4's pictures (bas.pipeline.MP4_CHANNELS)
    buffer = np.empty((SIZE[1], SIZE[0], MP4_CHANNELS), np.uint8)
    floors = {}
    for k in SAMPLES:
        r.antialias = k
        floors[k] = FloorRun(r, states, view, k)
    r.antialias = 0
    pictures = [r.render(s, c, out=np.empty_like(buffer)) for s, c in zip(states[::10], cams[::10])]

    snapshot = bas.simulate.World.snapshot
    copies = [0.0]

    def timed_snapshot(self):
        t0 = time.perf_counter()
        try:
            return snapshot(self)
        finally:
            copies[0] += time.perf_counter() - t0

    def simulate():
        copies[0] = 0.0
        bas.simulate.World.snapshot = timed_snapshot
        try:
            for _ in Session(scene).frames(n):
                pass
        finally:
            bas.simulate.World.snapshot = snapshot

    def draw():
        for s, c in zip(states, cams):
            r.render(s, c, out=buffer)

    def readback():
        for _ in range(n):
            r._context.repeat(r._drawn, buffer)

    def key():
        for s in states:
            sc.static_key(s, "wireframe", r._floor)

    def update():
        for s, c in zip(states, cams):
            r._static.update(s, c, *SIZE)

    def cast():
        for s in states:
            sc.write_cast(s, r._static)

    out: dict[str, list[float]] = {}

    def add(name, wall_cpu, cpu=True):
        out.setdefault(name, []).append(wall_cpu[0])
        if cpu:
            out.setdefault(name + "_cpu", []).append(wall_cpu[1])

    with tempfile.TemporaryDirectory() as tmp:

        def encode():
            with Mp4Writer(Path(tmp) / "e.mp4", scene.spec.fps, SIZE, channels=MP4_CHANNELS) as w:
                for i in range(n):
                    w.write(pictures[i // 10])

        def pipeline(k, on_thread):
            opts = RenderOptions(
                out=Path(tmp) / "o.mp4", format="mp4", antialias=k, simulate_on_thread=on_thread
            )
            return lambda: render_scene(scene, opts, renderer=r)

        r._reuse = True
        for k in SAMPLES:  # warm
            pipeline(k, True)()
        for _ in range(rounds):
            add("budget_simulation_ms", _timed(simulate, n))
            out.setdefault("budget_frame_state_copies_ms", []).append(copies[0] / n * 1e3)
            add("budget_static_key_ms", _timed(key, n), cpu=False)
            add("budget_scene_update_ms", _timed(update, n), cpu=False)
            add("budget_cast_vertices_ms", _timed(cast, n), cpu=False)
            add("budget_encoder_ms", _timed(encode, n))
            for k in SAMPLES:
                r.antialias = k
                r._reuse = False
                add(f"budget_draw_ms_aa{k}", _timed(draw, n))
                add(f"budget_readback_ms_aa{k}", _timed(readback, n), cpu=False)
                r._reuse = True
                add(f"budget_floor_ms_aa{k}", _timed(floors[k].ms, n))  # one pass: n frames
                thread = _timed(pipeline(k, True), n)
                loop = _timed(pipeline(k, False), n)
                add(f"budget_pipeline_ms_aa{k}", thread)
                add(f"budget_pipeline_loop_ms_aa{k}", loop)
                out.setdefault(f"budget_thread_over_loop_aa{k}", []).append(thread[0] / loop[0])
    for f in floors.values():
        f.close()
    r.close()
    return out


def run() -> list[tuple[str, float, str]]:
    rows = []
    for name, values in budget_rounds().items():
        unit = "ratio" if "_over_" in name else "ms"
        rows.append((name, median(values), unit))
        if unit == "ratio":
            rows += [(name + "_min", min(values), unit), (name + "_max", max(values), unit)]
    return rows


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.3f} {unit}")
