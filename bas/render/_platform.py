"""Which OpenGL platform the process renders with, and Ctrl-C held during GL work.

* **Platform choice.** PyOpenGL picks its platform (EGL, OSMesa, GLX) from the environment
  variable ``PYOPENGL_PLATFORM`` when ``OpenGL.platform`` is first imported, and never again.
  :func:`select_platform` turns the renderer's explicit ``platform`` option into that variable
  before the first OpenGL import, and raises :class:`RenderBackendError` if OpenGL was already
  loaded with another platform (or the process already chose the other one).
* **PyOpenGL's error check.** PyOpenGL checks for a GL error after every call it makes (a
  Python wrapper and a ``glGetError`` a call); bas's frames make a few dozen calls.
  :func:`select_platform` turns that per-call check off for the process when it is the first
  to import OpenGL and ``PYOPENGL_ERROR_CHECKING`` is not set (set it to 1 to have every
  call checked, for debugging); the renderer then asks for GL's error once a frame
  (:func:`check_frame_errors`). An OpenGL that something else imported first keeps its
  setting (docs/rendering.md, "Cost model", 11).
* **Ctrl-C during GL calls.** A KeyboardInterrupt raised while ctypes converts the arguments
  of a PyOpenGL call comes out as ``ctypes.ArgumentError``, an ordinary exception that
  PyOpenGL's wrappers may catch: the interrupt was lost (the render went on) or became a
  program error, about one Ctrl-C in fifteen. :func:`interrupts_held` holds a SIGINT that
  arrives during the context's work and raises it when that work is done.
* **Ctrl-C between threads.** ``queue.Queue`` and ``threading.Condition`` are Python code
  that a KeyboardInterrupt raised at the wrong bytecode leaves broken (a lock kept taken: the
  next put waits forever). :func:`handed_over` and :func:`taken`, the render loop's side of
  its queues (the PNG writer's thread, the simulation's), hold SIGINT inside the queue's code.

Importing this module does not import OpenGL (docs/rendering.md, "Platforms").
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import os
import queue
import signal
import sys
import threading

from bas.errors import PlatformNameError, RenderBackendError

__all__ = [
    "PLATFORMS",
    "RenderBackendError",
    "ERROR_CHECKING_VARIABLE",
    "check_frame_errors",
    "gl_error_checking",
    "handed_over",
    "interrupts_held",
    "resolve_platform",
    "taken",
    "select_platform",
]

PLATFORMS = ("egl", "osmesa")

_lock = threading.RLock()
_chosen_platform: str | None = None


@contextlib.contextmanager
def interrupts_held():
    """Hold a SIGINT (Ctrl-C) that arrives inside the block; on leaving it, hand the signal to
    the handler that was there (Python's raises KeyboardInterrupt), outside any GL call.

    Only in the main thread (where Python runs signal handlers) and only over a Python
    handler; otherwise (a worker thread, SIGINT ignored or default) the block just runs. A
    block of GL calls is one frame's drawing: a Ctrl-C waits for it, a few milliseconds."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.getsignal(signal.SIGINT)
    if not callable(previous):
        yield
        return
    held = []
    signal.signal(signal.SIGINT, lambda signum, frame: held.append(frame))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        if held:
            previous(signal.SIGINT, held[-1])


def handed_over(q: queue.Queue, item, timeout: float = 0.1) -> bool:
    """Put ``item`` into ``q`` if it has room within ``timeout`` seconds; whether it did.

    SIGINT is held while ``queue.Queue.put`` runs (:func:`interrupts_held`) and a Ctrl-C
    meanwhile is raised as the call returns. The queue's code and ``threading.Condition``'s
    are Python and not safe against an exception raised at any bytecode: a KeyboardInterrupt
    raised just after ``Condition.__enter__`` took the queue's lock leaves it taken (the next
    ``put``, an abort's, waits forever: the hang of ``bas-render``'s interrupted renders,
    tests/test_render_interrupts.py), one raised in ``Condition.wait`` before it took the
    lock back releases it twice ("release unlocked lock"). The timeout bounds how long a
    Ctrl-C waits."""
    with interrupts_held():
        try:
            q.put(item, timeout=timeout)
            return True
        except queue.Full:
            return False


def taken(q: queue.Queue, timeout: float = 0.1, empty=None):
    """The next item of ``q`` if one comes within ``timeout`` seconds, else ``empty``: the
    reading side of :func:`handed_over`, with SIGINT held the same way."""
    with interrupts_held():
        try:
            return q.get(timeout=timeout)
        except queue.Empty:
            return empty


def resolve_platform(platform: str | None) -> str:
    """The platform to use: ``platform`` if given; else the one this process already renders
    with; else ``$PYOPENGL_PLATFORM``; else ``"egl"``.

    Raises
    ------
    ValueError
        If the result is not one of :data:`PLATFORMS`.
    """
    source = "platform"
    if platform is None and _chosen_platform is not None:
        return _chosen_platform
    if platform is None:
        platform, source = os.environ.get("PYOPENGL_PLATFORM", "egl"), "$PYOPENGL_PLATFORM"
    platform = str(platform).lower()
    if platform not in PLATFORMS:
        raise PlatformNameError(
            f"{source} must be one of {PLATFORMS} for headless rendering, got {platform!r}"
        )
    return platform


def _loaded_opengl_platform() -> tuple[str, frozenset[str]] | None:
    """The platform PyOpenGL already loaded, or None: its name as PyOpenGL's platform class
    gives it ("egl", "osmesa", "glx", "linux", ...) and which of :data:`PLATFORMS` it serves.

    What it serves is read off what it can do, not off its name: PyOpenGL 3.1 loads one class
    per platform (``EGLPlatform``, ``GLXPlatform``, ``OSMesaPlatform``), PyOpenGL 4 one
    ``LinuxPlatform`` for the ``egl``, ``glx`` and ``linux`` keys alike, which serves EGL."""
    module = sys.modules.get("OpenGL.platform")
    loaded = getattr(module, "PLATFORM", None) if module is not None else None
    if loaded is None:
        return None
    name = type(loaded).__name__.removesuffix("Platform").lower() or "unknown"
    serves = set()
    for wanted, api in (("egl", "EGL"), ("osmesa", "OSMesa")):
        try:
            if getattr(loaded, api, None) is not None:
                serves.add(wanted)
        except (AttributeError, OSError):
            pass
    return name, frozenset(serves)


def _check_osmesa_library() -> None:
    names = [ctypes.util.find_library("OSMesa"), "libOSMesa.so.8", "libOSMesa.so.6", "libOSMesa.so"]
    for name in names:
        if not name:
            continue
        try:
            ctypes.CDLL(name)
            return
        except OSError:
            continue
    raise RenderBackendError(
        "platform='osmesa' needs the system library libOSMesa, which was not found "
        "(Debian/Ubuntu: apt-get install libosmesa6; or use platform='egl')"
    )


def select_platform(platform: str | None) -> str:
    """Fix the process's OpenGL platform before OpenGL is imported; return its name.

    Call this before importing ``OpenGL`` or ``pyrender``. Calling it again with the same
    platform is free.

    Raises
    ------
    ValueError
        For a platform name other than :data:`PLATFORMS`.
    RenderBackendError
        If the process already uses another platform (chosen here, or loaded by an earlier
        ``import OpenGL.GL`` under another ``PYOPENGL_PLATFORM``), or if OSMesa is asked for and
        libOSMesa is missing.
    """
    global _chosen_platform
    platform = resolve_platform(platform)
    with _lock:
        if _chosen_platform is not None:
            if platform != _chosen_platform:
                raise RenderBackendError(
                    f"this process already renders with platform={_chosen_platform!r}; "
                    f"platform={platform!r} needs a new process (PyOpenGL loads one platform "
                    "per process)"
                )
            return platform
        loaded = _loaded_opengl_platform()
        if loaded is not None and platform not in loaded[1]:
            raise RenderBackendError(
                f"OpenGL was already imported with the {loaded[0]!r} platform, so "
                f"platform={platform!r} cannot be used in this process; create the Renderer "
                f"before anything imports OpenGL, or set PYOPENGL_PLATFORM={platform} before "
                "starting Python"
            )
        if platform == "osmesa":
            _check_osmesa_library()
        os.environ["PYOPENGL_PLATFORM"] = platform
        _settle_error_checking()
        _chosen_platform = platform
        return platform


#: PyOpenGL's own environment variable for its per-call error check: "1" (or "true") checks
#: every call, anything else none; unset, bas turns the check off when it imports OpenGL
#: first (:func:`select_platform`).
ERROR_CHECKING_VARIABLE = "PYOPENGL_ERROR_CHECKING"


def _settle_error_checking() -> None:
    """Turn PyOpenGL's per-call error check off, if OpenGL's flags are not read yet (nothing
    imported ``OpenGL.GL`` or another API module: PyOpenGL reads ``OpenGL.ERROR_CHECKING``
    once, into ``OpenGL._configflags``, and builds its wrappers by it) and
    :data:`ERROR_CHECKING_VARIABLE` is not set. Imports only the ``OpenGL`` package (its
    flags), no GL."""
    if "OpenGL._configflags" in sys.modules or ERROR_CHECKING_VARIABLE in os.environ:
        return
    import OpenGL

    OpenGL.ERROR_CHECKING = False


def gl_error_checking() -> bool | None:
    """Whether PyOpenGL checks every GL call for an error in this process: its setting once
    an OpenGL API module was imported, None before (nothing is fixed yet)."""
    flags = sys.modules.get("OpenGL._configflags")
    return None if flags is None else bool(flags.ERROR_CHECKING)


#: GL's error codes by name (GL_NO_ERROR is 0).
_GL_ERRORS = {
    0x0500: "GL_INVALID_ENUM",
    0x0501: "GL_INVALID_VALUE",
    0x0502: "GL_INVALID_OPERATION",
    0x0503: "GL_STACK_OVERFLOW",
    0x0504: "GL_STACK_UNDERFLOW",
    0x0505: "GL_OUT_OF_MEMORY",
    0x0506: "GL_INVALID_FRAMEBUFFER_OPERATION",
}


def check_frame_errors(what: str) -> None:
    """Raise if GL flagged an error since the last ask (GL keeps the first error flagged
    until ``glGetError`` reads it): one call a frame instead of PyOpenGL's check after every
    call. ``what`` names the work, for the message.

    Raises
    ------
    RenderBackendError
        GL_OUT_OF_MEMORY (the machine).
    RuntimeError
        Any other error (a program error): the message says how to find the call
        (:data:`ERROR_CHECKING_VARIABLE`)."""
    from OpenGL import GL

    codes = []
    while len(codes) < 8:  # a context may keep one flag per kind of error
        code = int(GL.glGetError())
        if code == 0:
            break
        codes.append(code)
    if not codes:
        return
    names = ", ".join(_GL_ERRORS.get(c, hex(c)) for c in codes)
    if 0x0505 in codes:
        raise RenderBackendError(f"{what}: OpenGL ran out of memory ({names})")
    raise RuntimeError(
        f"{what}: OpenGL reported {names}; run with {ERROR_CHECKING_VARIABLE}=1 to have the "
        "call that failed raise it"
    )
