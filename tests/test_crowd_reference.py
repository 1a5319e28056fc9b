"""The crowd's disc reference (tools/crowd_reference.py): ORCA discs on the suite's scenes and
the doorway's capacity bound, against figures worked by hand."""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

_TOOLS = Path(__file__).resolve().parents[1] / "tools"
_spec = importlib.util.spec_from_file_location("crowd_reference", _TOOLS / "crowd_reference.py")
cr = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_reference", cr)  # its dataclasses look their module up
_spec.loader.exec_module(cr)
cs = cr.cs
RHO = cs.FIG.radius  # 0.3 m
V = cr.DEFAULT_SPEED_MPS  # 1.2 m/s


def test_a_disc_alone_takes_exactly_its_alone_time():
    """6 m straight at 1.2 m/s: arrives at 5 s, its alone time: ratio 1."""
    r = cr.simulate(cs.Scenario("one", [cs._walker("a", (-3.0, 0.0), (3.0, 0.0))]))
    assert r.alone_s[0] == pytest.approx(6.0 / V, abs=1e-12)
    assert r.arrival_s[0] == pytest.approx(6.0 / V, abs=1e-9)
    assert r.ratios == [pytest.approx(1.0, abs=1e-9)]
    assert r.hindered == 0


def test_a_disc_alone_round_a_table_follows_its_plan():
    """Its path bends round a table (the plan's arc as a polyline, re-planned each step): the
    ratio stays within 0.5 % of 1, and the disc keeps off the table."""
    sc = cs.Scenario(
        "table",
        [cs._walker("a", (-3.0, 0.1), (3.0, 0.0))],
        [("t", "table", (0.9, 0.75, 0.9), (0.0, 0.0), 0.0)],
    )
    r = cr.simulate(sc)
    assert r.alone_s[0] > 6.0 / V + 0.05  # the plan goes round
    assert 1.0 - 1e-9 <= r.ratios[0] <= 1.005
    assert r.min_prop_gap_m >= 0.0
    assert r.plan_failures == 0


def test_two_discs_head_on_each_deviate_to_its_right_and_arrive_within_the_bounds():
    """Two discs 6 m apart walk at each other. Passing needs their centres 2 rho = 0.6 m apart
    when level, so each goes 0.3 m aside: no path is shorter than 2 sqrt(3^2 + 0.3^2), a
    ratio of 1.00499. A sidestep at 45 degrees and back (0.3 m each way) is 2 (0.3 sqrt 2 -
    0.3) = 0.249 m longer: ratio 1.0414; ORCA's pass-right should do no worse. The walker's
    right of +x is +z: a goes to +z, b (walking -x) to -z."""
    sc = cs.Scenario(
        "two", [cs._walker("a", (-3.0, 0.0), (3.0, 0.0)), cs._walker("b", (3.0, 0.0), (-3.0, 0.0))]
    )
    r = cr.simulate(sc)
    assert r.arrived.all()
    low = 2 * math.hypot(3.0, RHO) / 6.0
    high = (6.0 + 2 * (RHO * math.sqrt(2) - RHO)) / 6.0
    assert low == pytest.approx(1.00499, abs=1e-5) and high == pytest.approx(1.0414, abs=1e-4)
    for x in r.ratios:
        assert low - 1e-9 <= x <= high
    a, b = r.track[:, 0, 1], r.track[:, 1, 1]
    assert a.max() >= RHO - 0.01 and a.min() >= -1e-3
    assert b.min() <= -RHO + 0.01 and b.max() <= 1e-3
    assert r.min_gap_m >= -1e-3


def test_a_suite_scene_is_read_from_the_suite_and_every_disc_arrives_apart():
    sc = cs.scenario("circle_4@1")
    r = cr.simulate(sc)
    assert r.names == [w[0] for w in sc.walkers]
    assert r.arrived.all()
    assert r.min_gap_m >= -1e-3
    assert all(x >= 1.0 - 1e-9 for x in r.ratios)  # alone is the straight way: nothing beats it
    again = cr.simulate(cs.scenario("circle_4@1"))
    assert np.array_equal(again.track, r.track)  # deterministic to the bit


def _door(width, walkers):
    thick, length = 0.2, 6.0
    props = [
        ("wall_n", "box", (thick, 2.0, length), (0.0, -(width / 2 + length / 2)), 0.0),
        ("wall_s", "box", (thick, 2.0, length), (0.0, width / 2 + length / 2), 0.0),
    ]
    return cs.Scenario("door", walkers, props)


def test_the_doorway_bound_by_hand():
    """Ten walkers from (-2, 0) to (2, 0) through a 1.2 m doorway in the line x = 0, alone
    4 / 1.2 s each. The p90 needs the 9th smallest ratio (numpy's linear p90 of 10 lies
    between the 9th and the 10th); the 9th disc to cross finishes at t0 + 9 c at the earliest,
    t0 = (2 - rho) / v, c = pi rho^2 / (w v), and walks (2 - rho) / v on from there."""
    sc = _door(1.2, [cs._walker(f"d{i}", (-2.0, 0.0), (2.0, 0.0)) for i in range(10)])
    alone = np.full(10, 4.0 / V)
    b = cr.door_bound(sc, alone)
    c = math.pi * RHO**2 / (1.2 * V)
    assert b["c_s"] == pytest.approx(c, rel=1e-12)
    assert b["per_s"] == pytest.approx(1.2 * V / (math.pi * RHO**2), rel=1e-12)  # 5.09 a second
    assert b["t0_s"] == pytest.approx((2.0 - RHO) / V, rel=1e-12)
    hand = (2 * (2.0 - RHO) / V + 9 * c) / (4.0 / V)
    assert hand == pytest.approx(1.38014, abs=1e-5)
    assert b["p90"] == pytest.approx(hand, rel=1e-9)
    # a doorway twice as wide passes twice as many: the capacity term halves
    wide = cr.door_bound(_door(2.4, sc.walkers), alone)
    assert wide["p90"] == pytest.approx((2 * (2.0 - RHO) / V + 4.5 * c) / (4.0 / V), rel=1e-9)
    assert cr.door_bound(cs.scenario("circle_8"), alone) is None  # no doorway


@pytest.mark.slow  # door_20's discs: about 5 s alone, 20 s on a loaded machine
def test_door_20s_bound_is_below_its_disc_figure():
    sc = cs.scenario("door_20")
    r = cr.simulate(sc)
    b = cr.door_bound(sc, r.alone_s)
    assert 1.0 <= b["p90"] <= float(np.percentile(r.ratios, 90))
