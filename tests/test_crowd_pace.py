"""Walkers among walkers (issue 17): the pace that follows the density of the crowd ahead
(Weidmann's fundamental diagram, walking._density), and a chain of walkers standing on each
other's goals resolving (walking._places.step_aside)."""

import math

import numpy as np
import pytest

from bas.defaults import default_world
from bas.figures import builtin_figure
from bas.skills.walking import walk_crowd
from bas.skills.walking._density import (
    AHEAD_M,
    FREE_RHO,
    MIN_SPEED_MPS,
    RHO_MAX,
    crowd_stride,
    density_ahead,
    pace_stride,
    weidmann,
)
from bas.skills.walking._gait import leg_length_m, step_length_m
from bas.skills.walking._places import walks_of

# -- the fundamental diagram ------------------------------------------------------------------


def _weidmann_raw(rho):  # Weidmann 1993: v / v_free = 1 - exp(-1.913 (1/rho - 1/5.4))
    return 1.0 - math.exp(-1.913 * (1.0 / rho - 1.0 / 5.4))


def test_the_diagram_is_free_up_to_the_free_density_and_weidmanns_beyond():
    assert weidmann(0.0) == 1.0 and weidmann(FREE_RHO) == 1.0
    assert weidmann(0.9) == 1.0
    for rho in (1.5, 2.0, 3.5):
        assert weidmann(rho) == pytest.approx(_weidmann_raw(rho) / _weidmann_raw(1.0), rel=1e-12)
    assert weidmann(2.0) == pytest.approx(0.573, abs=1e-3)  # about half speed at 2 a m^2
    assert weidmann(RHO_MAX) == 0.0
    speeds = [weidmann(r) for r in np.linspace(1.0, 5.4, 50)]
    assert all(a > b for a, b in zip(speeds, speeds[1:]))


def test_the_density_ahead_counts_the_half_disc_in_front_only():
    area = 0.5 * math.pi * AHEAD_M**2
    others = [(1.0, 0.0), (0.5, 0.5), (-0.5, 0.0), (2.0, 0.0), (0.0, -1.0)]
    # ahead along +x within 1.5 m: the first two (the one at x = 0 is beside, not ahead)
    assert density_ahead((0.0, 0.0), (3.0, 0.0), others) == pytest.approx(2 / area)
    assert density_ahead((0.0, 0.0), (-1.0, 0.0), others) == pytest.approx(1 / area)
    assert density_ahead((0.0, 0.0), (1.0, 0.0), []) == 0.0


def test_a_crowded_stride_walks_the_diagrams_speed_at_the_walks_cadence():
    fig = builtin_figure("human")
    leg = leg_length_m(fig)
    stage, fps, free = 5, 25, 1.1
    free_speed = step_length_m(free, leg) * fps / (3 * stage)
    assert crowd_stride(free, stage, fps, fig, 0.9) == free  # free flow: its own stride
    for rho in (1.5, 2.0, 3.0, 5.0):
        f = crowd_stride(free, stage, fps, fig, rho)
        speed = step_length_m(f, leg) * fps / (3 * stage)
        assert f < free
        assert speed == pytest.approx(max(MIN_SPEED_MPS, weidmann(rho) * free_speed), rel=1e-9)


def _ring_world(around: bool):
    """'me' at the origin walking to (6, 0); ten walkers on a ring of 1.2 m round it
    (``around``) or on one 4 m off, each walking 6 m +x."""
    w = default_world(25)
    w.create_actor("me", position=(0.0, 0.0), facing_deg=0.0)
    moves = [("me", "6,0")]
    for k in range(10):
        a = 2 * math.pi * k / 10
        x, z = 1.2 * math.cos(a) + (0.0 if around else 4.0), 1.2 * math.sin(a)
        w.create_actor(f"p{k}", position=(x, z), facing_deg=0.0)
        moves.append((f"p{k}", f"{x + 6:.3f},{z:.3f}"))
    walk_crowd(w, moves)
    w.step()
    return w


def test_a_walker_takes_shorter_steps_in_a_crowd_and_its_own_stride_free_of_it():
    w = _ring_world(around=True)
    me = walks_of(w)["me"]
    pos = me.body.rest()[0]
    others = [w.cast.actors[f"p{k}"].position() for k in range(10)]
    rho = density_ahead(pos, me.aim(pos)[2] - pos, others)
    assert rho >= 5 / (0.5 * math.pi * AHEAD_M**2)  # half the ring ahead, whichever way
    got = pace_stride(me, pos)
    assert got == crowd_stride(me.free_stride, me.body.stage, 25, me.actor.figure, rho)
    assert got < 0.8 * me.free_stride
    w = _ring_world(around=False)  # the ring 4 m ahead: nobody within 1.5 m
    me = walks_of(w)["me"]
    assert pace_stride(me, me.body.rest()[0]) == me.free_stride


# -- a chain of walkers on each other's goals -----------------------------------------------


def test_a_walker_waiting_on_its_occupied_goal_steps_off_the_goal_of_another():
    # 'x' stands for good on a's goal (0, 0); 'a' starts on b's goal (1.2, 0) and waits
    # there for 'x'. Before: 'b' waited for 'a' on its goal until both gave up (a chain of
    # failed walkers, each on another's goal: the circle of 32's w27, w28, w29); now 'a',
    # waiting anyway, steps off b's goal, and 'b' arrives
    w = default_world(25)
    w.create_actor("x", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("a", position=(1.2, 0.0), facing_deg=180.0)
    w.create_actor("b", position=(1.2, 3.0), facing_deg=-90.0)
    got = []
    w.listeners.append(got.append)
    walk_crowd(w, [("b", "1.2,0"), ("a", "0,0")])
    least = math.inf
    for _ in range(1500):
        w.step()
        a, b = w.cast.actors["a"], w.cast.actors["b"]
        least = min(least, float(np.hypot(*(a.position() - b.position()))) - 0.6)
        if len(got) == 2:
            break
    done = {c.actor: c for c in got}
    assert done["b"].ok, done["b"].reason
    assert np.hypot(*(w.cast.actors["b"].position() - (1.2, 0.0))) < 0.1
    assert not done["a"].ok and "occupied by 'x'" in done["a"].reason
    assert done["b"].frame < done["a"].frame
    assert least >= 0.0
    # 'a' ends no farther from its goal than it started (it stepped aside, not away)
    assert np.hypot(*w.cast.actors["a"].position()) <= 1.2 + 0.25
