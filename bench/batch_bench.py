"""Batch rendering: how much a second worker process buys.

``batch_speedup_2_workers``: the wall time of one batch of 8 variants (60 frames each at
320x240, half wireframe and half shaded, three actors) rendered by a pool of 1 worker process,
over the same batch by a pool of 2 (goal >= 1.7 on a 2-core machine). Both runs use a spawned
process pool and are timed from the call to ``run_batch`` to its return, so both include the
workers' start-up (imports and the GL context, ~2 s) and writing every PNG and track. Each run
renders into a fresh folder (no variant is skipped). ``python -m bench.batch_bench``.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

SCENE = """\
name: bench
fps: 25
length: 60
render: {size: [320, 240], style: shaded}
floor: {size: [8, 6]}
areas:
  - {name: stage, rect: [-2.5, -1.5, 2.5, 1.5], colour: [0.55, 0.45, 0.35]}
props:
  - {name: table, kind: table, position: [0, -2.2]}
  - {name: chair, kind: chair, position: [2.5, 1.8], facing: 180}
actors:
  - {name: ann, position: [-1.3, 0], facing: -90, colour: [0.9, 0.4, 0.35]}
  - {name: bob, position: [0, 0], facing: -90, colour: [0.35, 0.55, 0.9]}
  - {name: cid, position: [1.3, 0], facing: -90, colour: [0.4, 0.8, 0.45]}
cameras:
  - {name: front, eye: [0, 1.6, 6.5], target: [0, 0.9, 0], fov: 45}
timeline:
  - {at: 0, actor: ann, skill: wave}
  - {at: 5, actor: bob, skill: bow}
  - {at: 10, actor: cid, skill: nod_times, params: {times: 3}}
  - {at: 45, actor: bob, skill: arms_out}
"""

VARIANTS = """\
base: bench.yaml
matrix:
  render.style: [wireframe, shaded]
  actors[name=bob].position: [[0, 0], [0, -1], [0.5, 0.5], [-0.5, 0.5]]
"""


def _time_batch(folder: Path, workers: int) -> float:
    from bas.batch import load_variants, run_batch

    batch = load_variants(folder / "variants.yaml", out=folder / f"out{workers}")
    t0 = time.perf_counter()
    report = run_batch(batch, workers=workers, in_process=False)
    seconds = time.perf_counter() - t0
    if not report.ok or report.count("done") != 8:
        raise RuntimeError("batch bench: a variant failed:\n" + "\n".join(
            f"{r.name}: {r.error}" for r in report.results if r.status != "done"))
    return seconds


def run() -> list[tuple[str, float, str]]:
    with tempfile.TemporaryDirectory(prefix="bas-batch-bench-") as tmp:
        folder = Path(tmp)
        (folder / "bench.yaml").write_text(SCENE)
        (folder / "variants.yaml").write_text(VARIANTS)
        one = _time_batch(folder, 1)
        two = _time_batch(folder, 2)
    return [("batch_seconds_8_variants_1_worker", one, "s"),
            ("batch_seconds_8_variants_2_workers", two, "s"),
            ("batch_speedup_2_workers", one / two, "x")]


def main() -> int:
    for name, value, unit in run():
        print(f"{name} {value:.4g} {unit}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
