"""``walk_to(speed=)``: stride and cadence follow the speed together (issue 19; docs/walking.md,
"Speed").

The reference is the walk ratio relation (step length / cadence constant over walking speeds,
Sekiya and Nagasaki 1998), with the ratio 0.0064 m per step a minute, computed here by hand:
``step = sqrt(0.0064 * 60 v)``, ``cadence = sqrt(60 v / 0.0064)``. The walks are measured
from their pose tracks by the gait report (tools/gait_report.py), not from the skills' state.
"""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

from bas.errors import BasError
from bas.export.track import PoseTrack
from bas.motion import SkillError
from bas.scene import load_scene

_REPORT = Path(__file__).resolve().parents[1] / "tools" / "gait_report.py"

# (speed m/s, relation's step length m, relation's cadence steps/min), by hand
RELATION = [(0.6, 0.4800, 75.00), (1.1, 0.6499, 101.55), (1.8, 0.8314, 129.90)]


def _report():
    spec = importlib.util.spec_from_file_location("gait_report", _REPORT)
    mod = importlib.util.module_from_spec(spec)
    sys.modules.setdefault("gait_report", mod)
    spec.loader.exec_module(mod)
    return mod


def _walk(world, *args, frames=1500, **kwargs):
    got = []
    world.listeners.append(got.append)
    proc = world.run_skill("a", "walk_to", *args, **kwargs).process
    track = PoseTrack(world.fps)
    for _ in range(frames):
        if any(c.process == proc for c in got):
            break
        track.add(world.step())
    done = [c for c in got if c.process == proc]
    assert done and done[0].ok, "the walk did not end well"
    return track.arrays()


@pytest.mark.parametrize("speed,step_m,cadence", RELATION)
def test_a_walk_at_a_speed_has_the_walk_ratios_stride_and_cadence(world, speed, step_m, cadence):
    """Straight 12 m at 0.6, 1.1 and 1.8 m/s: the steady speed is the one asked (0.2 %: the
    swing is planned at the fraction whose own step is the stride's, :func:`gait_forward`); the
    cadence and the step length measured by the gait report are the relation's within 6 % (a
    swing lasts a whole number of frames, 3 * stage: at 25 fps 71.4, 100 or 125 steps a minute
    here); the swing stays exact: no fixed contact moves, no foot goes under the floor."""
    gr = _report()
    world.create_actor("a", position=(0.0, 0.0))
    arrays = _walk(world, "12,0", speed=speed)
    g = gr.measure_actor(
        "a",
        arrays["actor/a/limbs"],
        arrays["actor/a/world"],
        arrays["actor/a/tip"],
        arrays["actor/a/fixed"],
        world.fps,
    )
    v = g.values()
    assert v["cycles"] >= 6
    assert v["cadence_per_min"] == pytest.approx(cadence, rel=0.06)
    assert v["step_length_m"] == pytest.approx(step_m, rel=0.06)
    # the speed over the steady cycles: the body from the second initial contact to the
    # second last of the right foot (starting and stopping left out)
    limbs = list(arrays["actor/a/limbs"])
    world_m = arrays["actor/a/world"]
    heel = world_m[:, limbs.index("r_heel"), 1, 3]
    strikes = np.flatnonzero((heel[1:] < 1e-9) & (heel[:-1] > 1e-6)) + 1
    a, b = int(strikes[1]), int(strikes[-2])
    x = world_m[:, 0, 0, 3]
    assert (x[b] - x[a]) / ((b - a) / world.fps) == pytest.approx(speed, rel=0.002)
    assert v["fixed_drift_m"] <= 1e-9
    assert v["below_floor_m"] <= 1e-3
    assert world_m[-1, 0, 0, 3] == pytest.approx(12.0, abs=0.06)  # it arrives


def test_faster_walks_take_longer_steps_more_often(world):
    """Between 0.6 and 1.8 m/s both the step and the cadence grow (not one alone)."""
    from bas.skills.walking._gait import pace_for

    paces = [pace_for(v, 25) for v, _, _ in RELATION]
    for p, (v, step_m, cadence) in zip(paces, RELATION):
        assert p.step_m == pytest.approx(step_m, abs=1e-4)
        assert p.cadence == pytest.approx(cadence, abs=0.01)
        assert p.step_m * p.cadence / 60.0 == pytest.approx(v, rel=1e-12)
        # the cadence made is the one of a whole number of frames a swing nearest the relation's
        made = 60.0 * 25 / (3 * p.stage)
        assert all(
            abs(math.log(made / cadence)) <= abs(math.log(1500.0 / (3 * st) / cadence))
            for st in (p.stage - 1, p.stage + 1)
        )
    assert [p.stage for p in paces] == [7, 5, 4]
    assert all(a.stride < b.stride for a, b in zip(paces, paces[1:]))


