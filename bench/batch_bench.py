"""Batch rendering: how much a second worker process buys.

``batch_simulations_8_variants``: the simulations the bar batch runs (its 8 variants differ
only in how they are drawn: 1, simulated once and drawn 8 times; 8 before December 2026).
``batch_worker_cpu_seconds_*``: the CPU seconds of the workers and of the batch process (where
the simulations run). ``batch_speedup_2_workers``: the wall time of one batch of 8 variants of
the shipped bar scenario (``scenes/bar.yaml``, all 500 frames at 320x240, PNG frames and the
pose track: wireframe and shaded x the overview and the top camera x two glass colours)
rendered by a pool of 1 worker process, over the same batch by a pool of 2 (goal >= 1.7 on a
2-core machine): the kind of batch the issue's users run overnight, one variant ~4 s of work.
``..._small_variants``: the same for 8 tiny variants of a gesture scene (200 frames, 320x240,
~1.2 s each), where a pool's fixed costs weigh most: ~1.3 s for a worker to start (imports,
the GL context) and ~0.3 s to stop, paid once by either pool.
Both runs use a spawned process pool and are timed from the call to ``run_batch`` to its
return, so both include the workers' start-up and writing every PNG and track. Each run
renders into a fresh folder (no variant is skipped); the runs alternate and each figure is the
best of ``REPEATS``, since other load on a shared machine can only slow a run down (with one
of two cores busy elsewhere the speedup drops to ~1.1). The workers' CPU seconds (user + sys,
from ``RUSAGE_CHILDREN``) are printed too: equal CPU for both runs means that the second
worker adds no work, so a low speedup is the machine's other load.
``batch_grouped_over_ungrouped_2_workers``: the same bar batch on 2 workers, grouped (simulated
once, ``batch_seconds_8_variants_2_workers_grouped``) over ungrouped (each variant simulated on
its own, ``run_batch(group=False)``, as before December 2026: ``..._ungrouped``), timed in
turns, the median of the pairs' ratios with ``_min`` / ``_max`` (goal: 0.5, the issue's
"half"), and the same ratio of CPU seconds. ``python -m bench.batch_bench``.
"""

from __future__ import annotations

import resource
import sys
import tempfile
import time
from pathlib import Path
from statistics import median

SCENE = """\
name: bench
fps: 25
length: 200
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
  - {at: 90, actor: ann, skill: look_around}
  - {at: 120, actor: bob, skill: lower_left_arm}
  - {at: 120, actor: bob, skill: lower_right_arm}
"""

VARIANTS = """\
base: bench.yaml
matrix:
  render.style: [wireframe, shaded]
  actors[name=bob].position: [[0, 0], [0, -1], [0.5, 0.5], [-0.5, 0.5]]
"""

BAR = Path(__file__).resolve().parents[1] / "scenes" / "bar.yaml"

BAR_VARIANTS = f"""\
base: {BAR}
name: bar-bench
render: {{size: [320, 240], format: png}}
matrix:
  render.style: [wireframe, shaded]
  render.camera: [overview, top]
  props[name=glass1].colour: [[0.70, 0.85, 0.95], [0.95, 0.80, 0.50]]
"""

REPEATS = 2


def _cpu_children() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)  # exited (joined) workers only
    return r.ru_utime + r.ru_stime


def _time_batch(
    variants: Path, workers: int, k: int, group: bool = True, tag: str = ""
) -> tuple[float, float, int]:
    """(wall seconds, CPU seconds of the workers and of this process's simulations,
    simulations run) of one batch on a fresh pool into a fresh folder (``tag`` names it);
    ``group=False`` simulates every variant on its own, as before variants were grouped."""
    from bas.batch import load_variants, run_batch

    out = variants.parent / f"out{workers}_{k}{tag}"
    batch = load_variants(variants, out=out)
    cpu, t0, own = _cpu_children(), time.perf_counter(), time.process_time()
    report = run_batch(batch, workers=workers, in_process=False, group=group)
    seconds = time.perf_counter() - t0
    if not report.ok or report.count("done") != 8:
        raise RuntimeError(
            "batch bench: a variant failed:\n"
            + "\n".join(f"{r.name}: {r.error}" for r in report.results if r.status != "done")
        )
    return seconds, _cpu_children() - cpu + time.process_time() - own, report.simulations


def _speedup(variants: Path, repeats: int) -> tuple[tuple, tuple]:
    one, two = [], []
    for k in range(repeats):  # alternated, best of each: other load on the machine only
        one.append(_time_batch(variants, 1, k))  # ever slows a run down
        two.append(_time_batch(variants, 2, k))
    return min(one), min(two)


def _grouping(variants: Path, repeats: int) -> tuple[list, list]:
    """Pools of 2 workers, grouped and ungrouped in turns: ([grouped runs], [ungrouped])."""
    grouped, alone = [], []
    for k in range(repeats):
        grouped.append(_time_batch(variants, 2, k, group=True, tag="_grouped"))
        alone.append(_time_batch(variants, 2, k, group=False, tag="_ungrouped"))
    return grouped, alone


def run(repeats: int = REPEATS) -> list[tuple[str, float, str]]:
    with tempfile.TemporaryDirectory(prefix="bas-batch-bench-") as tmp:
        bar, small = Path(tmp) / "bar", Path(tmp) / "small"
        bar.mkdir()
        small.mkdir()
        (bar / "variants.yaml").write_text(BAR_VARIANTS)
        (small / "bench.yaml").write_text(SCENE)
        (small / "variants.yaml").write_text(VARIANTS)
        (one, cpu1, sims), (two, cpu2, _) = _speedup(bar / "variants.yaml", repeats)
        (s_one, *_), (s_two, *_) = _speedup(small / "variants.yaml", repeats)
        grouped, alone = _grouping(bar / "variants.yaml", repeats)
    paired = [g[0] / a[0] for g, a in zip(grouped, alone)]
    cpu_paired = [g[1] / a[1] for g, a in zip(grouped, alone)]
    return [
        ("batch_simulations_8_variants", sims, "simulations"),
        ("batch_seconds_8_variants_1_worker", one, "s"),
        ("batch_seconds_8_variants_2_workers", two, "s"),
        ("batch_worker_cpu_seconds_1_worker", cpu1, "s"),
        ("batch_worker_cpu_seconds_2_workers", cpu2, "s"),
        ("batch_speedup_2_workers", one / two, "x"),
        ("batch_seconds_8_small_variants_1_worker", s_one, "s"),
        ("batch_seconds_8_small_variants_2_workers", s_two, "s"),
        ("batch_speedup_2_workers_small_variants", s_one / s_two, "x"),
        ("batch_simulations_8_variants_ungrouped", alone[0][2], "simulations"),
        ("batch_seconds_8_variants_2_workers_grouped", min(g[0] for g in grouped), "s"),
        ("batch_seconds_8_variants_2_workers_ungrouped", min(a[0] for a in alone), "s"),
        ("batch_grouped_over_ungrouped_2_workers", median(paired), "ratio"),
        ("batch_grouped_over_ungrouped_2_workers_min", min(paired), "ratio"),
        ("batch_grouped_over_ungrouped_2_workers_max", max(paired), "ratio"),
        ("batch_grouped_over_ungrouped_cpu_2_workers", median(cpu_paired), "ratio"),
    ]


def main() -> int:
    for name, value, unit in run():
        print(f"{name} {value:.4g} {unit}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
