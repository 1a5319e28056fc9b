"""Tests of the segment-subdivision path planner (bas.planning, seed 4.4.1).

Paths are checked with an independent sampler written here from the conventions (not with the
planner's own segment test): every segment of a returned path is sampled every millimetre and
each sample's penetration into every grown obstacle must stay below 1 micrometre.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from planning_rooms import doorway_enclosure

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

SEED = 4041
PEN_TOL_M = 1e-6
STEP_M = 1e-3

PROPS = settings(
    deadline=None,
    derandomize=True,
    database=None,
    max_examples=200,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)


# -- the independent checker ----------------------------------------------------------------


def penetration(points: np.ndarray, ob) -> np.ndarray:
    """How deep (m) each point (K, 2) lies inside ``ob``; negative outside.

    Written from the documented conventions: a Rect's local (1, 0) is (cos a, -sin a) in
    world (x, z) and local (0, 1) is (sin a, cos a).
    """
    p = np.asarray(points, dtype=float) - np.asarray(ob.center)
    if isinstance(ob, Circle):
        return ob.radius - np.hypot(p[:, 0], p[:, 1])
    a = math.radians(ob.angle_deg)
    ex = np.array([math.cos(a), -math.sin(a)])
    ez = np.array([math.sin(a), math.cos(a)])
    u, w = p @ ex, p @ ez
    # a rounded rectangle: the core box (half sizes less the corner radius) grown by r
    r = ob.corner_radius
    qu = np.abs(u) - (ob.half_size[0] - r)
    qw = np.abs(w) - (ob.half_size[1] - r)
    outside = np.hypot(np.maximum(qu, 0.0), np.maximum(qw, 0.0))
    return r - outside - np.minimum(np.maximum(qu, qw), 0.0)


def samples(a, b) -> np.ndarray:
    a, b = np.asarray(a, float), np.asarray(b, float)
    n = max(2, int(math.ceil(np.hypot(*(b - a)) / STEP_M)) + 1)
    t = np.linspace(0.0, 1.0, n)[:, None]
    return a + t * (b - a)


def segment_clear(a, b, obstacles, from_start=False) -> bool:
    """Sampled check; from the start, an obstacle containing it may only be left."""
    pts = samples(a, b)
    for ob in obstacles:
        pen = penetration(pts, ob)
        if from_start and pen[0] > PEN_TOL_M:
            if np.any(pen > pen[0] + PEN_TOL_M):
                return False
        elif np.any(pen > PEN_TOL_M):
            return False
    return True


def assert_path_clear(start, result: PlanResult, obstacles):
    pts = [tuple(start)] + list(result.waypoints)
    for k, (a, b) in enumerate(zip(pts[:-1], pts[1:])):
        assert segment_clear(a, b, obstacles, from_start=(k == 0)), (k, a, b)
    for w in result.waypoints:
        for ob in obstacles:
            assert penetration(np.array([w]), ob)[0] <= PEN_TOL_M, (w, ob)


def shortest_round_circle(a, b, c, r) -> float:
    """Length of the shortest path from a to b round one circle (tangent, arc, tangent)."""
    a, b, c = (np.asarray(v, float) for v in (a, b, c))
    da, db = np.hypot(*(a - c)), np.hypot(*(b - c))
    ang = math.acos(np.dot(a - c, b - c) / (da * db))
    arc = ang - math.acos(r / da) - math.acos(r / db)
    return math.sqrt(da * da - r * r) + math.sqrt(db * db - r * r) + r * arc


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


# -- properties -----------------------------------------------------------------------------

coord = st.floats(-1.0, 7.0, allow_nan=False)
point = st.tuples(coord, coord)
circles = st.builds(
    Circle, st.tuples(st.floats(0.0, 6.0), st.floats(0.0, 6.0)), st.floats(0.1, 0.8)
)
rects = st.builds(
    Rect,
    st.tuples(st.floats(0.0, 6.0), st.floats(0.0, 6.0)),
    st.tuples(st.floats(0.1, 1.5), st.floats(0.1, 0.6)),
    st.floats(0.0, 180.0),
)
scenes = st.tuples(st.lists(circles, max_size=8), st.lists(rects, max_size=3)).map(
    lambda cr: cr[0] + cr[1]
)
clearances = st.sampled_from([0.0, 0.25])


def _inside_any(p, obstacles) -> bool:
    return any(penetration(np.array([p]), ob)[0] > PEN_TOL_M for ob in obstacles)


@PROPS
@given(scenes, point, point, clearances)
def test_prop_terminates_and_paths_clear(obs, start, goal, clearance):
    grown = [o.grown(clearance) for o in obs]
    res = plan_path(start, goal, obs, clearance=clearance)
    assert res.expansions <= 2000
    if res.ok:
        assert res.reason == "" and res.waypoints[-1] == (float(goal[0]), float(goal[1]))
        assert_path_clear(start, res, grown)
    else:
        assert res.reason and res.waypoints == ()
        if _inside_any(goal, grown):
            assert "goal" in res.reason


@PROPS
@given(scenes, point, point, clearances)
def test_prop_free_line_is_just_the_goal(obs, start, goal, clearance):
    grown = [o.grown(clearance) for o in obs]
    if segment_is_free(start, goal, grown):
        assert not any(_inside_any(p, grown) for p in (start, goal))
        assert plan_path(start, goal, obs, clearance=clearance).waypoints == (
            (float(goal[0]), float(goal[1])),
        )


@PROPS
@given(scenes, point, point)
def test_prop_segment_test_agrees_with_sampling(obs, a, b):
    free = segment_is_free(a, b, obs)
    pts = samples(a, b)
    deepest = max((penetration(pts, ob).max() for ob in obs), default=-1.0)
    if deepest > PEN_TOL_M:
        assert not free
    # Exact for circles: the closest point of the segment to each centre.
    for ob in obs:
        if isinstance(ob, Circle):
            d = np.subtract(b, a)
            t = np.clip(np.dot(np.subtract(ob.center, a), d) / max(np.dot(d, d), 1e-300), 0, 1)
            gap = np.hypot(*(np.add(a, t * d) - ob.center)) - ob.radius
            if gap > PEN_TOL_M:
                assert segment_is_free(a, b, (ob,))
            elif gap < -PEN_TOL_M:
                assert not segment_is_free(a, b, (ob,))


@PROPS
@given(scenes, st.lists(st.tuples(point, point), min_size=1, max_size=12))
def test_prop_batch_agrees_with_scalar(obs, segs):
    a = np.array([s[0] for s in segs])
    b = np.array([s[1] for s in segs])
    batch = segments_are_free(a, b, obs)
    scalar = [segment_is_free(p, q, obs) for p, q in segs]
    assert batch.tolist() == scalar


@PROPS
@given(scenes, point, point)
def test_prop_start_inside_leaves_without_going_deeper(obs, start, goal):
    grown = [o.grown(0.25) for o in obs]
    res = plan_path(start, goal, obs, clearance=0.25)
    if res.ok:
        assert_path_clear(start, res, grown)
    else:
        assert res.reason


def test_seeded_random_rooms_are_clear():
    rng = np.random.default_rng(SEED)
    solved = 0
    for _ in range(40):
        obs = [Circle(tuple(rng.uniform(0, 8, 2)), rng.uniform(0.15, 0.45)) for _ in range(12)]
        obs += [
            Rect(tuple(rng.uniform(1, 7, 2)), tuple(rng.uniform(0.2, 1.2, 2)), rng.uniform(0, 180))
            for _ in range(3)
        ]
        grown = [o.grown(0.25) for o in obs]
        s, g = tuple(rng.uniform(0, 8, 2)), tuple(rng.uniform(0, 8, 2))
        if _inside_any(s, grown) or _inside_any(g, grown):
            continue
        res = plan_path(s, g, obs, clearance=0.25)
        if res.ok:
            solved += 1
            assert_path_clear(s, res, grown)
        else:
            assert res.reason
    assert solved >= 20


def test_large_scene_uses_the_numpy_path_consistently():
    # 60 obstacles: past the size where single segments are tested with numpy.
    rng = np.random.default_rng(SEED + 1)
    obs = [Circle(tuple(rng.uniform(0, 12, 2)), rng.uniform(0.1, 0.3)) for _ in range(54)]
    obs += [
        Rect(tuple(rng.uniform(0, 12, 2)), tuple(rng.uniform(0.2, 0.8, 2)), rng.uniform(0, 180))
        for _ in range(6)
    ]
    a = rng.uniform(-1, 13, (300, 2))
    b = rng.uniform(-1, 13, (300, 2))
    scalar = [segment_is_free(p, q, obs) for p, q in zip(a, b)]
    assert segments_are_free(a, b, obs).tolist() == scalar
    assert 0 < sum(scalar) < len(scalar)
    grown = [o.grown(0.2) for o in obs]
    solved = 0
    for p, q in zip(a[:30], b[:30]):
        if _inside_any(p, grown) or _inside_any(q, grown):
            continue
        res = plan_path(p, q, obs, clearance=0.2)
        if res.ok:
            solved += 1
            assert_path_clear(p, res, grown)
    assert solved >= 10


# -- rooms with known shortest lengths (computed by hand) -----------------------------------


def wrap_length(start, goal, centres, r) -> float:
    """The length of the path from start that wraps the discs ``centres`` (radius r, all on
    the path's clockwise side, each turn clockwise) and goes on to goal: the tangent from the
    start, the segments between the discs' centres (outer tangents of equal discs are as long),
    the arcs (r times the whole heading change, clockwise) and the tangent to the goal."""
    s, g = np.asarray(start, float), np.asarray(goal, float)
    c = [np.asarray(p, float) for p in centres]
    ds, dg = np.hypot(*(c[0] - s)), np.hypot(*(c[-1] - g))
    # the tangent directions: the disc lies clockwise of the way of travel
    h0 = math.atan2(*(c[0] - s)[::-1]) + math.asin(r / ds)
    h1 = math.atan2(*(c[-1] - g)[::-1]) - math.asin(r / dg) - math.pi
    turn = (h0 - h1) % (2.0 * math.pi)
    between = sum(np.hypot(*(b - a)) for a, b in zip(c[:-1], c[1:]))
    return math.sqrt(ds * ds - r * r) + between + r * turn + math.sqrt(dg * dg - r * r)


def wall(x0, z0, x1, z1, name, half=0.05):
    """A wall along the x or z axis from (x0, z0) to (x1, z1), ``2 half`` thick."""
    if z0 == z1:
        return Rect(((x0 + x1) / 2, z0), (abs(x1 - x0) / 2, half), 0.0, name)
    return Rect((x0, (z0 + z1) / 2), (half, abs(z1 - z0) / 2), 0.0, name)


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
