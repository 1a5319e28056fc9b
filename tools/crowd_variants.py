"""Seeded variants of the crowd suite's scenarios (issue 17), and the suite measured over them.

A crowd run is chaotic: a 1 cm change of one start can turn who yields to whom, and one seeded
run of a scenario moved its time ratio p90 by 10-20 % either way under changes that did not
change what the walkers do in kind (2026-12-18: the passing-side hysteresis and the yields as
shortened strides could not be told from noise on the one run per scenario). So a change is
judged over several variants of each scenario, the same kind of scene with what is arbitrary in
it drawn again.

``NAME@K`` (``K`` >= 1, an int) is variant ``K`` of scenario ``NAME`` (``tools/crowd_suite.py``
:func:`scenario` takes it); ``NAME`` or ``NAME@0`` is the scenario itself, to the bit. Variant
``K`` is seeded by ``(SEED, the scenario's index, K)`` (a ``circle_N`` outside the suite:
``(SEED, 100 + N, K)``) and changes only what is arbitrary in the scene:

* circles: a new phase (uniform over the circle) and each start moved along the circle by up to
  ``CIRCLE_JITTER_M`` (uniform either way); the goal stays the point opposite the start, the
  facing towards it;
* lanes, door and crossing: each start and each goal moved by up to ``JITTER_M`` (a uniform
  direction, a uniform length), the facing turned by up to ``FACING_DEG`` either way from
  towards the goal; rows 0.9 m apart stay 0.7 m apart at least, so no two bodies (0.6 m across)
  overlap and no two goals coincide;
* ``room_30``: a new draw of its 30 starts, goals and facings (``crowd_suite._room``: 0.45 m
  from the props, 0.8 m apart, goals 3 m at least from the start); the props stay.

:func:`problems` checks a scene (no two bodies overlapping at the start, no goal inside a prop
or within a body's width of another goal, circles' goals opposite their starts).

    .venv/bin/python tools/crowd_variants.py --seeds N [--first K] [--avoid plan|orca] [NAME ...]

(or ``tools/crowd_suite.py --seeds N ...``) runs variants 0..N (K..N) of each scenario (default
all) and prints, per variant, its arrival, failures (and make-way failures), least gap, mean
time ratio and ratio p90; per scenario the mean, min and max of p90 over its variants; and over
everything run, the pooled p90 (every walker of every variant), and the mean and spread of the
per-variant pooled p90s (the suite's p90 over the scenarios of variant k, for each k). A variant
where a walker did not arrive or two bodies overlapped is marked ``!!`` and listed again at the
end (the worst case matters). ``--save FILE`` writes the per-variant figures as JSON; ``--pool
FILE ...`` runs nothing and pools saved files (runs made in several processes); ``--against
FILE`` compares with a saved baseline variant by variant.
"""

from __future__ import annotations

import math
import re
import sys
import time

import numpy as np

CIRCLE_JITTER_M = 0.1  # a circle's start moves along the circle by up to this
JITTER_M = 0.1  # a lane's, the door's or the crossing's start and goal move by up to this
FACING_DEG = 5.0  # ... and its facing turns by up to this either way
_NAME = re.compile(r"^(?P<base>[^@]+)@(?P<k>\d+)$")


def parse(name: str) -> tuple[str, int]:
    """``(base, K)`` of ``NAME@K`` (``NAME`` alone: K = 0); a ValueError for a variant that is
    not an int >= 0 (``circle_8@x``, ``circle_8@-1``)."""
    if "@" not in name:
        return name, 0
    m = _NAME.match(name)
    if not m:
        raise ValueError(
            f"bad crowd scenario variant {name!r}: NAME@K with K an int >= 0 (0: NAME itself)"
        )
    return m["base"], int(m["k"])


def _jitter(rng, p, m: float) -> tuple[float, float]:
    """Floor point p moved by up to m (m): a uniform direction and a uniform length."""
    a, r = rng.uniform(0, 2 * math.pi), rng.uniform(0, m)
    return (float(p[0] + r * math.cos(a)), float(p[1] + r * math.sin(a)))


