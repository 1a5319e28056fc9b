"""Batch rendering of scenario variants: a base scene, a matrix of overrides, N renders.

``load_variants(path)`` reads and expands a variants file (errors located in it);
``run_batch(batch, workers=..., scheduler=...)`` renders the variants that are not already
complete, on a local pool of worker processes or a Dask cluster; ``format_table(report)`` is
the report ``bas-batch`` prints. File format, naming and resume: docs/batch.md.
"""

from bas.batch.run import (
    MARKER,
    BatchReport,
    Job,
    VariantResult,
    format_table,
    is_complete,
    jobs_for,
    run_batch,
    run_variant,
    simulation_key,
)
from bas.batch.variants import (
    RENDER_CAMERA,
    Batch,
    Override,
    Variant,
    load_variants,
    parse_key_path,
    variant_digest,
    variant_scene,
)

__all__ = [
    "load_variants",
    "run_batch",
    "simulation_key",
    "format_table",
    "Batch",
    "Variant",
    "Override",
    "BatchReport",
    "VariantResult",
    "Job",
    "jobs_for",
    "run_variant",
    "is_complete",
    "variant_scene",
    "variant_digest",
    "parse_key_path",
    "RENDER_CAMERA",
    "MARKER",
]
