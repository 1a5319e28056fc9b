"""Walking on among walkers (issue 17, ``walking._passing``): a re-plan round walkers that
would turn the walker round where it stands is weighed, turn included, against the way on
from a step ahead (``keep_heading``)."""

import dataclasses

import numpy as np
import pytest

from bas.defaults import default_world
from bas.skills.walking import _passing, walk_crowd
from bas.skills.walking._gait import leg_length_m, step_length_m
from bas.skills.walking._places import walks_of
from bas.skills.walking._planner import Planned, path_left


def _walking(b_at, b_goal, b_facing, c_at=None):
    """'a' at the origin facing +x, its walk to (6, 0) under way, and 'b' walking from
    ``b_at`` to ``b_goal``; 'c' standing at ``c_at`` (no walk)."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=b_at, facing_deg=b_facing)
    if c_at is not None:
        w.create_actor("c", position=c_at, facing_deg=180.0)
    walk_crowd(w, [("a", "6,0"), ("b", b_goal)])
    a = walks_of(w)["a"]
    a.body.look()  # b's velocity from the swing it published
    return w, a


def _step_m(a):
    return step_length_m(a.body.stride, leg_length_m(a.actor.figure))


def test_the_turn_onto_a_way_costs_a_step_for_each_seventy_degrees_past_twenty():
    from bas.skills.walking._choice import turn_stride_cap

    assert turn_stride_cap(_passing._FULL_TURN_DEG) == 1.0  # a turn up to it: a full stride
    assert _passing.turn_cost_m(20.0, 0.7) == 0.0
    assert _passing.turn_cost_m(-10.0, 0.7) == 0.0
    assert _passing.turn_cost_m(90.0, 0.7) == pytest.approx(0.7)
    assert _passing.turn_cost_m(-160.0, 0.7) == pytest.approx(1.4)


def test_a_re_plan_round_walkers_that_turns_the_walker_round_gives_way_to_the_step_ahead():
    # b crosses far off on a's left, walking away: its way does not hinder a's step ahead
    w, a = _walking((1.0, -2.5), "1,-6", 90.0)
    pos = np.zeros(2)
    step = _step_m(a)
    # a new way that leaves 90 degrees to the right (1 m to (0, 1)) and then to the goal
    turned = dataclasses.replace(
        a.route,
        path=(np.array([0.0, 1.0]), np.array([6.0, 0.0])),
        known=frozenset({"b"}),
    )
    got = _passing.keep_heading(a, pos, turned)
    assert isinstance(got, Planned) and got is not turned
    # its first waypoint is a full step straight ahead, then on to the goal: shorter than
    # the turned way (7.08 m) with its turn (a step)
    assert got.path[0] == pytest.approx((step, 0.0))
    assert got.path[-1] == pytest.approx((6.0, 0.0))
    assert got.planned_path[0] == pytest.approx((0.0, 0.0))
    assert path_left(got.path, 0, pos) == pytest.approx(6.0, abs=1e-6)
    assert a.planner.yields == 0  # the look from the step ahead let nobody pass


def test_the_turned_way_stays_when_the_step_ahead_is_taken_or_the_turn_is_small():
    pos = np.zeros(2)
    turned_way = (np.array([0.0, 1.0]), np.array([6.0, 0.0]))
    # someone stands a step ahead: the step is not free, the new way is taken
    w, a = _walking((1.0, -2.5), "1,-6", 90.0, c_at=(0.6, 0.0))
    turned = dataclasses.replace(a.route, path=turned_way, known=frozenset({"b"}))
    assert _passing.keep_heading(a, pos, turned) is turned
    # a way within a stride's turn of the heading (30 degrees): taken as planned
    w, a = _walking((1.0, -2.5), "1,-6", 90.0)
    gentle = (np.array([1.0, 0.577]), np.array([6.0, 0.0]))
    out = dataclasses.replace(a.route, path=gentle, known=frozenset({"b"}))
    assert _passing.keep_heading(a, pos, out) is out
    # a way round no walker (a prop's corner): as planned, whatever the turn
    out = dataclasses.replace(a.route, path=turned_way, known=frozenset())
    assert _passing.keep_heading(a, pos, out) is out


def _waiting_for(b_at, b_goal, b_facing):
    """'a' at the origin facing +x (its walk to (6, 0) under way) and 'b' walking from
    ``b_at`` to ``b_goal``; the swings a would take are caught, not made."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=b_at, facing_deg=b_facing)
    walk_crowd(w, [("a", "6,0"), ("b", b_goal)])
    a = walks_of(w)["a"]
    taken = []
    a.body.swing = lambda ctx, pick, then: taken.append(pick)
    return w, a, taken


def test_a_walker_about_to_wait_in_the_way_of_the_one_it_waits_for_steps_off_that_way():
    # b, 1.2 m ahead, walks to (-4, 0), aiming at its goal: its way runs through a
    w, a, taken = _waiting_for((1.2, 0.0), "-4,0", 180.0)
    b = walks_of(w)["b"]
    b.path, b.i = [np.array([-4.0, 0.0])], 0
    pos, heading = a.body.rest()
    # while b has a safe swing it goes its way (it plans round a when it re-plans)
    assert b.stalls == 0
    assert not _passing.out_of_the_way(a, None, "b", pos, heading)
    assert taken == []
    # held up (no safe swing at its last decision), b waits on a: a steps off its way
    b.stalls = 1
    assert _passing.out_of_the_way(a, None, "b", pos, heading)
    (pick,) = taken
    rest, _ = a.body.simulate(pick.side, [(pick.forward, pick.turn, pick.sideways)])
    # it lands off b's way (the x axis) by more than it stood, out of the bodies' reach less
    # the room to spare it started with
    assert abs(rest[0][1]) > 0.1
    # b's way passes a by 2 m to the side: a stands where it is (it waits)
    w, a, taken = _waiting_for((1.2, 2.0), "-4,2", 180.0)
    b = walks_of(w)["b"]
    b.path, b.i, b.stalls = [np.array([-4.0, 2.0])], 0, 1
    pos, heading = a.body.rest()
    assert not _passing.out_of_the_way(a, None, "b", pos, heading)
    assert taken == []
    # one with no walk under way has no way to stand in
    assert not _passing.out_of_the_way(a, None, "nobody", pos, heading)
