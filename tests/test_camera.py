"""The camera (bas.camera): camera2world looks at its target with up up, its argument checks,
and the default camera framing the floor."""

from __future__ import annotations

import numpy as np
import pytest
from render_frames import PERSPECTIVE

from bas.camera import Camera, default_camera


def test_camera2world_looks_at_target():
    m = PERSPECTIVE.camera2world()
    forward = -m[:3, 2]
    to_target = np.subtract(PERSPECTIVE.target, PERSPECTIVE.eye)
    np.testing.assert_allclose(forward, to_target / np.linalg.norm(to_target), atol=1e-12)
    assert m[:3, 1][1] > 0.0  # up stays up


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(projection="fisheye"), "projection"),
        (dict(eye=(0, 0)), "eye"),
        (dict(target=(0, float("nan"), 0)), "target"),
        (dict(eye=(1, 2, 3), target=(1, 2, 3)), "coincide"),
        (dict(eye=(0, 5, 0), target=(0, 0, 0)), "parallel"),
        (dict(yfov_deg=180.0), "yfov_deg"),
        (dict(scale=0.0), "scale"),
        (dict(znear=1.0, zfar=0.5), "znear"),
    ],
)
def test_camera_validation(kwargs, message):
    args = dict(name="c", projection="perspective", eye=(5, 2, 5), target=(0, 1, 0))
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        Camera(**args)


def test_default_camera_frames_the_floor():
    camera = default_camera((-3, -2, 5, 2))
    assert camera.projection == "perspective"
    np.testing.assert_allclose(camera.target, (1.0, 0.9, 0.0))
    assert camera.eye[0] > 1.0 and camera.eye[1] > 0.9 and camera.eye[2] > 0.0
    with pytest.raises(ValueError, match="bounds"):
        default_camera((1, 1, 0, 0))
