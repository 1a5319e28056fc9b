"""ORCA (bas.avoidance) against hand-computed cases, brute force and properties."""

import math

import numpy as np
import pytest
from hypothesis import given, seed, settings
from hypothesis import strategies as st

from bas.avoidance import Obstacles, OrcaParams, neighbours, orca_velocities
from bas.planning import Rect

R = 0.3
NO_BIAS = OrcaParams(keep_right=0.0)


def _least_distance(p, u, horizon_s, n=6001):
    """Least distance between two bodies moving from p (2, 2) at constant u (2, 2)."""
    t = np.linspace(0.0, horizon_s, n)
    rel = (p[1] - p[0])[:, None] + np.outer(u[1] - u[0], t)
    return float(np.hypot(*rel).min())


def test_head_on_walkers_choose_mirrored_velocities_that_clear_by_the_radius_sum():
    p = np.array([[-2.0, 0.0], [2.0, 0.0]])
    v = np.array([[1.0, 0.0], [-1.0, 0.0]])
    got = orca_velocities(p, v, v, R, 1.2)
    u = got.velocity
    assert got.feasible.all()
    np.testing.assert_allclose(u[1], -u[0], atol=1e-12)  # mirror images (point symmetry)
    # each keeps right: heading +x, the right is +z (docs/conventions.md)
    assert u[0, 1] > 0.05 and u[1, 1] < -0.05
    # they clear each other by the radius sum over the whole horizon, just (ORCA's least change)
    d = _least_distance(p, u, OrcaParams().horizon_s)
    assert 2 * R - 1e-6 <= d < 2 * R + 0.01
    # the least change: each takes half; the relative velocity lies on the leg of the cone,
    # tangent to the circle of radius 0.6 round the other: sin(angle) = 0.6 / 4
    rel = u[0] - u[1]
    assert math.degrees(abs(math.atan2(rel[1], rel[0]))) == pytest.approx(
        math.degrees(math.asin(0.6 / 4.0)), abs=1e-6
    )


def test_a_walker_alone_keeps_its_preferred_velocity():
    pref = np.array([[0.8, -0.6]])
    got = orca_velocities(np.zeros((1, 2)), np.zeros((1, 2)), pref, R, 1.2, params=NO_BIAS)
    np.testing.assert_array_equal(got.velocity, pref)
    # with the keep-right bias: the preferred velocity turned 0.02 rad to the right
    # (x, z) -> cos(a) (x, z) + sin(a) (-z, x)
    got = orca_velocities(np.zeros((1, 2)), np.zeros((1, 2)), pref, R, 1.2)
    a = 0.02
    want = [math.cos(a) * 0.8 + math.sin(a) * 0.6, -math.cos(a) * 0.6 + math.sin(a) * 0.8]
    np.testing.assert_allclose(got.velocity[0], want, rtol=0, atol=1e-15)


def test_a_preferred_velocity_beyond_the_speed_circle_is_cut_to_it():
    got = orca_velocities(np.zeros((1, 2)), np.zeros((1, 2)), [[3.0, 4.0]], R, 1.0, params=NO_BIAS)
    np.testing.assert_allclose(got.velocity[0], [0.6, 0.8], atol=1e-15)


def test_a_standing_actor_is_an_obstacle_the_walker_avoids_alone():
    p = np.array([[-2.0, 0.0], [0.0, 0.05]])
    v = np.array([[1.0, 0.0], [0.0, 0.0]])
    got = orca_velocities(p, v, v, R, 1.2, deciding=[True, False])
    u = got.velocity
    np.testing.assert_array_equal(u[1], [0.0, 0.0])  # not deciding: it keeps its velocity
    d = _least_distance(p, u, OrcaParams().horizon_s)
    assert 2 * R - 1e-6 <= d < 2 * R + 0.01  # full responsibility: it alone clears


