"""SkeletonPool.solve keeps the local poses of limbs whose angles did not change since the last
solve: every solve must give, bit for bit, what a pool solved afresh at the same angles gives."""

from __future__ import annotations

import numpy as np
import pytest

from bas.figures import builtin_figure
from bas.skeleton import _HELD_MIN_LIMBS, _NOT_MADE, SkeletonPool, each_times, local_poses


def _pool(fig, actors: int, rng) -> SkeletonPool:
    pool = SkeletonPool(fig)
    for i in range(actors):
        base = np.eye(4)
        base[0, 3], base[2, 3] = i % 5, i // 5
        pool.add(base)
    pool.angles[:] = rng.uniform(-40.0, 40.0, pool.angles.shape) * fig.has_dof
    return pool


def _fresh(pool: SkeletonPool) -> SkeletonPool:
    """A new pool of the same actors (bases, fixes) and angles, solved once with every local
    pose made (none kept)."""
    other = SkeletonPool(pool.figure)
    for b in pool.base:
        other.add(b)
    other.angles[:] = pool.angles
    other.fixed_limb[:] = pool.fixed_limb
    other.fixed2world[:] = pool.fixed2world
    other.base[:] = pool.base
    other._local_at[:] = _NOT_MADE
    other.solve()
    return other


@pytest.mark.parametrize("actors", [1, 3, 8, 20])
def test_each_solve_is_a_fresh_solve_bit_for_bit(actors):
    fig = builtin_figure("human")
    rng = np.random.default_rng(actors)
    pool = _pool(fig, actors, rng)
    pool.solve()
    assert (actors * pool.L >= _HELD_MIN_LIMBS) == (actors >= 8)
    for _ in range(6):
        # a few DOFs of a few actors move; the rest hold still
        for _k in range(3):
            r, limb = rng.integers(actors), rng.integers(pool.L)
            pool.angles[r, limb, rng.integers(3)] += rng.uniform(-5.0, 5.0)
        expect = pool.base.copy()
        pool.solve()
        fresh = _fresh(pool)
        fresh.base[:] = expect
        fresh._local_at[:] = _NOT_MADE
        fresh.solve()
        assert pool.limb2world.tobytes() == fresh.limb2world.tobytes()
        assert pool.tip.tobytes() == fresh.tip.tobytes()
        w = pool.limb2world  # the tips as the stacked products give them
        assert (
            pool.tip.tobytes()
            == ((w[..., :3, :3] @ fig.tips[:, :, None])[..., 0] + w[..., :3, 3]).tobytes()
        )


def test_a_new_actor_and_a_removed_one_keep_the_others_poses():
    fig = builtin_figure("human")
    rng = np.random.default_rng(7)
    pool = _pool(fig, 8, rng)
    pool.solve()
    pool.remove(2)
    row = pool.add(np.eye(4))
    pool.angles[row] = rng.uniform(-40.0, 40.0, (pool.L, 3)) * fig.has_dof
    pool.angles[4, 3, 0] += 1.0
    pool.solve()
    assert pool.limb2world.tobytes() == _fresh(pool).limb2world.tobytes()


def test_the_least_change_of_an_angle_makes_the_pose_again():
    """An angle one ulp away gives another pose (its cosine or sine differs): the pose kept
    from before is not the pose now."""
    fig = builtin_figure("human")
    pool = _pool(fig, 8, np.random.default_rng(3))
    li = next(i for i in range(pool.L) if fig.has_dof[i, 0])
    pool.angles[:, li, 0] = 30.0
    pool.solve()
    before = pool.limb2world.copy()
    pool.angles[5, li, 0] = np.nextafter(30.0, 31.0)
    at30 = pool.angles[5].copy()
    at30[li, 0] = 30.0
    assert local_poses(fig, at30)[li].tobytes() != local_poses(fig, pool.angles[5])[li].tobytes()
    pool.solve()
    assert pool._local[5, li].tobytes() == local_poses(fig, pool.angles[5])[li].tobytes()
    assert pool.limb2world.tobytes() == _fresh(pool).limb2world.tobytes()
    assert pool.limb2world[5].tobytes() != before[5].tobytes()


@pytest.mark.parametrize("shape", [(1, 1), (3, 25), (40, 7)])
def test_each_times_is_the_stack_of_products_bit_for_bit(shape):
    """One product of each matrix with its row's matrices side by side gives what numpy's
    stacked product gives, to the bit (zeros and signed zeros among the entries)."""
    rng = np.random.default_rng(sum(shape))
    r, n = shape
    m = rng.standard_normal((r, 4, 4)) * 10.0 ** rng.uniform(-3, 3, (r, 1, 1))
    stack = rng.standard_normal((r, n, 4, 4))
    stack[rng.random(stack.shape) < 0.3] = 0.0
    stack[rng.random(stack.shape) < 0.1] = -0.0
    got = each_times(m, stack)
    assert got.flags.c_contiguous
    assert got.tobytes() == (m[:, None] @ stack).tobytes()
