"""Fuzzing figures (issue 23): a fixed-seed run of mutated scene files, check-passing scenes
run, skill files and session lines, in this process under a time and memory budget.

Prints ``fuzz_cases`` (cases run), ``fuzz_tracebacks`` (cases that ended in anything but
success or a located error: goal 0) and ``fuzz_over_budget`` (cases past the time or memory
budget: goal 0); ``python -m bench.fuzz_bench -v`` also prints each failing case.
"""

from __future__ import annotations

import random
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))

import fuzzing  # noqa: E402

SEED = 23
SCENE_CASES = 1300
RUN_CASES = 25  # check-passing scene mutations also run (the first RUN_FRAMES frames)
RUN_FRAMES = 40
SKILL_CASES = 500
SESSION_CASES = 300


def cases(verbose: bool = False) -> tuple[Counter, list[tuple[str, str, object]]]:
    rng = random.Random(SEED)
    counts: Counter = Counter()
    bad: list[tuple[str, str, object]] = []
    folder = fuzzing.SceneFolder()
    scenes = fuzzing.shipped_scene_texts()
    skills = fuzzing.shipped_skill_texts()

    def record(target: str, outcome, case) -> None:
        counts[target, outcome.kind] += 1
        if outcome.kind in ("traceback", "over_budget"):
            bad.append((target, outcome.kind + ": " + outcome.detail, case))
            if verbose:
                print(f"--- {target} {outcome.kind}\n{case!r}\n{outcome.detail}", flush=True)

    try:
        ran = 0
        for _ in range(SCENE_CASES):
            name, text = rng.choice(scenes)
            muts = fuzzing.random_mutations(rng, most=2)
            data = fuzzing.mutate(text, muts)
            out = fuzzing.check_scene(folder, data)
            record("scene", out, (name, muts))
            if out.kind == "ok" and ran < RUN_CASES:
                ran += 1
                record("run", fuzzing.run_scene(folder, data, RUN_FRAMES), (name, muts))
        for _ in range(SKILL_CASES):
            name, text = rng.choice(skills)
            muts = fuzzing.random_mutations(rng)
            record("skill", fuzzing.load_skill(folder, fuzzing.mutate(text, muts)), (name, muts))
        for _ in range(SESSION_CASES):
            muts = fuzzing.random_mutations(rng)
            record("session", fuzzing.session_lines(fuzzing.mutate_session(muts)), muts)
    finally:
        folder.close()
    return counts, bad


def run():
    t0 = time.perf_counter()
    counts, bad = cases(verbose="-v" in sys.argv)
    total = sum(counts.values())
    yield "fuzz_cases", total, "cases"
    yield "fuzz_tracebacks", sum(v for (t, k), v in counts.items() if k == "traceback"), "cases"
    yield "fuzz_over_budget", sum(v for (t, k), v in counts.items() if k == "over_budget"), "cases"
    yield "fuzz_located", sum(v for (t, k), v in counts.items() if k == "located"), "cases"
    for target in ("scene", "run", "skill", "session"):
        yield f"fuzz_{target}_cases", sum(v for (t, k), v in counts.items() if t == target), "cases"
    yield "fuzz_seconds", time.perf_counter() - t0, "s"


if __name__ == "__main__":
    for metric, value, unit in run():
        print(f"{metric} {value:.4g} {unit}", flush=True)