def test_a_walker_does_not_walk_into_a_wall_faster_than_its_obstacle_horizon_allows():
    wall = Obstacles.from_planning([Rect((1.0, 0.0), (0.1, 2.0), 0.0, name="w")])
    got = orca_velocities([[0.0, 0.0]], [[1.0, 0.0]], [[1.0, 0.0]], R, 1.2, obstacles=wall)
    # the wall's face is at x = 0.9; the body may close the 0.6 m gap in 1 s at most
    assert got.velocity[0, 0] == pytest.approx(0.6, abs=1e-12)
    assert abs(got.velocity[0, 1]) < 0.05  # and slides along it only by the keep-right bias


def test_obstacles_nearest_points_and_signed_distances():
    ob = Obstacles.from_planning([Rect((0.0, 0.0), (1.0, 0.5), 90.0, name="r")])
    # turned 90 degrees: its long side runs along z
    near, dist = ob.nearest(np.array([[2.0, 0.0], [0.0, 3.0], [0.1, 0.0]]))
    np.testing.assert_allclose(dist[:, 0], [1.5, 2.0, -0.4], atol=1e-12)
    np.testing.assert_allclose(near[0, 0], [0.5, 0.0], atol=1e-12)
    np.testing.assert_allclose(near[1, 0], [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(near[2, 0], [0.5, 0.0], atol=1e-12)


def _violation(res, rows, v):
    """How far each velocity v (M, 2) is outside each valid line of walker rows (M,)."""
    P, D, V = res.points[rows], res.directions[rows], res.valid[rows]
    d = D[:, :, 0] * (P[:, :, 1] - v[:, None, 1]) - D[:, :, 1] * (P[:, :, 0] - v[:, None, 0])
    return np.where(V, d, -np.inf)


def test_an_infeasible_dense_crowd_gets_the_least_penetrating_velocity():
    rng = np.random.default_rng(3)
    p = rng.uniform(-0.6, 0.6, (9, 2))
    got = orca_velocities(p, np.zeros((9, 2)), -p, R, 1.2)
    bad = np.flatnonzero(~got.feasible)
    assert bad.size >= 2
    # brute force: the velocity in the speed circle whose largest violation is least
    g = np.linspace(-1.2, 1.2, 481)
    grid = np.stack(np.meshgrid(g, g), axis=-1).reshape(-1, 2)
    grid = grid[np.hypot(*grid.T) <= 1.2]
    for i in bad:
        worst = _violation(got, np.full(len(grid), i), grid).max(axis=1)
        best = float(worst.min())
        mine = float(_violation(got, np.array([i]), got.velocity[i][None]).max())
        assert best > 0.0  # truly infeasible
        assert mine <= best + 1e-9  # as good as the best of the grid (which it may beat)
        assert mine >= best - 2 * 2.4 / 480  # and not better than the grid's resolution allows
        assert np.hypot(*got.velocity[i]) <= 1.2 + 1e-9


@seed(20261217)
@settings(max_examples=150, deadline=None)
@given(
    n=st.integers(2, 14),
    spread=st.floats(1.5, 6.0),
    speed=st.floats(0.3, 1.5),
    s=st.integers(0, 2**31 - 1),
)
def test_every_velocity_chosen_feasibly_satisfies_all_its_half_planes(n, spread, speed, s):
    rng = np.random.default_rng(s)
    p = rng.uniform(-spread, spread, (n, 2))
    v = rng.normal(0.0, speed, (n, 2))
    pref = rng.normal(0.0, speed, (n, 2))
    deciding = rng.random(n) < 0.8
    got = orca_velocities(p, v, pref, R, 1.4, deciding=deciding)
    rows = np.flatnonzero(got.feasible & deciding)
    if rows.size:
        assert _violation(got, rows, got.velocity[rows]).max() <= 1e-9
        assert np.hypot(*got.velocity[rows].T).max() <= 1.4 + 1e-9
    still = ~deciding
    np.testing.assert_array_equal(got.velocity[still], v[still])


def test_the_same_input_gives_the_same_bytes():
    rng = np.random.default_rng(5)
    p = rng.uniform(-3, 3, (40, 2))
    a = orca_velocities(p, np.zeros((40, 2)), -p, R, 1.2)
    b = orca_velocities(p.copy(), np.zeros((40, 2)), -p.copy(), R, 1.2)
    assert a.velocity.tobytes() == b.velocity.tobytes()


def test_neighbours_are_the_nearest_within_range_in_order():
    rng = np.random.default_rng(9)
    p = rng.uniform(0, 10, (60, 2))
    got = neighbours(p, 7, 3.0, chunk=16)
    for i in range(60):
        d = np.hypot(*(p - p[i]).T)
        d[i] = np.inf
        want = [j for j in np.argsort(d, kind="stable")[:7] if d[j] < 3.0]
        assert got[i, : len(want)].tolist() == want
        assert (got[i, len(want) :] == -1).all()


def test_a_walker_is_unhindered_only_while_its_preferred_velocity_is_in_every_half_plane():
    # side by side, walking the same way: nobody in the way
    p = np.array([[0.0, 0.0], [0.0, 1.0], [4.8, 0.0]])
    v = np.array([[1.0, 0.0], [1.0, 0.0], [-1.0, 0.0]])
    got = orca_velocities(p, v, v, R, 1.2)
    # the first meets the third head-on within the horizon (4.8 m closing at 2 m/s: 2.25 s)
    assert got.unhindered.tolist() == [False, True, False]
    slow = orca_velocities(p, v / 2, v / 2, R, 1.2)  # at 1 m/s they do not meet within 3 s
    assert slow.unhindered.all()


def test_with_the_right_of_way_one_walks_on_and_the_other_avoids_it_alone():
    p = np.array([[-2.0, 0.0], [2.0, 0.0]])
    v = np.array([[1.0, 0.0], [-1.0, 0.0]])
    got = orca_velocities(p, v, v, R, 1.2, priority=[1.0, 0.0], params=NO_BIAS)
    np.testing.assert_array_equal(got.velocity[0], v[0])  # it ignores the other
    assert not got.valid[0].any()
    # the other clears it alone: against its velocity, over the whole horizon
    d = _least_distance(p, got.velocity, OrcaParams().horizon_s)
    assert 2 * R - 1e-6 <= d < 2 * R + 0.01


def test_of_two_going_the_same_way_the_one_ahead_is_not_pushed_on():
    # the one behind is faster: it slows for the one ahead, which keeps its pace
    p = np.array([[0.0, 0.0], [-1.0, 0.0]])
    v = np.array([[0.8, 0.0], [1.2, 0.0]])
    got = orca_velocities(p, v, v, R, 1.2, priority=[0.0, 0.0], params=NO_BIAS)
    np.testing.assert_array_equal(got.velocity[0], v[0])
    # reciprocal (no priority given): the one ahead takes half and speeds up
    both = orca_velocities(p, v, v, R, 1.2, params=NO_BIAS)
    assert both.velocity[0, 0] > 0.8 + 1e-3


def test_not_reciprocal_each_walker_takes_the_whole_avoidance():
    p = np.array([[-2.0, 0.0], [2.0, 0.0]])
    v = np.array([[1.0, 0.0], [-1.0, 0.0]])
    solo = orca_velocities(p, v, v, R, 1.2, reciprocal=False)
    for k in range(2):  # each alone clears the other as if it kept its velocity
        u = v.copy()
        u[k] = solo.velocity[k]
        assert _least_distance(p, u, OrcaParams().horizon_s) >= 2 * R - 1e-6


# -- RVO2's half-planes, worked by hand (van den Berg et al. 2011, section 5; RVO2's
# Agent::computeNewVelocity: the cut-off circle, the legs, the overlap within one time step)


def test_the_cut_off_circle_case_two_standing_walkers_may_close_the_gap_half_each():
    # A at 0 and B at (1, 0), both standing, radii 0.3 (sum 0.6), horizon 2 s. w = rel_v -
    # rel_p / tau = (-0.5, 0) points back at the cut-off circle's centre, so the nearest
    # point of the truncated cone is on that circle: |w| = 0.5, u = (0.6 / 2 - 0.5) * (-1, 0)
    # = (0.2, 0); A's line passes through v_A + u / 2 = (0.1, 0) along (0, 1): A may approach
    # B at 0.1 m/s at most (the 0.4 m gap closes in the 2 s horizon at 0.2 m/s together)
    params = OrcaParams(horizon_s=2.0, keep_right=0.0, pass_right=0.0)
    p = np.array([[0.0, 0.0], [1.0, 0.0]])
    pref = np.array([[1.0, 0.0], [-1.0, 0.0]])
    got = orca_velocities(p, np.zeros((2, 2)), pref, R, 1.2, params=params)
    k = got.n_obstacle_lines
    np.testing.assert_allclose(got.points[0, k], [0.1, 0.0], atol=1e-15)
    np.testing.assert_allclose(np.abs(got.directions[0, k]), [0.0, 1.0], atol=1e-15)
    np.testing.assert_allclose(got.velocity, [[0.1, 0.0], [-0.1, 0.0]], atol=1e-15)
    # B standing still (not deciding): A takes all of u, 0.2 m/s
    alone = orca_velocities(p, np.zeros((2, 2)), pref, R, 1.2, [True, False], params=params)
    np.testing.assert_allclose(alone.velocity[0], [0.2, 0.0], atol=1e-15)


def test_the_leg_case_head_on_at_full_speed_passes_along_the_cone_leg():
    # A at 0 walking (1, 0), B standing at (3, 0); sum of radii 0.6, horizon 3 s: w = (1, 0)
    # - (1, 0) = 0, not on the cut-off circle's side, so the nearest point is on a leg: the
    # legs make sin(a) = 0.6 / 3 with the line of centres, and the relative velocity (1, 0)
    # projects onto the leg: |u| = sin(a). Taking all of it (B does not decide), A's new
    # velocity is the projection itself, of length cos(a), along the leg
    params = OrcaParams(keep_right=0.0, pass_right=0.0)
    p = np.array([[0.0, 0.0], [3.0, 0.0]])
    v = np.array([[1.0, 0.0], [0.0, 0.0]])
    got = orca_velocities(p, v, v, R, 1.2, [True, False], params=params)
    a = math.asin(0.6 / 3.0)
    u = got.velocity[0]
    assert np.hypot(*u) == pytest.approx(math.cos(a), abs=1e-12)
    assert abs(math.atan2(u[1], u[0])) == pytest.approx(a, abs=1e-12)
    # a meeting exactly head-on passes on the walker's right: heading +x, the right is +z
    assert u[1] > 0.0


def test_the_overlap_case_asks_overlapping_bodies_to_separate_within_one_step():
    # A at 0 and B at (0.5, 0) overlap by 0.1 m (radii sum 0.6). w = rel_v - rel_p / step =
    # -(0.5, 0) / 0.6; u = (0.6 / 0.6 - |w|) * w / |w| = (-1 / 6, 0): each moves away at 1/12
    # m/s at least, so that together they separate the 0.1 m in the step of 0.6 s
    params = OrcaParams(step_s=0.6, keep_right=0.0, pass_right=0.0)
    p = np.array([[0.0, 0.0], [0.5, 0.0]])
    got = orca_velocities(p, np.zeros((2, 2)), np.zeros((2, 2)), R, 1.2, params=params)
    k = got.n_obstacle_lines
    np.testing.assert_allclose(got.points[0, k], [-1.0 / 12.0, 0.0], atol=1e-15)
    np.testing.assert_allclose(got.velocity, [[-1.0 / 12.0, 0.0], [1.0 / 12.0, 0.0]], atol=1e-15)
