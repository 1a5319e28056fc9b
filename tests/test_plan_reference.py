"""The bench's exact reference (bench/plan_reference.py, shapely + networkx) on rooms whose
shortest lengths are known by hand, narrow doorways above all: a reference that closes a 5 mm
gap makes the planner's no-path figure wrong (it did: union_all's near-repeated points dropped
the corner where a grown wall's arc meets its side)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from planning_rooms import doorway_enclosure, wall, wrap_length

from bas.planning import Circle
from bench.plan_reference import QUAD_SEGS, Reference

#: The reference's polygonised arcs are inscribed: its length is below the true one by at
#: most this fraction of the arcs (and so of the whole path).
SAG = 1.0 - math.cos(math.pi / (4 * QUAD_SEGS))


def polyline_length(points) -> float:
    p = np.asarray(points, float)
    return float(np.hypot(*np.diff(p, axis=0).T).sum())


@pytest.mark.parametrize("gap", [0.005, 0.01, 0.05, 0.24])
def test_sharp_doorway_exact(gap):
    # Clearance 0: the walls are exact polygons, so the reference is exact. Wall at x = 5
    # (4.95-5.05), the lower part up to z = 2, the upper from 2 + gap. From below-left to
    # above-right the taut string turns counter-clockwise on the upper part's corner
    # (5.05, 2 + gap) and, in a doorway narrower than 3.4 cm (where the line from the start to
    # that corner meets the lower part), clockwise on the lower part's (4.95, 2) before it.
    obs = [wall(5.0, 0.0, 5.0, 2.0, "low"), wall(5.0, 2.0 + gap, 5.0, 6.0, "high")]
    floor = (0.0, 0.0, 10.0, 6.0)
    ref = Reference(obs, 0.0, floor)
    start, goal = (2.0, 1.0), (8.0, 4.0)
    if 1.0 + (1.0 + gap) * 2.95 / 3.05 < 2.0:
        best = polyline_length([start, (4.95, 2.0), (5.05, 2.0 + gap), goal])
    else:
        best = polyline_length([start, (5.05, 2.0 + gap), goal])
    assert ref.length(start, goal) == pytest.approx(best, abs=1e-9)
    assert ref.length(goal, start) == pytest.approx(best, abs=1e-9)
    # shut by 1 mm of overlap: none
    shut = [wall(5.0, 0.0, 5.0, 2.0, "low"), wall(5.0, 1.999, 5.0, 6.0, "high")]
    assert Reference(shut, 0.0, floor).length(start, goal) is None


@pytest.mark.parametrize("gap", [0.005, 0.2])
def test_grown_doorway_within_the_arcs_sag(gap):
    # Grown by 0.3 m the parts' ends are rounded (corner discs at (4.95, 2), (5.05, 2)) and
    # leave a gap of `gap`; the way goes over the lower part's end.
    c = 0.3
    obs = [wall(5.0, 0.0, 5.0, 2.0, "low"), wall(5.0, 2.0 + 2 * c + gap, 5.0, 6.0, "high")]
    floor = (0.0, 0.0, 10.0, 6.0)
    start, goal = (2.0, 1.0), (8.0, 1.0)
    best = wrap_length(start, goal, [(4.95, 2.0), (5.05, 2.0)], c)
    got = Reference(obs, c, floor).length(start, goal)
    assert got is not None and best * (1.0 - SAG) <= got <= best + 1e-9
    shut = [wall(5.0, 0.0, 5.0, 2.0, "low"), wall(5.0, 2.0 + 2 * c - 0.001, 5.0, 6.0, "high")]
    assert Reference(shut, c, floor).length(start, goal) is None


@pytest.mark.parametrize("door", [0.605, 0.61, 0.84])
def test_room_with_overlapping_walls_and_a_narrow_door(door):
    # Four walls overlapping at the corners (the union leaves points 1e-15 m apart there), a
    # doorway in the east wall 5 mm, 1 cm or 24 cm wide once grown by 0.3 m. In under the end
    # of wall_e2: its grown corner discs (2.05, door / 2) and (1.95, door / 2), radius 0.3.
    walls = [
        wall(-2.05, -2.0, 2.05, -2.0, "wall_s"),
        wall(-2.05, 2.0, 2.05, 2.0, "wall_n"),
        wall(-2.0, -2.05, -2.0, 2.05, "wall_w"),
        wall(2.0, -2.05, 2.0, -door / 2, "wall_e1"),
        wall(2.0, door / 2, 2.0, 2.05, "wall_e2"),
    ]
    ref = Reference(walls, 0.3, (-5.0, -5.0, 5.0, 5.0))
    z = door / 2
    for start, goal in (((4.0, 3.0), (0.0, z + 0.195)), ((0.0, z + 0.195), (4.0, 3.0))):
        best = wrap_length((4.0, 3.0), (0.0, z + 0.195), [(2.05, z), (1.95, z)], 0.3)
        got = ref.length(start, goal)
        assert got is not None and best * (1.0 - SAG) <= got <= best + 1e-9
    shut = walls[:3] + [wall(2.0, -2.05, 2.0, 2.05, "wall_e")]
    assert Reference(shut, 0.3, (-5.0, -5.0, 5.0, 5.0)).length((4.0, 3.0), (0.0, 0.0)) is None


def test_two_discs_five_mm_apart():
    # Circles of radius 0.2 grown by 0.3 m: discs of 0.5 whose rims are 5 mm apart at x = 0.
    c = 0.3
    obs = [Circle((-0.5025, 0.0), 0.2, "a"), Circle((0.5025, 0.0), 0.2, "b")]
    ref = Reference(obs, c, (-4.0, -4.0, 4.0, 4.0))
    assert ref.length((0.0, -3.0), (0.0, 3.0)) == pytest.approx(6.0, abs=1e-9)  # straight
    # From (-1.5, -3) to (1.5, 3) the straight line passes 0.449 m from each centre: the way
    # is through the gap, symmetric about the origin: from the origin along the inner tangent
    # (84.3 degrees) round b clockwise to the goal, and the same mirrored before it.
    start, goal = (-1.5, -3.0), (1.5, 3.0)
    best = 2.0 * wrap_length((0.0, 0.0), goal, [(0.5025, 0.0)], 0.5)
    got = ref.length(start, goal)
    assert got is not None and best * (1.0 - SAG) <= got <= best + 1e-9


def test_enclosure_walls_rotated_as_the_bench_builds_them():
    # The bench's enclosure_open room that the old reference called shut: four walls from
    # corner to corner (rotated by -90, 180 and 90 degrees), overlapping by their half
    # thickness, a doorway of 1 cm once grown by 0.35 m in the south wall. Grown, the east
    # wall's corner arc ends on the line of the south wall's side, where the union leaves two
    # points 1e-15 m apart: the corner vanished and the graph fell in two. From outside, east,
    # the way wraps the south-east corner disc (6.199, 2.553) and the lower disc of the
    # doorway's east end (5.353, 2.553), then goes straight up through the doorway.
    walls, r, bounds, start, goal, discs = doorway_enclosure()
    ref = Reference(walls, r, bounds)
    best = wrap_length(start, goal, discs, r)
    for a, b in ((start, goal), (goal, start)):
        got = ref.length(a, b)
        assert got is not None and best * (1.0 - SAG) <= got <= best + 1e-9
