"""Golden images of a small scene through the whole pipeline (scene file -> session ->
renderer -> PNG), in both styles and both projections. See golden_compare.py for the
tolerance and how to regenerate."""

from pathlib import Path

import numpy as np
import pytest
from golden_compare import GOLDEN_PLATFORM, compare_with_golden
from PIL import Image

from bas.pipeline import RenderOptions, render_scene
from bas.scene import load_scene

SCENE = Path(__file__).parent / "scenes" / "golden_room.yaml"


@pytest.mark.parametrize("antialias", [4, 0])
@pytest.mark.parametrize("camera", ["perspective", "parallel"])
@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_scene_golden(style, camera, antialias, tmp_path):
    """Both sample counts against their own goldens (``_aa0``: no multisampling); the goldens
    of 4 samples, the default, keep their old names."""
    scene = load_scene(SCENE)
    out = tmp_path / "frames"
    render_scene(
        scene,
        RenderOptions(
            out=out,
            style=style,
            camera=camera,
            size=(160, 120),
            antialias=antialias,
            frames=slice(15, 16),
            platform=GOLDEN_PLATFORM,
        ),
    )
    image = np.asarray(Image.open(out / "frame_00015.png").convert("RGB"))
    assert image.shape == (120, 160, 3)
    suffix = "" if antialias == 4 else f"_aa{antialias}"
    compare_with_golden(image, f"scene_{style}_{camera}{suffix}", tmp_path)
