"""The gait's figures (issue 19; the measures are tools/gait_report.py).

``run()`` simulates the shipped scenes that walk (``SCENES``) and returns, over all their
actors' steady walking cycles pooled:

* ``gait_out_of_range_count``: the measures the issue counts (double support, toe-off
  plantarflexion, peak swing knee, stance knee at loading, hip range, step width, vertical
  travel, minimum toe clearance, fixed-contact drift, foot below the floor) outside their human
  range (goal 0);
* one ``gait_<measure>`` row per measure of the report, in its unit.

``python -m bench.gait_bench`` prints one ``NAME VALUE UNIT`` line per row.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path

_ROOT = Path(__file__).resolve().parents[1]
_REPORT = _ROOT / "tools" / "gait_report.py"
SCENES = ["bar.yaml", "crossing.yaml", "greetings.yaml"]


def report():
    """tools/gait_report.py as a module."""
    spec = importlib.util.spec_from_file_location("gait_report", _REPORT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("gait_report", mod)  # its dataclasses look their module up
    spec.loader.exec_module(mod)
    return mod


def run() -> list[tuple[str, float, str]]:
    gr = report()
    gaits = []
    for name in SCENES:
        gaits += gr.measure_track(gr.simulate_scene(_ROOT / "scenes" / name))
    values = gr.summarise(gaits)
    rows = [("gait_out_of_range_count", float(len(gr.out_of_range(values))), "count")]
    for m in gr.MEASURES:
        unit = {"%": "pct", "% cycle": "pct_cycle", "/min": "per_min"}.get(m.unit, m.unit)
        rows.append((f"gait_{m.key}", values[m.key], unit))
    return rows


if __name__ == "__main__":
    for metric, value, unit in run():
        print(f"{metric} {value:.4g} {unit}")
