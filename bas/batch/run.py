"""Render a batch's variants: in-process, on a local pool of worker processes, or on Dask.

:func:`run_batch` is the whole of it; its parts are modules of this package:

* ``_job``: :class:`Job` (one variant, picklable), :class:`VariantResult`, :func:`jobs_for`
  and the completion markers (:func:`is_complete`);
* ``_variant``: :func:`run_variant`, rendering one job into ``OUT/<variant>/`` (the frames,
  ``track.npz``, then the marker ``.complete.json``), never raising for a bad variant, with one
  renderer per process kept for every job of that process;
* ``_simulations``: simulate once, render many (:func:`simulation_key`: the variants that
  differ only in how they are drawn or in colours share one simulation);
* ``_pool``: the local pool of spawned worker processes, surviving a worker that dies;
* ``_dask``: the jobs on a running Dask cluster;
* ``_report``: :class:`BatchReport`, ``OUT/report.json`` and :func:`format_table`.

A variant whose marker matches (same overrides and base scene digests, every output present
with its recorded size) is skipped; a partial output has no marker and is rendered again.
"""

from __future__ import annotations

import shutil
import time
from collections.abc import Callable

from bas.batch._dask import run_dask
from bas.batch._job import MARKER, Job, VariantResult, is_complete, jobs_for
from bas.batch._pool import RERUN_NOTE, run_pool, warm_key
from bas.batch._report import BatchReport, format_table, write_report
from bas.batch._simulations import forget_simulations, grouped, simulation_key
from bas.batch._variant import run_variant
from bas.batch.variants import Batch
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
    "RERUN_NOTE",
]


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
        pending, simulations = grouped(pending, sims)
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
                run_dask(pending, scheduler, on_result)
            elif in_process:
                for job in pending:
                    on_result(run_variant(job))
            else:
                run_pool(pending, n, warm_key(batch, platform), on_result)
        finally:
            shutil.rmtree(sims, ignore_errors=True)
            forget_simulations()
    report.results = [done[j.name] for j in jobs]
    report.seconds = time.perf_counter() - t0
    write_report(report, batch.file)
    return report
