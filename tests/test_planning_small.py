"""The exact method's plain-Python kernels for small rooms (bas/planning/_small.py, issue 17's
cost) give the numpy forms' answers to the bit: the segment test, the query's end tangents and
each disc's blocked rim stretches, on seeded random rooms whose segments include the tangents
that touch obstacles (distances a nanometre from the threshold) and segments parallel to an
axis or of no length."""

import numpy as np
import pytest
from test_planning_kernels import _rooms, _segments, same_bits

from bas.planning import _small
from bas.planning._exact import _Query, _Room
from bas.planning._scene import _Scene
from bas.planning._tangents import rim_stretches


def _tangent_segments(room):
    """The room's tangent segments between discs (every one, blocked or not)."""
    p = room.node_p
    return p[0::4], p[1::4]


def test_the_segment_test_in_plain_python_is_numpy_s(monkeypatch):
    checked = hits = 0
    for rng, obs, bounds in _rooms(31, 150, most=10):
        room = _Room(tuple(obs), bounds)
        sh = room.shapes
        a, b = _segments(rng, 24)
        ta, tb = _tangent_segments(room)
        # the rims' points too: ends on a boundary, a nanometre from the threshold
        for a_, b_ in ((a, b), (ta, tb), (ta, ta + 1e-3 * rng.standard_normal(ta.shape))):
            if not a_.shape[0]:
                continue
            monkeypatch.setattr(_small, "PY_PAIRS", 0)
            want = sh.blocked(a_, b_)
            monkeypatch.setattr(_small, "PY_PAIRS", 10**9)
            got = sh.blocked(a_, b_)
            assert got.dtype == bool and same_bits(got, want)
            checked += a_.shape[0]
            hits += int(want.sum())
    assert checked > 5000 and 0 < hits < checked  # both answers were seen


def _query_state(q):
    return (
        q.direct,
        q.K,
        np.array(q.T),
        q.O,
        np.array(q.XY, dtype=float).reshape(-1, 2),
        [n for n, _ in q.from_start],
        np.array([v for _, v in q.from_start]),
        sorted(q.to_goal),
        np.array([q.to_goal[n] for n in sorted(q.to_goal)]),
        {k: list(v) for k, v in q.extra.items()},
    )


def _same_state(x, y) -> bool:
    for u, v in zip(x, y, strict=True):
        if isinstance(u, np.ndarray):
            if not same_bits(u, v):
                return False
        elif u != v:
            return False
    return True


@pytest.mark.skipif(not _small.LIBM_AS_NUMPY, reason="math's libm is not numpy's here")
def test_the_end_tangents_in_plain_python_are_numpy_s(monkeypatch):
    seen_direct = seen_nodes = 0
    for rng, obs, bounds in _rooms(32, 150, most=10):
        room = _Room(tuple(obs), bounds)
        for _ in range(4):
            s, g = rng.uniform(-4.0, 4.0, (2, 2))
            if bounds is not None:
                s = np.clip(s, bounds[:2], bounds[2:])
                g = np.clip(g, bounds[:2], bounds[2:])
            monkeypatch.setattr(_small, "PY_DISCS", -1)
            want = _query_state(_Query(room, s, g))
            monkeypatch.setattr(_small, "PY_DISCS", 10**9)
            got = _query_state(_Query(room, s, g))
            assert _same_state(got, want)
            seen_direct += want[0]
            seen_nodes += len(want[1]) - room.n_nodes - 2
    assert seen_direct > 0 and seen_nodes > 1000


@pytest.mark.skipif(not _small.LIBM_AS_NUMPY, reason="math's libm is not numpy's here")
def test_each_disc_s_rim_alone_is_the_rim_of_all_at_once():
    discs = blocked = 0
    for _, obs, bounds in _rooms(33, 200, most=12):
        room = _Room(tuple(obs), bounds)
        lo, hi, ptr = rim_stretches(room.discs, room.shapes, room._neighbours(), bounds)
        for k in range(room.discs.n):
            got_lo, got_hi = room.blocked_rim(k)
            assert same_bits(got_lo, lo[ptr[k] : ptr[k + 1]])
            assert same_bits(got_hi, hi[ptr[k] : ptr[k + 1]])
            discs += 1
            blocked += got_lo.size
    assert discs > 1000 and blocked > 1000


def test_where_math_is_not_numpy_s_the_rims_are_made_all_at_once(monkeypatch):
    for _, obs, bounds in _rooms(34, 40, most=8):
        monkeypatch.setattr(_small, "LIBM_AS_NUMPY", True)
        lazy = _Room(tuple(obs), bounds)
        monkeypatch.setattr(_small, "LIBM_AS_NUMPY", False)
        eager = _Room(tuple(obs), bounds)
        assert len(eager._rims) == eager.discs.n  # made with the room
        for k in range(lazy.discs.n):
            for x, y in zip(lazy.blocked_rim(k), eager.blocked_rim(k)):
                assert same_bits(x, y)


@pytest.mark.skipif(not _small.LIBM_AS_NUMPY, reason="math's libm is not numpy's here")
def test_the_room_s_tangents_in_plain_python_are_numpy_s(monkeypatch):
    nodes = 0
    for _, obs, bounds in _rooms(35, 200, most=9):
        monkeypatch.setattr(_small, "PY_BUILD_DISCS", -1)
        want = _Room(tuple(obs), bounds)
        monkeypatch.setattr(_small, "PY_BUILD_DISCS", 10**9)
        got = _Room(tuple(obs), bounds)
        for name in ("node_k", "node_o", "tan_to", "n_nodes", "node_xy"):
            assert getattr(got, name) == getattr(want, name)
        for name in ("node_t", "tan_len", "node_p"):
            assert same_bits(np.array(getattr(got, name)), np.array(getattr(want, name)))
        assert list(got.chains) == list(want.chains)
        for key, chain in want.chains.items():
            assert [m for _, m in got.chains[key]] == [m for _, m in chain]
            assert same_bits(
                np.array([t for t, _ in got.chains[key]]), np.array([t for t, _ in chain])
            )
        nodes += want.n_nodes
    assert nodes > 10000


def test_the_subdivision_s_batched_test_in_plain_python_is_numpy_s(monkeypatch):
    """_Scene.free_many on seeded rooms, some obstacles holding the starts (exempt: a segment
    leaving one is blocked only going deeper), segments from the start and not, parallel to an
    axis, of no length, and from points on the boundaries."""
    checked = free = exempt_seen = 0
    for rng, obs, _ in _rooms(36, 150, most=10):
        sc = _Scene(tuple(obs))
        a, b = _segments(rng, 20)
        # starts inside obstacles: at their centres and a hair inside their boundaries
        for j, ob in enumerate(obs[:3]):
            a[j] = ob.center
        fs = rng.random(20) < 0.5
        for mask in (np.zeros(sc.n, bool), rng.random(sc.n) < 0.5):
            sc.set_exempt(mask)
            monkeypatch.setattr(_small, "PY_FREE_PAIRS", 0)
            want = sc.free_many(a, b, fs)
            monkeypatch.setattr(_small, "PY_FREE_PAIRS", 10**9)
            got = sc.free_many(a, b, fs)
            assert got.dtype == bool and same_bits(got, want)
            got1 = sc.free_many(a, b, True)
            monkeypatch.setattr(_small, "PY_FREE_PAIRS", 0)
            assert same_bits(got1, sc.free_many(a, b, True))
            checked += 20
            free += int(want.sum())
            exempt_seen += int(mask.any())
    assert checked > 5000 and 0 < free < checked and exempt_seen > 100
