"""The walker's planner asks who is near each segment of a path: all segments in one array
computation (``_Others.near_segments``), the same names as one segment at a time
(``_Others.near_segment``, the cast's broadcast query), also for actors on the very edge."""

import math

import numpy as np
import pytest

from bas.skills.walking import _planner
from bas.skills.walking._planner import _Others


class _Body:
    def __init__(self, p, r):
        self._p, self.radius = np.asarray(p, float), float(r)

    def position(self):
        return self._p


class _Cast:
    def __init__(self, pts, radii):
        self.actors = {f"o{k}": _Body(p, r) for k, (p, r) in enumerate(zip(pts, radii))}
        self.actors["me"] = _Body((0.0, 0.0), 0.3)


def _one_at_a_time(others, pts, margin):
    return [others.near_segment(a, b, margin) for a, b in zip(pts[:-1], pts[1:])]


def test_near_segments_are_near_segment_of_each_segment():
    rng = np.random.default_rng(17)
    for _ in range(300):
        n = int(rng.integers(0, 30))
        cast = _Cast(rng.uniform(-6, 6, (n, 2)), rng.uniform(0.2, 0.4, n))
        others = _Others(cast, "me")
        pts = rng.uniform(-6, 6, (int(rng.integers(1, 7)), 2))
        if len(pts) > 2 and rng.random() < 0.3:
            pts[2] = pts[1]  # a segment of no length
        margin = float(rng.uniform(0.0, 1.0))
        assert others.near_segments(pts, margin) == _one_at_a_time(others, pts, margin)


def _on_the_edge(rng, k):
    """Actors at (about) the distance where they are near a random segment: a few ulps either
    side of it, off its middle and beyond its ends."""
    a, b = rng.uniform(-5, 5, 2), rng.uniform(-5, 5, 2)
    d = (b - a) / np.hypot(*(b - a))
    normal = np.array([-d[1], d[0]])
    reach = 0.35 + 0.4  # radius + margin
    pts = []
    for _ in range(k):
        u = rng.uniform(-0.2, 1.2)
        foot = a + min(max(u, 0.0), 1.0) * (b - a)
        out = normal if 0.0 <= u <= 1.0 else (d if u > 1.0 else -d)
        r = reach
        for _ in range(int(rng.integers(-3, 4))):
            r = math.nextafter(r, math.inf if rng.random() < 0.5 else -math.inf)
        pts.append(foot + out * r)
    return np.array([a, b]), np.array(pts)


def test_near_segments_on_the_edge_are_near_segments_to_the_last_actor(monkeypatch):
    """Actors within a few ulps of the edge: the array computation leaves them to
    ``near_segment``, so the names are the same; deciding them in the array computation too
    (no margin) gives other names for some of them, which this test would see."""
    rng = np.random.default_rng(22)
    cases = [_on_the_edge(rng, 12) for _ in range(200)]

    def differ():
        bad = 0
        for seg, pts in cases:
            others = _Others(_Cast(pts, np.full(len(pts), 0.35)), "me")
            bad += others.near_segments(seg, 0.4) != _one_at_a_time(others, seg, 0.4)
        return bad

    assert differ() == 0
    monkeypatch.setattr(_planner, "_DECIDED_M", -1.0)  # decide everyone in the arrays
    assert differ() > 0


@pytest.mark.parametrize("n_pts", [0, 1])
def test_a_path_of_no_segment_has_no_one_near(n_pts):
    others = _Others(_Cast(np.zeros((3, 2)), np.full(3, 0.3)), "me")
    assert others.near_segments(np.zeros((n_pts, 2)), 0.5) == []


def test_settled_actors_on_the_edge_are_not_asked_one_at_a_time(monkeypatch):
    """Actors named ``settled`` (a plan's actors it already goes round) are decided in the
    arrays even on the edge: no segment is asked again for them, and every other actor's
    answer is still ``near_segment``'s."""
    rng = np.random.default_rng(23)
    seg, edge = _on_the_edge(rng, 6)
    far = np.array([[20.0, 20.0], [-20.0, 3.0]]) + rng.uniform(-1, 1, (2, 2))
    others = _Others(_Cast(np.vstack([edge, far]), np.full(8, 0.35)), "me")
    exact = _one_at_a_time(others, seg, 0.4)
    on_edge = {f"o{k}" for k in range(6)}
    calls = []
    real = others.near_segment
    monkeypatch.setattr(others, "near_segment", lambda *a: calls.append(a) or real(*a))
    assert others.near_segments(seg, 0.4) == exact and len(calls) == 1  # on the edge: asked
    calls.clear()
    got = others.near_segments(seg, 0.4, settled=on_edge)
    assert calls == []  # all on the edge are settled: none asked again
    assert [n for n in got[0] if n not in on_edge] == [n for n in exact[0] if n not in on_edge]
    calls.clear()
    some = {"o0", "o1", "o2"}  # the rest of the edge still asks, for the exact names
    got = others.near_segments(seg, 0.4, settled=some)
    assert len(calls) == 1 and got == exact
