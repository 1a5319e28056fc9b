"""Render a batch's variants: in-process, on a local pool of worker processes, or on Dask.

Every variant is one :class:`Job`, rendered by :func:`run_variant` into ``OUT/<variant>/``: the
frames (PNG files there, or ``<variant>.mp4``), the pose track ``track.npz`` and, written last
and atomically, the completion marker ``.complete.json``. A variant whose marker matches (same
overrides and base scene digests, every output present with its recorded size) is skipped; a
partial output has no marker and is rendered again. ``run_variant`` never raises for a bad
variant: the result says ``failed`` with the message (and the traceback for anything that is
not a SceneError or ValueError), so one bad variant does not stop the others.

One renderer per process: ``run_variant`` keeps its renderers in a module-level cache (one per
style, background and floor, all sharing the process's single GL context, never deleted), so a
pool worker or a Dask worker process builds its GL context once and reuses it for every job.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import shutil
import tempfile
import threading
import time
import traceback
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass
from pathlib import Path

from bas.batch.variants import Batch, Override, variant_digest, variant_scene
from bas.scene import SceneError
from bas.system import usable_cores

__all__ = [
    "Job",
    "VariantResult",
    "BatchReport",
    "jobs_for",
    "run_batch",
    "run_variant",
    "simulation_key",
    "is_complete",
    "format_table",
    "MARKER",
]

MARKER = ".complete.json"
TRACK = "track.npz"

_RENDERERS: dict[tuple, object] = {}  # this process's renderers; never deleted (EGL)
_SIMULATIONS: dict[str, object] = {}  # the stored simulation last loaded, by path
_JOB_LOCK = threading.Lock()  # one GL context per process: jobs of one process take turns


@dataclass(frozen=True)
class Job:
    """Everything a worker needs to render one variant (picklable; the base scene travels as
    text, its views and skill folders are read from ``base``'s folder on the worker)."""

    name: str
    index: int
    folder: str
    base: str
    base_text: str
    variants_file: str
    overrides: tuple[Override, ...]  # the file's render defaults first
    digest: str
    scene_digest: str
    platform: str | None = None
    simulation: str | None = None  # a stored simulation of its group (simulate once)


@dataclass
class VariantResult:
    name: str
    status: str  # "done", "skipped" or "failed"
    frames: int = 0
    seconds: float = 0.0
    error: str = ""
    traceback: str = ""  # for failures that are bugs rather than invalid input
    note: str = ""  # e.g. rendered again after a worker of its pool died


@dataclass
class BatchReport:
    batch: str
    out: Path
    results: list[VariantResult]
    seconds: float
    workers: str = ""
    simulations: int = 0  # stories simulated: one per group of variants that share one

    def count(self, status: str) -> int:
        return sum(r.status == status for r in self.results)

    @property
    def frames(self) -> int:
        return sum(r.frames for r in self.results if r.status == "done")

    @property
    def ok(self) -> bool:
        return self.count("failed") == 0


def jobs_for(batch: Batch, platform: str | None = None, antialias: int | None = None) -> list[Job]:
    """One job per variant. ``antialias`` (``bas-batch --antialias``), when given, sets
    ``render.antialias`` for every variant after its own overrides (it wins over the file's
    ``render:`` and matrix) and is part of each variant's digest."""
    scene_digest = hashlib.sha256(batch.base_text.encode("utf-8")).hexdigest()
    extra = (
        ()
        if antialias is None
        else (Override("--antialias", ("render", "antialias"), antialias, 0, 0, "command line"),)
    )
    return [
        Job(
            v.name,
            v.index,
            str(batch.out / v.name),
            str(batch.base),
            batch.base_text,
            str(batch.file),
            batch.defaults + v.overrides + extra,
            variant_digest(batch.defaults + extra, v),
            scene_digest,
            platform,
        )
        for v in batch.variants
    ]


# -- completion markers ------------------------------------------------------------------------


def _read_marker(folder: Path) -> dict | None:
    try:
        return json.loads((folder / MARKER).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None


def is_complete(job: Job) -> dict | None:
    """The marker of ``job``'s folder if its outputs are complete and current, else None."""
    folder = Path(job.folder)
    m = _read_marker(folder)
    if (
        not isinstance(m, dict)
        or m.get("overrides_sha256") != job.digest
        or m.get("scene_sha256") != job.scene_digest
    ):
        return None
    try:
        for rel, size in m["outputs"].items():
            if (folder / rel).stat().st_size != size:
                return None
        if m["format"] == "png" and len(list(folder.glob("frame_*.png"))) != m["frames"]:
            return None
    except (OSError, KeyError, TypeError, AttributeError):
        return None
    return m


def _write_json(path: Path, data: dict) -> None:
    """Atomically: a hidden temporary file in the same folder renamed into place."""
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            json.dump(data, fh, indent=2)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


# -- one job -----------------------------------------------------------------------------------


def _renderer_for(style: str, size, background, floor, platform):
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
            renderer = _renderer_for(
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
        _write_json(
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


# -- simulate once, render many ---------------------------------------------------------------

#: The colours of a scene: what a group's variants may differ in besides how they are drawn.
_COLOURED = ("actors", "props", "areas")


def simulation_key(scene) -> str:
    """sha256 of what a scene's simulation depends on: the scene file's fields but ``render``
    (style, camera, size, format, background, antialias), ``name`` and every colour (actors',
    props', areas', the floor's), and the scene's own path (its skills and views are read from
    its folder). Variants with equal keys have the same frame states but for colours."""
    data = scene.spec.model_dump(mode="json")
    data.pop("render", None)
    data.pop("name", None)
    data.get("floor", {}).pop("colour", None)
    for kind in _COLOURED:
        for item in data.get(kind) or []:
            item.pop("colour", None)
    data["path"] = str(Path(scene.path).resolve())
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _colour_of(c) -> tuple[float, ...]:
    # what the session's interface commands make of a colour (bas.scene.build: "%g")
    return tuple(float(f"{v:g}") for v in c)


def recoloured(simulated, scene):
    """``simulated`` (bas.pipeline.Simulated) with the colours of ``scene``'s actors, props
    and areas (by name; others, such as props created on the timeline, as they are)."""
    import dataclasses
    from types import MappingProxyType

    spec = scene.spec
    actors = {a.name: _colour_of(a.colour) for a in spec.actors}
    props = {p.name: _colour_of(p.resolved_colour) for p in spec.props}
    areas = {a.name: _colour_of(a.colour) for a in spec.areas}

    def paint(items, colours):
        return {
            name: (
                dataclasses.replace(x, colour=colours[name])
                if name in colours and tuple(x.colour) != colours[name]
                else x
            )
            for name, x in items.items()
        }

    states = []
    for s in simulated.states:
        area_list = tuple(
            dataclasses.replace(a, colour=areas[a.name])
            if a.name in areas and tuple(a.colour) != areas[a.name]
            else a
            for a in s.areas
        )
        states.append(
            dataclasses.replace(
                s,
                actors=MappingProxyType(paint(s.actors, actors)),
                props=MappingProxyType(paint(s.props, props)),
                areas=area_list,
            )
        )
    return dataclasses.replace(simulated, states=states)


def store_simulation(scene, path: Path) -> None:
    """Simulate ``scene`` (all its frames) and store the states and notes at ``path``
    (pickle, written atomically; read back by :func:`load_simulation`)."""
    import pickle

    from bas.pipeline import SIMULATE_AHEAD_FRAMES, session_notes, simulated_ahead
    from bas.scene import Session

    session = Session(scene)
    states = list(simulated_ahead(session.frames(scene.spec.length), SIMULATE_AHEAD_FRAMES))
    plain = [  # FrameState's mappings are read-only proxies, which pickle refuses
        (s.frame, s.fps, tuple(s.actors.values()), tuple(s.props.values()), s.areas, s.camera)
        for s in states
    ]
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump((plain, session_notes(session)), fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_simulation(path: str):
    """The bas.pipeline.Simulated stored at ``path`` (the last one loaded is kept)."""
    if path not in _SIMULATIONS:
        import pickle
        from types import MappingProxyType

        from bas.pipeline import Simulated
        from bas.state import FrameState

        with open(path, "rb") as fh:
            plain, notes = pickle.load(fh)
        states = [
            FrameState(
                frame,
                fps,
                MappingProxyType({a.name: a for a in actors}),
                MappingProxyType({p.name: p for p in props}),
                areas,
                camera,
            )
            for frame, fps, actors, props, areas, camera in plain
        ]
        _SIMULATIONS.clear()
        _SIMULATIONS[path] = Simulated(states, notes)
    return _SIMULATIONS[path]


def _grouped(jobs: list[Job], folder: Path) -> tuple[list[Job], int]:
    """``jobs`` with each group of two or more whose simulations are equal
    (:func:`simulation_key`) given one stored simulation (in ``folder``), simulated here; and
    how many simulations the batch then runs. A job whose scene is invalid, or whose group's
    simulation fails, is left to run alone (and report its own error)."""
    import dataclasses

    keys: dict[str, list[int]] = {}
    for i, job in enumerate(jobs):
        try:
            scene, _ = variant_scene(job.base, job.base_text, job.variants_file, job.overrides)
        except SceneError:
            continue
        keys.setdefault(simulation_key(scene), []).append(i)
    out = list(jobs)
    stored = 0
    for key, members in keys.items():
        if len(members) < 2:
            continue
        first = jobs[members[0]]
        path = folder / f"{key[:24]}.pickle"
        try:
            scene, _ = variant_scene(
                first.base, first.base_text, first.variants_file, first.overrides
            )
            folder.mkdir(parents=True, exist_ok=True)
            store_simulation(scene, path)
        except Exception:  # each variant of it runs alone and says what went wrong
            continue
        stored += 1
        for i in members:
            out[i] = dataclasses.replace(jobs[i], simulation=str(path))
    alone = sum(1 for job in out if job.simulation is None)
    return out, stored + alone


# -- the local pool ----------------------------------------------------------------------------


def _watch_parent(parent: int) -> None:
    """Exit when the batch process is gone (killed), instead of rendering on as an orphan."""
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            os._exit(1)


def _init_worker(parent: int, llvmpipe_threads: int, warm: tuple | None) -> None:
    """Pool initializer, in a fresh ("spawn") process: no GL state inherited from the parent.
    Splits llvmpipe's rasteriser threads among the workers (unless LP_NUM_THREADS is set) and
    builds the worker's renderer (its GL context) once."""
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    os.environ.setdefault("LP_NUM_THREADS", str(llvmpipe_threads))
    if warm is not None:
        try:
            _renderer_for(*warm)
        except Exception:  # reported by each job of this worker, with the traceback
            pass


def _warm_key(batch: Batch, platform) -> tuple | None:
    """(style, size, background, floor, platform) of the base scene with the file's defaults."""
    try:
        from bas.pipeline import scene_floor_rect

        scene, _ = variant_scene(batch.base, batch.base_text, batch.file, batch.defaults)
    except SceneError:
        return None
    r = scene.spec.render
    return (r.style, tuple(r.size), tuple(r.background), scene_floor_rect(scene), platform)


def _failed(job: Job, exc: BaseException) -> VariantResult:
    return VariantResult(
        job.name,
        "failed",
        error=f"{type(exc).__name__}: {exc}",
        traceback="".join(traceback.format_exception(exc)),
    )


def _pool_round(jobs, workers: int, warm, on_result, run) -> list:
    """Run ``jobs`` on a fresh pool; return the jobs lost with a worker that died (a crash,
    the OOM killer) instead of failing them."""
    import multiprocessing
    from concurrent.futures.process import BrokenProcessPool

    cores = usable_cores()
    ctx = multiprocessing.get_context("spawn")  # never fork a process that may hold GL state
    pool = ProcessPoolExecutor(
        workers,
        mp_context=ctx,
        initializer=_init_worker,
        initargs=(os.getpid(), max(1, cores // workers), warm),
    )
    lost = []
    try:
        futures = {pool.submit(run, job): job for job in jobs}
        for fut in as_completed(futures):
            try:
                result = fut.result()
            except BrokenProcessPool:
                lost.append(futures[fut])
            except Exception as e:  # the job could not even be handed over
                on_result(_failed(futures[fut], e))
            else:  # (an error of on_result itself is not the variant's)
                on_result(result)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return lost


#: The note on a variant rendered again because a worker of its pool died.
RERUN_NOTE = "rendered again: a worker of its pool died (a crash or the OOM killer)"


def _run_pool(jobs, workers: int, warm, on_result, run=run_variant) -> None:
    """The local pool. When a worker process dies, every job of that pool still running or
    waiting is lost with it. Those are run again together in a fresh pool (a crash by chance
    costs one pool's start); the ones lost a second time are run each alone in a fresh
    one-worker pool, so only a variant that itself kills its worker is reported failed."""

    def noted(result: VariantResult) -> None:  # a crash stays in view in the report
        if not result.note:
            result.note = RERUN_NOTE
        on_result(result)

    lost = _pool_round(jobs, workers, warm, on_result, run)
    if len(lost) > 1:
        lost = _pool_round(lost, min(workers, len(lost)), warm, noted, run)
    for job in sorted(lost, key=lambda j: j.name):
        for again in _pool_round([job], 1, warm, noted, run):
            on_result(
                VariantResult(
                    again.name,
                    "failed",
                    error=(
                        "its worker process died while rendering it alone, after its pool had lost "
                        "a worker (a crash or the OOM killer; the system log says which)"
                    ),
                )
            )


def _run_dask(jobs, address: str, on_result) -> None:
    from dask.distributed import Client
    from dask.distributed import as_completed as dask_completed

    with Client(address, timeout="20s") as client:
        futures = [
            client.submit(
                run_variant, job, key=f"bas-batch-{job.name}-{job.digest[:12]}", pure=False
            )
            for job in jobs
        ]
        by_key = {f.key: job for f, job in zip(futures, jobs)}
        for fut in dask_completed(futures):
            try:
                on_result(fut.result())
            except Exception as e:  # a worker died on it (KilledWorker) or could not run it
                on_result(_failed(by_key[fut.key], e))
            fut.release()


def run_batch(
    batch: Batch,
    workers: int | None = None,
    scheduler: str | None = None,
    platform: str | None = None,
    force: bool = False,
    names: Callable[[str], bool] | None = None,
    progress: Callable[[BatchReport], None] | None = None,
    in_process: bool | None = None,
    antialias: int | None = None,
    group: bool = True,
) -> BatchReport:
    """Render every variant of ``batch`` that is not already complete.

    Parameters
    ----------
    workers : int, optional
        Local worker processes (default: the cores this process may use); 1 renders in this
        process.
        Ignored with ``scheduler``.
    scheduler : str, optional
        ``tcp://host:port`` of a running Dask scheduler: the jobs run on its workers, which
        need bas installed and this batch's files and ``OUT`` at the same paths.
    force : bool
        Render complete variants again.
    names : callable(name) -> bool, optional
        Only the variants it accepts (the others are left out of the report).
    progress : callable(report), optional
        Called after each variant with the report so far.
    in_process : bool, optional
        Render in this process (default: when there is one worker) or on a process pool
        (``False``: a pool even of one worker, e.g. to time pools of different sizes alike).
    antialias : {0, 2, 4, 8}, optional
        Samples a pixel for every variant, over the file's ``render.antialias`` and matrix.
    group : bool
        Simulate once per group of variants whose simulations are equal (they differ only in
        style, camera, size, colours, format, background or antialiasing:
        :func:`simulation_key`), here, before the variants are rendered from the stored
        states; the outputs are the same bytes as rendering each alone. Not on a Dask
        cluster (its workers need not share this machine's disk): each job simulates there.

    Returns
    -------
    BatchReport
        ``results`` in variant order; it is also written to ``OUT/report.json``.
    """
    t0 = time.perf_counter()
    jobs = [j for j in jobs_for(batch, platform, antialias) if names is None or names(j.name)]
    batch.out.mkdir(parents=True, exist_ok=True)
    done: dict[str, VariantResult] = {}
    pending = []
    for job in jobs:
        marker = None if force else is_complete(job)
        if marker is not None:
            done[job.name] = VariantResult(job.name, "skipped", int(marker["frames"]), 0.0)
        else:
            pending.append(job)
    n = max(1, min(workers or usable_cores(), len(pending) or 1))
    if in_process is None:
        in_process = n == 1
    how = (
        (
            f"dask {scheduler}"
            if scheduler
            else "in-process"
            if in_process
            else f"{n} worker{'s' if n > 1 else ''}"
        )
        if pending
        else "nothing to render"
    )
    sims = batch.out / ".simulations"
    if pending and group and not scheduler:
        pending, simulations = _grouped(pending, sims)
    else:
        simulations = len(pending)
    report = BatchReport(batch.name, batch.out, [], 0.0, how, simulations)

    def on_result(result: VariantResult) -> None:
        done[result.name] = result
        report.results = [done[j.name] for j in jobs if j.name in done]
        report.seconds = time.perf_counter() - t0
        if progress:
            progress(report)

    if pending:
        if progress:
            report.results = [done[j.name] for j in jobs if j.name in done]
            progress(report)
        try:
            if scheduler:
                _run_dask(pending, scheduler, on_result)
            elif in_process:
                for job in pending:
                    on_result(run_variant(job))
            else:
                _run_pool(pending, n, _warm_key(batch, platform), on_result)
        finally:
            shutil.rmtree(sims, ignore_errors=True)
            _SIMULATIONS.clear()
    report.results = [done[j.name] for j in jobs]
    report.seconds = time.perf_counter() - t0
    _write_json(
        batch.out / "report.json",
        {
            "batch": batch.name,
            "variants_file": str(batch.file),
            "seconds": report.seconds,
            "workers": how,
            "simulations": report.simulations,
            "results": [asdict(r) for r in report.results],
        },
    )
    return report


def format_table(report: BatchReport) -> str:
    """The report as a text table: variant, status, frames, seconds, error (or the note of a
    variant that did not fail); then the traceback of each failure that is not a SceneError
    (likely a bug, or a broken platform)."""
    rows = [("variant", "status", "frames", "seconds", "error")]
    for r in report.results:
        ran = r.status != "skipped"
        rows.append(
            (
                r.name,
                r.status,
                str(r.frames) if r.status != "failed" else "-",
                f"{r.seconds:.1f}" if ran else "-",
                r.error or (f"({r.note})" if r.note else ""),
            )
        )
    w = [max(len(row[i]) for row in rows) for i in range(4)]
    lines = [
        f"{a:<{w[0]}}  {b:<{w[1]}}  {c:>{w[2]}}  {d:>{w[3]}}  {e}".rstrip()
        for a, b, c, d, e in rows
    ]
    for r in report.results:
        if r.status == "failed" and r.traceback:
            lines += ["", f"{r.name}: {r.error}", r.traceback.rstrip()]
    return "\n".join(lines)
