"""The path planner (bas.planning) against an independent exact optimum, in seeded rooms.

Suites (walker clearance 0.35 m, the floor rectangle bounding every plan):

* ``random_N`` for N = 5, 10, 20, 40: N obstacles, half circles (diameter 0.2-1.5 m), half
  rotated rectangles (sides 0.2-1.5 m), on a square floor of about 3.6 m^2 per obstacle;
  start and goal free points at least half the floor's side apart (in a room where no path
  exists, too);
* ``restaurant``: 4 x 4 tables with 4 chairs each, jittered;
* ``wall_gaps``: a wall across the room with one or two doorways, some as narrow as 5 mm once
  the walls are grown;
* ``u_trap``: the start inside a U of walls whose opening faces away from the goal;
* ``enclosure_open`` / ``enclosure_shut``: four walls round the goal (or the start) with one
  doorway (5 mm to 0.6 m once grown), or none.

The reference is :class:`bench.plan_reference.Reference` (shapely + networkx, nothing of
bas.planning). Figures printed (``NAME VALUE UNIT``):

* ``plan_found_rate_N`` (N = 20, 40): paths found / queries where the reference has one;
* ``plan_length_ratio_p95_N``, ``plan_length_ratio_max_N``: planner length / optimum;
* ``plan_ms_p99_N``: the 99th percentile of one query's time, the room already indexed;
  ``plan_first_ms_p99_N``: each room's first query and the one that built the room's index
  (the first that the exact method answered). Times are the process's CPU time
  (``time.process_time``), which other processes on a shared machine disturb less than the
  wall clock does;
* ``plan_no_path_proved_rate``: over every suite, queries where the reference has no path that
  the planner answers ``Failure.NO_PATH``;
* ``plan_found_rate_structured``, ``plan_length_ratio_max_structured``: the structured suites;
* ``plan_collisions``: returned paths that leave the reference's free region (by > 1 um);
* ``plan_reference_misses``: queries where the reference finds no path but the planner's path
  lies in the reference's own free region (the reference at fault; goal 0);
* ``plan_length_ratio_median``: all suites;
* ``plan_crowd_us_p50``, ``plan_crowd_us_p90``: one plan's CPU time (us) in a seeded crowd's
  rooms (:func:`crowd_us`), the plans', grown obstacles' and rooms' memos empty (the disc
  pairs' memo, ``_tangents._disc_pairs``, stays warm; in a crowd nearly every room is new: the
  others have moved), the cost that issue 17's crowds pay a plan.

Goals: found rate 1.0, p95 <= 1.05, max <= 1.15, no-path proved 1.0, p99 <= 20 ms,
collisions 0, reference misses 0. ``python -m bench.plan_bench`` prints the rows; ``-v`` prints
every suite, its worst ratio and every query where the planner and the reference differ.
"""

from __future__ import annotations

import math
import sys
import time

import numpy as np

from bas.planning import Circle, Failure, Rect, path_length, plan_path
from bas.planning._exact import room_for
from bench.plan_reference import Reference

SEED = 20261217
CLEARANCE_M = 0.35
WALL_HALF_M = 0.05  # a wall 10 cm thick
RANDOM_SUITES = {5: (12, 5), 10: (12, 5), 20: (16, 5), 40: (16, 5)}  # N: (rooms, queries)
STRUCTURED_ROOMS = 6


# -- rooms ----------------------------------------------------------------------------------


def _random_room(rng, n: int):
    side = max(5.0, math.sqrt(3.6 * n))
    obs = []
    for i in range(n):
        c = tuple(rng.uniform(0.0, side, 2))
        if i % 2 == 0:
            obs.append(Circle(c, rng.uniform(0.1, 0.75), f"c{i}"))
        else:
            half = tuple(rng.uniform(0.1, 0.75, 2))
            obs.append(Rect(c, half, rng.uniform(0.0, 180.0), f"r{i}"))
    return obs, (0.0, 0.0, side, side)


def wall_from_to(a, b, name):
    """A wall from floor point a to b (its centre line), 10 cm thick, rotated by the angle of
    a-b (so cos and sin of 90 degrees come out 6e-17, not 0, as in the bench's rooms)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    d = b - a
    length = float(np.hypot(*d))
    ang = -math.degrees(math.atan2(d[1], d[0]))  # local +x along a-b (bas.planning convention)
    c = (a + b) / 2.0
    return Rect((c[0], c[1]), (length / 2.0, WALL_HALF_M), ang, name)


def _gap_width(rng):
    """A doorway's width once grown: 5 mm, 1 cm, 5 cm or up to 0.8 m."""
    return float(rng.choice([0.005, 0.01, 0.05, rng.uniform(0.1, 0.8)]))


