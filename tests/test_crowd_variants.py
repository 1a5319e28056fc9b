"""The crowd suite's seeded variants (tools/crowd_variants.py): ``NAME@K`` scenes, valid and
reproducible, and the figures pooled over them (no walk is simulated here)."""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pytest

_TOOLS = Path(__file__).resolve().parents[1] / "tools"
_spec = importlib.util.spec_from_file_location("crowd_suite", _TOOLS / "crowd_suite.py")
cs = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_suite", cs)  # its dataclasses look their module up
_spec.loader.exec_module(cs)
cv = cs._tool("crowd_variants")

ALL = cs.SCENARIOS + ("circle_4",)


def test_a_variant_differs_from_the_scenario_and_is_the_same_built_twice():
    plain, one, again = (
        cs.scenario("circle_4"),
        cs.scenario("circle_4@1"),
        cs.scenario("circle_4@1"),
    )
    assert one == again
    assert one.name == "circle_4@1"
    assert [w[1] for w in one.walkers] != [w[1] for w in plain.walkers]
    assert cs.scenario("circle_4@2").walkers != one.walkers


@pytest.mark.parametrize("name", ALL)
def test_variant_zero_is_the_scenario_itself(name):
    assert cs.scenario(f"{name}@0") == cs.scenario(name)


@pytest.mark.parametrize("name", ALL)
def test_every_variant_is_a_valid_scene_of_the_same_kind(name):
    plain = cs.scenario(name)
    assert cv.problems(cs, plain) == []
    for k in range(1, 6):
        sc = cs.scenario(f"{name}@{k}")
        assert cv.problems(cs, sc) == [], f"{name}@{k}"
        assert [w[0] for w in sc.walkers] == [w[0] for w in plain.walkers]
        assert sc.props == plain.props
        s = np.array([w[1] for w in sc.walkers])
        g = np.array([w[3] for w in sc.walkers])
        s0 = np.array([w[1] for w in plain.walkers])
        g0 = np.array([w[3] for w in plain.walkers])
        if name.startswith("circle"):  # the same circle, goals opposite
            r = np.hypot(*s0.T)
            assert np.hypot(*s.T) == pytest.approx(r)
            assert g == pytest.approx(-s)
        elif not name.startswith("room"):  # starts and goals moved by 0.1 m at most
            assert np.hypot(*(s - s0).T).max() <= cv.JITTER_M + 1e-12
            assert np.hypot(*(g - g0).T).max() <= cv.JITTER_M + 1e-12
            assert np.hypot(*(s - s0).T).max() > 0.02
            to = np.degrees(np.arctan2(-(g - s)[:, 1], (g - s)[:, 0]))
            turn = (np.array([w[2] for w in sc.walkers]) - to + 180) % 360 - 180
            assert np.abs(turn).max() <= cv.FACING_DEG + 1e-9
        else:  # a new draw among the same props
            assert not np.allclose(s, s0)


def test_circle_variants_move_starts_along_the_circle_by_a_tenth_of_a_metre_at_most():
    sc, n = cs.scenario("circle_16@3"), 16
    a = np.sort(np.arctan2(*np.array([w[1] for w in sc.walkers])[:, ::-1].T))
    step = np.diff(np.append(a, a[0] + 2 * math.pi))  # the angle to the next walker
    r = max(3.0, n * 0.9 / (2 * math.pi))
    assert np.abs(step - 2 * math.pi / n).max() * r <= 2 * cv.CIRCLE_JITTER_M + 1e-9
    assert np.abs(step - 2 * math.pi / n).max() * r > 0.01


def test_problems_catch_overlapping_starts_goals_in_props_and_circles_not_opposite():
    sc = cs.scenario("door_20")
    sc.walkers[1] = (sc.walkers[1][0], sc.walkers[0][1], 0.0, sc.walkers[1][3])
    sc.walkers[2] = (sc.walkers[2][0], sc.walkers[2][1], 0.0, (0.0, -2.0))  # in wall_n
    bad = cv.problems(cs, sc)
    assert any("starts of 'd0' and 'd1'" in b for b in bad)
    assert any("'d2' is inside prop 'wall_n'" in b for b in bad)
    circle = cs.scenario("circle_4")
    circle.walkers[0] = circle.walkers[0][:3] + ((0.0, 0.0),)
    assert cv.problems(cs, circle) == ["the goal of 'w0' is not opposite"]


@pytest.mark.parametrize("bad", ["circle_8@x", "circle_8@-1", "circle_8@", "circle_8@1.5"])
def test_a_bad_variant_is_a_clear_value_error(bad):
    with pytest.raises(ValueError, match="NAME@K with K an int >= 0"):
        cs.scenario(bad)
    with pytest.raises(ValueError, match="no crowd scenario 'lane_9'"):
        cs.scenario("lane_9@2")


