"""Hand-built rooms that the planner's tests (tests/test_planning_exact.py) and the bench
reference's tests (tests/test_plan_reference.py) both use, built as the bench builds its
rooms, and the hand computation of a shortest length round discs."""

from __future__ import annotations

import math

import numpy as np

from bas.planning import Rect
from bench.plan_bench import wall_from_to


def doorway_enclosure():
    """The bench's enclosure_open room that the old reference called shut: four walls from
    corner to corner (rotated by -90, 180 and 90 degrees), overlapping by their half thickness,
    a doorway of 1 cm once grown by the clearance (0.35 m) in the south wall. Grown, the east
    wall's corner arc ends on the line of the south wall's side, where shapely's union leaves
    two points 1e-15 m apart. From outside, east, the shortest way wraps the south-east corner
    disc and the lower disc of the doorway's east end, then goes straight up through the
    doorway.

    Returns ``(walls, clearance, bounds, start, goal, discs)``: the discs (centres, radius the
    clearance) the shortest way wraps, in order from ``start``."""
    cx, cz, hw, hh, r, h = 4.98896, 4.21531, 1.16021, 1.61254, 0.35, 0.05
    m, door = cx + 0.00893, 0.01 + 2 * r
    sw, se, ne, nw = (cx - hw, cz - hh), (cx + hw, cz - hh), (cx + hw, cz + hh), (cx - hw, cz + hh)
    walls = [
        wall_from_to((sw[0] - h, sw[1]), (m - door / 2, sw[1]), "wall_s1"),
        wall_from_to((m + door / 2, sw[1]), (se[0] + h, se[1]), "wall_s2"),
        wall_from_to((se[0], se[1] - h), (ne[0], ne[1] + h), "wall_e"),
        wall_from_to((ne[0] + h, ne[1]), (nw[0] - h, nw[1]), "wall_n"),
        wall_from_to((nw[0], nw[1] + h), (sw[0], sw[1] - h), "wall_w"),
    ]
    discs = [(se[0] + h, se[1] - h), (m + door / 2, se[1] - h)]
    return walls, r, (0.0, 0.0, 9.0, 9.0), (7.35, 4.63), (4.97, 4.47), discs


def wall(x0, z0, x1, z1, name, half=0.05):
    """A wall along the x or z axis from (x0, z0) to (x1, z1), ``2 half`` thick."""
    if z0 == z1:
        return Rect(((x0 + x1) / 2, z0), (abs(x1 - x0) / 2, half), 0.0, name)
    return Rect((x0, (z0 + z1) / 2), (half, abs(z1 - z0) / 2), 0.0, name)


def wrap_length(start, goal, centres, r) -> float:
    """The path from start wrapping the discs ``centres`` (radius r) clockwise, each on the
    path's right, to goal: two tangents, the centre-to-centre segments (outer tangents of equal
    discs are as long) and r times the whole clockwise heading change."""
    s, g = np.asarray(start, float), np.asarray(goal, float)
    c = [np.asarray(p, float) for p in centres]
    ds, dg = np.hypot(*(c[0] - s)), np.hypot(*(c[-1] - g))
    h0 = math.atan2(*(c[0] - s)[::-1]) + math.asin(r / ds)
    h1 = math.atan2(*(c[-1] - g)[::-1]) - math.asin(r / dg) - math.pi
    turn = (h0 - h1) % (2.0 * math.pi)
    between = sum(np.hypot(*(b - a)) for a, b in zip(c[:-1], c[1:]))
    return math.sqrt(ds * ds - r * r) + between + r * turn + math.sqrt(dg * dg - r * r)
