"""Passing through a crowd on the default path (issue 17, ``walking._passing``): a walker's far
goal swept over by another walker is not waited for, a way round walkers far off the heading
is taken with a side step instead of a turn in place, and every walk fails by its own bound
of time (so the crowd suite's clock, set past the walks' bounds, never ends a walk)."""

import dataclasses
import math

import numpy as np
import pytest

from bas.defaults import default_world
from bas.planning import Circle, Rect, path_length
from bas.skills.walking import _passing, walk_crowd, walk_time_bound_s
from bas.skills.walking._places import walks_of


def _two_walking(a_goal="6,0", b_goal="0,4", b_at=(1.0, 1.0), b_facing=-90.0, c_at=None):
    """A world where 'a' (at the origin, facing +x) and 'b' (and 'c' at ``c_at``, walking to
    (-4, 0)) have a walk under way."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=b_at, facing_deg=b_facing)
    moves = [("a", a_goal), ("b", b_goal)]
    if c_at is not None:
        w.create_actor("c", position=c_at, facing_deg=180.0)
        moves.append(("c", "-4,0"))
    walk_crowd(w, moves)
    return w, walks_of(w)["a"]


def _in_a_crowd():
    """'a' with two walkers within 1.2 m: b ahead on its left, c behind on its right."""
    return _two_walking(c_at=(-1.0, -1.0))


def test_the_time_bound_is_twelve_times_the_way_at_the_pace_and_twenty_seconds():
    assert walk_time_bound_s(6.0, 1.2) == pytest.approx(12 * 6.0 / 1.2 + 20.0)
    assert walk_time_bound_s(0.0, 1.2) == pytest.approx(20.0)
    w, a = _two_walking()
    # the first plan is straight (nobody in the way yet): 6 m at a's pace, from frame 0
    pace = a.pace_mps()
    assert a.started == 0
    assert a.deadline == pytest.approx(25 * (12 * 6.0 / pace + 20.0))


def test_a_walk_past_its_bound_fails_and_says_so(monkeypatch):
    # a bound of 2 s for a walk of 6 m (alone about 6 s): it fails after 2 s, not before
    monkeypatch.setattr(_passing, "_BOUND_FACTOR", 0.0)
    monkeypatch.setattr(_passing, "_BOUND_SLACK_S", 2.0)
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    got = []
    w.listeners.append(got.append)
    walk_crowd(w, [("a", "6,0")])
    for _ in range(400):
        w.step()
        if got:
            break
    (c,) = got
    assert not c.ok
    assert "took " in c.reason and "longer than its bound of 2.0 s (0 times" in c.reason
    assert "blocked by" not in c.reason  # nobody is in its way
    assert 50 < c.frame <= 50 + 2 * 15 + 15  # past 2 s: at the next decision, then the stop
    assert 0.5 < w.cast.actors["a"].position()[0] < 6.0 - 0.5


def test_a_walker_sweeping_over_a_far_goal_is_planned_round_only_where_it_stands():
    w, a = _two_walking()
    sweep = Rect((6.0, 0.5), (1.0, 0.3), 90.0, name="b")  # over a's goal (6, 0)
    prop = Circle((3.0, 2.0), 0.4, name="t")
    far = a.planner.passing_over(np.zeros(2), np.array([6.0, 0.0]), [prop, sweep])
    assert far[0] is prop and len(far) == 2
    body = far[1]
    assert isinstance(body, Circle) and body.name == "b"
    assert body.center == pytest.approx(tuple(w.cast.actors["b"].position()))
    # near the goal (within FAR_GOAL_M) the sweep is planned round, as before
    near = a.planner.passing_over(np.array([5.0, 0.0]), np.array([6.0, 0.0]), [prop, sweep])
    assert near == [prop, sweep]
    # a sweep that does not cover the goal is kept
    off = Rect((3.0, -2.0), (1.0, 0.3), 0.0, name="b")
    assert a.planner.passing_over(np.zeros(2), np.array([6.0, 0.0]), [off]) == [off]


def test_in_a_crowd_a_way_round_walkers_far_off_the_heading_is_a_side_step_not_a_turn():
    w, a = _in_a_crowd()
    pos, heading = a.body.rest()
    a.route = dataclasses.replace(a.route, known=frozenset({"b"}))  # the way goes round b
    right = np.array([0.0, 1.0])  # heading 0 faces +x: right is +z, 90 degrees off
    pick = _passing.side_step(a, pos, heading, right, -90.0)
    assert pick is not None and pick.forward >= 0.0
    assert pick.sideways > 0.0 and pick.side == "r" and abs(pick.turn) < 1e-9
    # its exact prediction lands to the right, the facing kept
    rest, _ = a.body.simulate(pick.side, [(pick.forward, pick.turn, pick.sideways)])
    assert rest[0][1] > 0.1 and abs(rest[0][0]) < 0.1
    # not when the way is within a stride's turn of the heading
    a.side_steps = 0
    ahead = np.array([math.cos(math.radians(30)), -math.sin(math.radians(30))])
    assert _passing.side_step(a, pos, heading, ahead, 30.0) is None
    # not when the way does not go round walkers (a prop's corner, a walk's first turn)
    a.route = dataclasses.replace(a.route, known=frozenset())
    assert _passing.side_step(a, pos, heading, right, -90.0) is None


def test_at_most_two_side_steps_in_a_row():
    w, a = _in_a_crowd()
    pos, heading = a.body.rest()
    a.route = dataclasses.replace(a.route, known=frozenset({"b"}))
    right = np.array([0.0, 1.0])
    assert _passing.side_step(a, pos, heading, right, -90.0) is not None
    assert _passing.side_step(a, pos, heading, right, -90.0) is not None
    assert _passing.side_step(a, pos, heading, right, -90.0) is None  # then it turns
    assert _passing.side_step(a, pos, heading, right, -90.0) is not None


def test_no_side_step_with_nobody_near_nor_beside_one_walker_alone():
    w, a = _two_walking(b_at=(0.0, 5.0), c_at=(-1.0, 5.0))  # b and c 5 m off
    pos, heading = a.body.rest()
    a.route = dataclasses.replace(a.route, known=frozenset({"b"}))
    assert _passing.walkers_near(a, pos, 1.2) == 0
    assert _passing.side_step(a, pos, heading, np.array([0.0, 1.0]), -90.0) is None
    # one walker passing is not a crowd (the shipped bar and crossing scenes turn as before)
    w, a = _two_walking()
    pos, heading = a.body.rest()
    a.route = dataclasses.replace(a.route, known=frozenset({"b"}))
    assert _passing.walkers_near(a, pos, 1.2) == 1
    assert _passing.side_step(a, pos, heading, np.array([0.0, 1.0]), -90.0) is None


def _through_standing(w, walker, path):
    """The actors (names) whose bounding circle the body of ``walker`` overlaps somewhere
    along ``path`` (its start, then the waypoints), by hand: the distance from each centre
    to each segment against the two radii."""
    me = w.cast.actors[walker]
    pts = [np.asarray(p, float) for p in path]
    out = []
    for n, o in w.cast.actors.items():
        if n == walker:
            continue
        c = o.position()
        for a, b in zip(pts, pts[1:]):
            d = b - a
            t = min(1.0, max(0.0, float((c - a) @ d) / max(float(d @ d), 1e-12)))
            if float(np.hypot(*(c - a - t * d))) < o.radius + me.radius:
                out.append(n)
                break
    return out


def test_a_plan_never_goes_through_a_block_of_standing_actors():
    # nine actors stand shoulder to shoulder (0.55 m apart, bodies 0.6 m wide: no way between
    # them) across the way of 'me' to (4, 0): the planner's rounds (plan, ask who is on the
    # way, plan round them too) found one or two more each time, and its fifth path went
    # through the ninth (s0 at (2, -2.2)); now the way goes round the whole row
    w = default_world(25)
    w.create_actor("me", position=(0.0, 0.0), facing_deg=0.0)
    for k in range(9):
        w.create_actor(f"s{k}", position=(2.0 + 0.25 * (k % 2), (k - 4) * 0.55), facing_deg=180.0)
    walk_crowd(w, [("me", "4,0")])
    route = walks_of(w)["me"].route
    path = [(0.0, 0.0)] + [tuple(p) for p in route.path]
    assert _through_standing(w, "me", path) == []
    assert max(abs(p[1]) for p in path) > 4 * 0.55 + 0.6  # round the end of the row
    got = []
    w.listeners.append(got.append)
    for _ in range(1500):
        w.step()
        if got:
            break
    (c,) = got
    assert c.ok, c.reason
    assert float(np.hypot(*(w.cast.actors["me"].position() - (4.0, 0.0)))) < 0.1


def _at_a_door(b_goal="4,0", walls=True):
    """'a' at (-3, 0) walking to (3, 0) through a 1.2 m door in a wall at x = 0 (two boxes
    0.2 m thick, 6 m long), 'b' in the door's mouth at (-0.2, 0), its walk under way to
    ``b_goal``; a has let b pass 4 times already (``_MAX_YIELDS``: it would take the detour)."""
    w = default_world(25)
    if walls:
        for name, z in (("wall_n", -3.6), ("wall_s", 3.6)):
            w.cast.create_prop(name, "box", (0.2, 2.0, 6.0), position=(0.0, z), facing_deg=0.0)
    w.create_actor("a", position=(-3.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(-0.2, 0.0), facing_deg=0.0 if b_goal[0] != "-" else 180.0)
    walk_crowd(w, [("b", b_goal), ("a", "3,0")])
    a = walks_of(w)["a"]
    a.planner.yields = 4
    return a.planner.plan(np.array([-3.0, 0.0]))


def test_a_walker_queues_behind_one_in_the_doors_mouth_rather_than_go_round_the_wall():
    """The way round b (through the door shut by b: round a wall's end, 15.6 m) is more than
    ``QUEUE_DETOUR_M`` longer than the way through it (6 m), and b walks the same way, ahead,
    standing in a narrows: a waits behind it. (Before: a took the 15.6 m way; door_20's d6
    switched between the door and the wall's ends 9 times and failed.)"""
    from bas.skills.walking._planner import Planned, WaitFor

    got = _at_a_door()
    assert isinstance(got, WaitFor) and got.actor == "b"
    assert got.reason == "queueing behind 'b'"
    # coming the other way, b is no queue (of two walkers neither waits for the other): the
    # way round the wall, as ever
    other = _at_a_door(b_goal="-4,0")
    assert isinstance(other, Planned)
    assert path_length((-3.0, 0.0), [tuple(p) for p in other.path]) > 6.0 + _passing.QUEUE_DETOUR_M
    # in the open (no narrows) a walks round b: a short way
    open_ = _at_a_door(walls=False)
    assert isinstance(open_, Planned)
    assert path_length((-3.0, 0.0), [tuple(p) for p in open_.path]) < 6.5


def test_a_plan_stops_its_rounds_once_the_way_round_walkers_makes_it_let_them_pass():
    """'me' plans from (-3, 0) to (4, 0) across a file of six walkers crossing at x = 2-2.3:
    each round of the plan finds more of them on its way and goes round them too. Once a
    round's way round walking actors is longer than the way round the props alone by more
    than ``YIELD_DETOUR_M``, the walker lets them pass: later rounds, round more of them,
    could only make the way longer (the shortest way round more obstacles is never shorter),
    so the plan stops there instead of running every round (before: all 5, the last two
    already over the bound)."""
    from bas.skills.walking._planner import YIELD_DETOUR_M, WaitFor

    w = default_world(25)
    w.create_actor("me", position=(-3.0, 0.0), facing_deg=0.0)
    moves = []
    for k in range(6):
        x, z = 2.0 + 0.3 * (k % 2), -2.0 + 0.8 * k
        w.create_actor(f"c{k}", position=(x, z), facing_deg=-90.0)
        moves.append((f"c{k}", f"{x:.2f},{z + 6.0:.2f}"))
    walk_crowd(w, moves)
    for _ in range(3):  # under way: each has published a swing that moves it
        w.step()
    walk_crowd(w, [("me", "4,0")])
    planner = walks_of(w)["me"].planner
    rounds = []  # (the way's length, the actors it goes round) of each round
    plan_to = planner.plan_to

    def recorded(pos, goal, face, grown):
        res = plan_to(pos, goal, face, grown)
        names = {ob.name for ob in grown if ob.name in w.cast.actors}
        rounds.append((path_length(tuple(pos), res.waypoints), names))
        return res

    planner.plan_to = recorded
    yields = planner.yields  # (its walk's first plan, as it started, let them pass too)
    got = planner.plan(np.array([-3.0, 0.0]))
    assert isinstance(got, WaitFor) and got.reason == f"letting {got.actor!r} pass"
    assert planner.yields == yields + 1
    plain = rounds[0][0]
    assert not rounds[0][1] and len(rounds) >= 3
    assert rounds[-1][0] > plain + YIELD_DETOUR_M  # the round that stopped the plan ...
    assert all(length <= plain + YIELD_DETOUR_M for length, _ in rounds[1:-1])  # ... the first
    assert len(rounds) < 5 and len(rounds[-1][1]) < 6  # before every round, every walker
    assert got.actor in rounds[-1][1]  # one it went round
