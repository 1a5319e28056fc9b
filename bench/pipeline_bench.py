"""Rendering figures of the whole pipeline on a shipped scene, at 640x480.

* ``render_ms_per_frame_640x480_wireframe`` / ``_shaded``: drawing and reading back one frame
  of the shipped scene (``Renderer.render``, first 100 frames), best pass of several.
* ``render_overhead_ratio``: the whole pipeline per frame (simulation from frame 0, drawing,
  read-back, MP4 encoding: ``render_scene`` to MP4, wireframe, the first 250 frames = 10 s
  through the scene's first camera) over pyrender's own time to render and read back the same
  geometry as an already built static scene (goal <= 1.25). The two are timed in turns, in one
  renderer, best of several passes, so load from other processes hits them alike. 250 frames,
  because a file's fixed cost (ffmpeg and x264 starting, the last frames' encoding and the
  MP4 index: ~40 ms a file) is a cost per render, not per frame.
* ``render_scaling_50_over_1``: time per frame (simulation + drawing) with 50 actors each
  running a skill over the time with 1 (goal <= 3).
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from bench.core_bench import SKILLS
from bas.camera import default_camera
from bas.pipeline import RenderOptions, render_scene, scene_floor_rect
from bas.scene import Session, load_scene

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "bar.yaml"
FALLBACK = Path(__file__).resolve().parents[1] / "scenes" / "greetings.yaml"
SIZE = (640, 480)
FRAMES = 100
PIPELINE_FRAMES = 250
REPEATS = 3
PIPELINE_REPEATS = 5


def _scene():
    return load_scene(SCENE if SCENE.exists() else FALLBACK)


def _camera(scene, state):
    return scene.cameras.get(state.camera) or default_camera(scene_floor_rect(scene))


def draw_ms(scene, states, style: str) -> float:
    from bas.render import Renderer

    r = Renderer(*SIZE, style=style, floor=scene_floor_rect(scene))
    r.render(states[0], _camera(scene, states[0]))
    best = float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for s in states:
            r.render(s, _camera(scene, s))
        best = min(best, (time.perf_counter() - t0) / len(states) * 1e3)
    r.close()
    return best


def pipeline_and_baseline_ms(scene, frames: int) -> tuple[float, float]:
    """(whole pipeline, pyrender alone) ms per frame over the first ``frames`` frames.

    The pipeline is ``render_scene`` to MP4 with one renderer kept, as a batch worker keeps it,
    through the camera of frame 0 (so the baseline's view is the same all along). The baseline
    is pyrender rendering and reading back that renderer's scene as it stands after the pass:
    static decor and props, the camera, the cast of the last frame, all uploaded."""
    from bas.render import Renderer

    first = next(iter(Session(scene).frames(1)))
    camera = first.camera if first.camera in scene.cameras else None
    r = Renderer(*SIZE, style="wireframe", floor=scene_floor_rect(scene),
                 background=scene.spec.render.background)
    flags = r._scene_module.pyrender.RenderFlags.FLAT
    full = base = float("inf")
    with tempfile.TemporaryDirectory() as tmp:
        opts = RenderOptions(out=Path(tmp) / "o.mp4", format="mp4", size=SIZE, camera=camera,
                             frames=slice(0, frames))
        render_scene(scene, opts, renderer=r)  # warm: shaders, static scene, buffers
        for _ in range(PIPELINE_REPEATS):
            res = render_scene(scene, opts, renderer=r)
            full = min(full, res.seconds / res.frames * 1e3)
            static, ctx = r._static.scene, r._context
            t0 = time.perf_counter()
            for _ in range(frames):
                ctx.render(static, *SIZE, flags)
            base = min(base, (time.perf_counter() - t0) / frames * 1e3)
    r.close()
    return full, base


def scaling(n_actors: int, frames: int = 60) -> float:
    from bas.render import Renderer
    from bas.simulate import World

    w = World(fps=25)
    for i in range(n_actors):
        w.create_actor(f"a{i}", position=(i % 10 - 4.5, i // 10 - 2.0))
    r = Renderer(*SIZE, style="wireframe", floor=(-6.0, -4.0, 6.0, 4.0))
    cam = default_camera((-6.0, -4.0, 6.0, 4.0))
    best = float("inf")
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for f in range(frames):
            for i, a in enumerate(w.cast.actors.values()):
                if a.motion.is_idle():
                    w.run_skill(a.name, SKILLS[(i + f) % len(SKILLS)])
            r.render(w.step(), cam)
        best = min(best, (time.perf_counter() - t0) / frames * 1e3)
    r.close()
    return best


def run() -> list[tuple[str, float, str]]:
    scene = _scene()
    n = min(FRAMES, scene.spec.length)
    states = list(Session(scene).frames(n))
    rows = [(f"render_ms_per_frame_640x480_{style}", draw_ms(scene, states, style), "ms")
            for style in ("wireframe", "shaded")]
    full, base = pipeline_and_baseline_ms(scene, min(PIPELINE_FRAMES, scene.spec.length))
    rows.append(("render_pipeline_ms_per_frame_640x480_wireframe", full, "ms"))
    rows.append(("pyrender_baseline_ms_640x480_wireframe", base, "ms"))
    rows.append(("render_overhead_ratio", full / base, "ratio"))
    one, fifty = scaling(1), scaling(50)
    rows.append(("render_scaling_50_over_1", fifty / one, "ratio"))
    return rows


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.3f} {unit}")
