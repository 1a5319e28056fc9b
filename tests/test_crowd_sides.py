"""Keeping to a side while passing a walker (issue 17, ``walking._passing``): a re-plan keeps
the side on which the walk's last way passed each walker it went round, unless the other
side is shorter by a clear margin or the side kept is blocked (``CrowdPlanner.keep_sides``).
"""

import numpy as np
import pytest

from bas.defaults import default_world
from bas.planning import path_length
from bas.skills.walking import _passing, walk_crowd
from bas.skills.walking._places import walks_of
from bas.skills.walking._planner import Planned


def _head_on(b_at=(2.0, 0.03), wall=False):
    """'a' at the origin facing +x, walking to (6, 0); 'b' at ``b_at`` facing -x, walking to
    (-4, b_at's z): both walks under way, nothing moved yet. ``wall``: a box from 0.45 m
    beside b (on +z) to 4 m off, shutting that side."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=b_at, facing_deg=180.0)
    if wall:
        w.cast.create_prop("wall", "box", (0.4, 1.0, 3.6), position=(b_at[0], b_at[1] + 2.25))
    walk_crowd(w, [("a", "6,0"), ("b", f"-4,{b_at[1]}")])
    return w, walks_of(w)["a"]


def _side(w, pos, out) -> int:
    """The side (swept_deg's sign) on which the way of ``out`` from ``pos`` passes 'b'."""
    pts = np.vstack([np.asarray(pos, float)[None], np.asarray(out.path, float)])
    a = float(_passing.swept_deg(pts, w.cast.actors["b"].position()[None])[0])
    assert abs(a) >= _passing._SIDE_MIN_DEG  # it goes round b
    return 1 if a > 0.0 else -1


def _length(pos, out) -> float:
    return path_length(tuple(map(float, pos)), [tuple(map(float, p)) for p in out.path])


def test_the_angle_a_way_sweeps_round_a_point_says_the_side_it_passes_it_on():
    c = np.array([[1.0, 0.0]])
    # from (0, 0) to (2, 0): over +z (passing the point with it on the right of +x)
    over = np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 0.0]])
    under = np.array([[0.0, 0.0], [1.0, -1.0], [2.0, 0.0]])
    assert _passing.swept_deg(over, c)[0] == pytest.approx(-180.0)
    assert _passing.swept_deg(under, c)[0] == pytest.approx(180.0)
    # a point behind the start: the way hardly sweeps round it
    assert abs(_passing.swept_deg(over, np.array([[-3.0, 0.0]]))[0]) < 1e-9
    # the half-line that shuts a side: crossed by the way on that side, not by the other
    bar = _passing.shut_side(c[0], (0.0, 0.0), -180.0)
    from bas.planning import segment_is_free

    assert not segment_is_free((1.0, 1.0), (2.0, 0.0), [bar]) or not segment_is_free(
        (0.0, 0.0), (1.0, 1.0), [bar]
    )
    assert segment_is_free((0.0, 0.0), (1.0, -1.0), [bar])
    assert segment_is_free((1.0, -1.0), (2.0, 0.0), [bar])


def test_a_re_plan_keeps_the_side_it_passed_a_walker_on():
    w, a = _head_on()
    pos = np.zeros(2)
    fresh = a.planner.plan(pos)
    assert isinstance(fresh, Planned) and "b" in fresh.known
    side = _side(w, pos, fresh)
    # its last way passed b on the other side (b stood a little off): it keeps that side
    a.planner.sides = {"b": -side}
    kept = a.planner.plan(pos)
    assert isinstance(kept, Planned)
    assert _side(w, pos, kept) == -side
    assert _length(pos, kept) <= _length(pos, fresh) + _passing.KEEP_SIDE_M
    assert _length(pos, kept) > _length(pos, fresh)  # the shortest way was the other side
    # remembered from the route taken, it holds through the next re-plan too
    a.planner.remember(pos, kept)
    assert a.planner.sides == {"b": -side}
    assert _side(w, pos, a.planner.plan(pos)) == -side
    # and without a side remembered, the plan is the planner's shortest, as before
    a.planner.sides = {}
    again = a.planner.plan(pos)
    assert _side(w, pos, again) == side
    assert _length(pos, again) == pytest.approx(_length(pos, fresh))


def test_the_other_side_is_taken_when_it_is_shorter_by_a_clear_margin(monkeypatch):
    # b stands 0.6 m off a's line (-z): round its far side is 0.62 m longer, more than a
    # margin of 0.3 m (the default margin is about all a single walker's sides differ by)
    monkeypatch.setattr(_passing, "KEEP_SIDE_M", 0.3)
    w, a = _head_on(b_at=(2.0, -0.6))
    pos = np.zeros(2)
    fresh = a.planner.plan(pos)
    side = _side(w, pos, fresh)
    a.planner.sides = {"b": -side}
    got = a.planner.plan(pos)
    assert _side(w, pos, got) == side
    assert _length(pos, got) == pytest.approx(_length(pos, fresh))


def test_a_side_kept_that_is_blocked_gives_way_to_the_other():
    w, a = _head_on(b_at=(2.0, 0.03), wall=True)
    pos = np.zeros(2)
    fresh = a.planner.plan(pos)
    side = _side(w, pos, fresh)
    a.planner.sides = {"b": -side}
    got = a.planner.plan(pos)
    assert isinstance(got, Planned)
    assert _side(w, pos, got) == side  # the wall shuts the side remembered
