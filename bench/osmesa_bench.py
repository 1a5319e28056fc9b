"""The two OpenGL back ends side by side: drawing the shipped scene on OSMesa and on EGL.

* ``render_ms_per_frame_640x480_wireframe_osmesa``: ``Renderer.render`` (drawing and reading
  back one frame) of the bar scene's first ``FRAMES`` frames at 640x480, wireframe, on OSMesa
  (Mesa's software rasteriser drawing into client memory, no EGL), best of
  ``pipeline_bench.REPEATS`` passes: :func:`bench.pipeline_bench.draw_ms`, the function behind
  ``render_ms_per_frame_640x480_wireframe`` (EGL).
* ``render_ms_per_frame_640x480_wireframe_egl_same_run`` and ``render_osmesa_over_egl_ratio``:
  the same on EGL, timed in the same run, so the ratio compares like with like.

PyOpenGL loads one platform per process, so each back end is timed in a process of its own
(the scene is simulated in each). Without libOSMesa the OSMesa figure is not printed and the
reason goes to stderr (``make system-deps`` installs it).
"""

from __future__ import annotations

import os
import subprocess
import sys

FRAMES = 20

_CODE = """
from bench.pipeline_bench import _scene, draw_ms
from bas.scene import Session
scene = _scene()
states = list(Session(scene).frames({frames}))
print("MS", draw_ms(scene, states, "wireframe"))
"""


def _draw_ms(platform: str) -> float | None:
    env = dict(os.environ, PYOPENGL_PLATFORM=platform)
    done = subprocess.run(
        [sys.executable, "-c", _CODE.format(frames=FRAMES)],
        capture_output=True,
        text=True,
        env=env,
        timeout=600,
    )
    lines = [line for line in done.stdout.splitlines() if line.startswith("MS ")]
    if done.returncode != 0 or not lines:
        reason = (done.stderr.strip().splitlines() or ["no output"])[-1]
        print(f"osmesa_bench: {platform}: {reason}", file=sys.stderr)
        return None
    return float(lines[-1].split()[1])


def run() -> list[tuple[str, float, str]]:
    rows = []
    osmesa, egl = _draw_ms("osmesa"), _draw_ms("egl")
    if osmesa is not None:
        rows.append(("render_ms_per_frame_640x480_wireframe_osmesa", osmesa, "ms"))
    if egl is not None:
        rows.append(("render_ms_per_frame_640x480_wireframe_egl_same_run", egl, "ms"))
    if osmesa is not None and egl is not None:
        rows.append(("render_osmesa_over_egl_ratio", osmesa / egl, "x"))
    return rows


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.4g} {unit}")
