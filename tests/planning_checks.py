"""The planner tests' independent checker and hypothesis strategies (tests/test_planning.py,
tests/test_planning_properties.py, tests/test_planning_exact.py).

Paths are checked with an independent sampler written here from the conventions (not with the
planner's own segment test): every segment of a returned path is sampled every millimetre and
each sample's penetration into every grown obstacle must stay below 1 micrometre.
"""

from __future__ import annotations

import math

import numpy as np
from hypothesis import HealthCheck, settings
from hypothesis import strategies as st

from bas.planning import Circle, PlanResult, Rect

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


# -- scenes drawn by hypothesis ---------------------------------------------------------------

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
