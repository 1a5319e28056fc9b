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

from bas.planning import (
    CIRCLE_PUSH,
    RECT_PUSH_M,
    Circle,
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
    return np.minimum(ob.half_size[0] - np.abs(u), ob.half_size[1] - np.abs(w))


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
    # Squared corners: a point near the grown corner is inside (conservative).
    assert r.contains((1.2, 0.7))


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
    assert res == PlanResult(True, ((4.0, 0.25),), "", "", res.expansions)
    assert plan_path((1, 2), (3, 4), []).waypoints == ((3.0, 4.0),)


def test_one_circle_seed_waypoint_and_clearance():
    centre, r = (0.0, -0.2), 1.0
    obs = [Circle(centre, r, "table")]
    start, goal = (-3.0, 0.0), (3.0, 0.0)
    raw = plan_path(start, goal, obs, shortcut=False)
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
    res = plan_path(start, goal, obs)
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
    assert not res.ok and res.reason
    assert res.waypoints == ()
    assert res.expansions <= 2000


def test_depth_and_budget_limits_are_reported():
    obs = [Circle((0.0, 0.0), 1.0, "table")]
    res = plan_path((-3.0, 0.0), (3.0, 0.0), obs, max_depth=0)
    assert not res.ok and "depth 0" in res.reason and res.blocking == "table"
    res = plan_path((-3.0, 0.0), (3.0, 0.0), obs, max_expansions=1)
    assert not res.ok and "1 segment tests" in res.reason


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
