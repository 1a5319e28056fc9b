"""Operators and the motion structure: bend, fix, pivot, callbacks, clamping."""

import numpy as np
import pytest

from bas.motion import SkillError
from bas.skills import procedure  # noqa: F401


def _states(world, n):
    return list(world.run(n))


def _proc(world, name, fn):
    world.library.register(name, fn)


def test_bend_interpolates_linearly_and_hits_target_exactly(world):
    world.create_actor("a")

    def skill(ctx):
        ctx.start(2)
        ctx.bend("r_biceps", "Z", 100.0, 8)

    _proc(world, "t", skill)
    world.run_skill("a", "t")
    st = _states(world, 14)
    z = [s.actors["a"].angles[s.actors["a"].limbs.index("r_biceps"), 2] for s in st]
    np.testing.assert_allclose(z[:3], 0.0)
    np.testing.assert_allclose(z[2:11], np.linspace(0, 100, 9), atol=1e-12)
    assert z[10] == 100.0  # exactly, at start + duration
    assert all(v == 100.0 for v in z[10:])


def test_new_bend_replaces_running_one_from_current_angle(world):
    world.create_actor("a")

    def skill(ctx):
        ctx.bend("head", "Y", 60, 10)
        ctx.start(5)  # from frame 5, where the running bend is at 30
        ctx.bend("head", "Y", -20, 4)

    _proc(world, "twice", skill)
    world.run_skill("a", "twice")
    st = _states(world, 13)
    i = st[0].actors["a"].limbs.index("head")
    y = [s.actors["a"].angles[i, 1] for s in st]
    assert y[4] == pytest.approx(24.0)
    np.testing.assert_allclose(y[5:10], np.linspace(30, -20, 5), atol=1e-12)
    assert y[9] == -20.0 and y[-1] == -20.0  # the first bend no longer pulls towards 60


def test_a_skill_replacing_another_starts_where_the_cancelled_bend_stopped(world):
    world.create_actor("a")

    def first(ctx):
        ctx.bend("head", "Y", 60, 10)

    def second(ctx):
        ctx.bend("head", "Y", -20, 4)

    _proc(world, "first", first)
    _proc(world, "second", second)
    got = []
    world.listeners.append(got.append)
    one = world.run_skill("a", "first").process
    st = _states(world, 5)  # frames 0..4: at frame 4 the angle is 24
    i = st[0].actors["a"].limbs.index("head")
    two = world.run_skill("a", "second", policy="replace").process
    assert [(c.process, c.ok, c.reason, c.frame) for c in got] == [
        (one, False, f"replaced by process {two} (second)", 5)
    ]
    st += _states(world, 8)
    y = [s.actors["a"].angles[i, 1] for s in st]
    # the first stops at 24 (frame 4); the second starts there at frame 5, -20 at frame 9
    np.testing.assert_allclose(y[4:10], [24.0, *np.linspace(24, -20, 5)], atol=1e-12)
    assert y[-1] == -20.0 and [c.process for c in got] == [one, two]


def test_consecutive_bends_on_one_dof_reach_every_target(world):
    """wave: r_biceps 0 -> 100 over frames 0..10, -> 70 by 15, -> 110 by 20: each keyframe's
    target is reached exactly at its end, the next one starting there."""
    world.create_actor("a")
    world.run_skill("a", "wave")
    st = _states(world, 41)
    i = st[0].actors["a"].limbs.index("r_biceps")
    z = [s.actors["a"].angles[i, 2] for s in st]
    assert (z[10], z[15], z[20], z[25], z[30], z[40]) == (100.0, 70.0, 110.0, 70.0, 110.0, 0.0)
    np.testing.assert_allclose(z[10:16], np.linspace(100, 70, 6), atol=1e-12)


def test_clamping_is_reported(world):
    world.create_actor("a")

    def skill(ctx):
        r = ctx.bend("l_tibia", "Z", 30, 5)  # a knee bends backwards only
        assert r.clamped and r.target_deg == 0.0

    _proc(world, "t", skill)
    inv = world.run_skill("a", "t")
    assert inv.warnings and "clamped to 0" in inv.warnings[0]
    assert "limits [-150, 0]" in inv.warnings[0]


def test_fixed_limb_keeps_world_pose_while_others_bend(world):
    world.create_actor("a", position=(1.0, 2.0), facing_deg=30)

    def skill(ctx):
        ctx.start(0)
        ctx.fix("r_foot")
        ctx.bend("body", "Y", 80, 100)
        ctx.bend("r_femur", "Z", 60, 100)
        ctx.bend("r_tibia", "Z", -90, 100)
        ctx.bend("torso", "Z", -40, 100)
        ctx.bend("l_femur", "X", 30, 100)

    _proc(world, "t", skill)
    world.run_skill("a", "t")
    st = _states(world, 101)
    i = st[0].actors["a"].limbs.index("r_foot")
    ref = st[0].actors["a"].limb2world[i]
    for s in st:
        a = s.actors["a"]
        assert a.fixed[i] and a.fixed.sum() == 1
        np.testing.assert_allclose(a.limb2world[i], ref, atol=1e-9)
    # ... and the rest of the body did move
    assert np.linalg.norm(st[-1].actors["a"].tip[0] - st[0].actors["a"].tip[0]) > 0.1


