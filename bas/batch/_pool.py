"""The local pool: a batch's jobs on worker processes of this machine, surviving a worker that
dies.

Workers are spawned (never forked: the parent may hold GL state), exit when the batch process
is gone, split llvmpipe's rasteriser threads among them and build their renderer (their GL
context) once, before the first job. A worker that dies (a crash, the OOM killer) breaks its
pool and loses every job still running or waiting there: :func:`run_pool` runs those again.
"""

from __future__ import annotations

import os
import threading
import time
from concurrent.futures import ProcessPoolExecutor, as_completed

from bas.batch._job import VariantResult, failed
from bas.batch._variant import renderer_for, run_variant
from bas.batch.variants import Batch, variant_scene
from bas.scene import SceneError
from bas.system import usable_cores

#: The note on a variant rendered again because a worker of its pool died.
RERUN_NOTE = "rendered again: a worker of its pool died (a crash or the OOM killer)"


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
            renderer_for(*warm)
        except Exception:  # reported by each job of this worker, with the traceback
            pass


def warm_key(batch: Batch, platform) -> tuple | None:
    """(style, size, background, floor, platform) of the base scene with the file's defaults:
    the renderer each worker builds before its first job (None if the base scene is invalid)."""
    try:
        from bas.pipeline import scene_floor_rect

        scene, _ = variant_scene(batch.base, batch.base_text, batch.file, batch.defaults)
    except SceneError:
        return None
    r = scene.spec.render
    return (r.style, tuple(r.size), tuple(r.background), scene_floor_rect(scene), platform)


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
                on_result(failed(futures[fut], e))
            else:  # (an error of on_result itself is not the variant's)
                on_result(result)
    except BaseException:
        pool.shutdown(wait=False, cancel_futures=True)
        raise
    pool.shutdown(wait=True)
    return lost


def run_pool(jobs, workers: int, warm, on_result, run=run_variant) -> None:
    """Run ``jobs`` (each with ``run``, by default :func:`run_variant`) on ``workers`` local
    processes, calling ``on_result`` with each result as it comes; ``warm`` is the
    :func:`warm_key` of the renderer each worker builds first, or None.

    When a worker process dies, every job of that pool still running or waiting is lost with
    it. Those are run again together in a fresh pool (a crash by chance costs one pool's
    start); the ones lost a second time are run each alone in a fresh one-worker pool, so only
    a variant that itself kills its worker is reported failed. The variants run again carry
    :data:`RERUN_NOTE`."""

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