def _restaurant(rng):
    obs = []
    for i in range(4):
        for j in range(4):
            c = np.array([1.6 + 2.3 * i, 1.6 + 2.3 * j]) + rng.uniform(-0.25, 0.25, 2)
            r = rng.uniform(0.35, 0.5)
            obs.append(Circle(tuple(c), r, f"table{i}{j}"))
            a0 = rng.uniform(0.0, 2.0 * math.pi)
            for k in range(4):
                a = a0 + k * math.pi / 2.0
                p = c + (r + 0.3) * np.array([math.cos(a), math.sin(a)])
                obs.append(Circle(tuple(p), 0.22, f"chair{i}{j}{k}"))
    return obs, (0.0, 0.0, 10.0, 10.0)


def _wall_gaps(rng):
    w, h = 10.0, 6.0
    n_gaps = int(rng.integers(1, 3))
    widths = [_gap_width(rng) + 2.0 * CLEARANCE_M for _ in range(n_gaps)]
    centres = sorted(rng.uniform(0.8, h - 0.8, n_gaps))
    if n_gaps == 2 and centres[1] - centres[0] < 1.5:
        centres = [centres[0], min(centres[0] + 1.5, h - 0.5)]
    x = w / 2.0 + rng.uniform(-1.0, 1.0)
    edges = [0.0]
    for c, gw in zip(centres, widths):
        edges += [c - gw / 2.0, c + gw / 2.0]
    edges.append(h)
    obs = [
        wall_from_to((x, edges[k]), (x, edges[k + 1]), f"wall{k // 2}")
        for k in range(0, len(edges), 2)
        if edges[k + 1] - edges[k] > 1e-3
    ]
    return obs, (0.0, 0.0, w, h), ("left", "right", x)


def _u_trap(rng):
    side = 9.0
    c = np.array([side / 2.0, side / 2.0]) + rng.uniform(-0.5, 0.5, 2)
    a = rng.uniform(0.0, 2.0 * math.pi)
    u, v = np.array([math.cos(a), math.sin(a)]), np.array([-math.sin(a), math.cos(a)])
    depth, width = rng.uniform(1.5, 3.0), rng.uniform(1.8, 3.0)
    back = c + u * depth / 2.0  # the closed side faces +u, the goal's way
    p1, p2 = back + v * width / 2.0, back - v * width / 2.0
    q1, q2 = p1 - u * depth, p2 - u * depth
    obs = [
        wall_from_to(p1, p2, "u_back"),
        wall_from_to(p1, q1, "u_left"),
        wall_from_to(p2, q2, "u_right"),
    ]
    start = c + u * (depth / 2.0 - 0.6)
    goal = c + u * (depth / 2.0 + rng.uniform(1.0, 2.5)) + v * rng.uniform(-1.0, 1.0)
    return obs, (0.0, 0.0, side, side), [(tuple(start), tuple(goal))]