def _circle(cs, n: int, rng):
    """A circle swap of n as crowd_suite._circle, with a new phase and jittered starts."""
    r = max(3.0, n * 0.9 / (2 * math.pi))
    phase = rng.uniform(0, 2 * math.pi)
    out = []
    for i in range(n):
        a = phase + 2 * math.pi * i / n + rng.uniform(-CIRCLE_JITTER_M, CIRCLE_JITTER_M) / r
        p = (r * math.cos(a), r * math.sin(a))
        out.append(cs._walker(f"w{i}", p, (-p[0], -p[1])))
    return cs.Scenario(f"circle_{n}", out)


def _moved(cs, sc, rng):
    """The scene sc with every start and goal jittered by up to JITTER_M and every facing
    turned by up to FACING_DEG from towards the goal (props the same)."""
    out = []
    for name, start, _, goal in sc.walkers:
        s, g = _jitter(rng, start, JITTER_M), _jitter(rng, goal, JITTER_M)
        facing = cs._facing(s, g) + rng.uniform(-FACING_DEG, FACING_DEG)
        out.append(cs._walker(name, s, g, facing=facing))
    return cs.Scenario(sc.name, out, list(sc.props), sc.clock)


def variant(cs, name: str):
    """The scenario ``NAME@K`` of crowd_suite ``cs`` (the module: its scenes and SEED)."""
    base, k = parse(name)
    plain = cs.scenario(base)  # a ValueError for an unknown base
    if k == 0:
        return plain
    kind, _, n = base.partition("_")
    index = cs.SCENARIOS.index(base) if base in cs.SCENARIOS else 100 + int(n)
    rng = np.random.default_rng([cs.SEED, index, k])
    if kind == "circle":
        sc = _circle(cs, int(n), rng)
    elif kind == "room":
        sc = cs._room(rng)
    else:
        sc = _moved(cs, plain, rng)
    sc.name = f"{base}@{k}"
    bad = problems(cs, sc)
    if bad:  # the amounts above keep every scene valid: a bug if not
        raise AssertionError(f"{sc.name}: {'; '.join(bad)}")
    return sc


def problems(cs, sc) -> list[str]:
    """What is wrong with a scene as sentences (empty: none): two bodies (``cs.FIG.radius``)
    overlapping at the start, a goal inside a prop's footprint (its box, turned by its facing,
    grown by the body's radius) or within a body's width of another goal, a circle's goal not
    opposite its start (1 mm)."""
    out = []
    rad = cs.FIG.radius
    names = [w[0] for w in sc.walkers]
    starts = np.array([w[1] for w in sc.walkers], float).reshape(-1, 2)
    goals = np.array([w[3] for w in sc.walkers], float).reshape(-1, 2)
    for what, pts in (("starts", starts), ("goals", goals)):
        i, j = np.triu_indices(len(pts), 1)
        d = np.hypot(*(pts[i] - pts[j]).T)
        for a, b, dd in zip(i[d < 2 * rad], j[d < 2 * rad], d[d < 2 * rad]):
            out.append(f"{what} of {names[a]!r} and {names[b]!r} are {dd:.3f} m apart")
    for pname, _, size, pos, facing in sc.props:
        t = math.radians(facing)  # facing_deg: positive turns +x towards -z
        u = np.array([math.cos(t), -math.sin(t)])
        v = np.array([math.sin(t), math.cos(t)])
        q = goals - np.asarray(pos, float)
        inside = (np.abs(q @ u) < size[0] / 2 + rad) & (np.abs(q @ v) < size[2] / 2 + rad)
        out += [f"the goal of {names[k]!r} is inside prop {pname!r}" for k in np.where(inside)[0]]
    if sc.name.startswith("circle"):
        off = np.hypot(*(goals + starts).T)
        out += [f"the goal of {names[k]!r} is not opposite" for k in np.where(off > 1e-3)[0]]
    return out


# -- the suite over variants --------------------------------------------------------------------


def _p90(x) -> float:
    return float(np.percentile(x, 90)) if len(x) else math.nan


def _line(vname: str, res: dict) -> str:
    """One variant's line: ``!!`` first where a walker did not arrive or a gap was < 0."""
    rat = res["ratios"]
    bad = res["arrived"] < res["walkers"] or res["min_body_gap_m"] < 0
    mw = len(res.get("make_way_failed", ()))
    return (
        f"{'!! ' if bad else ''}{vname}: arrived {res['arrived']}/{res['walkers']} "
        f"({len(res['failed'])} failed, {len(res['out_of_clock'])} out of clock"
        f"{f', {mw} make-way failed' if mw else ''}), "
        f"least gap {res['min_body_gap_m']:.3f} m, mean ratio "
        f"{np.mean(rat) if rat else math.nan:.2f}, p90 {_p90(rat):.2f}"
    )


