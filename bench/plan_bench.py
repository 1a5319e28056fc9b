"""Benchmarks of the segment-subdivision planner (bas.planning, seed 4.4.1).

``run()`` returns ``(name, value, unit)`` rows:

* ``plan_us_per_query_20_obstacles``: mean wall time of one :func:`bas.planning.plan_path` call
  in seeded 8 m x 8 m rooms of 17 circles and 3 rectangles, walker clearance 0.25 m
  (successful and failed queries alike).
* ``plan_length_ratio_median``: over 200 seeded rooms, the median of the planner's path length
  over the shortest path of the visibility graph of the same grown obstacles (each grown circle
  replaced by its circumscribed 32-gon, slightly larger than the circle); only rooms where
  both find a path count. Goal: <= 1.10.

``python -m bench.plan_bench`` prints one ``NAME VALUE UNIT`` line per row.
"""

from __future__ import annotations

import math
import time

import networkx as nx
import numpy as np

from bas.planning import Circle, Rect, path_length, plan_path

SEED = 20240501
ROOM_M = 8.0
CLEARANCE_M = 0.25
POLY_SIDES = 32
_TOL = 1e-9


# -- rooms --------------------------------------------------------------------------------


def _obstacles(rng, n_circles: int, n_rects: int):
    obs = []
    for i in range(n_circles):
        c = rng.uniform(0.5, ROOM_M - 0.5, 2)
        obs.append(Circle((c[0], c[1]), rng.uniform(0.15, 0.45), f"c{i}"))
    for i in range(n_rects):
        c = rng.uniform(1.0, ROOM_M - 1.0, 2)
        half = (rng.uniform(0.3, 1.2), rng.uniform(0.2, 0.5))
        obs.append(Rect((c[0], c[1]), half, rng.uniform(0.0, 180.0), f"r{i}"))
    return obs


def _free_point(rng, polys, min_from=None, min_dist=0.0, tries=200):
    for _ in range(tries):
        p = rng.uniform(0.0, ROOM_M, 2)
        if min_from is not None and np.hypot(*(p - min_from)) < min_dist:
            continue
        if not _inside_any(p, polys):
            return p
    return None


def _room(rng, n_circles: int, n_rects: int):
    """Obstacles, their grown polygons, and a start and goal outside both."""
    while True:
        obs = _obstacles(rng, n_circles, n_rects)
        polys = [_polygon(ob.grown(CLEARANCE_M)) for ob in obs]
        s = _free_point(rng, polys)
        if s is None:
            continue
        g = _free_point(rng, polys, s, 3.0)
        if g is None:
            continue
        return obs, polys, (float(s[0]), float(s[1])), (float(g[0]), float(g[1]))


# -- the reference: visibility graph over convex polygons -----------------------------------


def _polygon(ob) -> np.ndarray:
    """(K, 2) counter-clockwise vertices: a rectangle's corners, or the circumscribed 32-gon."""
    if isinstance(ob, Rect):
        return np.array(ob.corners()[::-1] if _area(np.array(ob.corners())) < 0 else ob.corners())
    k = np.arange(POLY_SIDES)
    ang = (k + 0.5) * 2.0 * math.pi / POLY_SIDES
    big = ob.radius / math.cos(math.pi / POLY_SIDES)
    return np.asarray(ob.center) + big * np.stack([np.cos(ang), np.sin(ang)], axis=1)


