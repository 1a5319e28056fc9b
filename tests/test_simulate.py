"""The frame loop of bas.simulate.World: when a fix scheduled from a completion callback begins.

A fix holds its limb at its world pose "from the keyframe start on" (SkillContext.fix). A
motion scheduled from a callback at frame f (a chained continuation, ``save_callback(then=)``,
or a listener starting the next skill when one completes) opens its keyframe at f, after f's
pose was solved: its fix must take f's pose and hold it from there, whatever limb was fixed
before. Checked from the pose track, to 1e-9 m.
"""

import numpy as np
import pytest

from bas.export.track import PoseTrack

SWITCH = 6  # the frame of the completion callback that schedules the second motion


def _first(ctx):
    """The left foot fixed, the left thigh bent: the body turns about the left foot."""
    ctx.start(0)
    ctx.fix("l_foot")
    ctx.bend("l_femur", "Z", -20.0, SWITCH)
    ctx.save_callback(SWITCH)


def _second(how):
    """From the callback: the other foot fixed (``fix``) or pivoted about (``pivot``), while the
    left thigh bends back, which moves the right foot unless it is held."""

    def then(ctx):
        ctx.start(0)
        if how == "fix":
            ctx.fix("r_foot")
        else:
            ctx.pivot("r_foot", "Z", 15.0, 8)
        ctx.bend("l_femur", "Z", 25.0, 8)
        ctx.bend("body", "Y", 10.0, 8)
        ctx.save_callback(10)

    return then


def _track(world, frames):
    track = PoseTrack(world.fps)
    for state in world.run(frames):
        track.add(state)
    return track.arrays()


def _held_from(arrays, limb, frame, until=None):
    """The largest distance (m) of ``limb``'s joint and tip from their places at ``frame``,
    over the frames from there to ``until`` (inclusive; None: the end); and whether the limb
    is reported fixed at each of those frames."""
    names = list(arrays["actor/ann/limbs"])
    i = names.index(limb)
    span = slice(frame, None if until is None else until + 1)
    moved = max(
        np.abs(p - p[0]).max()
        for p in (arrays["actor/ann/world"][span, i, :3, 3], arrays["actor/ann/tip"][span, i])
    )
    return moved, arrays["actor/ann/fixed"][span, i]


@pytest.mark.parametrize("how", ["fix", "pivot"])
def test_a_fix_scheduled_from_a_continuation_holds_its_limb_from_that_frame(world, how):
    def skill(ctx):
        _first(ctx)
        ctx.save_callback(SWITCH, then=_second(how))

    world.library.register("test_two_fixes", skill)
    world.create_actor("ann")
    world.run_skill("ann", "test_two_fixes")
    arrays = _track(world, SWITCH + 12)
    # a pivot holds its limb while it turns (8 frames), then gives the fix back (after the
    # pose of its last frame)
    moved, fixed = _held_from(arrays, "r_foot", SWITCH, SWITCH + 8 if how == "pivot" else None)
    assert moved <= 1e-9, f"the right foot moved {moved:.3g} m after its fix began"
    assert fixed[: 8 if how == "pivot" else None].all()
    # the first motion did move it (a fix that came late would move it on)
    before, _ = _held_from(arrays, "r_foot", 0, SWITCH)
    assert before > 0.05


def test_a_fix_of_a_skill_started_by_a_listener_holds_its_limb_from_that_frame(world):
    world.library.register("test_first", _first)
    world.library.register("test_second", _second("fix"))
    world.create_actor("ann")
    started = []

    def next_skill(completion):
        if completion.skill == "test_first":
            started.append(world.run_skill("ann", "test_second"))

    world.listeners.append(next_skill)
    world.run_skill("ann", "test_first")
    arrays = _track(world, SWITCH + 12)
    assert [inv.start for inv in started] == [SWITCH]
    moved, fixed = _held_from(arrays, "r_foot", SWITCH)
    assert moved <= 1e-9, f"the right foot moved {moved:.3g} m after its fix began"
    assert fixed.all()