def test_pivot_on_knee_leaves_tibia_and_foot_still(world):
    world.create_actor("a")

    def skill(ctx):
        ctx.pivot("l_tibia", "Z", -60, 20)

    _proc(world, "t", skill)
    world.run_skill("a", "t")
    st = _states(world, 25)
    limbs = st[0].actors["a"].limbs
    tib, foot, fem = (limbs.index(n) for n in ("l_tibia", "l_foot", "l_femur"))
    for s in st:
        a = s.actors["a"]
        np.testing.assert_allclose(a.limb2world[tib], st[0].actors["a"].limb2world[tib], atol=1e-9)
        np.testing.assert_allclose(
            a.limb2world[foot], st[0].actors["a"].limb2world[foot], atol=1e-9
        )
    # the rest rotated about the knee: the femur now leans back by 60 degrees
    femur_dir = st[-1].actors["a"].limb2world[fem, :3, 1]
    assert np.degrees(np.arccos(femur_dir[1])) == pytest.approx(60.0, abs=1e-6)
    # a bend would have moved the shank instead
    assert np.isclose(st[-1].actors["a"].angles[tib, 2], -60)


def test_callbacks_fire_once_on_the_right_frame(world):
    world.create_actor("a")
    got = []
    world.listeners.append(got.append)
    world.time = 3
    inv = world.run_skill("a", "nod", process=42)  # 12 frames
    assert inv.end == 15
    _states(world, 30)
    assert [(c.process, c.frame, c.ok) for c in got] == [(42, 15, True)]


def test_continuation_chains_and_failure(world):
    world.create_actor("a")
    got = []
    world.listeners.append(got.append)

    def chained(ctx, n: int = 3):
        def step(c, left=n):
            if left == 0:
                return
            c.bend("head", "Y", 10 * left, 4)
            c.save_callback(4, then=lambda c2: step(c2, left - 1))

        step(ctx)

    def failing(ctx):
        ctx.bend("head", "Z", 10, 4)
        ctx.save_callback(4, then=lambda c: c.fail("goal is blocked"))

    _proc(world, "chained", chained)
    _proc(world, "failing", failing)
    world.run_skill("a", "chained", 3)
    _states(world, 20)
    assert [(c.frame, c.ok) for c in got] == [(12, True)]
    world.run_skill("a", "failing")
    _states(world, 10)
    assert got[-1].ok is False and got[-1].reason == "goal is blocked" and got[-1].frame == 24


def test_two_fixes_in_one_keyframe_and_unknown_names(world):
    world.create_actor("a")

    def two(ctx):
        ctx.fix("l_foot")
        ctx.fix("r_foot")

    _proc(world, "two", two)
    with pytest.raises(SkillError, match="at most one fix"):
        world.run_skill("a", "two")
    assert world.cast.actor("a").motion.is_idle()  # nothing half-scheduled
    with pytest.raises(SkillError, match="did you mean wave"):
        world.run_skill("a", "wavee")

    def bad_axis(ctx):
        ctx.bend("r_biceps", "X", 10, 3)

    _proc(world, "bad_axis", bad_axis)
    with pytest.raises(SkillError, match="has no X DOF"):
        world.run_skill("a", "bad_axis")


def test_sit_down_keeps_feet_on_floor(world):
    world.create_actor("a")
    world.run_skill("a", "sit_down")
    st = _states(world, 40)
    limbs = st[0].actors["a"].limbs
    for s in st:
        a = s.actors["a"]
        for side in "lr":  # the heel and the ball on the floor
            heel, foot = limbs.index(f"{side}_heel"), limbs.index(f"{side}_foot")
            assert abs(a.limb2world[heel, 1, 3]) < 1e-9 and abs(a.tip[foot, 1]) < 1e-9
    body = st[-1].actors["a"].limb2world[0, :3, 3]
    np.testing.assert_allclose(body, [-0.45, 0.55, 0.0], atol=1e-9)  # a thigh back and down


def test_sub_skills_compose_with_continuations(world):
    """A composite skill calls a chained skill, then continues; failure propagates."""
    world.create_actor("a")
    got = []
    world.listeners.append(got.append)

    def chained(ctx, n: int = 2):
        def step(c, left=n):
            if left == 0:
                return
            c.bend("head", "Y", 10 * left, 4)
            c.save_callback(4, then=lambda c2: step(c2, left - 1))

        step(ctx)

    def composite(ctx):
        ctx.call("chained", 2, then=lambda c: (c.bend("head", "Z", -20, 3), c.save_callback(3)))

    def composite_fail(ctx):
        ctx.call("nod", then=lambda c: c.call("failing"))

    def failing(ctx):
        ctx.fail("no path: the goal is inside table t1")

    for n, fn in [
        ("chained", chained),
        ("composite", composite),
        ("composite_fail", composite_fail),
        ("failing", failing),
    ]:
        _proc(world, n, fn)
    inv = world.run_skill("a", "composite")
    st = _states(world, 15)
    assert [(c.process, c.frame, c.ok) for c in got] == [(inv.process, 11, True)]
    a = st[-1].actors["a"]
    assert a.angles[a.limbs.index("head"), 2] == -20
    inv = world.run_skill("a", "composite_fail")
    _states(world, 20)
    assert got[-1].process == inv.process and not got[-1].ok
    assert "inside table t1" in got[-1].reason and got[-1].frame == 15 + 12
    assert world.cast.actor("a").motion.is_idle()
