"""Planning round walkers by the time of meeting (issue 17, ``walking._timed``): a walker under
way is planned round where it will be when this walker could first reach it, over one swing
either side of that time, and not at all when that time is beyond the horizon."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from bas.defaults import default_world
from bas.planning import Circle, Rect
from bas.skills.walking import _passing, _timed, walk_crowd
from bas.skills.walking._places import walks_of
from bas.skills.walking._timed import meeting_frames, timed_obstacle


def test_meeting_time_of_a_standing_an_oncoming_and_a_receding_disc():
    # 3 m off, radii 0.5 m: 2.5 m to walk at 0.05 m a frame
    assert meeting_frames((3.0, 0.0), (0.0, 0.0), 0.05, 0.5) == pytest.approx(50.0)
    # coming head-on at 0.05: they close at 0.1 m a frame
    assert meeting_frames((3.0, 0.0), (-0.05, 0.0), 0.05, 0.5) == pytest.approx(25.0)
    # going away at 0.02: they close at 0.03
    assert meeting_frames((3.0, 0.0), (0.02, 0.0), 0.05, 0.5) == pytest.approx(2.5 / 0.03)
    # going away faster than this walker walks: never
    assert meeting_frames((3.0, 0.0), (0.06, 0.0), 0.05, 0.5) == math.inf
    # already touching
    assert meeting_frames((0.4, 0.0), (0.03, 0.0), 0.05, 0.5) == 0.0


def test_meeting_time_of_a_crossing_disc_is_the_first_touch():
    rel, v, s, r = np.array([2.0, -3.0]), np.array([0.0, 0.04]), 0.05, 0.6
    t = meeting_frames(rel, v, s, r)
    assert 0.0 < t < math.inf
    gap = lambda t: float(np.hypot(*(rel + v * t))) - r - s * t  # noqa: E731
    assert gap(t) == pytest.approx(0.0, abs=1e-9)
    assert all(gap(x) > 0.0 for x in np.linspace(0.0, t * 0.999, 50))  # not before


def _body(p_other, v, planned_goal=None, stage=5, fps=25):
    """A fake ``_Walker`` at the origin (radius 0.3, clearance 0.4) seeing one walker 'b' of
    radius 0.3 at ``p_other`` walking at ``v`` (m a frame), sweeping a rectangle."""
    other = SimpleNamespace(
        position=lambda: np.asarray(p_other, float),
        radius=0.3,
        planned_path=[(0.0, 0.0), planned_goal] if planned_goal is not None else [],
    )
    world = SimpleNamespace(cast=SimpleNamespace(actors={"b": other}), fps=fps)
    return SimpleNamespace(
        world=world,
        velocity={"b": np.asarray(v, float)},
        radius=0.3,
        clearance=0.4,
        stage=stage,
        actor_obstacle=lambda name: Rect(tuple(p_other), (0.5, 0.3), 0.0, name=name),
    )


def test_a_near_walker_is_planned_round_over_its_next_swing():
    body = _body((0.5, 0.0), (0.0, 0.04))  # touching range: t* = 0
    ob = timed_obstacle(body, "b", np.zeros(2), 0.05)
    assert isinstance(ob, Rect) and ob.name == "b"
    reach = 0.04 * 3 * 5 * _timed.WINDOW_SWINGS  # one swing of its walk, from where it is
    assert ob.half_size[0] == pytest.approx(reach / 2.0 + 0.3)
    assert ob.center == pytest.approx((0.5, reach / 2.0))  # ahead of it, on its way


def test_a_walker_further_off_is_planned_round_where_it_will_be():
    p, v = np.array([2.0, -1.5]), np.array([0.0, 0.03])
    body = _body(p, v)
    t = meeting_frames(p, v, 0.05, 0.3 + 0.4)
    ob = timed_obstacle(body, "b", np.zeros(2), 0.05)
    w = 3 * 5 * _timed.WINDOW_SWINGS
    assert t > w  # the window does not reach back to where it stands
    assert isinstance(ob, Rect)
    assert ob.center == pytest.approx(tuple(p + v * t))  # centred on its place at the meeting
    assert not ob.contains(tuple(p))  # where it stands now is not in the way


def test_a_walker_out_of_reach_in_the_horizon_is_not_planned_round():
    body = _body((8.0, 0.0), (0.0, 0.03))
    assert timed_obstacle(body, "b", np.zeros(2), 0.05) is None
    body = _body((2.0, 0.0), (0.08, 0.0))  # walking away faster: never met
    assert timed_obstacle(body, "b", np.zeros(2), 0.05) is None


def test_the_window_stops_at_the_goal_it_planned():
    # it ends its walk 0.05 m on: planned round as its circle there
    body = _body((2.0, 0.0), (0.0, 0.03), planned_goal=(2.0, 0.05))
    ob = timed_obstacle(body, "b", np.zeros(2), 0.05)
    assert isinstance(ob, Circle)
    assert ob.center == pytest.approx((2.0, 0.05))


def test_a_standing_actor_is_planned_round_as_ever():
    body = _body((2.0, 0.0), (0.0, 0.0))
    circle = Circle((2.0, 0.0), 0.3, name="b")
    body.actor_obstacle = lambda name: circle
    assert timed_obstacle(body, "b", np.zeros(2), 0.05) is circle


def _far_walker():
    """'a' at the origin walking to (12, 0); 'b' 9 m off crossing its way, under way."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(9.0, 0.0), facing_deg=90.0)
    walk_crowd(w, [("a", "12,0"), ("b", "9,-6")])
    for _ in range(20):
        w.step()
    a = walks_of(w)["a"]
    a.body.look()
    assert float(np.hypot(*a.body.velocity["b"])) > 0.01  # b is under way
    sweep = a.body.actor_obstacle("b")
    assert isinstance(sweep, Rect)
    return w, a, sweep


