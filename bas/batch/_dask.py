"""A batch's jobs on a running Dask distributed cluster (``bas-batch --scheduler``).

Each job is submitted as :func:`bas.batch.run_variant` (impure, keyed by variant name and
digest) and gathered as it completes; a job whose worker died on it (``KilledWorker``) or that
could not be run there is reported failed, and the others go on. The workers need bas and this
batch's files and ``OUT`` at the same paths (docs/batch.md, "Dask").
"""

from __future__ import annotations

from bas.batch._job import failed
from bas.batch._variant import run_variant


def run_dask(jobs, address: str, on_result) -> None:
    """Run ``jobs`` on the Dask scheduler at ``address`` (``tcp://host:port``), calling
    ``on_result`` with each :class:`VariantResult` as it comes."""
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
                on_result(failed(by_key[fut.key], e))
            fut.release()
