"""The renderer's back ends and process-level behaviour: its argument checks, a renderer made
on one thread rendering on another, OpenGL already imported with another platform, OSMesa
present or missing (these three in fresh processes: PyOpenGL loads one platform per process),
and a Ctrl-C during GL work held until the block ends. The goldens on OSMesa:
tests/test_backends.py."""

from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

from bas.render import Renderer

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(width=0, height=10), "width"),
        (dict(width=10, height=2.5), "height"),
        (dict(width=10, height=10, style="toon"), "style"),
        (dict(width=10, height=10, background=(1, 1)), "background"),
        (dict(width=10, height=10, background=(0, 0, 300)), "background"),
        (dict(width=10, height=10, platform="glx"), "platform"),
        (dict(width=10, height=10, floor=(1, 1, 0, 2)), "floor"),
    ],
)
def test_renderer_validation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Renderer(**kwargs)


def test_renderer_made_on_one_thread_renders_on_another():
    # An EGL context is current to one thread at a time: one created on a worker thread that
    # never renders there must not stay bound to it (a fresh process: the context is made once)
    script = """
import threading
from bas.camera import default_camera
from bas.render import Renderer
from bas.state import FrameState
made = []
t = threading.Thread(target=lambda: made.append(Renderer(32, 24)))
t.start(); t.join()
out = []
t = threading.Thread(target=lambda: out.append(made[0].render(FrameState(0, 25),
                                                default_camera((-5, -5, 5, 5)))))
t.start(); t.join()
print(out[0].shape)
"""
    r = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert r.returncode == 0 and r.stdout.strip() == "(24, 32, 3)", r.stderr[-2000:]


def _run_python(code: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("PYOPENGL_PLATFORM", None)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "tests")])
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )


@pytest.mark.parametrize("imported, wanted", [("glx", "egl"), ("osmesa", "egl"), ("egl", "osmesa")])
def test_opengl_imported_with_another_platform_renders_or_is_refused_by_name(imported, wanted):
    """OpenGL imported first under PYOPENGL_PLATFORM=imported, then a Renderer asks for
    ``wanted``: if the platform PyOpenGL loaded can serve ``wanted`` (PyOpenGL 4's one Linux
    platform serves EGL for the 'glx' key too) a frame is drawn; otherwise one clear refusal
    that names the loaded platform and how to choose before starting Python. Asserted on what
    the loaded platform can do, so it holds on PyOpenGL 3.1.x (one class per platform) and 4.x."""
    api = {"egl": "EGL", "osmesa": "OSMesa"}[wanted]
    code = (
        f"import os; os.environ['PYOPENGL_PLATFORM'] = {imported!r}\n"
        "import OpenGL.platform as P\n"
        "try:\n"
        f"    serves = getattr(P.PLATFORM, {api!r}, None) is not None\n"
        "except OSError:\n    serves = False\n"
        "print('LOADED', type(P.PLATFORM).__name__, 'SERVES', serves)\n"
        "from bas.render import Renderer, RenderBackendError\n"
        "from render_frames import make_frame, PERSPECTIVE\n"
        f"try:\n    r = Renderer(32, 24, platform={wanted!r})\n"
        "except RenderBackendError as e:\n    print('REFUSED', e)\n"
        "else:\n    print('RENDERED', r.render(make_frame(), PERSPECTIVE).shape)\n"
    )
    done = _run_python(code)
    out = done.stdout
    assert done.returncode == 0 and "LOADED" in out, out + done.stderr
    loaded_class = out.split("LOADED ", 1)[1].split()[0]
    if "SERVES True" in out:
        assert "RENDERED (24, 32, 3)" in out, out + done.stderr
    else:
        name = loaded_class.removesuffix("Platform").lower()
        assert (
            f"REFUSED OpenGL was already imported with the {name!r} platform, so "
            f"platform={wanted!r} cannot be used in this process"
        ) in out, out + done.stderr
        assert f"PYOPENGL_PLATFORM={wanted}" in out


def test_osmesa_renders_where_libosmesa_is_and_says_what_is_missing_elsewhere():
    """With libOSMesa (``make system-deps`` installs it) OSMesa must draw; without it the
    refusal names the library and the package. The missing case is made by hiding the
    library from the loader: the check looks it up by name, as PyOpenGL does."""
    code = (
        "import sys, ctypes, ctypes.util\n"
        "if sys.argv[1] == 'hide':\n"
        "    ctypes.util.find_library = lambda name: None\n"
        "    real = ctypes.CDLL.__init__\n"
        "    def cdll(self, name, *a, **k):\n"
        "        if name and 'OSMesa' in str(name):\n"
        "            raise OSError(name + ': cannot open shared object file')\n"
        "        real(self, name, *a, **k)\n"
        "    ctypes.CDLL.__init__ = cdll\n"
        "from bas.render import Renderer, RenderBackendError\n"
        "from render_frames import make_frame, PERSPECTIVE\n"
        "try:\n    r = Renderer(32, 24, platform='osmesa')\n"
        "except RenderBackendError as e:\n    print('MISSING', e)\n"
        "else:\n    print('RENDERED', r.render(make_frame(), PERSPECTIVE).shape)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "tests")])
    hidden = subprocess.run(
        [sys.executable, "-c", code, "hide"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )
    assert "MISSING platform='osmesa' needs the system library libOSMesa" in hidden.stdout, (
        hidden.stdout + hidden.stderr
    )
    assert "apt-get install libosmesa6" in hidden.stdout
    if ctypes.util.find_library("OSMesa") is None and not os.environ.get("CI"):
        pytest.skip("libOSMesa is not installed here (`make system-deps`)")
    done = subprocess.run(
        [sys.executable, "-c", code, "keep"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )
    assert "RENDERED (24, 32, 3)" in done.stdout, done.stdout + done.stderr


def test_a_ctrl_c_during_gl_work_is_held_until_the_block_ends():
    # a SIGINT inside the block would surface from a ctypes argument conversion as
    # ctypes.ArgumentError (and be lost); held, it is raised as KeyboardInterrupt after it
    import signal
    import threading

    from bas.render._gl import interrupts_held

    # Python's own handler, whatever this process was started with (a shell starts a
    # background job with SIGINT ignored, and then there is nothing to hold)
    started_with = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        before = signal.getsignal(signal.SIGINT)
        ran_on = []
        with pytest.raises(KeyboardInterrupt):
            with interrupts_held():
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):  # Python runs the handler at one of these
                    ran_on.append(1)
                assert len(ran_on) == 1000  # not interrupted inside
        assert signal.getsignal(signal.SIGINT) is before
        with interrupts_held():  # nothing pending: nothing raised
            pass

        def off_main():  # handlers belong to the main thread: off it, the block just runs
            with interrupts_held():
                ran_on.append(threading.current_thread().name)

        t = threading.Thread(target=off_main, name="worker")
        t.start()
        t.join()
        assert ran_on[-1] == "worker" and signal.getsignal(signal.SIGINT) is before
    finally:
        signal.signal(signal.SIGINT, started_with)
