"""The constrained discs (tools/crowd_constrained.py): with every constraint off they are the
reference's discs to the bit, and a lone disc under each constraint takes the time the
constraint implies (docs/walking.md, "What each walker-like constraint costs")."""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from bas.skills.walking import turn_stride_cap

_TOOLS = Path(__file__).resolve().parents[1] / "tools"
for _name in ("crowd_reference", "crowd_constrained"):
    _spec = importlib.util.spec_from_file_location(_name, _TOOLS / f"{_name}.py")
    _mod = importlib.util.module_from_spec(_spec)
    sys.modules.setdefault(_name, _mod)  # its dataclasses look their module up
    _spec.loader.exec_module(sys.modules[_name])
cc = sys.modules["crowd_constrained"]
cr, cs = cc.cr, cc.cs
RHO = cs.FIG.radius  # 0.3 m
V = cr.DEFAULT_SPEED_MPS  # 1.2 m/s
Config = cc.Config


def _one(facing=None):
    return cs.Scenario("one", [cs._walker("a", (-3.0, 0.0), (3.0, 0.0), facing)])


def _head_on():
    return cs.Scenario(
        "two", [cs._walker("a", (-3.0, 0.0), (3.0, 0.0)), cs._walker("b", (3.0, 0.0), (-3.0, 0.0))]
    )


def test_the_walkers_figures():
    """Read from the walker: a swing of 18 frames at 30 fps at 1.2 m/s (0.72 m), the side step
    2 L sin 12 deg, and the closing of the feet the rest of the lone walker's 0.60 s."""
    assert cc.swing_s(V) == pytest.approx(0.6, abs=1e-12)
    assert cc.SIDE_M == pytest.approx(0.3576, abs=1e-4)
    assert cc.CLOSE_S == pytest.approx(0.40, abs=1e-12)
    assert Config.parse("all") == Config(True, True, True, True, True)
    assert Config.parse("all-turn+room") == Config(swing=True, face=True, start=True)
    assert Config.parse("swing+face") == Config(swing=True, face=True)
    with pytest.raises(ValueError, match="unknown"):
        Config.parse("legs")


@pytest.mark.parametrize(
    "sc", [cs.scenario("circle_4@1"), cs.scenario("door_20")], ids=["circle_4@1", "door_20"]
)
def test_every_constraint_off_is_the_reference_to_the_bit(sc):
    if sc.name == "door_20":  # its props; the first 60 steps are enough to differ
        a, b = cr.simulate(sc, clock_s=3.0), cc.simulate(sc, clock_s=3.0)
    else:
        a, b = cr.simulate(sc), cc.simulate(sc)
    assert np.array_equal(a.track, b.track)
    assert np.array_equal(a.arrival_s, b.arrival_s, equal_nan=True)
    assert np.array_equal(a.alone_s, cc.alone_times(sc, Config()))
    assert (a.min_gap_m, a.hindered, a.infeasible) == (b.min_gap_m, b.hindered, b.infeasible)


@pytest.mark.parametrize("name", ["none", "swing", "turn", "face", "room", "swing+turn"])
def test_a_lone_straight_walk_takes_its_alone_time(name):
    """6 m facing the goal: 5 s under each constraint that changes no straight walk (a held
    velocity whose last swing is counted at full speed, as the reference's last step)."""
    r = cc.simulate(_one(), Config.parse(name))
    assert r.arrival_s[0] == pytest.approx(6.0 / V, abs=1e-9)
    assert cc.alone_times(_one(), Config.parse(name))[0] == pytest.approx(6.0 / V, abs=1e-9)


@pytest.mark.parametrize("name", ["start", "all"])
def test_start_and_stop_add_the_walkers_own(name):
    """The first swing moves 0.48 m instead of 0.72 (0.2 s more) and closing adds 0.4 s:
    5.60 s, the lone walker's on 6 m (docs/walking.md); its ratio to its own alone walk is 1."""
    r = cc.simulate(_one(), Config.parse(name))
    assert r.arrival_s[0] == pytest.approx(5.6, abs=1e-6)
    assert r.arrival_s[0] / cc.alone_times(_one(), Config.parse(name))[0] == pytest.approx(1.0)


