"""The planner's memos and its restacked kernels (issue 17's cost): the room memo answers for
the room asked and never for another one a hair away, a plan through the memos is the plan
made afresh, the ways out of a start at once are each way out alone, and the segment tests that
look at bounding boxes first keep every pair the distance test keeps. (The restacked kernels
were checked against their old forms to the bit on seeded random rooms and by replaying 4,309
recorded plans when they were written; the planner's own tests hold them to exact
references.)"""

import numpy as np

from bas.planning import Circle, Rect, _exact, _plan, _tangents, plan_path
from bas.planning._exact import _Room
from bas.planning._scene import _Scene
from bas.planning._tangents import _Shapes


def same_bits(a, b) -> bool:
    """Whether two arrays are equal element by element to the bit (a -0.0 is not a 0.0)."""
    a, b = np.asarray(a), np.asarray(b)
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a.view(np.uint64), b.view(np.uint64)))
    return bool(np.array_equal(a, b))


def _room(rng, n, spread=3.0):
    """n obstacles: circles, rectangles grown by a radius (some by as much as their smaller
    half size: no core on that axis), some turned by 0 or 90 degrees, some centred on an axis
    (0.0 or -0.0)."""
    obs = []
    for k in range(n):
        c = rng.uniform(-spread, spread, 2)
        if rng.random() < 0.2:
            c[int(rng.integers(2))] = float(rng.choice([0.0, -0.0]))
        c = tuple(float(v) for v in c)
        if rng.random() < 0.4:
            obs.append(Circle(c, float(rng.uniform(0.1, 0.8)), f"c{k}"))
            continue
        half = tuple(float(v) for v in rng.uniform(0.05, 0.8, 2))
        angle = float(rng.choice([0.0, 90.0, rng.uniform(-180, 180)]))
        rect = Rect(c, half, angle, f"r{k}")
        m = float(rng.uniform(0.0, 0.4))
        if rng.random() < 0.15:  # grown from a corner radius equal to a half size: no core
            rect = Rect(c, half, angle, f"r{k}", corner_radius=min(half))
        obs.append(rect.grown(m) if m > 0.05 else rect)
    return obs


def _rooms(seed, count, most=9):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        obs = _room(rng, int(rng.integers(1, most)))
        bounds = None
        if rng.random() < 0.6:  # a floor that some rims leave
            x0, z0 = rng.uniform(-4.0, -2.0, 2)
            bounds = (float(x0), float(z0), float(x0 + rng.uniform(3, 7)), float(z0 + 6.0))
        yield rng, obs, bounds


def _segments(rng, m, spread=4.0):
    """m segments, some parallel to an axis (in the world; rectangles at 0 or 90 degrees have
    them parallel to a side), some of no length, some from an obstacle's centre."""
    a, b = rng.uniform(-spread, spread, (2, m, 2))
    kind = rng.integers(0, 5, m)
    b[kind == 1, 0] = a[kind == 1, 0]  # parallel to z
    b[kind == 2, 1] = a[kind == 2, 1]  # parallel to x
    b[kind == 3] = a[kind == 3]  # no length
    return a, b


def _clear_memos():
    _plan._plan.cache_clear()
    _plan._prepared.cache_clear()
    _exact.room_for.cache_clear()
    _tangents._disc_pairs.cache_clear()


def _nudged(ob, k=1):
    """``ob`` with its centre's x moved by k floats (k ulps)."""
    x, z = ob.center
    x = float(np.nextafter(x, np.inf)) if k > 0 else float(np.nextafter(x, -np.inf))
    if isinstance(ob, Circle):
        return Circle((x, z), ob.radius, ob.name)
    return Rect((x, z), ob.half_size, ob.angle_deg, ob.name, ob.corner_radius)


def test_the_room_memo_answers_for_the_room_asked_never_a_neighbour():
    rng = np.random.default_rng(8)
    for _ in range(30):
        obs = tuple(o.grown(0.3) for o in _room(rng, int(rng.integers(2, 8))))
        j = int(rng.integers(len(obs)))
        near = obs[:j] + (_nudged(obs[j]),) + obs[j + 1 :]
        a = _exact.room_for(obs, None)
        b = _exact.room_for(near, None)
        assert a is not b and _exact.room_for(obs, None) is a  # kept, and asked again
        for room, key in ((a, obs), (b, near)):
            fresh = _Room(key, None)
            assert same_bits(room.node_p, fresh.node_p)
            for k in range(room.discs.n):
                assert same_bits(room.blocked_rim(k)[0], fresh.blocked_rim(k)[0])
            assert same_bits(room.discs.c, fresh.discs.c)
        assert not same_bits(a.shapes.c, b.shapes.c)  # the hair between them is in the index


