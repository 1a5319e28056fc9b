"""Hand-built rooms that the planner's tests (tests/test_planning_exact.py) and the bench
reference's tests (tests/test_plan_reference.py) both use, built as the bench builds its
rooms."""

from __future__ import annotations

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
