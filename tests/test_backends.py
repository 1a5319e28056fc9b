"""Both OpenGL back ends draw the same pictures: the golden tests again, on OSMesa.

PyOpenGL loads one platform per process, so the golden tests of tests/test_render.py and
tests/test_golden_scenes.py run here once more in a process of their own with
``BAS_GOLDEN_PLATFORM=osmesa``, against the same goldens with the same tolerance. bas draws
into framebuffers of its own on both back ends, so antialiasing works alike on OSMesa.
"""

import ctypes.util
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
GOLDEN_TESTS = ["tests/test_render.py", "tests/test_golden_scenes.py"]


def _collected(extra_env: dict) -> subprocess.CompletedProcess:
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env.update(extra_env)
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-k", "golden"]
        + GOLDEN_TESTS,
        cwd=REPO,
        env=env,
        capture_output=True,
        text=True,
        timeout=1800,
    )


@pytest.mark.slow
def test_the_goldens_hold_on_osmesa():
    if ctypes.util.find_library("OSMesa") is None:
        message = "libOSMesa is missing: `make system-deps` installs it (libosmesa6)"
        if os.environ.get("CI"):
            pytest.fail(message)  # CI installs it: a missing library there is a broken set-up
        pytest.skip(message)
    done = _collected({"BAS_GOLDEN_PLATFORM": "osmesa", "PYOPENGL_PLATFORM": "osmesa"})
    summary = done.stdout.strip().splitlines()[-1] if done.stdout.strip() else ""
    assert done.returncode == 0, done.stdout[-4000:] + done.stderr[-2000:]
    passed = re.search(r"(\d+) passed", summary)
    assert passed and int(passed.group(1)) == 12, summary  # 4 in test_render, 8 scenes
    assert "skipped" not in summary and "failed" not in summary, summary