def _area(v: np.ndarray) -> float:
    x, y = v[:, 0], v[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def _halfplanes(poly: np.ndarray):
    """Outward normals (K, 2) and offsets (K,) with n . p <= c inside."""
    e = np.roll(poly, -1, axis=0) - poly
    n = np.stack([e[:, 1], -e[:, 0]], axis=1)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    return n, (n * poly).sum(1)


def _inside_any(p, polys) -> bool:
    for poly in polys:
        n, c = _halfplanes(poly)
        if np.all(n @ p < c - _TOL):
            return True
    return False


def _visibility_length(start, goal, polys) -> float | None:
    hp = [_halfplanes(p) for p in polys]
    pad = max(len(p) for p in polys)
    normals = np.zeros((len(polys), pad, 2))
    offsets = np.zeros((len(polys), pad))
    for k, (n, c) in enumerate(hp):
        normals[k, : len(c)], offsets[k, : len(c)] = n, c
        normals[k, len(c) :], offsets[k, len(c) :] = n[0], c[0]  # repeat: harmless
    centres = np.array([p.mean(0) for p in polys])
    radii = np.array([np.max(np.hypot(*(p - p.mean(0)).T)) for p in polys])

    verts = np.concatenate(polys)
    keep = [v for v in verts if not _inside_any(v, polys)]
    nodes = np.array([start, goal] + keep)
    i, j = np.triu_indices(len(nodes), 1)
    a, b = nodes[i], nodes[j]
    d = b - a
    dd = (d * d).sum(1)
    # Prefilter by each polygon's circumscribed circle.
    f = a[:, None, :] - centres[None]
    t = np.clip(-(f * d[:, None, :]).sum(2) / np.maximum(dd[:, None], 1e-300), 0.0, 1.0)
    closest = f + t[..., None] * d[:, None, :]
    near = (closest**2).sum(2) < radii[None] ** 2
    e_idx, k_idx = np.nonzero(near)
    blocked = np.zeros(len(a), dtype=bool)
    if e_idx.size:
        n = normals[k_idx]  # (P, K, 2)
        num = offsets[k_idx] - _TOL - np.einsum("pkc,pc->pk", n, a[e_idx])
        den = np.einsum("pkc,pc->pk", n, d[e_idx])
        with np.errstate(divide="ignore", invalid="ignore"):
            r = num / den
        enter = np.max(np.where(den < 0, r, -np.inf), axis=1)
        leave = np.min(np.where(den > 0, r, np.inf), axis=1)
        outside = np.any((den == 0) & (num < 0), axis=1)
        hit = ~outside & (np.maximum(enter, 0.0) < np.minimum(leave, 1.0))
        np.logical_or.at(blocked, e_idx, hit)
    g = nx.Graph()
    free = ~blocked
    g.add_weighted_edges_from(zip(i[free], j[free], np.sqrt(dd[free])))
    try:
        return float(nx.shortest_path_length(g, 0, 1, weight="weight"))
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        return None


# -- the two measures -----------------------------------------------------------------------


def length_ratios(n_rooms: int = 200, seed: int = SEED):
    """Per-room planner/optimal length ratios and the count of rooms each side solved."""
    rng = np.random.default_rng(seed)
    ratios, planner_ok, reference_ok = [], 0, 0
    for _ in range(n_rooms):
        obs, polys, s, g = _room(rng, int(rng.integers(3, 9)), int(rng.integers(1, 4)))
        res = plan_path(s, g, obs, clearance=CLEARANCE_M)
        ref = _visibility_length(s, g, polys)
        planner_ok += res.ok
        reference_ok += ref is not None
        if res.ok and ref is not None and ref > 0:
            ratios.append(path_length(s, res.waypoints) / ref)
    return np.array(ratios), planner_ok, reference_ok


def time_queries(n_rooms: int = 20, per_room: int = 10, seed: int = SEED + 1) -> float:
    """Mean microseconds per plan_path call with 20 obstacles."""
    rng = np.random.default_rng(seed)
    cases = []
    for _ in range(n_rooms):
        obs, polys, _, _ = _room(rng, 17, 3)
        for _ in range(per_room):
            s = _free_point(rng, polys)
            g = _free_point(rng, polys, s, 3.0)
            if s is not None and g is not None:
                cases.append((tuple(s), tuple(g), obs))
    for s, g, obs in cases[:10]:  # warm up
        plan_path(s, g, obs, clearance=CLEARANCE_M)
    t0 = time.perf_counter()
    for s, g, obs in cases:
        plan_path(s, g, obs, clearance=CLEARANCE_M)
    return (time.perf_counter() - t0) / len(cases) * 1e6


def run() -> list[tuple[str, float, str]]:
    us = time_queries()
    ratios, _, _ = length_ratios()
    return [
        ("plan_us_per_query_20_obstacles", float(us), "us"),
        ("plan_length_ratio_median", float(np.median(ratios)), "ratio"),
    ]


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.6g} {unit}")