def _scenario_line(name: str, v: dict) -> str:
    p = [_p90(r["ratios"]) for r in v.values()]
    return (
        f"{name} p90 over {len(p)} variants: mean {np.mean(p):.2f}, min {np.min(p):.2f}, "
        f"max {np.max(p):.2f} ({' '.join(f'{x:.2f}' for x in p)})"
    )


def figures(per: dict) -> dict:
    """``{"per", "pooled_p90", "variant_p90": {k: p90 over the scenarios' variant k}, "worst":
    [lines]}`` of per-variant results ``per`` (``{name: {k: result}}``)."""
    pooled = _p90([x for v in per.values() for r in v.values() for x in r["ratios"]])
    ks = sorted({k for v in per.values() for k in v})
    vp = {k: _p90([x for v in per.values() if k in v for x in v[k]["ratios"]]) for k in ks}
    worst = [
        _line(f"{name}@{k}" if k else name, r)
        for name, v in per.items()
        for k, r in v.items()
        if r["arrived"] < r["walkers"] or r["min_body_gap_m"] < 0
    ]
    return {"per": per, "pooled_p90": pooled, "variant_p90": vp, "worst": worst}


def measure_seeds(cs, names, seeds: int, out=None, avoid=None, alone=None, first=0) -> dict:
    """Measure variants first..seeds (default 0..seeds) of each scenario in names with
    crowd_suite ``cs``, walking with ``avoid`` (None: ``cs.AVOID``), printing as it goes
    (``out``: a function of a line; None: print); ``alone`` caches each variant's alone frames
    (``NAME@K`` -> ``cs.alone_frames``) across calls. Returns :func:`figures` (the results
    without their runs)."""
    out = out or (lambda s: print(s, flush=True))
    alone = {} if alone is None else alone
    per: dict = {}
    for name in names:
        per[name] = {}
        for k in range(first, seeds + 1):
            t0 = time.perf_counter()
            vname = f"{name}@{k}" if k else name
            sc = cs.scenario(vname)
            if f"{name}@{k}" not in alone:  # the same for both paths (nobody to avoid)
                alone[f"{name}@{k}"] = cs.alone_frames(sc, avoid)
            res = cs.measure(sc, alone=alone[f"{name}@{k}"], avoid=avoid)
            run = res.pop("run")
            # walks that ended ok with the body off the goal (not arrived, not failed): m off
            off = np.hypot(*(run.body[-1] - run.goals).T) if len(run.body) else []
            res["off_goal"] = {
                n: round(float(d), 3)
                for n, d, a in zip(run.names, off, cs.arrived(run))
                if not a and n in run.done and run.done[n].ok
            }
            per[name][k] = res
            out(
                f"{_line(vname, res)}, skate {res['foot_skate_frames']} "
                f"({time.perf_counter() - t0:.0f} s)"
            )
            for line in cs.problem_lines(res):
                out(line)
            for n, d in res["off_goal"].items():
                out(f"  {n} ended its walk ok {d:.3f} m from its goal")
        out(_scenario_line(name, per[name]))
    return figures(per)


def summary(fig: dict) -> list[str]:
    """The pooled lines of :func:`figures`: the pooled p90, the per-variant pooled p90s' mean,
    range and sd, arrival and least gap over every run, and the ``!!`` variants again."""
    vp = list(fig["variant_p90"].values())
    per = fig["per"]
    walkers = sum(r["walkers"] for v in per.values() for r in v.values())
    arrived = sum(r["arrived"] for v in per.values() for r in v.values())
    gap = min(r["min_body_gap_m"] for v in per.values() for r in v.values())
    mw = sum(len(r.get("make_way_failed", ())) for v in per.values() for r in v.values())
    lines = [
        f"pooled over {len(vp)} variants of {len(per)} scenarios: p90 {fig['pooled_p90']:.3f}; "
        f"per-variant pooled p90 mean {np.mean(vp):.3f}, min {np.min(vp):.3f}, max "
        f"{np.max(vp):.3f}, sd {np.std(vp):.3f} ({' '.join(f'{x:.3f}' for x in vp)})",
        f"arrival {arrived}/{walkers}, least gap {gap:.4f} m, make-way failures {mw}",
    ]
    if fig["worst"]:
        lines.append(f"!! {len(fig['worst'])} variants with a walker not arrived or a gap < 0:")
        lines += [f"!!   {w.removeprefix('!! ')}" for w in fig["worst"]]
    return lines


