"""The crowd suite's figures (issue 17; the scenes and measures are tools/crowd_suite.py).

``run()`` returns ``(name, value, unit)`` rows over the whole suite (circle swaps of 8, 16, 32;
lane swaps of 2x10, 2x25; 20 through a doorway; two crossing flows of 10; 30 in a furnished
room):

* ``crowd_arrival_rate``: walkers that arrived over all walkers (goal 1.0);
* ``crowd_min_body_gap_m``: least distance between two bodies' bounding circles (goal >= 0);
* ``crowd_time_ratio_p90``: 90th percentile of the time to arrive over the same walk alone
  (goal <= 1.5);
* ``crowd_foot_skate_frames``: actor-frames where a foot on the floor moves (goal 0);
* ``crowd_us_per_walker_frame_50``: wall time of ``World.step`` per walker-frame in the 2x25
  lane swap, simulation only (goal <= 150).

Both ways of avoiding other walkers are measured, on the same alone times: ``walk_to``'s
default (``avoid="plan"``: the rows as named above) and ORCA (``avoid="orca"``: the same rows
with the suffix ``_orca``, e.g. ``crowd_arrival_rate_orca``); ``make bench`` prints both.

``python -m bench.crowd_bench [--avoid plan|orca|both] [NAME ...]`` prints one ``NAME VALUE
UNIT`` line per row for those scenarios (default all; ``both`` is the default) and one line
per scenario on stderr.

``--seeds N`` (opt-in, not in ``make bench``: it takes N + 1 times as long) measures each
scenario's seeded variants 0..N too (``NAME@K``, tools/crowd_variants.py: one run of a crowd is
chaotic, a change is judged over several), the plain rows being variant 0's, and adds per path:

* ``crowd_time_ratio_p90_seeds``: the p90 over every walker of every variant, pooled;
* ``crowd_time_ratio_p90_seeds_mean`` / ``_min`` / ``_max``: of the per-variant pooled p90s
  (variant k's p90 over the scenarios, for each k);
* ``crowd_time_ratio_p90_seeds_<NAME>`` with ``_min`` / ``_max``: the mean of the scenario's
  p90s over its variants and their range;
* ``crowd_arrival_rate_seeds`` and ``crowd_min_body_gap_m_seeds``: over every run (the worst).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

import numpy as np

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"


def _suite():
    spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("crowd_suite", mod)  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


#: walk_to's avoid= of each path measured, and the suffix of its rows
PATHS = {"plan": "", "orca": "_orca"}
_UNITS = {
    "crowd_arrival_rate": "",
    "crowd_min_body_gap_m": "m",
    "crowd_time_ratio_p90": "",
    "crowd_foot_skate_frames": "frames",
}


def seed_rows(cs, fig: dict, suffix: str = "") -> list[tuple[str, float, str]]:
    """The ``_seeds`` rows of the figures ``fig`` of ``crowd_variants.measure_seeds``."""
    vp = list(fig["variant_p90"].values())
    runs = [r for v in fig["per"].values() for r in v.values()]
    key = "crowd_time_ratio_p90_seeds"
    rows = [
        (key + suffix, fig["pooled_p90"], ""),
        (key + "_mean" + suffix, float(np.mean(vp)), ""),
        (key + "_min" + suffix, min(vp), ""),
        (key + "_max" + suffix, max(vp), ""),
    ]
    for name, v in fig["per"].items():
        p = [float(np.percentile(r["ratios"], 90)) if r["ratios"] else np.inf for r in v.values()]
        rows += [
            (f"{key}_{name}{suffix}", float(np.mean(p)), ""),
            (f"{key}_{name}_min{suffix}", min(p), ""),
            (f"{key}_{name}_max{suffix}", max(p), ""),
        ]
    walkers = sum(r["walkers"] for r in runs)
    rows.append(
        ("crowd_arrival_rate_seeds" + suffix, sum(r["arrived"] for r in runs) / walkers, "")
    )
    rows.append(
        ("crowd_min_body_gap_m_seeds" + suffix, min(r["min_body_gap_m"] for r in runs), "m")
    )
    return rows


def run(names=None, avoid=("plan", "orca"), seeds: int = 0) -> list[tuple[str, float, str]]:
    """The rows of each path of ``avoid`` over the scenarios ``names`` (default all); with
    ``seeds`` > 0 each scenario's variants 0..seeds too and the ``_seeds`` rows."""
    cs = _suite()
    alone = {}
    rows = []
    for path in avoid:
        suffix = PATHS[path]
        results = {}
        if seeds > 0:
            cv = cs._tool("crowd_variants")
            say = lambda line, p=path: print(f"# ({p}) {line}", file=sys.stderr, flush=True)  # noqa: E731
            fig = cv.measure_seeds(cs, names or cs.SCENARIOS, seeds, say, path, alone)
            results = {n: v[0] for n, v in fig["per"].items()}  # variant 0: the plain rows
            rows += [(k + suffix, v, _UNITS[k]) for k, v in cs.suite_figures(results).items()]
            rows += seed_rows(cs, fig, suffix)
            best = min(cs.us_per_walker_frame_50(avoid=path) for _ in range(3))
            rows.append(("crowd_us_per_walker_frame_50" + suffix, best, "us"))
            continue
        for name in names or cs.SCENARIOS:
            sc = cs.scenario(name)
            if name + "@0" not in alone:  # the same for both paths (nobody to avoid)
                alone[name + "@0"] = cs.alone_frames(sc, path)
            res = results[name] = cs.measure(sc, alone=alone[name + "@0"], avoid=path)
            res.pop("run")
            print(
                f"# {name} ({path}): {res['arrived']}/{res['walkers']} arrived, "
                f"{len(res['failed'])} failed, {len(res['out_of_clock'])} out of clock, "
                f"gap {res['min_body_gap_m']:.3f} m, time ratio p90 "
                f"{np.percentile(res['ratios'], 90) if res['ratios'] else np.nan:.2f}, "
                f"{len(res['false_reasons'])} failure reasons not true",
                file=sys.stderr,
                flush=True,
            )
        fig = cs.suite_figures(results)
        rows += [(k + suffix, v, _UNITS[k]) for k, v in fig.items()]
        best = min(cs.us_per_walker_frame_50(avoid=path) for _ in range(3))
        rows.append(("crowd_us_per_walker_frame_50" + suffix, best, "us"))
    return rows


def main(argv) -> None:
    import argparse

    ap = argparse.ArgumentParser(description="The crowd suite's figures (issue 17).")
    ap.add_argument("names", nargs="*", help="scenarios (default all)")
    ap.add_argument("--avoid", default="both", choices=("plan", "orca", "both"))
    ap.add_argument("--seeds", type=int, default=0, help="variants 1..N of each too (NAME@K)")
    args = ap.parse_args(argv)
    paths = ("plan", "orca") if args.avoid == "both" else (args.avoid,)
    for name, value, unit in run(args.names or None, paths, args.seeds):
        print(f"{name} {value:.4g} {unit}")


if __name__ == "__main__":
    main(sys.argv[1:])
