"""Turns in place on the ball of the support foot (issue 19, docs/walking.md "Turning in place";
bas/skills/walking/_ballturn.py): the support toe fixed (its joint, the ball, held to 1e-9 m
through the pivot), the heel raised, the foot turned about the vertical through the ball, the
body turning about its own vertical over the point it stood on, the turn ending there; against
positions computed by hand from the figure's dimensions (tests read the pose track)."""

import math
from pathlib import Path

import numpy as np
import pytest
from walking_checks import _body_xz, _check_feet, _heading, _limb, _world_after

import bas.figures
from bas.defaults import default_world
from bas.figures import load_figure
from bas.skills.walking._ballturn import BALL_HEEL_RISE_DEG
from bas.skills.walking._gait import BallTurn
from bas.skills.walking._kinematics import _Kinematics

#: The human figure's foot (bas/figures/human.yaml): the ball 0.14 m ahead of the ankle and
#: 0.08 m below it, the heel's point 0.05 m behind it; half the hips' distance.
BALL_AHEAD, ANKLE_UP, HEEL_BEHIND, HALF_HIPS = 0.14, 0.08, 0.05, 0.055


def _ry(deg):
    t = math.radians(deg)
    return np.array([[math.cos(t), 0, math.sin(t)], [0, 1, 0], [-math.sin(t), 0, math.cos(t)]])


def _one_swing(world, side, turn, stage):
    def go(ctx):
        ctx.run(f"walk_{side}_swing", 0.0, 0.0, turn, stage)
        ctx.save_callback(3 * stage)

    world.library.register("test_turn", go)
    return _world_after(world, [("a", "test_turn")])


@pytest.mark.parametrize("stage", [3, 5])
@pytest.mark.parametrize("side,turn", [("right", 45.0), ("left", -45.0), ("right", 70.0)])
def test_a_turn_in_place_pivots_about_the_ball(world, side, turn, stage):
    """Standing at (1, -2) facing 20 degrees, one swing turning ``turn``: the support (the
    other leg) is fixed by its toe from the first frame until the end of stage 2, its ball
    where the figure puts it, ``Ry(20) (0.14, 0, -+0.055)`` from the start; by the end of
    stage 1 the heel is ``0.19 sin 15`` up and the foot turned ``turn`` about the ball (the
    heel's point ``Ry(20 + turn) (-0.19 cos 15, 0.19 sin 15, 0)`` from the ball), the toe's Y
    ``-turn``; the body never leaves its floor point and turns ``turn``; the swing foot lands
    at ``Ry(20 + turn) (0, 0.08, +-0.055)`` from it, straight under its hip."""
    world.create_actor("a", position=(1.0, -2.0), facing_deg=20)
    start = world.cast.actor("a").position().copy()
    arrays, done = _one_swing(world, side, turn, stage)
    assert done["a"].ok
    _check_feet(arrays, "a")
    w = arrays["actor/a/world"]
    fixed = arrays["actor/a/fixed"]
    s = "l" if side == "right" else "r"
    sw = "r" if s == "l" else "l"
    lat = -HALF_HIPS if s == "l" else HALF_HIPS  # +z is the figure's right
    toe, heel, foot = (_limb(arrays, "a", f"{s}_{p}") for p in ("toe", "heel", "foot"))
    # the ball fixed from frame 0 until the weight passes at 2S, held to 1e-9 m to then
    assert fixed[: 2 * stage, toe].all() and not fixed[2 * stage :, toe].any()
    ball = np.array([start[0], 0.0, start[1]]) + _ry(20.0) @ [BALL_AHEAD, 0.0, lat]
    assert np.abs(w[: 2 * stage + 1, toe, :3, 3] - ball).max() < 1e-9
    # heel up, the foot turned about the ball, by the end of stage 1
    rise = math.radians(BALL_HEEL_RISE_DEG)
    back = BALL_AHEAD + HEEL_BEHIND
    heel_at = ball + _ry(20.0 + turn) @ [-back * math.cos(rise), back * math.sin(rise), 0.0]
    np.testing.assert_allclose(w[stage, heel, :3, 3], heel_at, atol=1e-9)
    i = _limb(arrays, "a", f"{s}_toe")
    assert arrays["actor/a/angles"][stage, i, 1] == pytest.approx(-turn, abs=1e-12)
    # the body stays over where it stood, and turns
    p = _body_xz(arrays, "a")
    assert np.hypot(*(p - start).T).max() < 1e-9
    assert _heading(arrays, "a", stage) == pytest.approx(20.0 + turn, abs=1e-9)
    assert _heading(arrays, "a") == pytest.approx(20.0 + turn, abs=1e-9)
    # the swing foot lands under its hip, where the stance about the start puts it
    land = _limb(arrays, "a", f"{sw}_foot")
    at = np.array([start[0], 0.0, start[1]]) + _ry(20.0 + turn) @ [0.0, ANKLE_UP, -lat]
    np.testing.assert_allclose(w[2 * stage, land, :3, 3], at, atol=1e-9)
    assert fixed[2 * stage :, land].all()
    # the support foot's ankle: turned about the ball, not where it stood
    assert np.hypot(*(w[stage, foot, :3, 3] - w[0, foot, :3, 3])[[0, 2]]) > 0.05


