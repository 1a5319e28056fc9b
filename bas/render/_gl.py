"""The one place that talks to OpenGL platforms: platform choice and the shared offscreen context.

Three problems of headless pyrender are solved here, and only here (docs/rendering.md):

* **Platform choice.** PyOpenGL picks its platform (EGL, OSMesa, GLX) from the environment
  variable ``PYOPENGL_PLATFORM`` when ``OpenGL.platform`` is first imported, and never again.
  :func:`select_platform` turns the renderer's explicit ``platform`` option into that variable
  before the first OpenGL import, and raises :class:`RenderBackendError` if OpenGL was already
  loaded with another platform (or the process already chose the other one).
* **One context per process.** Deleting a pyrender ``OffscreenRenderer`` on EGL calls
  ``eglTerminate`` on the display, which kills every other renderer of the process; creating one
  costs ~100 ms. :func:`shared_context` keeps one context per process, resized per call and
  released at interpreter exit; ``Renderer.close()`` only forgets its own meshes.
* **Colour-only read-back.** pyrender's offscreen path always reads and linearises the depth
  buffer (~3 ms at 640x480 on llvmpipe); the renderer here returns colour only.
* **Ctrl-C during GL calls.** A KeyboardInterrupt raised while ctypes converts the arguments
  of a PyOpenGL call comes out as ``ctypes.ArgumentError``, an ordinary exception that
  PyOpenGL's wrappers may catch: the interrupt was lost (the render went on) or became a
  program error, about one Ctrl-C in fifteen. :func:`interrupts_held` holds a SIGINT that
  arrives during the context's work and raises it when that work is done.

Importing this module does not import OpenGL.
"""

from __future__ import annotations

import atexit
import contextlib
import ctypes
import ctypes.util
import os
import signal
import sys
import threading

import numpy as np

from bas.errors import PlatformNameError, RenderBackendError

__all__ = [
    "PLATFORMS",
    "RenderBackendError",
    "interrupts_held",
    "resolve_platform",
    "select_platform",
    "shared_context",
]

PLATFORMS = ("egl", "osmesa")

_lock = threading.RLock()
_chosen_platform: str | None = None
_context: _SharedContext | None = None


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
        _chosen_platform = platform
        return platform


def _colour_renderer_class():
    """pyrender's Renderer with a colour-only read-back (imported only after the platform)."""
    import pyrender
    from OpenGL import GL

    class ColourRenderer(pyrender.Renderer):
        last_read = None  # the last colour read back, bottom row first (see draw/repeat)

        def _read_main_framebuffer(self, scene, flags):
            width, height = self._main_fb_dims
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
            GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
            GL.glBlitFramebuffer(
                0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR
            )
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
            self.last_read = _read_rgb(width, height)
            return _top_down(self.last_read)

        def forget(self, meshes) -> None:
            """Free the GL buffers of ``meshes`` if they are in this context."""
            for mesh in set(meshes) & self._meshes:
                for primitive in mesh.primitives:
                    primitive.delete()
                self._meshes.discard(mesh)

    return ColourRenderer


def _read_rgb(width: int, height: int) -> np.ndarray:
    """The bound read framebuffer's colour, (height, width, 3) uint8 in GL's row order (the
    bottom row first): a new array."""
    from OpenGL import GL

    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)  # rows of odd widths are not 4-byte padded
    # Reading into our own array skips PyOpenGL's bytes round trip (~1.5 ms at 640x480).
    image = np.empty((height, width, 3), dtype=np.uint8)
    GL.glReadPixels(0, 0, width, height, GL.GL_RGB, GL.GL_UNSIGNED_BYTE, image)
    return image


def _top_down(bottom_up: np.ndarray) -> np.ndarray:
    """A new array with row 0 at the top (GL's origin is the bottom-left corner)."""
    return np.ascontiguousarray(bottom_up[::-1])


