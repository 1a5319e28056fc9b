"""The segment tests' packed scene (bas.planning._scene._Scene) packs its arrays on first use:
the same answers as packed at once, and the obstacles that contain the start taken afresh at
every ``set_exempt``; the exact method's tangents among the discs in one array computation, as
each kind alone."""

import numpy as np

from bas.planning import Circle, Rect
from bas.planning._scene import _Scene


def _room(rng, n):
    obs = []
    for k in range(n):
        c = tuple(rng.uniform(-3.0, 3.0, 2))
        if k % 2:
            obs.append(Circle(c, float(rng.uniform(0.1, 0.8)), f"c{k}"))
        else:
            half = tuple(rng.uniform(0.1, 0.8, 2))
            obs.append(
                Rect(c, half, float(rng.uniform(-90, 90)), f"r{k}").grown(rng.uniform(0, 0.3))
            )
    return obs


def test_a_scene_packed_on_first_use_answers_as_one_packed_at_once():
    rng = np.random.default_rng(22)
    for _ in range(40):
        obs = _room(rng, int(rng.integers(1, 9)))
        lazy, eager = _Scene(obs), _Scene(obs)
        eager._pack()
        assert "cc" not in lazy.__dict__  # nothing packed yet
        a, b = rng.uniform(-4, 4, (30, 2)), rng.uniform(-4, 4, (30, 2))
        for p, q in zip(a, b):  # the scalar paths first: they need no arrays
            assert lazy.first_hit(p, q, False) == eager.first_hit(p, q, False)
            assert lazy.containing(p) == eager.containing(p)
        assert "cc" not in lazy.__dict__
        assert np.array_equal(lazy.entries(a, b, False), eager.entries(a, b, False))
        # the bounding circles as the packed arrays have them
        assert lazy.bounds == list(zip(lazy.bcx.tolist(), lazy.bcz.tolist(), lazy.br2.tolist()))


def test_the_exempt_obstacles_follow_each_set_exempt():
    """A start inside an obstacle may leave it: the segments from it that go deeper are
    blocked, those that leave are free; after ``set_exempt`` with another mask the entries
    follow the new mask (a mask kept from before would answer for the old one)."""
    obs = [Circle((0.0, 0.0), 1.0, "a"), Rect((3.0, 0.0), (0.5, 0.5), 0.0, "b").grown(0.2)]
    a = np.array([[0.5, 0.0], [0.5, 0.0], [3.1, 0.0]])
    b = np.array([[2.0, 0.0], [-0.5, 0.0], [5.0, 0.0]])  # out of a, deeper into a, out of b
    s = _Scene(obs)
    s.entries(a, b, True)  # packs with no obstacle exempt
    s.set_exempt(np.array([True, False]))
    t = s.entries(a, b, True)
    assert np.isinf(t[0, 0]) and t[1, 0] == 0.0  # leaving a is free, going deeper is not
    assert t[2, 1] == 0.0  # b is not exempt: the start inside it blocks
    s.set_exempt(np.array([False, True]))
    t = s.entries(a, b, True)
    assert t[0, 0] == 0.0 and np.isinf(t[2, 1])
    fresh = _Scene(obs)
    fresh.set_exempt(np.array([False, True]))
    assert np.array_equal(t, fresh.entries(a, b, True))


def _bitangents_kind_by_kind(d):
    """The tangents of each kind (outer +, outer -, crossing +, crossing -) one kind at a time,
    each end's exposure on its own: the reference for the one-array computation."""
    import math

    i, j = np.triu_indices(d.n, 1)
    same = d.ob[i] == d.ob[j]
    adj = same & ((d.sign[i, 0] == d.sign[j, 0]) | (d.sign[i, 1] == d.sign[j, 1])) & d.corner[i]
    keep = ~same | adj
    i, j = i[keep], j[keep]
    v = d.c[j] - d.c[i]
    r1, r2 = d.r[i], d.r[j]
    dist = np.hypot(v[:, 0], v[:, 1])
    alpha = np.arctan2(v[:, 1], v[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        ext = np.arccos(np.clip((r1 - r2) / dist, -1.0, 1.0))
        ok_e = dist > np.abs(r1 - r2) + 1e-12
        inn = np.arccos(np.clip((r1 + r2) / dist, -1.0, 1.0))
        ok_i = (dist > r1 + r2 + 1e-12) & ~(d.ob[i] == d.ob[j])
    out = []
    for beta, ok, internal in ((ext, ok_e, False), (inn, ok_i, True)):
        for sgn in (1.0, -1.0):
            phi = alpha + sgn * beta
            phi2 = phi + math.pi if internal else phi
            out.append((i[ok], j[ok], phi[ok] % (2 * math.pi), phi2[ok] % (2 * math.pi)))
    ii, jj, th1, th2 = (np.concatenate(c) for c in zip(*out))
    keep = d.exposed(ii, th1) & d.exposed(jj, th2)
    return ii[keep], jj[keep], th1[keep], th2[keep]


def test_the_tangents_in_one_array_computation_are_each_kind_alone_to_the_bit():
    from bas.planning._tangents import _Discs, _Shapes, bitangents

    rng = np.random.default_rng(7)
    for _ in range(60):
        obs = _room(rng, int(rng.integers(1, 8)))
        d = _Discs(_Shapes([o.grown(0.3) for o in obs]))
        if d.n < 2:
            continue
        want = _bitangents_kind_by_kind(d)
        got = bitangents(d, with_directions=True)
        for w, g in zip(want, got[:4]):
            assert np.array_equal(w, g)
        c1, s1, c2, s2 = got[4:]
        assert np.array_equal(c1, np.cos(got[2])) and np.array_equal(s1, np.sin(got[2]))
        assert np.array_equal(c2, np.cos(got[3])) and np.array_equal(s2, np.sin(got[3]))
