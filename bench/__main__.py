"""`make bench`: every figure the issues name, one `NAME VALUE UNIT` line each."""

from __future__ import annotations

import importlib
import sys

MODULES = [
    "bench.core_bench",
    "bench.plan_bench",
    "bench.crowd_bench",
    "bench.pipeline_bench",
    "bench.osmesa_bench",
    "bench.reach_bench",
    "bench.batch_bench",
    "bench.fuzz_bench",
    "bench.gait_bench",
]


def main() -> int:
    for name in MODULES:
        try:
            mod = importlib.import_module(name)
        except ModuleNotFoundError as e:
            if e.name == name:
                continue
            raise
        for metric, value, unit in mod.run():
            print(f"{metric} {value:.4g} {unit}", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