def test_in_a_knot_the_crowd_planner_leaves_out_a_walker_it_cannot_reach_in_time(monkeypatch):
    w, a, sweep = _far_walker()
    monkeypatch.setattr(_passing, "TIMED", True)
    monkeypatch.setattr(_passing, "TIMED_CROWD", 1)
    monkeypatch.setattr(_passing, "TIMED_NEAR_M", 9.0)
    pos = w.cast.actors["a"].position()
    prop = Circle((3.0, 2.0), 0.4, name="t")
    assert a.planner.in_a_knot(pos)
    assert a.planner.timed(pos, np.array([12.0, 0.0]), [prop, sweep]) == [prop]
    assert a.planner.replan_obstacle("b", pos) is None


def test_among_a_few_walkers_their_sweeps_are_planned_round_as_ever(monkeypatch):
    monkeypatch.setattr(_passing, "TIMED", True)
    w, a, sweep = _far_walker()
    pos = w.cast.actors["a"].position()
    assert not a.planner.in_a_knot(pos)  # one walker, 9 m off: no knot
    prop = Circle((3.0, 2.0), 0.4, name="t")
    assert a.planner.timed(pos, np.array([12.0, 0.0]), [prop, sweep]) == [prop, sweep]
    got = a.planner.replan_obstacle("b", pos)
    want = sweep.grown(a.body.radius)
    assert got.center == pytest.approx(want.center) and got.half_size == want.half_size


def test_the_path_meets_a_crossing_walker_only_when_both_are_there_at_once():
    # 'a' walks along +x from the origin at 0.05 m a frame; 'b' crosses x = 2 going -z
    pts = [(0.0, 0.0), (6.0, 0.0)]
    w = 3 * 5 * _timed.WINDOW_SWINGS
    # b reaches the crossing at frame 40, as a does: met, its window round the first frame
    # they come within its radius and the clearance (0.7 m)
    body = _body((2.0, 1.2), (0.0, -0.03))
    got = _timed.path_conflicts(body, ["b"], pts, 0.05)
    assert set(got) == {"b"}
    ob = got["b"]
    assert isinstance(ob, Rect) and ob.contains((2.0, 0.0))
    assert ob.half_size[0] <= (2 * w * 0.03) / 2.0 + 0.3 + 1e-9
    # b crossed long before a gets there (it starts past the way, going away): not met
    body = _body((2.0, -1.5), (0.0, -0.03))
    assert _timed.path_conflicts(body, ["b"], pts, 0.05) == {}
    # b standing (no velocity): left to the planner's rounds, not met in time
    body = _body((2.0, 0.0), (0.0, 0.0))
    assert _timed.path_conflicts(body, ["b"], pts, 0.05) == {}


def test_off_by_default_nobody_plans_by_the_time_of_meeting(monkeypatch):
    assert _passing.TIMED is False  # measured: it lost walkers (docs/walking.md)
    w, a, sweep = _far_walker()
    monkeypatch.setattr(_passing, "TIMED_CROWD", 1)
    monkeypatch.setattr(_passing, "TIMED_NEAR_M", 9.0)
    pos = w.cast.actors["a"].position()
    assert not a.planner.in_a_knot(pos)
    assert a.planner.timed(pos, np.array([12.0, 0.0]), [sweep]) == [sweep]