class _SharedContext:
    """One offscreen GL context and pyrender renderer for the whole process."""

    def __init__(self, platform: str, width: int, height: int) -> None:
        self.platform_name = platform
        self._renderer_class = _colour_renderer_class()
        self._platform = None
        self._renderer = None
        self._serial = 0  # renders so far: names the picture last read back
        self._last = None  # that picture (bottom row first), for repeat()
        self._create(width, height)

    def _create(self, width: int, height: int) -> None:
        if self.platform_name == "egl":
            from pyrender.platforms import egl

            device_id = int(os.environ.get("EGL_DEVICE_ID", "0"))
            try:
                device = egl.get_device_by_index(device_id)
                platform = egl.EGLPlatform(width, height, device=device)
                platform.init_context()
            except (AssertionError, RuntimeError, ValueError, OSError) as exc:
                raise RenderBackendError(
                    f"could not create an EGL context on device {device_id} "
                    f"(EGL_DEVICE_ID): {exc!r}; is libEGL (Mesa or a GPU driver) installed?"
                ) from exc
        else:
            from pyrender.platforms.osmesa import OSMesaPlatform

            platform = OSMesaPlatform(width, height)
            try:
                platform.init_context()
            except Exception as exc:  # PyOpenGL raises several kinds here
                raise RenderBackendError(f"could not create an OSMesa context: {exc!r}") from exc
        platform.make_current()
        self._platform = platform
        self._renderer = self._renderer_class(width, height)

    def render(self, scene, width: int, height: int, flags: int) -> np.ndarray:
        """Render ``scene`` at ``width`` x ``height``; (height, width, 3) uint8, colour only,
        row 0 at the top, a new array.

        An EGL context is current to one thread at a time; a render on a thread other than the
        main one (a Dask worker's thread pool) hands the context back when it is done, so the
        next render may come from any thread."""
        return self.draw(scene, width, height, flags)[0]

    def draw(self, scene, width: int, height: int, flags: int) -> tuple[np.ndarray, int]:
        """:meth:`render`, and the number that names this picture for :meth:`repeat`."""
        with _lock, interrupts_held():
            self._renderer.last_read = None
            try:
                image = self._render(scene, width, height, flags)
            finally:
                if threading.current_thread() is not threading.main_thread():
                    self._release_current()
            self._serial += 1
            # kept for repeat(); None when another read-back ran (a benchmark swaps pyrender's
            # own in: colour and depth)
            self._last = self._renderer.last_read
            return image, self._serial

    def repeat(self, serial: int) -> np.ndarray | None:
        """The picture :meth:`draw` named ``serial`` again (a new array), if nothing was
        drawn in this context since; else None."""
        with _lock:
            if serial != self._serial or self._last is None:
                return None
            return _top_down(self._last)

    def _release_current(self) -> None:
        display = getattr(self._platform, "_egl_display", None)
        if display is not None:  # pyrender's EGLPlatform.make_uncurrent() does nothing
            from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglMakeCurrent

            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)

    def _render(self, scene, width: int, height: int, flags: int) -> np.ndarray:
        import pyrender

        self._platform.make_current()
        if self._platform.supports_framebuffers():
            self._renderer.viewport_width, self._renderer.viewport_height = width, height
            return self._renderer.render(scene, flags | pyrender.RenderFlags.OFFSCREEN)
        # OSMesa draws into a fixed-size client buffer: a new size needs a new context.
        if (self._platform.viewport_width, self._platform.viewport_height) != (width, height):
            self._destroy()
            self._create(width, height)
        self._renderer.render(scene, flags)
        from OpenGL import GL

        GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, 0)
        GL.glReadBuffer(GL.GL_FRONT)
        self._renderer.last_read = _read_rgb(width, height)
        return _top_down(self._renderer.last_read)

    def forget(self, meshes) -> None:
        """Free the GL buffers of ``meshes`` (a closing renderer's scene)."""
        with _lock, interrupts_held():
            if self._renderer is not None:
                self._platform.make_current()
                try:
                    self._renderer.forget(meshes)
                finally:
                    if threading.current_thread() is not threading.main_thread():
                        self._release_current()

    def _destroy(self) -> None:
        if self._renderer is not None:
            self._platform.make_current()
            self._renderer.delete()
            self._platform.delete_context()
        self._renderer = None
        self._platform = None


def shared_context(platform: str | None, width: int, height: int) -> _SharedContext:
    """The process's offscreen context, created on first use with ``platform``.

    Raises
    ------
    RenderBackendError
        As :func:`select_platform`, or if no context can be created.
    """
    global _context
    platform = select_platform(platform)
    with _lock, interrupts_held():
        if _context is None:
            try:
                _context = _SharedContext(platform, width, height)
            except RenderBackendError:
                raise
            except Exception as exc:  # no GL library, a broken driver: the machine's failure
                raise RenderBackendError(
                    f"cannot load OpenGL for platform={platform!r}: {type(exc).__name__}: {exc}"
                ) from exc
            if threading.current_thread() is not threading.main_thread():
                _context._release_current()  # so that any thread may render next
        return _context


@atexit.register
def _release_at_exit() -> None:
    global _context
    with _lock:
        if _context is not None:
            try:
                _context._destroy()
            except Exception:  # the interpreter is going away; nothing left to report to
                pass
            _context = None
