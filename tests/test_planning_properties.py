"""Properties of the path planner (bas.planning) over scenes drawn by hypothesis and seeded
random rooms: it terminates and its paths are clear (by the independent sampler of
tests/planning_checks.py), a free line is just the goal, the segment test agrees with sampling,
the batch test with the scalar one, a start inside leaves without going deeper, and a large
scene takes the numpy path consistently."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st
from planning_checks import (
    PEN_TOL_M,
    PROPS,
    SEED,
    _inside_any,
    assert_path_clear,
    clearances,
    penetration,
    point,
    samples,
    scenes,
)

from bas.planning import (
    Circle,
    Rect,
    plan_path,
    segment_is_free,
    segments_are_free,
)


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