def test_the_figures_pool_every_walker_of_every_variant(monkeypatch, tmp_path):
    ratios = {  # scenario@k -> the walkers' time ratios
        "circle_4": [1.0, 2.0],
        "circle_4@1": [3.0, 4.0],
        "lane_10": [1.5],
        "lane_10@1": [5.0],
    }

    from bas.motion import Completion

    def measure(sc, alone, avoid):
        assert alone == {"w0": 1} and avoid == "plan"
        gap = -0.01 if sc.name == "lane_10@1" else 0.05
        body = np.zeros((1, 2, 2))
        body[0, 1] = [0.2, 0.0] if sc.name == "circle_4@1" else [0.0, 0.0]  # w1 0.2 m off
        done = {n: Completion(k, n, "walk_to", 1, ok=True, reason="") for k, n in enumerate("ab")}
        z = np.zeros((1, 2, 2, 3))
        run = cs.Run(["a", "b"], np.zeros((2, 2)), np.full(2, 0.3), done, body, z, z, 1, 0)
        return {
            "walkers": 2,
            "arrived": 2,
            "failed": {},
            "out_of_clock": [],
            "min_body_gap_m": gap,
            "ratios": ratios[sc.name],
            "foot_skate_frames": 0,
            "false_reasons": [],
            "run": run,
        }

    monkeypatch.setattr(cs, "measure", measure)
    monkeypatch.setattr(cs, "alone_frames", lambda sc, avoid: {"w0": 1})
    lines = []
    fig = cv.measure_seeds(cs, ["circle_4", "lane_10"], 1, out=lines.append, avoid="plan")
    assert fig["pooled_p90"] == pytest.approx(np.percentile([1, 2, 3, 4, 1.5, 5], 90))
    assert fig["variant_p90"][0] == pytest.approx(np.percentile([1, 2, 1.5], 90))
    assert fig["variant_p90"][1] == pytest.approx(np.percentile([3, 4, 5], 90))
    p = [np.percentile([1, 2], 90), np.percentile([3, 4], 90)]
    assert any(f"circle_4 p90 over 2 variants: mean {np.mean(p):.2f}" in s for s in lines)
    assert [w.split(":")[0] for w in fig["worst"]] == ["!! lane_10@1"]
    assert fig["per"]["circle_4"][1]["off_goal"] == {"b": 0.2}
    assert fig["per"]["circle_4"][0]["off_goal"] == {}
    assert "  b ended its walk ok 0.200 m from its goal" in lines
    out = cv.summary(fig)
    assert any(s.startswith("!! 1 variants") for s in out)
    assert out[-1].startswith("!!   lane_10@1: arrived 2/2")
    assert out[1] == "arrival 8/8, least gap -0.0100 m, make-way failures 0"
    cv.save(fig, tmp_path / "base.json")  # saved and pooled again: the same figures
    back = cv.load([tmp_path / "base.json"])
    assert back["pooled_p90"] == fig["pooled_p90"]
    assert back["variant_p90"] == fig["variant_p90"]
    assert back["worst"] == [w.split(", skate")[0] for w in fig["worst"]]
    better = cv.figures({"circle_4": {0: {**back["per"]["circle_4"][0], "ratios": [1.0, 1.0]}}})
    cmp = cv.against(better, back)
    assert cmp[0] == "circle_4: p90 mean 1.00 against 1.90, lower in 1 of 1 variants (-0.90)"
    assert cmp[-1] == "pooled p90 over the common variants: 1.000 against 1.900"


def test_the_bench_rows_over_variants():
    from bench.crowd_bench import seed_rows

    def res(ratios, arrived=2, gap=0.05):
        return {"walkers": 2, "arrived": arrived, "min_body_gap_m": gap, "ratios": ratios}

    per = {"circle_4": {0: res([1.0, 2.0]), 1: res([3.0, 4.0], arrived=1, gap=-0.02)}}
    fig = {"per": per, "pooled_p90": 3.7, "variant_p90": {0: 1.9, 1: 3.9}}
    rows = {n: v for n, v, _ in seed_rows(None, fig, "_orca")}
    assert rows["crowd_time_ratio_p90_seeds_orca"] == 3.7
    assert rows["crowd_time_ratio_p90_seeds_mean_orca"] == pytest.approx(2.9)
    assert (
        rows["crowd_time_ratio_p90_seeds_min_orca"],
        rows["crowd_time_ratio_p90_seeds_max_orca"],
    ) == (1.9, 3.9)
    assert rows["crowd_time_ratio_p90_seeds_circle_4_orca"] == pytest.approx((1.9 + 3.9) / 2)
    assert rows["crowd_time_ratio_p90_seeds_circle_4_max_orca"] == pytest.approx(3.9)
    assert rows["crowd_arrival_rate_seeds_orca"] == 0.75
    assert rows["crowd_min_body_gap_m_seeds_orca"] == -0.02
