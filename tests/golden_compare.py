"""Comparison of rendered images with the golden copies under tests/golden/.

A pixel "differs" when any channel differs by more than GOLDEN_CHANNEL_TOL (edges move a
little between Mesa versions), and at most GOLDEN_MAX_FRACTION of the pixels may differ. On a
mismatch ``<name>_actual.png`` and ``<name>_diff.png`` are written to the test's tmp_path and
named in the failure. Regenerate after an intended change (then look at the images!) with

    make golden        # BAS_UPDATE_GOLDEN=1 pytest tests/test_render.py tests/test_golden_scenes.py
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

GOLDEN_DIR = Path(__file__).parent / "golden"
# The OpenGL back end the golden tests draw with: EGL, or OSMesa when tests/test_backends.py
# runs them again in a process of their own (PyOpenGL loads one platform per process). Both
# meet the same goldens with the same tolerance.
GOLDEN_PLATFORM = os.environ.get("BAS_GOLDEN_PLATFORM", "egl")
GOLDEN_CHANNEL_TOL = 24
GOLDEN_MAX_FRACTION = 0.01


def compare_with_golden(image: np.ndarray, name: str, out_dir: Path) -> None:
    golden_path = GOLDEN_DIR / f"{name}.png"
    if os.environ.get("BAS_UPDATE_GOLDEN") == "1":
        GOLDEN_DIR.mkdir(exist_ok=True)
        Image.fromarray(image).save(golden_path)
        pytest.skip(f"BAS_UPDATE_GOLDEN=1: wrote {golden_path}; look at it before committing")
    assert golden_path.exists(), (
        f"no golden image {golden_path}; make it with "
        "BAS_UPDATE_GOLDEN=1 pytest tests/test_render.py"
    )
    golden = np.asarray(Image.open(golden_path).convert("RGB"))
    assert golden.shape == image.shape, f"{name}: size {image.shape} != golden {golden.shape}"
    diff = np.abs(image.astype(np.int16) - golden.astype(np.int16)).max(axis=2)
    bad = diff > GOLDEN_CHANNEL_TOL
    fraction = bad.mean()
    if fraction > GOLDEN_MAX_FRACTION:
        actual_path, diff_path = out_dir / f"{name}_actual.png", out_dir / f"{name}_diff.png"
        Image.fromarray(image).save(actual_path)
        vis = np.zeros(image.shape, np.uint8)
        vis[..., 0] = np.clip(diff * 4, 0, 255)
        vis[bad] = (255, 255, 0)
        Image.fromarray(vis).save(diff_path)
        pytest.fail(
            f"{name}: {fraction:.2%} of pixels differ by more than {GOLDEN_CHANNEL_TOL} "
            f"(allowed {GOLDEN_MAX_FRACTION:.0%}); see {actual_path} and {diff_path} "
            f"against {golden_path}"
        )
