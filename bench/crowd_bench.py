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


def run(names=None, avoid=("plan", "orca")) -> list[tuple[str, float, str]]:
    """The rows of each path of ``avoid`` over the scenarios ``names`` (default all)."""
    cs = _suite()
    alone = {}
    rows = []
    for path in avoid:
        suffix = PATHS[path]
        results = {}
        for name in names or cs.SCENARIOS:
            sc = cs.scenario(name)
            if name not in alone:  # the same for both paths (nobody to avoid)
                alone[name] = cs.alone_frames(sc, path)
            res = results[name] = cs.measure(sc, alone=alone[name], avoid=path)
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
    args = ap.parse_args(argv)
    paths = ("plan", "orca") if args.avoid == "both" else (args.avoid,)
    for name, value, unit in run(args.names or None, paths):
        print(f"{name} {value:.4g} {unit}")


if __name__ == "__main__":
    main(sys.argv[1:])
