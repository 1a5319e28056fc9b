"""The planner's kernels, restacked for fewer numpy calls (issue 17's cost), give what they gave
before to the bit (their old forms: tests/planning_kernels_old.py) on seeded random rooms, with
the degenerate cases drawn on purpose: rectangles with no core on an axis, segments parallel to
an axis or of no length, points on the axes of an obstacle and exactly on a rim. The room memo
answers for the room asked and never for another one a hair away, and a plan through the memos
is the plan made afresh."""

import numpy as np
import planning_kernels_old as old

from bas.planning import Circle, Rect, _exact, _plan, plan_path
from bas.planning._exact import _Query, _Room
from bas.planning._scene import _quotient, _rounded_entries, _Scene, _slab
from bas.planning._tangents import _Discs, _segment_box_distance, _Shapes, point_tangents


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


def test_shapes_and_discs_pack_the_rows_as_one_row_at_a_time():
    for _, obs, _ in _rooms(1, 80):
        sh, want = _Shapes(obs), old.OldShapes(obs)
        for name in ("c", "cos", "sin", "h", "r"):
            assert same_bits(getattr(sh, name), getattr(want, name)), name
        d, want_d = _Discs(sh), old.OldDiscs(sh)
        for name in ("ob", "c", "r", "sign", "cos", "sin", "corner"):
            assert same_bits(getattr(d, name), getattr(want_d, name)), name


def _segments(rng, m, spread=4.0):
    """m segments, some parallel to an axis (in the world; rectangles at 0 or 90 degrees have
    them parallel to a side), some of no length, some from an obstacle's centre."""
    a, b = rng.uniform(-spread, spread, (2, m, 2))
    kind = rng.integers(0, 5, m)
    b[kind == 1, 0] = a[kind == 1, 0]  # parallel to z
    b[kind == 2, 1] = a[kind == 2, 1]  # parallel to x
    b[kind == 3] = a[kind == 3]  # no length
    return a, b


def test_segment_box_distance_is_the_old_one_to_the_bit():
    for rng, obs, _ in _rooms(2, 60):
        sh = _Shapes(obs)
        a, b = _segments(rng, 40)
        a[:3] = sh.c[rng.integers(0, sh.n, 3)]  # from a centre: u or w exactly 0
        jj = rng.integers(0, sh.n, 40)
        j2 = np.concatenate([jj, jj])
        ends = np.concatenate([a, b])
        u, w = sh.local(ends[:, 0], ends[:, 1], j2)
        got = _segment_box_distance(u, w, 40, sh.h[j2])
        want = old.segment_box_distance(u[:40], w[:40], u[40:], w[40:], sh.h[jj, 0], sh.h[jj, 1])
        assert same_bits(got, want)
        assert same_bits(sh._segment_distance(a, b, jj), want)


def test_rim_stretches_are_the_old_ones_to_the_bit():
    checked = 0
    for _, obs, bounds in _rooms(3, 80, most=12):
        room = _Room(tuple(obs), bounds)
        want = old.rim_stretches(room.discs, room.shapes, old.neighbours(room), bounds)
        got = (room._rim_lo, room._rim_hi, room._rim_ptr)
        for g, w in zip(got, want):
            assert same_bits(g, w)
        checked += int(want[0].size > 0)
        assert [room.touches_edge(j) for j in range(len(obs))] == [
            any(e for k, (_, e) in enumerate(old.neighbours(room)) if room.discs.ob[k] == j)
            for j in range(len(obs))
        ]
    assert checked > 40  # most rooms have blocked stretches to compare


