"""Rooms with known shortest lengths, computed by hand: the planner's exact (visibility) paths
round one circle, through a gap in a wall, out of a U trap, in shut and one-doorway rooms and
the bench's doorway enclosure, against tangent-arc-tangent lengths; its exact paths stay clear
and on the floor (hypothesis), and its arc check is exact against a neighbour and the floor."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from planning_checks import (
    _inside_any,
    assert_path_clear,
    penetration,
    point,
    samples,
    scenes,
    shortest_round_circle,
)
from planning_rooms import doorway_enclosure, wall, wrap_length

from bas.planning import (
    Circle,
    Failure,
    Rect,
    path_length,
    plan_path,
)


def test_single_circle_is_tangent_arc_tangent():
    start, goal = (-3.0, 0.0), (3.0, 0.0)
    res = plan_path(start, goal, [Circle((0.0, 0.0), 0.7, "t1")], clearance=0.3)
    best = shortest_round_circle(start, goal, (0.0, 0.0), 1.0)  # 6.3365 m
    assert best == pytest.approx(2 * math.sqrt(8) + math.pi - 2 * math.acos(1 / 3))
    assert res.ok and res.method == "visibility"
    assert (
        best <= path_length(start, res.waypoints) <= best + 1e-3
    )  # the arcs as polygons 0.2 mm out
    assert_path_clear(start, res, [Circle((0.0, 0.0), 1.0)])
    # the same with wrap_length (the disc on the clockwise side: the way round below)
    assert wrap_length(start, goal, [(0.0, 0.0)], 1.0) == pytest.approx(best)


@pytest.mark.parametrize("gap", [0.005, 0.2])
def test_wall_with_a_gap(gap):
    # A wall across the floor at x = 5 with a doorway at z = 2; grown by 0.3 m it leaves a
    # gap of `gap` (5 mm or 20 cm). The way goes over the top of the lower part's grown end:
    # its two corner discs (4.95, 2) and (5.05, 2), radius 0.3.
    c = 0.3
    obs = [wall(5.0, 0.0, 5.0, 2.0, "low"), wall(5.0, 2.0 + 2 * c + gap, 5.0, 6.0, "high")]
    floor = (0.0, 0.0, 10.0, 6.0)
    start, goal = (2.0, 1.0), (8.0, 1.0)
    res = plan_path(start, goal, obs, clearance=c, bounds=floor)
    assert res.ok and res.method == "visibility"
    # over the top, heading up, level, down: a clockwise turn with the discs below the path
    best = wrap_length(start, goal, [(4.95, 2.0), (5.05, 2.0)], c)
    assert (
        best <= path_length(start, res.waypoints) <= best + 1e-3
    )  # the arcs as polygons 0.2 mm out
    assert_path_clear(start, res, [o.grown(c) for o in obs])
    # shut (the doorway 1 mm too narrow): no path, and the reason says so
    shut = [wall(5.0, 0.0, 5.0, 2.0, "low"), wall(5.0, 2.0 + 2 * c - 0.001, 5.0, 6.0, "high")]
    res = plan_path(start, goal, shut, clearance=c, bounds=floor)
    assert not res.ok and res.failure == Failure.NO_PATH
    assert set(res.blockers) == {"low", "high"}
    assert "enclosed by 'low', 'high' and the edge of the floor" in res.reason


def test_u_trap():
    # A U open to -x: arms from x = -0.05 to 2.05 at z = +-1 (10 cm thick), its back at x = 2.
    # From inside, the way out wraps the upper arm's open end, runs along its top and turns
    # down round the U's outer corner to the goal behind the back.
    c = 0.3
    obs = [
        Rect((1.0, 1.0), (1.05, 0.05), 0.0, "arm_up"),
        Rect((1.0, -1.0), (1.05, 0.05), 0.0, "arm_down"),
        Rect((2.0, 0.0), (0.05, 1.05), 0.0, "back"),
    ]
    start, goal = (1.5, 0.2), (4.0, 0.0)
    res = plan_path(start, goal, obs, clearance=c, bounds=(-4.0, -4.0, 6.0, 4.0))
    assert res.ok and res.method == "visibility"
    # wraps the arm's end discs (-0.05, 0.95) and (-0.05, 1.05), then the corner (2.05, 1.05)
    best = wrap_length(start, goal, [(-0.05, 0.95), (-0.05, 1.05), (2.05, 1.05)], c)
    assert (
        best <= path_length(start, res.waypoints) <= best + 1e-3
    )  # the arcs as polygons 0.2 mm out
    assert_path_clear(start, res, [o.grown(c) for o in obs])


def _room(door: float | None):
    """Four walls round (0, 0), 4 x 4 m, overlapping at the corners; a doorway of ``door``
    m (grown: door - 0.6) in the east wall, or none."""
    walls = [
        wall(-2.05, -2.0, 2.05, -2.0, "wall_s"),
        wall(-2.05, 2.0, 2.05, 2.0, "wall_n"),
        wall(-2.0, -2.05, -2.0, 2.05, "wall_w"),
    ]
    if door is None:
        walls.append(wall(2.0, -2.05, 2.0, 2.05, "wall_e"))
    else:
        walls += [
            wall(2.0, -2.05, 2.0, -door / 2, "wall_e1"),
            wall(2.0, door / 2, 2.0, 2.05, "wall_e2"),
        ]
    return walls


def test_the_shut_room_and_the_enclosed_start():
    walls = _room(None)
    floor = (-5.0, -5.0, 5.0, 5.0)
    res = plan_path((4.0, 0.0), (0.0, 0.5), walls, clearance=0.3, bounds=floor)
    assert not res.ok and res.failure == Failure.NO_PATH
    assert res.reason == (
        "no path exists: the goal (0.000, 0.500) is enclosed by 'wall_s', 'wall_n', 'wall_w',"
        " 'wall_e'"
    )
    assert res.blockers == ("wall_s", "wall_n", "wall_w", "wall_e")
    out = plan_path((0.0, 0.5), (4.0, 0.0), walls, clearance=0.3, bounds=floor)
    assert out.failure == Failure.NO_PATH and "the start (0.000, 0.500) is enclosed" in out.reason
    # and told apart from a goal inside a wall, and from one off the floor
    inside = plan_path((4.0, 0.0), (2.2, 0.0), walls, clearance=0.3, bounds=floor)
    assert inside.failure == Failure.GOAL_INSIDE
    assert inside.reason == "goal (2.200, 0.000) is inside obstacle 'wall_e' (grown by 0.30 m)"
    off = plan_path((4.0, 0.0), (6.0, 0.0), walls, clearance=0.3, bounds=floor)
    assert off.failure == Failure.GOAL_OFF_FLOOR and "off the floor" in off.reason


def test_the_room_with_one_doorway():
    walls = _room(0.61)  # 1 cm once grown by 0.3 m
    floor = (-5.0, -5.0, 5.0, 5.0)
    res = plan_path((4.0, 3.0), (0.0, 0.5), walls, clearance=0.3, bounds=floor)
    assert res.ok and res.method == "visibility"
    assert_path_clear((4.0, 3.0), res, [o.grown(0.3) for o in walls])
    # in through the doorway: under the end of wall_e2, whose grown corner discs are at
    # (2.05, 0.305) and (1.95, 0.305), turning clockwise (heading 234, 180, then 166 degrees)
    best = wrap_length((4.0, 3.0), (0.0, 0.5), [(2.05, 0.305), (1.95, 0.305)], 0.3)
    assert (
        best <= path_length((4.0, 3.0), res.waypoints) <= best + 1e-3
    )  # the arcs as polygons 0.2 mm out


floors = st.tuples(
    st.floats(-1.0, 0.5), st.floats(-1.0, 0.5), st.floats(5.5, 7.0), st.floats(5.5, 7.0)
)


@settings(
    deadline=None,
    derandomize=True,
    database=None,
    max_examples=60,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(scenes, point, point, floors)
def test_prop_exact_paths_stay_clear_and_on_the_floor(obs, start, goal, floor):
    clearance = 0.3
    grown = [o.grown(clearance) for o in obs]
    x0, z0, x1, z1 = floor
    if _inside_any(start, grown) or not (x0 <= start[0] <= x1 and z0 <= start[1] <= z1):
        return
    res = plan_path(start, goal, obs, clearance=clearance, bounds=floor)
    if not res.ok:
        assert res.failure != Failure.BUDGET and res.reason
        return
    assert_path_clear(start, res, grown)
    pts = np.concatenate([samples(a, b) for a, b in zip((start,) + res.waypoints, res.waypoints)])
    assert (pts[:, 0] >= x0 - 1e-9).all() and (pts[:, 0] <= x1 + 1e-9).all()
    assert (pts[:, 1] >= z0 - 1e-9).all() and (pts[:, 1] <= z1 + 1e-9).all()


def test_arc_check_is_exact_against_a_neighbour_and_the_floor():
    # The disc of a circle at the origin (radius 1); a neighbour circle at (1.5, 0) radius 1
    # covers its rim where cos(theta) > (1 + 2.25 - 1) / 3 = 0.75; a rotated box whose grown
    # corner reaches in; and the floor's edge at x = -0.8 cuts it where cos(theta) < -0.8.
    from bas.planning._exact import room_for

    lim, edge = math.acos(0.75), math.acos(-0.8)
    obs = (Circle((0.0, 0.0), 1.0, "me"), Circle((1.5, 0.0), 1.0, "n"))
    room = room_for(obs, (-0.8, -5.0, 5.0, 5.0))
    k = 0  # the first disc is the first circle's
    eps = 1e-7
    # up to the neighbour's stretch and no further, from either side, either way round
    assert room.arc_free(k, lim + eps, edge - lim - 2 * eps, 1)
    assert not room.arc_free(k, lim - eps, 0.1, 1)
    assert room.arc_free(k, -lim - eps, 0.5, -1)
    assert not room.arc_free(k, -lim + eps, 0.5, -1)
    # ... and the floor's stretch (edge, 2 pi - edge)
    assert not room.arc_free(k, edge - eps, 0.1, 1)
    # that way round runs over the floor's stretch
    assert not room.arc_free(k, 2 * math.pi - edge + eps, 2 * math.pi - edge - lim - 3 * eps, -1)
    assert room.arc_free(k, 2 * math.pi - edge + eps, edge - lim - 2 * eps, 1)
    lo, hi = room.blocked_rim(k)
    ang = np.linspace(0.0, 2 * math.pi, 20001)[:-1]
    want = (np.cos(ang) > 0.75) | (np.cos(ang) < -0.8)
    assert (in_stretches(ang, lo, hi) == want).all()
    # a box rotated 30 degrees, its corner disc reaching over the rim: every blocked sample of
    # a dense sampling lies in a blocked stretch, and every free one outside
    box = Rect((-0.2, 1.3), (0.4, 0.2), 30.0, "b", corner_radius=0.1)
    room = room_for((obs[0], box), None)
    lo, hi = room.blocked_rim(0)
    ang = np.linspace(0.0, 2 * math.pi, 20001)[:-1]
    pts = np.stack([np.cos(ang), np.sin(ang)], 1)
    inside = penetration(pts, box) > 1e-7
    near = np.abs(penetration(pts, box)) < 1e-6
    assert inside.any() and ((inside == in_stretches(ang, lo, hi)) | near).all()


def in_stretches(ang, lo, hi):
    """Whether each angle lies in one of the intervals [lo, hi) (mod 2 pi; the stretches are
    open, but touching ones are not merged, as at the cut at angle 0)."""
    off = (ang[:, None] - lo[None]) % (2 * math.pi)
    return (off < (hi - lo)[None]).any(axis=1)


def test_the_bench_room_its_old_reference_called_shut():
    # The bench's enclosure whose walls run corner to corner (rotated by -90, 180 and 90
    # degrees) with a doorway of 1 cm once grown by 0.35 m: from outside, east, the way wraps
    # the south-east corner disc and the lower disc of the doorway's east end, then goes up
    # through the doorway (tests/test_plan_reference.py checks the reference on it too).
    walls, r, bounds, start, goal, discs = doorway_enclosure()
    best = wrap_length(start, goal, discs, r)
    for a, b in ((start, goal), (goal, start)):
        res = plan_path(a, b, walls, clearance=r, bounds=bounds)
        assert res.ok and res.method == "visibility"
        assert best <= path_length(a, res.waypoints) <= best + 1e-3
        assert_path_clear(a, res, [o.grown(r) for o in walls])