def test_with_decisions_once_a_swing_the_velocity_is_held_for_the_swing():
    r = cc.simulate(_head_on(), Config(swing=True))
    v = np.diff(r.track, axis=0)  # (steps, 2, 2) per step
    k = 12  # 0.6 s of 0.05 s steps
    for s in range(0, len(v) - k, k):
        assert np.allclose(v[s : s + k], v[s], atol=1e-12)
    assert not np.allclose(v[0], v[-k])  # it did change between swings
    assert r.arrived.all()


def test_a_disc_facing_away_turns_in_place_then_walks():
    """Facing away from its goal (180 deg), a turning disc deciding once a swing stands two
    swings (70 deg each; a change over 55 deg is a turn in place) and walks in the third: at
    least 1.2 s more than the 5 s; with free turning it walks the 5 s."""
    r = cc.simulate(_one(180.0), Config(swing=True, turn=True))
    assert np.allclose(r.track[:25], r.track[0], atol=1e-12)
    assert not np.allclose(r.track[36], r.track[0])
    assert 6.2 <= r.arrival_s[0] <= 7.5
    assert cc.simulate(_one(180.0), Config()).arrival_s[0] == pytest.approx(5.0, abs=1e-9)


def _at(deg, length=1.0):
    return length * np.array([math.cos(math.radians(deg)), math.sin(math.radians(deg))])


def test_the_turn_rule_is_turn_stride_caps():
    """No ORCA lines: a wanted full step 15 deg off is that turn and a full stride; 40 deg
    off, a turn of at most 40 with a stride of at most turn_stride_cap of it (the walker's
    trade of landing error against turning); 120 deg off, a turn in place of the 70 at most."""
    step = 0.72
    move, turn, _ = cc.turn_move(_at(15, step), 0.0, _at(15), step, 1.0, [], 0.6)
    assert math.degrees(turn) == pytest.approx(15.0, abs=1e-9)
    assert move == pytest.approx(_at(15, step), abs=1e-12)
    move, turn, _ = cc.turn_move(_at(40, step), 0.0, _at(40), step, 1.0, [], 0.6)
    t = math.degrees(turn)
    assert 20.0 <= t <= 40.0 + 1e-9
    assert math.hypot(*move) <= step * turn_stride_cap(t) + 1e-12
    move, turn, _ = cc.turn_move(_at(120, step), 0.0, _at(120), step, 1.0, [], 0.6)
    assert math.hypot(*move) == 0.0 and math.degrees(turn) == pytest.approx(70.0)
    # deciding every step (12 a swing) makes a twelfth of the swing's choice
    move, turn, _ = cc.turn_move(_at(15, step / 12), 0.0, _at(15), step / 12, 12.0, [], 0.05)
    assert math.degrees(turn) == pytest.approx(15.0 / 12, abs=1e-9)
    assert move == pytest.approx(_at(15 / 12, step / 12), abs=1e-12)


def test_facing_never_steps_back_and_room_keeps_the_walkers_gap():
    """Head on: facing alone, no step has a part backwards of the one before; with the bigger
    room the discs keep ORCA_PAD_M more each (0.1 m between the bodies' circles)."""
    r = cc.simulate(_head_on(), Config(face=True))
    v = np.diff(r.track, axis=0)
    moving = np.hypot(*v.transpose(2, 0, 1)) > 1e-9
    dots = np.einsum("sij,sij->si", v[1:], v[:-1])
    assert (dots[moving[1:] & moving[:-1]] >= -1e-15).all()
    plain = cc.simulate(_head_on(), Config())
    room = cc.simulate(_head_on(), Config(room=True))
    assert room.min_gap_m >= 2 * cc.ORCA_PAD_M - 1e-3 > plain.min_gap_m + 0.05
    assert room.arrived.all() and min(room.ratios) >= min(plain.ratios) - 1e-9