@pytest.mark.parametrize("speed", [0.3, 2.5, -1.0, float("nan"), float("inf"), "fast", True])
def test_walk_to_refuses_a_speed_it_cannot_walk(world, speed):
    world.create_actor("a", position=(0.0, 0.0))
    with pytest.raises(SkillError, match=r"speed must be a walking speed in m/s from 0.6 to 1.8"):
        world.run_skill("a", "walk_to", "3,0", speed=speed)


def test_walk_to_refuses_a_speed_with_a_stage(world):
    world.create_actor("a", position=(0.0, 0.0))
    with pytest.raises(SkillError, match="give speed or stage, not both"):
        world.run_skill("a", "walk_to", "3,0", stage=5, speed=1.2)


def test_a_scene_with_a_speed_that_is_no_number_is_refused_where_it_stands(tmp_path):
    path = tmp_path / "s.yaml"
    path.write_text(
        "name: s\nfps: 25\nlength: 50\nactors:\n  - {name: a, position: [0, 0]}\n"
        "timeline:\n  - {at: 0, actor: a, skill: walk_to, args: ['2,0'], params: {speed: fast}}\n"
    )
    with pytest.raises(BasError) as e:
        load_scene(path)
    msg = str(e.value)
    assert f"{path}:7:" in msg and "speed" in msg


@pytest.mark.parametrize("fraction,stage", [(1.3706, 4), (0.7745, 7)])
def test_a_fast_and_a_slow_swing_land_where_the_walker_predicts(world, fraction, stage):
    """The walker's prediction (forward kinematics of the planned frames with their fixes, at
    the walk's own stage) is where the third swing of a walk at 1.8 or 0.6 m/s's stride and
    stage leaves the body, to 1e-9 m."""
    from bas.skills.walking import swing_targets
    from bas.skills.walking._kinematics import _Kinematics

    a = world.create_actor("a", position=(0.0, 0.0))
    kin = _Kinematics(a.figure, stage)
    predicted = []

    def chain(k):
        def step(ctx):
            if k == 3:
                return
            side = "rl"[k % 2]
            if k == 2:
                targets = [swing_targets(side, fraction, 0.0, 0.0)]
                s = "l" if side == "r" else "r"
                rest, track = kin.swing_track(
                    s, ctx.actor.limb2world(f"{s}_foot"), ctx.actor.angles.copy(), targets, 4
                )
                predicted.append((world.time, track[0][-1]))
            ctx.run(f"walk_{'right' if side == 'r' else 'left'}_swing", fraction, 0.0, 0.0, stage)
            ctx.save_callback(3 * stage, then=chain(k + 1))

        return step

    world.library.register("test_swings", chain(0))
    world.run_skill("a", "test_swings")
    poses = {}
    for _ in range(9 * stage + 2):
        st = world.step()  # the state of frame world.time - 1
        poses[world.time - 1] = st.actors["a"].limb2world[0, [0, 2], 3].copy()
    t0, end = predicted[0]
    assert poses[t0 + 3 * stage] == pytest.approx(end, abs=1e-9)


