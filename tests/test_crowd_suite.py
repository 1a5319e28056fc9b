"""The crowd suite's measures (tools/crowd_suite.py), against hand-computed tracks."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"
_spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
cs = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_suite", cs)  # its dataclasses look their module up
_spec.loader.exec_module(cs)


# -- the measures, against hand-computed tracks -----------------------------------------------


def test_min_body_gap_is_the_least_distance_between_bounding_circles():
    body = np.zeros((3, 3, 2))
    body[:, 1] = [[2.0, 0.0], [1.0, 0.0], [3.0, 0.0]]  # 1 m from the first at frame 1
    body[:, 2] = [[0.0, 5.0], [0.0, 5.0], [0.0, 0.5]]  # 0.5 m from it at frame 2
    assert cs.min_body_gap(body, np.array([0.3, 0.3, 0.1])) == pytest.approx(0.5 - 0.4)
    assert cs.min_body_gap(body[:2], np.array([0.3, 0.3, 0.1])) == pytest.approx(1.0 - 0.6)


def test_foot_skate_counts_only_a_foot_on_the_floor_that_moves():
    f, n = 5, 2
    ankle = np.zeros((f, n, 2, 3))
    toe = np.zeros((f, n, 2, 3))
    toe[..., 0] = 0.2
    assert cs.foot_skate_frames(ankle, toe) == 0  # feet planted
    lifted = ankle.copy()
    lifted[:, 0, 1, 1] = 0.05  # actor 0's left foot is in the air ...
    lifted[:, 0, 1, 0] = np.arange(f) * 0.1  # ... and swings forward: no skate
    toe2 = toe.copy()
    toe2[:, 0, 1, 1] = 0.05
    assert cs.foot_skate_frames(lifted, toe2) == 0
    slide = ankle.copy()
    slide[3:, 1, 0, 2] = 0.01  # actor 1's right foot slides 1 cm on the floor at frame 3
    assert cs.foot_skate_frames(slide, toe) == 1
    toe3 = toe.copy()
    toe3[2:, 0, 0, 0] = 0.21  # actor 0's right foot turns about its heel at frame 2
    assert cs.foot_skate_frames(ankle, toe3) == 1
