"""PyOpenGL's per-call error check, and GL's errors asked once a frame instead.

bas turns PyOpenGL's check after every GL call off when it is the first to import OpenGL and
``PYOPENGL_ERROR_CHECKING`` is not set; an OpenGL imported before keeps its setting, and the
variable turns every call's check back on. Either way a GL error during a frame is raised
(the renderer asks GL once a frame). Each case in a fresh process: PyOpenGL fixes the
setting when its first API module is imported."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

CODE = """
import json
{before}
from render_frames import PERSPECTIVE, make_frame
from bas.render import Renderer
from bas.render._platform import gl_error_checking

r = Renderer(32, 24, antialias=0)
image = r.render(make_frame(), PERSPECTIVE)
from OpenGL import GL

try:
    GL.glEnable(0x7FFF)  # not an enum: GL_INVALID_ENUM, raised here when every call is checked
    at_call = None
except Exception as exc:
    at_call = type(exc).__name__
try:
    r.render(make_frame(shift=0.2), PERSPECTIVE)
    error = None
except Exception as exc:
    error = type(exc).__name__ + ": " + str(exc)
again = r.render(make_frame(), PERSPECTIVE)  # the flag was read: the next frame draws
print(json.dumps({{"checking": gl_error_checking(), "at_call": at_call, "error": error,
                  "same": bool((again == image).all())}}))
"""


def _run(before: str = "", **env_extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_ERROR_CHECKING"}
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "tests")])
    env.update(env_extra)
    done = subprocess.run(
        [sys.executable, "-c", CODE.format(before=before)],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout.strip().splitlines()[-1])


def test_bas_turns_the_per_call_check_off_and_asks_gl_once_a_frame():
    got = _run()
    assert got["checking"] is False and got["at_call"] is None
    # the error flagged before the frame is reported by the frame's one ask, named
    assert got["error"].startswith("RuntimeError: drawing a frame: OpenGL reported GL_INVALID_ENUM")
    assert "PYOPENGL_ERROR_CHECKING=1" in got["error"]
    assert got["same"]


@pytest.mark.parametrize("value", ["1", "true"])
def test_the_variable_turns_every_calls_check_on(value):
    got = _run(PYOPENGL_ERROR_CHECKING=value)
    assert got["checking"] is True
    assert got["at_call"] == "GLError"  # PyOpenGL's own, raised by the call that failed
    assert got["error"] is None and got["same"]  # so the frame after found no error left


def test_an_opengl_imported_before_bas_keeps_its_setting():
    got = _run(before="import OpenGL.GL")  # PyOpenGL's default: every call checked
    assert got["checking"] is True and got["at_call"] == "GLError"
