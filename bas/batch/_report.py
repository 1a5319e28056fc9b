"""A batch's report: :class:`BatchReport` (what ``run_batch`` returns), ``OUT/report.json``
and the text table ``bas-batch`` prints (:func:`format_table`)."""

from __future__ import annotations

from dataclasses import asdict, dataclass
from pathlib import Path

from bas.batch._job import VariantResult, write_json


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


def write_report(report: BatchReport, variants_file: Path) -> None:
    """``report`` as ``OUT/report.json`` (atomically)."""
    write_json(
        report.out / "report.json",
        {
            "batch": report.batch,
            "variants_file": str(variants_file),
            "seconds": report.seconds,
            "workers": report.workers,
            "simulations": report.simulations,
            "results": [asdict(r) for r in report.results],
        },
    )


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
