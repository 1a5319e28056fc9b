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

``python -m bench.crowd_bench [NAME ...]`` prints one ``NAME VALUE UNIT`` line per row (and one
line per scenario on stderr).
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"


def _suite():
    spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("crowd_suite", mod)  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def run(names=None) -> list[tuple[str, float, str]]:
    cs = _suite()
    results = {}
    for name in names or cs.SCENARIOS:
        res = results[name] = cs.measure(cs.scenario(name))
        print(
            f"# {name}: {res['arrived']}/{res['walkers']} arrived, {len(res['failed'])} failed, "
            f"{len(res['out_of_clock'])} out of clock, gap {res['min_body_gap_m']:.3f} m",
            file=sys.stderr,
            flush=True,
        )
    fig = cs.suite_figures(results)
    units = {
        "crowd_arrival_rate": "",
        "crowd_min_body_gap_m": "m",
        "crowd_time_ratio_p90": "",
        "crowd_foot_skate_frames": "frames",
    }
    rows = [(k, v, units[k]) for k, v in fig.items()]
    best = min(cs.us_per_walker_frame_50() for _ in range(3))
    rows.append(("crowd_us_per_walker_frame_50", best, "us"))
    return rows


if __name__ == "__main__":
    for name, value, unit in run(sys.argv[1:] or None):
        print(f"{name} {value:.4g} {unit}")
