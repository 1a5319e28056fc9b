"""Render one variant: :func:`run_variant`, what every runner (in-process, the local pool,
Dask) runs for each job.

It renders into ``job.folder`` the frames (PNG files there, or ``<variant>.mp4``), the pose
track ``track.npz`` and, last, the completion marker (:mod:`bas.batch._job`); it removes the
marker first, so a partial output has none and is rendered again. It never raises for a bad
variant: the result says ``failed`` with the message (and the traceback for anything that is
not a SceneError), so one bad variant does not stop the others.

One renderer per process: the renderers are kept in a module-level cache (one per style,
background, floor and platform, all sharing the process's single GL context, never deleted),
so a pool worker or a Dask worker process builds its GL context once and reuses it for every
job; the jobs of one process take turns on a lock.
"""

from __future__ import annotations

import glob
import shutil
import threading
import time
import traceback
from pathlib import Path

from bas.batch._job import MARKER, TRACK, Job, VariantResult, write_json
from bas.batch._simulations import load_simulation, recoloured
from bas.batch.variants import variant_scene
from bas.scene import SceneError

_RENDERERS: dict[tuple, object] = {}  # this process's renderers; never deleted (EGL)
_JOB_LOCK = threading.Lock()  # one GL context per process: jobs of one process take turns


def renderer_for(style: str, size, background, floor, platform):
    """This process's renderer for ``(style, background, floor, platform)`` (``size`` is
    ``(width, height)`` in pixels, used when it is first made)."""
    key = (style, tuple(background), tuple(floor), platform)
    if key not in _RENDERERS:
        from bas.render import Renderer

        _RENDERERS[key] = Renderer(
            *size, style=style, platform=platform, background=background, floor=floor
        )
    return _RENDERERS[key]


def run_variant(job: Job) -> VariantResult:
    """Render one variant into ``job.folder``; never raises for a bad variant (see the module)."""
    t0 = time.perf_counter()
    folder = Path(job.folder)
    try:
        (folder / MARKER).unlink(missing_ok=True)  # from here on the folder is incomplete
        for partial in folder.parent.glob(f".{glob.escape(folder.name)}.*.partial"):
            shutil.rmtree(partial, ignore_errors=True)  # left by a worker that died on it
        scene, camera = variant_scene(job.base, job.base_text, job.variants_file, job.overrides)
        from bas.pipeline import RenderOptions, render_scene, scene_floor_rect

        spec = scene.spec.render
        out = folder if spec.format == "png" else folder / f"{job.name}.mp4"
        opts = RenderOptions(
            out=out,
            format=spec.format,
            camera=camera,
            style=spec.style,
            size=tuple(spec.size),
            antialias=spec.antialias,
            track=folder / TRACK,
            platform=job.platform,
            background_writes=False,
        )  # the pool spreads the work
        with _JOB_LOCK:
            renderer = renderer_for(
                spec.style, spec.size, spec.background, scene_floor_rect(scene), job.platform
            )
            if spec.format == "mp4":
                for old in folder.glob("frame_*.png"):  # a png render of this variant before
                    old.unlink()
            simulated = None
            if job.simulation is not None:
                simulated = recoloured(load_simulation(job.simulation), scene)
            result = render_scene(scene, opts, renderer=renderer, simulated=simulated)
        outputs = {TRACK: (folder / TRACK).stat().st_size}
        if spec.format == "mp4":
            outputs[out.name] = out.stat().st_size
        write_json(
            folder / MARKER,
            {
                "variant": job.name,
                "frames": result.frames,
                "format": spec.format,
                "overrides_sha256": job.digest,
                "scene_sha256": job.scene_digest,
                "overrides": {o.key: o.value for o in job.overrides},
                "outputs": outputs,
                "seconds": round(result.seconds, 3),
            },
        )
        return VariantResult(job.name, "done", result.frames, time.perf_counter() - t0)
    except SceneError as e:  # invalid input, located: the message says it all
        return VariantResult(job.name, "failed", 0, time.perf_counter() - t0, str(e))
    except Exception as e:  # a bug, or a broken GL platform: keep the traceback for the report
        return VariantResult(
            job.name,
            "failed",
            0,
            time.perf_counter() - t0,
            f"{type(e).__name__}: {e}",
            traceback.format_exc(),
        )