def save(fig: dict, path: str) -> None:
    """Write the per-variant figures of ``fig`` as JSON (what :func:`load` reads back)."""
    import json

    keep = ("walkers", "arrived", "failed", "out_of_clock", "min_body_gap_m", "ratios", "off_goal")
    keep += ("make_way_failed",)  # (a file saved before it has none)
    per = {
        n: {str(k): {f: r[f] for f in keep if f in r} for k, r in v.items()}
        for n, v in fig["per"].items()
    }
    with open(path, "w") as f:
        json.dump(per, f, indent=1)


def load(paths) -> dict:
    """:func:`figures` of the files :func:`save` wrote (merged: a later file's scenario wins)."""
    import json

    per: dict = {}
    for path in paths:
        with open(path) as f:
            for name, v in json.load(f).items():
                per[name] = {int(k): r for k, r in v.items()}
    return figures(per)


def against(fig: dict, base: dict) -> list[str]:
    """Lines comparing ``fig`` with ``base`` variant by variant (the variants both ran): per
    scenario the p90s' mean each and how many variants' p90 fell, and the pooled p90s."""
    lines = []
    common = {}
    for name, v in fig["per"].items():
        ks = sorted(set(v) & set(base["per"].get(name, {})))
        if not ks:
            continue
        common[name] = ks
        a = [_p90(v[k]["ratios"]) for k in ks]
        b = [_p90(base["per"][name][k]["ratios"]) for k in ks]
        d = " ".join(f"{x - y:+.2f}" for x, y in zip(a, b))
        lines.append(
            f"{name}: p90 mean {np.mean(a):.2f} against {np.mean(b):.2f}, lower in "
            f"{sum(x < y for x, y in zip(a, b))} of {len(ks)} variants ({d})"
        )
    pa = _p90([x for n, ks in common.items() for k in ks for x in fig["per"][n][k]["ratios"]])
    pb = _p90([x for n, ks in common.items() for k in ks for x in base["per"][n][k]["ratios"]])
    lines.append(f"pooled p90 over the common variants: {pa:.3f} against {pb:.3f}")
    return lines


def main(cs, argv) -> None:
    """``--seeds N [--avoid plan|orca] [NAME ...]`` with crowd_suite ``cs``."""
    import argparse

    ap = argparse.ArgumentParser(description="The crowd suite over seeded variants (issue 17).")
    ap.add_argument("names", nargs="*", help=f"scenarios (default all): {', '.join(cs.SCENARIOS)}")
    ap.add_argument("--seeds", type=int, help="variants 1..N (and 0) of each")
    ap.add_argument("--first", type=int, default=0, help="from variant K on (a hunt: 8..11)")
    ap.add_argument("--avoid", default=cs.AVOID, choices=("", "plan", "orca"))
    ap.add_argument("--save", metavar="FILE", help="write the per-variant figures there (JSON)")
    ap.add_argument("--pool", metavar="FILE", nargs="+", help="run nothing: pool saved files")
    ap.add_argument("--against", metavar="FILE", help="compare variant by variant with a save")
    args = ap.parse_args(argv)
    if args.pool:
        fig = load(args.pool)
        for name, v in fig["per"].items():
            for k, r in v.items():
                print(_line(f"{name}@{k}" if k else name, r))
            print(_scenario_line(name, v))
    else:
        if args.seeds is None or args.seeds < 0:
            ap.error("--seeds N needs N >= 0 (or --pool FILE ...)")
        cs.AVOID = args.avoid
        fig = measure_seeds(cs, args.names or cs.SCENARIOS, args.seeds, first=args.first)
    if args.save:
        save(fig, args.save)
    for line in summary(fig) + (against(fig, load([args.against])) if args.against else []):
        print(line, flush=True)


if __name__ == "__main__":
    import importlib.util
    from pathlib import Path

    _path = Path(__file__).resolve().parent / "crowd_suite.py"
    _spec = importlib.util.spec_from_file_location("crowd_suite", _path)
    _cs = importlib.util.module_from_spec(_spec)
    sys.modules.setdefault("crowd_suite", _cs)
    _spec.loader.exec_module(_cs)
    main(_cs, sys.argv[1:])
