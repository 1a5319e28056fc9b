"""Tests of the segment-subdivision path planner (bas.planning, seed 4.4.1): the obstacles
(rect angle convention, growing, validation, segment tests by hand) and hand-made plans (round
one circle, a rectangle, two in a row, waypoints inside others, goals and starts inside, the
unreachable, the limits, shortcuts). Properties over drawn scenes:
tests/test_planning_properties.py; rooms with known shortest lengths:
tests/test_planning_exact.py; the independent checker: tests/planning_checks.py.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from planning_checks import (
    SEED,
    assert_path_clear,
    shortest_round_circle,
)

from bas.planning import (
    CIRCLE_PUSH,
    RECT_PUSH_M,
    Circle,
    Failure,
    PlanResult,
    Rect,
    first_blocking,
    path_length,
    plan_path,
    segment_is_free,
    segments_are_free,
)

# -- obstacles ------------------------------------------------------------------------------


def test_rect_angle_convention():
    # Positive angle turns local +x towards -z: a long 90-degree counter runs along z.
    r = Rect((0.0, 0.0), (1.0, 0.2), angle_deg=90.0, name="counter")
    assert r.contains((0.0, 0.9))
    assert not r.contains((0.9, 0.0))
    u = r.to_world((1.0, 0.0))
    assert u == pytest.approx((0.0, -1.0), abs=1e-12)
    r30 = Rect((1.0, 2.0), (1.0, 0.5), angle_deg=30.0)
    q = (0.3, -0.4)
    assert r30.to_local(r30.to_world(q)) == pytest.approx(q, abs=1e-12)
    a = math.radians(30.0)
    assert r30.to_world((1.0, 0.0)) == pytest.approx((1.0 + math.cos(a), 2.0 - math.sin(a)))


def test_grown_and_contains():
    c = Circle((1.0, 1.0), 0.5, "chair").grown(0.25)
    assert c == Circle((1.0, 1.0), 0.75, "chair")
    assert c.contains((1.7, 1.0)) and not c.contains((1.8, 1.0))
    assert not c.contains((1.75, 1.0))  # the boundary is outside
    r = Rect((0.0, 0.0), (1.0, 0.5), 0.0, "counter").grown(0.25)
    assert r.half_size == (1.25, 0.75) and r.name == "counter"
    # Rounded corners (the Minkowski sum): 0.283 m from the corner (1.0, 0.5) is outside,
    # 0.212 m is inside.
    assert r.corner_radius == 0.25
    assert not r.contains((1.2, 0.7)) and r.contains((1.15, 0.65))


def test_obstacle_validation():
    with pytest.raises(ValueError, match="radius"):
        Circle((0.0, 0.0), 0.0)
    with pytest.raises(ValueError, match="half_size"):
        Rect((0.0, 0.0), (1.0, -0.1))
    with pytest.raises(ValueError, match="finite"):
        Circle((float("nan"), 0.0), 1.0)
    with pytest.raises(ValueError, match="margin"):
        Circle((0.0, 0.0), 1.0).grown(-0.1)
    with pytest.raises(TypeError, match="obstacles"):
        plan_path((0, 0), (1, 1), ["table"])
    with pytest.raises(ValueError, match="goal"):
        plan_path((0, 0), (1, float("inf")), [])
    with pytest.raises(ValueError, match="clearance"):
        plan_path((0, 0), (1, 1), [], clearance=-0.1)


def test_segment_tests_by_hand():
    c = Circle((0.0, 0.0), 1.0, "table")
    assert not segment_is_free((-2.0, 0.5), (2.0, 0.5), (c,))
    assert segment_is_free((-2.0, 1.0), (2.0, 1.0), (c,))  # tangent is free
    assert segment_is_free((-2.0, 1.5), (2.0, 1.5), (c,))
    assert segment_is_free((2.0, -2.0), (2.0, 2.0), (c,))
    r = Rect((0.0, 0.0), (1.0, 0.5), 0.0, "counter")
    assert not segment_is_free((-2.0, 0.0), (2.0, 0.0), (r,))
    assert segment_is_free((-2.0, 0.5), (2.0, 0.5), (r,))  # along a side is free
    assert not segment_is_free((0.0, 0.0), (0.1, 0.0), (r,))  # wholly inside
    near = Circle((-3.0, 0.0), 0.5, "near")
    assert first_blocking((-5.0, 0.0), (5.0, 0.0), [c, near]) is near
    assert first_blocking((-5.0, 3.0), (5.0, 3.0), [c]) is None


@pytest.mark.filterwarnings("error")
@pytest.mark.parametrize("corner_radius", [0.0, 0.1])
def test_a_segment_parallel_to_a_side_but_for_subnormals_is_tested_without_overflow(
    corner_radius,
):
    # z goes up by 5e-324 m (the smallest float) over 4 m: the slab parameters of a box's z
    # sides are beyond the largest float (numpy warned "overflow encountered in divide"). The
    # answers are those of the exactly parallel segment: blocked with the box's z slab
    # (|z - centre| < 0.3) round the segment, free along its side and beside it, batched and
    # one at a time alike
    a, b, flat = (0.0, 0.0), (4.0, 5e-324), (4.0, 0.0)
    for centre_z, free in ((0.0, False), (0.25, False), (-0.3, True), (0.6, True)):
        box = Rect((2.0, centre_z), (0.5, 0.3), 0.0, "box", corner_radius=corner_radius)
        assert segment_is_free(a, b, [box]) == segment_is_free(a, flat, [box]) == free
        both = segments_are_free(np.array([a, a]), np.array([b, flat]), [box])
        assert both.tolist() == [free, free], centre_z
        assert (first_blocking(a, b, [box]) is None) == free


# -- hand-made plans ------------------------------------------------------------------------


def test_free_line_is_just_the_goal():
    obs = [Circle((0.0, 3.0), 1.0, "table"), Rect((0.0, -3.0), (2.0, 0.5), 10.0, "counter")]
    res = plan_path((-4.0, 0.0), (4.0, 0.25), obs, clearance=0.25)
    assert res == PlanResult(True, ((4.0, 0.25),), "", "", res.expansions, method="straight")
    assert plan_path((1, 2), (3, 4), []).waypoints == ((3.0, 4.0),)


def test_one_circle_seed_waypoint_and_clearance():
    centre, r = (0.0, -0.2), 1.0
    obs = [Circle(centre, r, "table")]
    start, goal = (-3.0, 0.0), (3.0, 0.0)
    raw = plan_path(start, goal, obs, shortcut=False, exact=False)
    assert raw.ok
    # Seed Figure 4-24: the first waypoint is on the normal to AB through the centre, on the
    # side of the segment, just outside the circle.
    m = (0.0, centre[1] + r * (1 + CIRCLE_PUSH) + 1e-6)
    assert any(np.allclose(w, m, atol=1e-9) for w in raw.waypoints)
    res = plan_path(start, goal, obs)
    assert res.ok and res.waypoints[-1] == goal
    assert_path_clear(start, res, obs)
    best = shortest_round_circle(start, goal, centre, r)
    assert best <= path_length(start, res.waypoints) <= best * (1 + 2 * CIRCLE_PUSH)
    # The path passes above (the segment's side of the centre).
    assert all(w[1] > 0.0 for w in res.waypoints[:-1])


def test_rectangle_corners_first_crossed_side():
    obs = [Rect((0.0, 0.0), (1.0, 0.5), 0.0, "counter")]
    start, goal = (-3.0, 0.1), (3.0, 0.1)
    res = plan_path(start, goal, obs, exact=False)
    e = RECT_PUSH_M
    # Seed Figure 4-25: M is the corner of the side first crossed nearer the segment (the top
    # one), then N for M-B, which crosses the counter again.
    assert res.ok
    assert np.allclose(res.waypoints, [(-1 - e, 0.5 + e), (1 + e, 0.5 + e), goal], atol=1e-12)
    assert_path_clear(start, res, obs)


def test_rotated_rectangle_path_clears():
    obs = [Rect((0.0, 0.0), (1.5, 0.4), 35.0, "counter")]
    start, goal = (-3.0, -0.5), (3.0, 0.6)
    res = plan_path(start, goal, obs, clearance=0.25)
    assert res.ok and len(res.waypoints) >= 2
    assert_path_clear(start, res, [o.grown(0.25) for o in obs])


def test_two_obstacles_in_a_row():
    obs = [Circle((-1.5, 0.1), 0.6, "chair"), Circle((1.5, -0.1), 0.6, "stool")]
    start, goal = (-4.0, 0.0), (4.0, 0.0)
    res = plan_path(start, goal, obs, clearance=0.25)
    grown = [o.grown(0.25) for o in obs]
    assert res.ok
    assert_path_clear(start, res, grown)
    assert path_length(start, res.waypoints) < 8.0 * 1.1


def test_waypoint_inside_another_obstacle_is_avoided():
    # Two overlapping circles: the first circle's seed waypoint lies inside the second.
    obs = [Circle((0.0, 0.0), 1.0, "a"), Circle((0.0, 1.2), 0.8, "b")]
    start, goal = (-3.0, 0.3), (3.0, 0.3)
    res = plan_path(start, goal, obs)
    assert res.ok
    assert_path_clear(start, res, obs)


def test_goal_inside_obstacle_fails_with_name():
    obs = [Rect((2.0, 0.0), (1.0, 0.5), 0.0, "counter"), Circle((-2.0, 0.0), 0.5, "chair")]
    res = plan_path((0.0, 3.0), (2.0, 0.6), obs, clearance=0.25)
    assert not res.ok and res.waypoints == ()
    assert "goal" in res.reason and "counter" in res.reason
    assert res.blocking == "counter"
    anon = plan_path((0.0, 3.0), (-2.0, 0.0), [Circle((-2.0, 0.0), 0.5)])
    assert not anon.ok and "obstacles[0]" in anon.reason


def test_start_inside_grown_obstacle_may_leave():
    # An actor standing close to a counter: inside its grown area, never deeper.
    obs = [Rect((0.0, 0.0), (1.0, 0.5), 0.0, "counter")]
    grown = [o.grown(0.25) for o in obs]
    start = (0.2, 0.6)
    assert grown[0].contains(start)
    res = plan_path(start, (0.0, -3.0), obs, clearance=0.25)
    assert res.ok
    assert_path_clear(start, res, grown)
    away = plan_path(start, (0.5, 3.0), obs, clearance=0.25)
    assert away.waypoints == ((0.5, 3.0),)
    circ = [Circle((0.0, 0.0), 0.5, "actor")]
    res = plan_path((0.0, 0.6), (0.0, -3.0), circ, clearance=0.25)
    assert res.ok
    assert_path_clear((0.0, 0.6), res, [c.grown(0.25) for c in circ])


def test_unreachable_goal_fails_and_terminates():
    ring = [
        Circle((2.0 * math.cos(k * math.pi / 6), 2.0 * math.sin(k * math.pi / 6)), 0.7, f"c{k}")
        for k in range(12)
    ]
    res = plan_path((5.0, 0.0), (0.0, 0.0), ring)
    assert not res.ok and res.waypoints == ()
    # the circles (radius 0.7 m, centres 2 sin 15 deg = 1.035 m apart) overlap: a proof
    assert res.failure == Failure.NO_PATH
    assert res.reason.startswith("no path exists: the goal (0.000, 0.000) is enclosed by 'c0'")
    assert set(res.blockers) == {f"c{k}" for k in range(12)}
    # the seed's subdivision alone gives up instead
    res = plan_path((5.0, 0.0), (0.0, 0.0), ring, exact=False)
    assert res.failure == Failure.BUDGET and "exact=False" in res.reason


def test_depth_and_budget_limits_are_reported():
    obs = [Circle((0.0, 0.0), 1.0, "table")]
    res = plan_path((-3.0, 0.0), (3.0, 0.0), obs, max_depth=0, exact=False)
    assert not res.ok and "depth 0" in res.reason and res.blocking == "table"
    res = plan_path((-3.0, 0.0), (3.0, 0.0), obs, max_expansions=1, exact=False)
    assert not res.ok and "1 segment tests" in res.reason
    assert res.failure == Failure.BUDGET
    # with the exact method the limits only cut the first try short
    res = plan_path((-3.0, 0.0), (3.0, 0.0), obs, max_expansions=1)
    assert res.ok and res.method == "visibility"


def test_shortcut_never_lengthens():
    rng = np.random.default_rng(SEED)
    for _ in range(20):
        obs = [Circle(tuple(rng.uniform(0, 6, 2)), rng.uniform(0.2, 0.6)) for _ in range(8)]
        s, g = (-0.5, rng.uniform(0, 6)), (6.5, rng.uniform(0, 6))
        raw = plan_path(s, g, obs, shortcut=False)
        cut = plan_path(s, g, obs)
        assert raw.ok == cut.ok
        if raw.ok:
            assert path_length(s, cut.waypoints) <= path_length(s, raw.waypoints) + 1e-12
            assert set(cut.waypoints) <= set(raw.waypoints)


def test_grown_obstacles_are_the_checked_constructors():
    """``grown`` makes its obstacle without running the checks again: the same object (equal,
    the same hash) as the checked constructor gives, and the checks' error past the floats."""
    rng = np.random.default_rng(18)
    for _ in range(2000):
        hx, hz = rng.uniform(0.01, 3.0, 2)
        cr = float(min(hx, hz)) if rng.random() < 0.3 else float(rng.uniform(0.0, min(hx, hz)))
        r = Rect(tuple(rng.uniform(-5, 5, 2)), (hx, hz), float(rng.uniform(-180, 180)), "r", cr)
        c = Circle(tuple(rng.uniform(-5, 5, 2)), float(rng.uniform(0.01, 2.0)), "c")
        m = 0.0 if rng.random() < 0.1 else float(rng.uniform(0.0, 1.0))
        want = Rect(r.center, (hx + m, hz + m), r.angle_deg, "r", cr + m)
        assert r.grown(m) == want and hash(r.grown(m)) == hash(want)
        assert c.grown(m) == Circle(c.center, c.radius + m, "c")
    with pytest.raises(ValueError, match="finite"):
        Circle((0.0, 0.0), 1.7e308).grown(1.7e308)
    with pytest.raises(ValueError, match="finite"):
        Rect((0.0, 0.0), (1.7e308, 1.0)).grown(1.7e308)
    with pytest.raises(ValueError, match="margin"):
        Rect((0.0, 0.0), (1.0, 1.0)).grown(-math.inf)
