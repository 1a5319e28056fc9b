"""Poses along a figure's chains relative to its floor frame (the actor's base), from
angles in batches: the forward kinematics the walker's predictions and the swing plans run on
candidate poses (:mod:`._phases`, :mod:`._kinematics`, :mod:`._ballturn`, :mod:`._gait`), from
the local poses :meth:`bas.skeleton.SkeletonPool.solve` makes (:func:`bas.skeleton.local_poses`),
composed parents first."""

from __future__ import annotations

import functools
import math

import numpy as np

from bas.skeleton import local_poses


def tiled(idx, count: int) -> np.ndarray:
    """``np.tile(idx, count)`` for a 1-D ``idx`` (N,), limb indices or frames: (count * N,),
    without its Python wrapper (a frame's many small chains and candidates pay for it)."""
    return np.asarray(idx)[None].repeat(count, 0).reshape(-1)


def rel_poses(figure, angles: np.ndarray, limbs) -> dict:
    """The poses of ``limbs`` (names) relative to the floor frame (the actor's base) at each of
    ``angles`` (..., L, 3): ``{name: (..., 4, 4)}``, from one batch of local poses of those
    limbs and their ancestors only, the chains' common parts composed once, proximal first."""
    ang = np.asarray(angles, dtype=float)
    need, steps, rows = _rel_layout(figure, tuple(limbs))
    sel = ang[..., need, :]
    shape = sel.shape[:-2]
    count = math.prod(shape)
    loc = local_poses(figure, sel.reshape(-1, 3), tiled(need, count)).reshape(
        shape + (len(need), 4, 4)
    )
    rel: list = [None] * len(need)
    for r, p in steps:  # rel = rel[parent] @ local, parents first
        rel[r] = loc[..., r, :, :] if p < 0 else rel[p] @ loc[..., r, :, :]
    return {n: rel[r] for n, r in zip(limbs, rows)}


@functools.lru_cache(maxsize=128)
def _rel_layout(figure, limbs: tuple) -> tuple[np.ndarray, tuple[tuple[int, int], ...], tuple]:
    """For :func:`rel_poses`: the limbs ``limbs`` (names) and their ancestors, each once
    (their indices, read-only), the composition steps ``(row, parent's row or -1)`` parents
    first, and the row of each of ``limbs``. A memo: the predictions ask for the same few
    chains again and again."""
    parents = figure.parents
    need: list[int] = []  # first-seen order
    row: dict[int, int] = {}
    for n in limbs:
        i = figure.index[n]
        while i >= 0 and i not in row:
            row[i] = len(need)
            need.append(i)
            i = int(parents[i])
    order = sorted(range(len(need)), key=lambda r: int(figure.depth[need[r]]))
    steps = [(r, row[int(parents[need[r]])] if parents[need[r]] >= 0 else -1) for r in order]
    idx = np.array(need, dtype=np.intp)
    idx.flags.writeable = False
    return idx, tuple(steps), tuple(row[figure.index[n]] for n in limbs)


def chain_poses(figure, chain: list[int], angles: np.ndarray) -> np.ndarray:
    """The pose of the last limb of ``chain`` (root first) relative to the floor frame (the
    actor's base) at each of ``angles`` (..., L, 3): (..., 4, 4)."""
    idx = _chain_index(tuple(chain))
    ang = angles[..., idx, :]
    shape = ang.shape[:-2]
    count = math.prod(shape)
    loc = local_poses(figure, ang.reshape(-1, 3), tiled(idx, count)).reshape(
        shape + (len(idx), 4, 4)
    )
    out = loc[..., 0, :, :]
    for j in range(1, len(idx)):
        out = out @ loc[..., j, :, :]
    return out


@functools.lru_cache(maxsize=64)
def _chain_index(chain: tuple) -> np.ndarray:
    """A chain's limb indices as a read-only array (a memo: the same few chains every
    swing)."""
    idx = np.array(chain, dtype=np.intp)
    idx.flags.writeable = False
    return idx