def test_the_slab_and_the_rounded_entries_are_the_old_ones_to_the_bit():
    rng = np.random.default_rng(4)
    for _ in range(60):
        m, nr = int(rng.integers(1, 12)), int(rng.integers(1, 6))
        lu, lw = rng.uniform(-2, 2, (2, m, nr))
        du, dw = rng.uniform(-3, 3, (2, m, nr))
        du[rng.random((m, nr)) < 0.2] = 0.0  # parallel to a side
        dw[rng.random((m, nr)) < 0.2] = 0.0
        dw[rng.random((m, nr)) < 0.05] = 5e-324  # a quotient past the largest float
        lu[rng.random((m, nr)) < 0.1] = -0.0
        half = rng.uniform(0.1, 1.0, (nr, 2))
        rad = rng.uniform(0.0, 1.0, nr) * half.min(1)
        rad[rng.random(nr) < 0.3] = 0.0
        rad[rng.random(nr) < 0.2] = half.min(1)[0] if nr else 0.0
        rad = np.minimum(rad, half.min(1))
        h = half[:, 0] - 1e-9
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            for g, w in zip(_slab(lu, du, h, np.abs(lu) < h), old.slab(lu, du, h, np.abs(lu) < h)):
                assert same_bits(g, w)
            assert same_bits(_quotient(h - lu, dw), old.quotient(h - lu, dw))
            tr = np.where(rng.random((m, nr)) < 0.5, np.inf, rng.uniform(0, 1, (m, nr)))
            inside = rng.random((m, nr)) < 0.3
            got = _rounded_entries(lu, lw, du, dw, half, rad, tr, inside)
            want = old.rounded_entries(lu, lw, du, dw, half, rad, tr, inside)
        for g, w in zip(got, want):
            assert same_bits(g, w)


def test_the_scene_entries_are_the_old_ones_to_the_bit():
    """Against rectangles both axes' slabs are now one stacked computation."""
    for rng, obs, _ in _rooms(5, 60):
        a, b = _segments(rng, 25)
        a[:2] = [ob.center for ob in obs[:1]] * 2  # from a centre
        start = rng.random(25) < 0.3
        new, want = _Scene(obs), old.OldScene(obs)
        mask = rng.random(len(obs)) < 0.3
        new.set_exempt(mask)
        want.set_exempt(mask)
        assert same_bits(new.entries(a, b, start), want.entries(a, b, start))
        assert same_bits(new.entries(a, b, False), want.entries(a, b, False))


def _free_points(rng, room, k, spread=4.0):
    """k points outside every obstacle of ``room`` and on its floor."""
    out = []
    while len(out) < k:
        p = rng.uniform(-spread, spread, 2)
        if (room.shapes.sdf(p[None]) > 1e-6).all() and room.in_bounds(p[None])[0]:
            out.append((float(p[0]), float(p[1])))
    return out


def _lists_same(a, b) -> bool:
    return same_bits(np.array(a, dtype=float), np.array(b, dtype=float))


def test_the_query_tangents_are_the_old_ones_to_the_bit():
    searched = 0
    for rng, obs, bounds in _rooms(6, 60):
        room = _Room(tuple(obs), bounds)
        for s, g in zip(*[iter(_free_points(rng, room, 6))] * 2):
            new, want = _Query(room, s, g), old.OldQuery(room, s, g)
            assert new.direct == want.direct
            assert new.K == want.K and new.O == want.O
            assert _lists_same(new.T, want.T) and _lists_same(new.XY, want.XY)
            assert new.extra == want.extra
            assert new.from_start == want.from_start and new.to_goal == want.to_goal
            assert _lists_same([v for _, v in new.from_start], [v for _, v in want.from_start])
            assert new.search() == want.search()
            searched += int(not new.direct)
        for end in _free_points(rng, room, 2):  # one end alone, as before
            got = point_tangents(room.discs, np.array(end), with_directions=True)
            for g_, w_ in zip(got, old.point_tangents(room.discs, np.array(end), True)):
                assert same_bits(g_, w_)
    assert searched > 30


def _clear_memos():
    _plan._plan.cache_clear()
    _plan._prepared.cache_clear()
    _exact.room_for.cache_clear()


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
            assert same_bits(room._rim_lo, fresh._rim_lo)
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