def test_a_plan_through_the_memos_is_the_plan_made_afresh():
    """Walkers in a crowd plan rooms that differ by a hair from rooms planned just before: a
    plan through warm memos (the plans, the grown rooms, the indexed rooms) is the plan made
    with every memo empty, and one round an obstacle moved by a float differs from the plan
    round it unmoved where the path wraps that obstacle (so an answer kept for the unmoved
    room would be seen)."""
    rng = np.random.default_rng(9)
    moved_apart = 0
    for _ in range(40):
        obs = _room(rng, int(rng.integers(2, 9)), spread=2.0)
        start, goal = (-3.5, float(rng.uniform(-1, 1))), (3.5, float(rng.uniform(-1, 1)))
        bounds = (-4.0, -3.0, 4.0, 3.0)
        kw = {"clearance": 0.25, "bounds": bounds, "arc_overshoot": 0.02}
        first = plan_path(start, goal, obs, **kw)
        for j in range(len(obs)):
            near = obs[:j] + [_nudged(obs[j], 1 if j % 2 else -1)] + obs[j + 1 :]
            warm = plan_path(start, goal, near, **kw)
            _clear_memos()
            assert warm == plan_path(start, goal, near, **kw)
            assert plan_path(start, goal, obs, **kw) == first
            if first.ok and warm.ok and first.method == "visibility":
                moved_apart += int(warm.waypoints != first.waypoints)
    assert moved_apart > 10


def test_the_ray_exits_at_once_are_each_ray_exit_to_the_bit():
    """The ways out of the obstacles holding a start, every direction at once."""
    for rng, obs, _ in _rooms(10, 60):
        scene = _Scene(obs)
        ang = np.concatenate([rng.uniform(-np.pi, np.pi, 20), [0.0, 0.5 * np.pi, np.pi]])
        ux, uz = np.cos(ang), np.sin(ang)
        ux = np.concatenate([ux, [1.0, 0.0, -1.0, 0.0]])  # along the axes exactly
        uz = np.concatenate([uz, [0.0, 1.0, 0.0, -1.0]])
        for j, ob in enumerate(obs):
            for o in (ob.center, tuple(rng.uniform(-3, 3, 2))):
                got = scene.ray_exits(j, o[0], o[1], ux, uz)
                want = [scene.ray_exit(j, o[0], o[1], x, z) for x, z in zip(ux, uz)]
                assert same_bits(got, np.array(want, dtype=float))


def test_the_segment_tests_box_first_keep_every_pair_the_distance_keeps(monkeypatch):
    """Big batches of segment tests first keep the (segment, obstacle) pairs whose bounding
    boxes meet: the same answers as the distance test on every pair, with segments drawn to
    pass the obstacles' reach circles at a hair's distance either side."""
    import bas.planning._tangents as tangents

    for rng, obs, _ in _rooms(11, 40, most=12):
        sh = _Shapes(obs)
        a, b = _segments(rng, 120)
        # segments along a tangent line of an obstacle's reach circle, a hair in or out
        j = rng.integers(0, sh.n, 40)
        ang = rng.uniform(-np.pi, np.pi, 40)
        off = sh.reach[j] + rng.choice([-1e-9, -1e-12, 0.0, 1e-12, 1e-9, 1e-7], 40)
        n = np.array([np.cos(ang), np.sin(ang)]).T
        foot = sh.c[j] + off[:, None] * n
        along = np.array([-n[:, 1], n[:, 0]]).T * rng.uniform(0.1, 2.0, (40, 1))
        a[:40], b[:40] = foot - along, foot + along
        monkeypatch.setattr(tangents, "_BOX_FIRST_FROM", 1 << 60)
        want = sh.blocked(a, b)
        some = [k for k in range(sh.n) if rng.random() < 0.6] or [0]
        want_some = sh.blocked(a, b, some)
        monkeypatch.setattr(tangents, "_BOX_FIRST_FROM", 0)
        assert np.array_equal(sh.blocked(a, b), want)
        assert np.array_equal(sh.blocked(a, b, some), want_some)