def test_a_stride_is_planned_at_the_fraction_whose_own_step_is_the_compass_step(human):
    """A swing with human phases is planned at the fraction whose steady step, heel rise
    included (:func:`human_step_m`), is the compass formula's ``2 L sin(22 f)`` for the stride
    asked (:func:`gait_forward`): within 1e-6 m from 0.6 of a stride, 5e-5 m about the
    step's kink at 0.984 planned (the strike's hip at 18 deg, where a short stride's swing
    ankle stops reaching toes up further), to ``MAX_HUMAN_FORWARD``. Below ~0.55, where the
    human swing steps further than the compass (0.27 m at ``MIN_FORWARD`` against 0.198), a
    stride is planned as asked, so that every stride steps its own distance. At a
    full stride the human step planned as 1.0 is 0.600 m, by
    the compass formula 0.644 (by hand: 2 * 0.86 * sin 22 deg): the raised body at heel
    strike lets the leading heel reach less far; so it is planned longer."""
    from bas.skills.walking._gait import (
        MAX_HUMAN_FORWARD,
        MIN_FORWARD,
        gait_forward,
        human_step_m,
        step_length_m,
    )

    fs = np.linspace(0.6, MAX_HUMAN_FORWARD, 400)
    planned = gait_forward(human, fs)
    err = np.abs(human_step_m(human, planned) - [step_length_m(f) for f in fs])
    kink = np.abs(planned - 0.984) < 0.003
    assert 0 < kink.sum() < 10
    assert err[~kink].max() < 1e-6 and err[kink].max() < 5e-5
    assert step_length_m(1.0) == pytest.approx(2 * 0.86 * math.sin(math.radians(22.0)))
    assert float(human_step_m(human, 1.0)[0]) == pytest.approx(0.600, abs=1e-3)
    assert 1.0 < gait_forward(human, 1.0) < 1.1
    # the step grows with the planned fraction (one fraction for each step)
    table = human_step_m(human, np.linspace(MIN_FORWARD, 1.6, 45))
    assert np.all(np.diff(table) > 0)
    # short strides: planned as asked, each a step of its own, longer than the compass's
    short = np.linspace(MIN_FORWARD, 0.5, 9)
    assert np.array_equal(gait_forward(human, short), short)
    steps = human_step_m(human, gait_forward(human, np.linspace(MIN_FORWARD, 1.4, 200)))
    assert np.all(np.diff(steps) > 0)
    assert np.all(human_step_m(human, short) > [step_length_m(f) for f in short])


def test_the_default_walk_is_a_normal_adults_pace():
    """Neither speed nor stage: 1.2 m/s, made as any speed (at 25 fps stage 5, 100 steps a
    minute, and the stride whose step 2 L sin(22 f) walks 1.2 m/s there: 0.72 m in 0.6 s, so
    sin(22 f) = 0.72 / 1.72 and f = 1.1249, by hand); a stage alone is the seed's full strides
    (no pace); both given are refused."""
    from bas.skills.walking._gait import DEFAULT_SPEED_MPS, walk_pace

    assert DEFAULT_SPEED_MPS == 1.2
    pace = walk_pace(0, 0, 25)
    assert pace.speed == 1.2 and pace.stage == 5 and pace.made_cadence(25) == 100.0
    assert pace.stride == pytest.approx(math.degrees(math.asin(0.72 / 1.72)) / 22.0, rel=1e-12)
    assert pace.stride == pytest.approx(1.1249, abs=1e-4)
    assert walk_pace(0, 5, 25) is None
    # under 13 fps 1.2 m/s needs strides past 1.4 at the least stage (3): full strides then
    assert walk_pace(0, 0, 10) is None and walk_pace(0, 0, 13).stage == 3
    assert walk_pace(1.8, 0, 25).stage == 4
    with pytest.raises(SkillError, match="not both"):
        walk_pace(1.1, 5, 25)
    with pytest.raises(SkillError, match="from 0.6 to 1.8"):
        walk_pace(2.5, 0, 25)


def test_an_orca_walker_keeps_the_default_stages_full_strides(world):
    """ORCA (experimental) was tuned at full strides at the default stage: without a speed its
    walkers keep them (0.644 m in 15 frames: 1.07 m/s by the compass formula, 5 %)."""
    from bas.skills.walking._gait import walking_speed_mps

    world.create_actor("a", position=(0.0, 0.0))
    arrays = _walk(world, "9,0", avoid="orca")
    x = arrays["actor/a/world"][:, 0, 0, 3]
    steady = slice(30, len(x) - 30)
    speed = (x[steady][-1] - x[steady][0]) / ((len(x[steady]) - 1) / 25.0)
    assert speed == pytest.approx(walking_speed_mps(25, 1.0, 5), rel=0.05)


def test_a_figure_whose_step_does_not_grow_with_the_stride_is_refused(human, monkeypatch):
    """``gait_forward`` inverts the step table by interpolation, which needs a step that grows
    with the stride: a figure of other proportions whose table does not is refused with a
    reason naming where, not planned at a fraction picked from a table read wrongly."""
    from bas.skills.walking import _gait

    def flat_after_one(figure, forward):
        f = np.atleast_1d(np.asarray(forward, dtype=float))
        return np.minimum(f, 1.0) * 0.6  # the step stops growing at a full stride

    monkeypatch.setattr(_gait, "human_step_m", flat_after_one)
    _gait._table.cache_clear()
    try:
        with pytest.raises(SkillError, match=r"steps no further at 1\.0025 of a stride"):
            _gait.gait_forward(human, 0.9)
    finally:
        _gait._table.cache_clear()
