"""The gait report's measures (tools/gait_report.py), against a hand-built track."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

_REPORT = Path(__file__).resolve().parents[1] / "tools" / "gait_report.py"
_spec = importlib.util.spec_from_file_location("gait_report", _REPORT)
gr = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("gait_report", gr)  # its dataclasses look their module up
_spec.loader.exec_module(gr)

LIMBS = ["body", "pelvis", "l_femur", "r_femur", "l_tibia", "r_tibia", "l_foot", "r_foot"]


def _walk(cycles=4, period=20):
    """A hand-built walk along +x at 1 m a cycle of ``period`` frames: the left foot lands at
    frames 0, 20, ... at x = k, the right one at 10, 30, ... at x = k + 0.5; each foot is on the
    floor for 12 frames of 20 (60 %), so both are for frames 0-1 and 10-11 of a cycle (20 %).
    Ankles 0.05 m either side of the body's line, lifted 5 cm in swing; straight legs; the body
    at 1 + 0.02 cos(2 pi f / 10) m (4 cm of travel a cycle); the fixed foot is the one that
    landed last."""
    F = cycles * period + 1
    L = len(LIMBS)
    ix = {n: i for i, n in enumerate(LIMBS)}
    world = np.tile(np.eye(4), (F, L, 1, 1))
    tip = np.zeros((F, L, 3))
    fixed = np.zeros((F, L), dtype=bool)
    f = np.arange(F)
    body = np.stack([0.05 * f, 1.0 + 0.02 * np.cos(2 * np.pi * f / 10), np.zeros(F)], axis=1)
    for s, off, z in (("l", 0, -0.05), ("r", 10, 0.05)):
        ph = (f - off) % period
        k = (f - off) // period  # the landing of this cycle
        land = k + off / period * 1.0
        on = ph < 12
        # in swing: from the last landing to the next, 5 cm up
        u = np.clip((ph - 12) / 8.0, 0, 1)
        x = np.where(on, land, land + u)
        ankle = np.stack([x, np.where(on, 0.0, 0.05), np.full(F, z)], axis=1)
        hip = body + [0.0, -0.06, z]
        knee = (hip + ankle) / 2
        world[:, ix[f"{s}_femur"], :3, 3], tip[:, ix[f"{s}_femur"]] = hip, knee
        world[:, ix[f"{s}_tibia"], :3, 3], tip[:, ix[f"{s}_tibia"]] = knee, ankle
        world[:, ix[f"{s}_foot"], :3, 3], tip[:, ix[f"{s}_foot"]] = ankle, ankle + [0.2, 0, 0]
        fixed[:, ix[f"{s}_foot"]] = on & (ph >= 2)  # the other foot holds the first 2 frames
    world[:, ix["body"], :3, 3] = body
    world[:, ix["pelvis"], :3, 3] = body
    tip[:, ix["body"]] = body
    tip[:, ix["pelvis"]] = body + [0, -0.06, 0]
    return world, tip, fixed


def _measure(world, tip, fixed):
    return gr.measure_actor("a", LIMBS, world, tip, fixed, 25.0).values()


def test_the_hand_built_walk_measures_as_built():
    v = _measure(*_walk())
    # left 20-40, 40-60, 60-80; right 30-50, 50-70 (right 10-30 starts with a step from no
    # landing of the left foot before it: not known steady)
    assert v["cycles"] == 5
    assert v["double_support_pct"] == pytest.approx(20.0)
    assert v["stance_pct"] == pytest.approx(60.0)
    assert v["step_width_m"] == pytest.approx(0.10)
    assert v["step_length_m"] == pytest.approx(0.5)
    assert v["cadence_per_min"] == pytest.approx(60 * 25 / 10)
    assert v["vertical_travel_m"] == pytest.approx(0.04)
    assert v["min_toe_clearance_m"] == pytest.approx(0.05)
    assert v["swing_knee_deg"] == pytest.approx(0.0, abs=1e-6)
    assert v["fixed_drift_m"] == 0.0
    assert v["below_floor_m"] == 0.0
    assert np.isnan(v["heel_off_pct"])  # a flat foot: no heel off


def test_a_fixed_foot_that_moves_and_a_foot_below_the_floor_are_reported():
    world, tip, fixed = _walk()
    j = LIMBS.index("l_foot")
    run = np.flatnonzero(fixed[:, j])[:5]
    world[run[3], j, 0, 3] += 1e-3  # slides 1 mm while fixed
    tip[10, LIMBS.index("r_foot"), 1] = -0.002  # the right toe 2 mm into the floor as it lands
    v = _measure(world, tip, fixed)
    assert v["fixed_drift_m"] == pytest.approx(1e-3)
    assert v["below_floor_m"] == pytest.approx(0.002)
    assert set(gr.out_of_range(v)) >= {"fixed_drift_m", "below_floor_m"}


def test_a_bent_knee_and_a_plantarflexed_toe_off_are_measured_in_degrees():
    world, tip, fixed = _walk()
    ix = {n: i for i, n in enumerate(LIMBS)}
    # the right knee bent 60 degrees at frame 46 (mid-swing): the knee 0.45 m forward-up
    f = 46
    hip = world[f, ix["r_femur"], :3, 3]
    knee = hip + 0.45 * np.array([np.sin(np.radians(30)), -np.cos(np.radians(30)), 0.0])
    ankle = knee + 0.45 * np.array([-np.sin(np.radians(30)), -np.cos(np.radians(30)), 0.0])
    tip[f, ix["r_femur"]], world[f, ix["r_tibia"], :3, 3] = knee, knee
    tip[f, ix["r_tibia"]] = ankle
    world[f, ix["r_foot"], :3, 3], tip[f, ix["r_foot"]] = ankle, ankle + [0.2, 0, 0]
    g = gr.measure_actor("a", LIMBS, world, tip, fixed, 25.0)
    assert max(g.cycles["swing_knee_deg"]) == pytest.approx(60.0)
    # the right foot's last stance frame of its cycle 30-50 is 41: its toe 20 degrees down
    # from a foot at right angles to the shank (the rest angle when no frame stands at rest)
    world2, tip2, fixed2 = _walk()
    a = np.radians(20)
    tip2[41, ix["r_foot"]] = world2[41, ix["r_foot"], :3, 3] + 0.2 * np.array(
        [np.cos(a), -np.sin(a), 0]
    )
    world2[41, ix["r_foot"], 1, 3] += 0.2 * np.sin(a)  # the heel up, the toe on the floor
    tip2[41, ix["r_foot"], 1] += 0.2 * np.sin(a)
    tip2[41, ix["r_tibia"]] = world2[41, ix["r_foot"], :3, 3]  # the shank vertical above it
    world2[41, ix["r_tibia"], :3, 3] = tip2[41, ix["r_tibia"]] + [0, 0.45, 0]
    g2 = gr.measure_actor("a", LIMBS, world2, tip2, fixed2, 25.0)
    assert max(g2.cycles["toe_off_pf_deg"]) == pytest.approx(20.0, abs=1e-9)


def _stopping_walk():
    """The hand-built walk of three cycles, but the right foot's landing at frame 50 is a last
    step to a standing stance: it lands beside the left foot (x = 2, 0.1 m across it) and from
    there both feet stay down and the body stops (a 1 m cycle, 30-50, that holds a stop)."""
    world, tip, fixed = _walk(cycles=3)
    ix = {n: i for i, n in enumerate(LIMBS)}
    for s in "lr":
        j, k, t = ix[f"{s}_foot"], ix[f"{s}_femur"], ix[f"{s}_tibia"]
        ankle = world[:, j, :3, 3].copy()
        ankle[50:] = [2.0, 0.0, -0.05 if s == "l" else 0.05]
        if s == "r":  # the swing 42-50 ends at x = 2 instead of 2.5
            ankle[42:50, 0] = 1.5 + 0.5 * (np.arange(42, 50) - 42) / 8.0
        world[:, j, :3, 3], tip[:, j] = ankle, ankle + [0.2, 0, 0]
        hip = world[:, k, :3, 3].copy()
        hip[50:, 0] = 2.0
        world[:, k, :3, 3] = hip
        knee = (hip + ankle) / 2
        tip[:, k], world[:, t, :3, 3], tip[:, t] = knee, knee, ankle
        fixed[50:, j] = True
    for j in (ix["body"], ix["pelvis"]):
        world[50:, j, 0, 3] = 2.0
        tip[50:, j, 0] = 2.0
    return world, tip, fixed


def test_a_cycle_that_holds_a_stop_is_not_steady():
    """The hand-built walk of three cycles has three steady ones (steps of 0.51 m). Stopped at
    50, left 20-40 stays steady; right 30-50 travels 1 m but ends with a last step of 0.1 m
    beside the other foot: it holds a stop and is left out (a 0.3 m travel rule let it in),
    and the left foot lands no more (no cycle 40-60)."""
    g = gr.measure_actor("a", LIMBS, *_walk(cycles=3), 25.0)
    assert len(g.cycles["stance_pct"]) == 3  # left 20-40, 40-60, right 30-50
    g = gr.measure_actor("a", LIMBS, *_stopping_walk(), 25.0)
    assert len(g.cycles["stance_pct"]) == 1  # left 20-40 only
    assert g.values()["step_length_m"] == pytest.approx(0.5)


def test_a_walk_whose_steps_change_length_is_not_steady():
    """The hand-built walk with every foot's landing from frame 50 on 0.3 m back (the right
    foot's step at 50 one of 0.2 m, the rest 0.5 m): only the cycles whose three steps are all
    0.5 m long count: left 20-40 and 60-80 (each of the other three holds the step at 50)."""
    world, tip, fixed = _walk()
    for s, f0 in (("r", 43), ("l", 53)):  # from the swing into each landing on
        for n in (f"{s}_foot", f"{s}_tibia"):
            j = LIMBS.index(n)
            world[f0:, j, 0, 3] -= 0.3 if n.endswith("foot") else 0.15
            tip[f0:, j, 0] -= 0.3
    g = gr.measure_actor("a", LIMBS, world, tip, fixed, 25.0)
    assert len(g.cycles["stance_pct"]) == 2


# -- the shipped scenes against the human ranges (issue 19) -----------------------------------

#: The ranges the shipped scenes' walks reach (issue 19, "What it must show"), pooled over
#: every steady cycle of bar, crossing and greetings: every counted measure (the hip range,
#: 35-45 deg, since the default walk is a normal adult's 1.2 m/s: 36.5 deg pooled, 40.4 deg
#: on a straight walk; it was 33.3 at the old 1.06 m/s default).
REACHED = [
    "double_support_pct",
    "hip_range_deg",
    "toe_off_pf_deg",
    "swing_knee_deg",
    "stance_knee_deg",
    "step_width_m",
    "vertical_travel_m",
    "min_toe_clearance_m",
    "fixed_drift_m",
    "below_floor_m",
]


#: The shipped scenes whose tracks are measured (bench/gait_bench.py pools the same).
SCENES = ("bar.yaml", "crossing.yaml", "greetings.yaml")
#: What a scene with no steady walking cycles (greetings) is checked on.
ALWAYS = ["fixed_drift_m", "below_floor_m"]


@pytest.mark.slow
def test_the_shipped_scenes_walk_in_the_human_ranges():
    """Pooled over the shipped scenes every counted measure is in its human range; each
    scene's own summary too, every measure (a scene without steady cycles: no drift, no foot
    under the floor)."""
    root = Path(__file__).resolve().parents[1] / "scenes"
    by_scene = {name: gr.measure_track(gr.simulate_scene(root / name)) for name in SCENES}
    v = gr.summarise([g for gaits in by_scene.values() for g in gaits])
    assert v["cycles"] >= 16
    out = {k: v[k] for k in REACHED if not gr.in_range(gr.BY_KEY[k], v[k])}
    assert out == {}
    for name, gaits in by_scene.items():
        v = gr.summarise(gaits)
        keys = REACHED if v["cycles"] else ALWAYS
        out = {k: v[k] for k in keys if not gr.in_range(gr.BY_KEY[k], v[k])}
        assert out == {}, (name, out)
    # each walks enough to be measured alone. The bar's walks are short: 3 steady cycles, all
    # ann's (bob's and cid's walks turn, stop and start every few steps). It had 4 with the
    # compass-length steps: on her way out ann's step into her stop for a walker crossing her
    # way (frame 402) is now 0.689 m against her steady 0.728 (5.4 % short, out of the steady
    # rule's 5 %), where it was a full 0.723: a cycle that ends slowing down, rightly not steady
    assert gr.summarise(by_scene["bar.yaml"])["cycles"] >= 3
    assert gr.summarise(by_scene["crossing.yaml"])["cycles"] >= 12