def _enclosure(rng, door: bool):
    side = 9.0
    c = np.array([side / 2.0, side / 2.0]) + rng.uniform(-0.5, 0.5, 2)
    hw, hh = rng.uniform(1.0, 2.0), rng.uniform(1.0, 2.0)
    corners = [c + (sx * hw, sz * hh) for sx, sz in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    obs = []
    for k in range(4):
        a, b = corners[k], corners[(k + 1) % 4]
        d = (b - a) / np.hypot(*(b - a))
        a, b = a - d * WALL_HALF_M, b + d * WALL_HALF_M  # overlapping at the corners
        if door and k == 0:
            gw = float(rng.choice([0.005, 0.01, rng.uniform(0.05, 0.6)])) + 2 * CLEARANCE_M
            m = (a + b) / 2.0 + d * rng.uniform(-0.3, 0.3)
            obs += [
                wall_from_to(a, m - d * gw / 2, "wall_s1"),
                wall_from_to(m + d * gw / 2, b, "wall_s2"),
            ]
        else:
            obs.append(wall_from_to(a, b, ("wall_s", "wall_e", "wall_n", "wall_w")[k]))
    inside = tuple(c + rng.uniform(-0.3, 0.3, 2))
    outside = tuple(c + np.array([hw + 1.2, rng.uniform(-hh, hh)]))
    pairs = [(outside, inside), (inside, outside)]
    return obs, (0.0, 0.0, side, side), pairs


def _free_points(rng, ref: Reference, floor, count: int, min_apart: float):
    x0, z0, x1, z1 = floor
    out = []
    for _ in range(400 * count):
        if len(out) >= count:
            break
        s = (float(rng.uniform(x0, x1)), float(rng.uniform(z0, z1)))
        g = (float(rng.uniform(x0, x1)), float(rng.uniform(z0, z1)))
        if math.hypot(g[0] - s[0], g[1] - s[1]) < min_apart:
            continue
        if ref.region.covers(_pt(s)) and ref.region.covers(_pt(g)):
            out.append((s, g))
    return out


def _pt(p):
    from shapely.geometry import Point

    return Point(p)


# -- measuring ------------------------------------------------------------------------------


def _run_room(obs, floor, pairs, ref: Reference, rec: dict) -> None:
    room = rec["rooms"]
    rec["rooms"] += 1
    for q, (s, g) in enumerate(pairs):
        built = room_for.cache_info().misses
        t0 = time.process_time()
        res = plan_path(s, g, obs, clearance=CLEARANCE_M, bounds=floor)
        ms = (time.process_time() - t0) * 1e3
        # the query that indexed the room (the first the exact method answered, which need not
        # be the room's first query) is timed apart
        indexed = room_for.cache_info().misses != built
        (rec["first_ms"] if indexed or q == 0 else rec["ms"]).append(ms)
        opt = ref.length(s, g)
        where = (room, q)
        if opt is None:
            rec["none"] += 1
            if res.failure == Failure.NO_PATH:
                rec["proved"] += 1
            else:
                rec["misses"].append((where, res.failure.value or "found"))
                if res.ok and ref.covers_path((s,) + res.waypoints):
                    # the planner's path lies in the reference's own free region: the
                    # reference is wrong, not the planner
                    rec["ref_misses"] += 1
            continue
        rec["exist"] += 1
        if res.ok:
            rec["found"] += 1
            ratio = path_length(s, res.waypoints) / max(opt, 1e-12)
            rec["ratios"].append(ratio)
            if ratio > rec["worst"][0]:
                rec["worst"] = (ratio, where)
            if not ref.covers_path((s,) + res.waypoints):
                rec["collisions"] += 1
        else:
            rec["misses"].append((where, res.failure.value))


def _record():
    return {
        "ms": [],
        "first_ms": [],
        "ratios": [],
        "exist": 0,
        "found": 0,
        "none": 0,
        "proved": 0,
        "collisions": 0,
        "ref_misses": 0,
        "rooms": 0,
        "misses": [],  # ((room, query), what the planner said) where it and the reference differ
        "worst": (0.0, None),  # the largest ratio and its (room, query)
    }


def measure(seed: int = SEED) -> dict:
    """Every suite's record: times (ms), ratios, counts."""
    rng = np.random.default_rng(seed)
    out = {}
    for n, (rooms, queries) in RANDOM_SUITES.items():
        rec = out[f"random_{n}"] = _record()
        for _ in range(rooms):
            obs, floor = _random_room(rng, n)
            ref = Reference(obs, CLEARANCE_M, floor)
            pairs = _free_points(rng, ref, floor, queries, 0.5 * (floor[2] - floor[0]))
            _run_room(obs, floor, pairs, ref, rec)
    for name in ("restaurant", "wall_gaps", "u_trap", "enclosure_open", "enclosure_shut"):
        rec = out[name] = _record()
        for _ in range(STRUCTURED_ROOMS):
            if name == "restaurant":
                obs, floor = _restaurant(rng)
                ref = Reference(obs, CLEARANCE_M, floor)
                pairs = _free_points(rng, ref, floor, 4, 4.0)
            elif name == "wall_gaps":
                obs, floor, (_, _, x) = _wall_gaps(rng)
                ref = Reference(obs, CLEARANCE_M, floor)
                pairs = [
                    (
                        (float(rng.uniform(0.5, x - 1.0)), float(rng.uniform(0.5, floor[3] - 0.5))),
                        (
                            float(rng.uniform(x + 1.0, floor[2] - 0.5)),
                            float(rng.uniform(0.5, floor[3] - 0.5)),
                        ),
                    )
                    for _ in range(2)
                ]
            elif name == "u_trap":
                obs, floor, pairs = _u_trap(rng)
                ref = Reference(obs, CLEARANCE_M, floor)
            else:
                obs, floor, pairs = _enclosure(rng, name == "enclosure_open")
                ref = Reference(obs, CLEARANCE_M, floor)
            _run_room(obs, floor, pairs, ref, rec)
    return out


#: The crowd's rooms: the walker's clearance and the floor (m), rooms and plans per room
CROWD_CLEARANCE_M = 0.3
CROWD_FLOOR = (-4.0, -4.0, 4.0, 4.0)
CROWD_ROOMS = 120


def _crowd_room(rng) -> tuple[list, tuple, tuple]:
    """One walker's planning room in a lane swap: 1 to 10 others near its way from x = -3 to
    x = 3, each a body (a circle of 0.25 m) or the area it sweeps over its next swings (a
    rectangle along its heading, turned up to 40 degrees either way), some within reach of
    the start (which is then inside a grown obstacle: the planner moves it out first)."""
    z0 = float(rng.uniform(-1.5, 1.5))
    start, goal = (-3.0, z0), (3.0, float(z0 + rng.uniform(-0.5, 0.5)))
    obs = []
    for k in range(int(rng.integers(1, 11))):
        c = (float(rng.uniform(-2.6, 2.3)), float(z0 + rng.uniform(-1.2, 1.2)))
        if rng.random() < 0.4:
            obs.append(Circle(c, 0.25, f"w{k}"))
        else:
            half = (float(rng.uniform(0.3, 0.7)), 0.25)
            obs.append(Rect(c, half, float(rng.uniform(-40.0, 40.0)) + 180.0 * k, f"w{k}"))
    return obs, start, goal


def crowd_us(seed: int = SEED) -> list[float]:
    """CPU time (us) of each plan in :data:`CROWD_ROOMS` seeded crowd rooms, with the
    planner's memos of plans, grown obstacles, indexed rooms and the pieces rooms share
    (:mod:`bas.planning._reuse`) emptied first (the small memo of which discs a room's
    tangents may join, ``_tangents._disc_pairs``, stays warm: it is keyed by a room's
    make-up, which crowds repeat)."""
    from bas.planning import _plan, _reuse

    rng = np.random.default_rng(seed + 17)
    out = []
    for _ in range(CROWD_ROOMS):
        obs, start, goal = _crowd_room(rng)
        _plan._plan.cache_clear()
        _plan._prepared.cache_clear()
        room_for.cache_clear()
        _reuse.clear()
        t0 = time.process_time()
        plan_path(start, goal, obs, CROWD_CLEARANCE_M, bounds=CROWD_FLOOR, arc_overshoot=0.02)
        out.append((time.process_time() - t0) * 1e6)
    return out


def _p(values, q: float) -> float:
    return float(np.percentile(values, q)) if len(values) else float("nan")


def run(verbose: bool = False) -> list[tuple[str, float, str]]:
    recs = measure()
    rows = []
    for n in (20, 40):
        r = recs[f"random_{n}"]
        rows += [
            (f"plan_found_rate_{n}", r["found"] / max(r["exist"], 1), "ratio"),
            (f"plan_length_ratio_p95_{n}", _p(r["ratios"], 95), "ratio"),
            (f"plan_length_ratio_max_{n}", max(r["ratios"], default=float("nan")), "ratio"),
            (f"plan_ms_p99_{n}", _p(r["ms"], 99), "ms"),
            (f"plan_first_ms_p99_{n}", _p(r["first_ms"], 99), "ms"),
        ]
    none = sum(r["none"] for r in recs.values())
    proved = sum(r["proved"] for r in recs.values())
    structured = [recs[k] for k in recs if not k.startswith("random_")]
    s_ratios = [x for r in structured for x in r["ratios"]]
    all_ratios = [x for r in recs.values() for x in r["ratios"]]
    rows += [
        ("plan_no_path_proved_rate", proved / max(none, 1), "ratio"),
        (
            "plan_found_rate_structured",
            sum(r["found"] for r in structured) / max(sum(r["exist"] for r in structured), 1),
            "ratio",
        ),
        ("plan_length_ratio_max_structured", max(s_ratios, default=float("nan")), "ratio"),
        ("plan_collisions", float(sum(r["collisions"] for r in recs.values())), "paths"),
        ("plan_reference_misses", float(sum(r["ref_misses"] for r in recs.values())), "queries"),
        ("plan_length_ratio_median", float(np.median(all_ratios)), "ratio"),
    ]
    crowd = crowd_us()
    rows += [("plan_crowd_us_p50", _p(crowd, 50), "us"), ("plan_crowd_us_p90", _p(crowd, 90), "us")]
    if verbose:
        for name, r in recs.items():
            print(
                f"# {name}: found {r['found']}/{r['exist']}, no path proved"
                f" {r['proved']}/{r['none']}, ratio p95 {_p(r['ratios'], 95):.4f} max"
                f" {max(r['ratios'], default=float('nan')):.4f}, ms p50 {_p(r['ms'], 50):.2f}"
                f" p99 {_p(r['ms'], 99):.2f}, first p99 {_p(r['first_ms'], 99):.2f},"
                f" collisions {r['collisions']}"
            )
            if r["worst"][1] is not None:
                print(f"#   worst ratio {r['worst'][0]:.4f} at (room, query) {r['worst'][1]}")
            for where, said in r["misses"]:
                print(f"#   differs from the reference at (room, query) {where}: {said}")
    return rows


if __name__ == "__main__":
    t0 = time.perf_counter()
    for name, value, unit in run(verbose="-v" in sys.argv):
        print(f"{name} {value:.6g} {unit}")
    if "-v" in sys.argv:
        print(f"# {time.perf_counter() - t0:.1f} s")
