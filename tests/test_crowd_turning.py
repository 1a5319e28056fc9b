"""Turning while walking in a crowd (issue 17, ``walking._passing.turning_gait``): a walker
among walkers keeps part of its stride through a sharp turn (``turn_stride_cap``'s turning
gait) instead of turning in place; alone, or beside one walker, a turn of 55 degrees or more
is still made in place (the shipped scenes' tracks)."""

import dataclasses
import math

import numpy as np
import pytest

from bas.defaults import default_world
from bas.skills.walking import _choice, _passing, turn_stride_cap, walk_crowd
from bas.skills.walking._places import walks_of


def _walking(c_at=None):
    """'a' at the origin facing +x walking to (6, 0), 'b' walking from (1, 1) to (0, 4), and
    'c' (at ``c_at``) walking to (-4, 0)."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(1.0, 1.0), facing_deg=-90.0)
    moves = [("a", "6,0"), ("b", "0,4")]
    if c_at is not None:
        w.create_actor("c", position=c_at, facing_deg=180.0)
        moves.append(("c", "-4,0"))
    walk_crowd(w, moves)
    return w, walks_of(w)["a"]


def test_the_turning_gait_keeps_a_stride_through_a_sharp_turn():
    turns = np.linspace(0.0, 70.0, 141)
    plain = np.array([turn_stride_cap(t) for t in turns])
    turning = np.array([turn_stride_cap(t, turning=True) for t in turns])
    # as before: a full stride up to 20 degrees, none from 55
    assert turn_stride_cap(20.0) == 1.0 and turn_stride_cap(-20.0) == 1.0
    assert turn_stride_cap(37.5) == pytest.approx(0.5)
    assert turn_stride_cap(55.0) == 0.0 and turn_stride_cap(70.0) == 0.0
    # the turning gait: full up to its own turn, then shorter, and never nothing
    assert turn_stride_cap(_choice._TURNING_FULL_DEG, turning=True) == 1.0
    assert turn_stride_cap(70.0, turning=True) == pytest.approx(_choice._TURNING_AT_MAX)
    assert turn_stride_cap(-70.0, turning=True) == pytest.approx(_choice._TURNING_AT_MAX)
    assert 0.0 < _choice._TURNING_AT_MAX < 1.0
    assert (np.diff(turning) <= 1e-12).all()  # shorter the sharper the turn
    assert (turning >= plain - 1e-12).all()  # never shorter than the plain cap
    assert turn_stride_cap(60.0, turning=True) > turn_stride_cap(70.0, turning=True) > 0.0


def test_in_a_crowd_the_chooser_strides_through_a_sharp_turn_where_alone_it_turns_in_place():
    w, a = _walking()
    pos, heading = a.body.rest()
    turn = 65.0  # left: towards -z
    h = math.radians(heading + turn)
    wp = pos + 1.5 * np.array([math.cos(h), -math.sin(h)])
    picks = []
    for turning in (False, True):
        a.chooser.forget()
        a.chooser.turning = turning
        picks.append(a.chooser.choose(turn, wp, pos, pos))
    a.chooser.turning = False
    still, walking = picks
    assert still.forward == 0.0 and still.turn == pytest.approx(turn)  # a turn in place
    assert walking.forward > 0.2 and walking.turn == pytest.approx(turn)  # a turning stride
    assert walking.forward <= a.body.stride * turn_stride_cap(turn, turning=True) + 1e-9
    # the stride lands nearer the waypoint than the turn in place does
    lands = [
        a.body.simulate(p.side, [(p.forward, p.turn, p.sideways)])[0][0] for p in (still, walking)
    ]
    assert np.hypot(*(lands[1] - wp)) < np.hypot(*(lands[0] - wp)) - 0.15


def test_the_turning_gait_is_for_a_crowd_on_a_way_round_walkers_only():
    # one walker passing is not a crowd (the shipped bar and crossing scenes turn as before)
    w, a = _walking()
    pos, _ = a.body.rest()
    a.route = dataclasses.replace(a.route, known=frozenset({"b"}))
    assert _passing.walkers_near(a, pos, 1.2) == 1
    assert not _passing.turning_gait(a, pos)
    # two walkers within 1.2 m and a way round one of them: a crowd
    w, a = _walking(c_at=(-1.0, -1.0))
    pos, _ = a.body.rest()
    a.route = dataclasses.replace(a.route, known=frozenset({"b"}))
    assert _passing.walkers_near(a, pos, 1.2) == 2
    assert _passing.turning_gait(a, pos)
    # not on a way that goes round no walker (a prop's corner, the walk's first turn)
    a.route = dataclasses.replace(a.route, known=frozenset())
    assert not _passing.turning_gait(a, pos)
