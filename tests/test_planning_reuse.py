"""The exact method's rooms reuse what earlier rooms made (bas/planning/_reuse.py: each disc
pair's tangents, each end's tangents to a disc, each disc's blocked rim, each segment's test,
kept by value; issue 17's cost): a room made with those memos warm from rooms that share
some of its obstacles, in another order, is the room made from nothing, to the bit, and so is
a query on it; a signed zero in the obstacles is not taken for its twin."""

import numpy as np
import pytest
from test_planning_kernels import _room, same_bits

from bas.planning import _reuse, _small
from bas.planning._exact import _Query, _Room
from bas.planning._obstacles import Circle, Rect

pytestmark = pytest.mark.skipif(not _small.LIBM_AS_NUMPY, reason="math's libm is not numpy's")


def _state(room, s, g):
    """Everything a room and a query from s to g hold, as plain lists and arrays."""
    q = _Query(room, s, g)
    rims = [room.blocked_rim(k) for k in range(room.discs.n)]
    return [
        room.node_k,
        room.node_o,
        room.tan_to,
        room.node_xy,
        np.array(room.node_t),
        np.array(room.tan_len),
        room.node_p,
        [(key, [m for _, m in ch]) for key, ch in room.chains.items()],
        np.array([t for ch in room.chains.values() for t, _ in ch]),
        *[np.concatenate([lo, hi]) for lo, hi in rims],
        q.direct,
        q.K,
        q.O,
        np.array(q.T),
        np.array(q.XY, dtype=float).reshape(-1, 2),
        q.from_start,
        sorted(q.to_goal.items()),
        {k: list(v) for k, v in q.extra.items()},
    ]


def _same(x, y) -> bool:
    assert len(x) == len(y)
    for u, v in zip(x, y):
        if isinstance(u, np.ndarray):
            if not same_bits(u, v):
                return False
        elif repr(u) != repr(v):
            return False
    return True


def _with_more(rng, obs, extra):
    """``obs`` with the obstacles ``extra`` put in at random places (the rounds of a plan
    insert actors in name order among those known)."""
    out = list(obs)
    for ob in extra:
        out.insert(int(rng.integers(0, len(out) + 1)), ob)
    return tuple(out)


def test_a_room_made_from_an_earlier_room_s_pieces_is_the_room_made_afresh(monkeypatch):
    monkeypatch.setattr(_small, "PY_BUILD_DISCS", 10**9)
    monkeypatch.setattr(_small, "PY_DISCS", 10**9)
    made = []
    pair_tangents = _reuse._pair_tangents
    monkeypatch.setattr(
        _reuse,
        "_pair_tangents",
        lambda rows, pairs, b: made.append(len(pairs)) or pair_tangents(rows, pairs, b),
    )
    rng = np.random.default_rng(41)
    fresh = warm = 0
    for _ in range(60):
        first = _room(rng, int(rng.integers(1, 6)))
        grown = _with_more(rng, first, _room(rng, int(rng.integers(1, 4))))
        bounds = None if rng.random() < 0.4 else (-4.0, -3.5, 4.5, 3.0)
        s, g = (tuple(float(v) for v in rng.uniform(-4.0, 4.0, 2)) for _ in range(2))
        _reuse.clear()
        made.clear()
        want = _state(_Room(grown, bounds), s, g)
        fresh += sum(made)
        _reuse.clear()
        _state(_Room(tuple(first), bounds), s, g)  # the earlier round, its pieces kept
        made.clear()
        got = _state(_Room(grown, bounds), s, g)
        warm += sum(made)
        assert _same(got, want)
    assert 0 < warm < 0.8 * fresh  # the pairs of the earlier room were not made again


def test_a_signed_zero_is_not_taken_for_its_twin(monkeypatch):
    # an angle of atan2 may tell -0.0 from 0.0: the geometry's memos key the floats' bytes,
    # so a room with -0.0 where another had 0.0 makes its own pieces (and the same state)
    monkeypatch.setattr(_small, "PY_BUILD_DISCS", 10**9)
    monkeypatch.setattr(_small, "PY_DISCS", 10**9)
    pos = (Circle((1.0, 0.0), 0.3, "a"), Rect((-1.0, 0.0), (0.4, 0.3), 0.0, "b", 0.1))
    neg = (Circle((1.0, -0.0), 0.3, "a"), Rect((-1.0, -0.0), (0.4, 0.3), -0.0, "b", 0.1))
    s, g = (-3.0, -0.0), (3.0, 0.5)
    _reuse.clear()
    want = _state(_Room(neg, None), s, g)
    _reuse.clear()
    _state(_Room(pos, None), s, g)
    n_pairs, n_ends = len(_reuse._PAIRS), len(_reuse._ENDS)
    assert _same(_state(_Room(neg, None), s, g), want)
    assert len(_reuse._PAIRS) == 2 * n_pairs and len(_reuse._ENDS) == 2 * n_ends