@pytest.mark.parametrize(
    "target,turned",
    [("1,-1", 45.0), ("1,1", -45.0), ("0,-3", 90.0), ("0,3", -90.0)]
    + [("-3,-1", 161.57), ("-3,1", -161.57)],
)
def test_turn_to_on_the_ball_ends_where_it_began(world, target, turned):
    """``turn_to`` at 45, 90 and 162 degrees each way, swings of at most 45 on the ball: the
    body's floor point never moves (1e-9 m, mid-turn too: the ankle's pivot carried it up to
    0.036 m), every swing's support fixed by its toe, which holds to 1e-9 m, no foot under the
    floor."""
    world.create_actor("a", position=(0.0, 0.0))
    arrays, done = _world_after(world, [("a", "turn_to", target)])
    assert done["a"].ok
    p = _body_xz(arrays, "a")
    assert np.hypot(*p.T).max() < 1e-9
    assert _heading(arrays, "a") == pytest.approx(turned, abs=4.0)
    fixed = arrays["actor/a/fixed"]
    toes = [_limb(arrays, "a", f"{s}_toe") for s in "lr"]
    swings = math.ceil(abs(turned) / 45.0 - 1e-9)
    starts = np.flatnonzero(np.diff(fixed[:, toes].any(axis=1).astype(int)) == 1) + 1
    assert len(starts) + int(fixed[0, toes].any()) == swings
    _check_feet(arrays, "a")


@pytest.mark.parametrize("side,turn", [("r", 45.0), ("l", -60.0)])
def test_the_walker_predicts_the_ball_turn_it_makes(world, side, turn):
    """The walker's prediction of a turn on the ball (:meth:`_Kinematics.swing_track`, a
    sample every frame) is the track the swing makes, frame by frame, to 1e-9 m, and its rest
    point the body's at the end."""
    world.create_actor("a", position=(0.5, 1.0), facing_deg=-30)
    a = world.cast.actor("a")
    s = "l" if side == "r" else "r"
    stage = 5
    kin = _Kinematics(a.figure, stage)
    rest, track = kin.swing_track(
        s, a.limb2world(f"{s}_foot"), a.angles.copy(), [BallTurn(side, turn)], stage
    )
    arrays, done = _one_swing(world, "right" if side == "r" else "left", turn, stage)
    assert done["a"].ok
    made = _body_xz(arrays, "a")
    assert np.abs(track[0] - made[1 : 3 * stage + 1]).max() < 1e-9
    assert np.abs(rest[0] - made[-1]).max() < 1e-9


def test_a_figure_without_a_ball_turns_about_its_ankle_re_centred(tmp_path):
    """A human figure whose toe has no Y (no twist about the ball) turns in place with the
    compass swing, about the ankle, landing re-centred: it strays mid-turn and ends where it
    began."""
    text = (Path(bas.figures.__file__).parent / "human.yaml").read_text()
    ball = "order: ZYX, dofs: {Y: [-70, 70], Z: [-20, 70]}"
    assert text.count(ball) == 2
    path = tmp_path / "human.yaml"
    path.write_text(text.replace(ball, "dofs: {Z: [-20, 70]}"))
    world = default_world(25, {"human": load_figure(path)})
    world.create_actor("a", position=(0.0, 0.0))
    arrays, done = _world_after(world, [("a", "turn_to", "0,-3")])
    assert done["a"].ok
    p = _body_xz(arrays, "a")
    assert np.hypot(*p[-1]) < 1e-9
    assert np.hypot(*p.T).max() > 0.01  # about the ankle: it strays mid-turn
    _check_feet(arrays, "a")
