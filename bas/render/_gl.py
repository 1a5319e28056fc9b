"""The process's one offscreen context: a platform (``_platform``) and a ColourRenderer
(``_colour``) shared by every Renderer.

Deleting a pyrender ``OffscreenRenderer`` on EGL calls ``eglTerminate`` on the display, which
kills every other renderer of the process; creating one costs ~100 ms. :func:`shared_context`
keeps one context per process, resized per call and released at interpreter exit;
``Renderer.close()`` only forgets its own meshes. The platform choice and the Ctrl-C guard
live in :mod:`bas.render._platform`, the sample count, the colour-only read-back and the lean
forward pass in :mod:`bas.render._colour`; their names are re-exported here.

Importing this module does not import OpenGL.
"""

from __future__ import annotations

import atexit
import os
import threading

import numpy as np

from bas.render._colour import SAMPLE_COUNTS, check_samples, colour_renderer_class
from bas.render._passes import check_out
from bas.render._platform import (
    PLATFORMS,
    RenderBackendError,
    _lock,
    check_frame_errors,
    interrupts_held,
    resolve_platform,
    select_platform,
)

__all__ = [
    "PLATFORMS",
    "SAMPLE_COUNTS",
    "RenderBackendError",
    "check_out",
    "check_samples",
    "interrupts_held",
    "resolve_platform",
    "select_platform",
    "shared_context",
]

_context: _SharedContext | None = None


class _SharedContext:
    """One offscreen GL context and pyrender renderer for the whole process."""

    def __init__(self, platform: str, width: int, height: int) -> None:
        self.platform_name = platform
        self._renderer_class = colour_renderer_class()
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

            class _OSMesaWithFramebuffers(OSMesaPlatform):
                """Mesa's OSMesa contexts (OpenGL 3.3 core) have framebuffer objects: bas draws
                into its own there, as on EGL, so the sample count and the picture are the
                same on both back ends (pyrender assumes OSMesa draws into its client buffer
                only, without multisampling)."""

                def supports_framebuffers(self):
                    return True

            platform = _OSMesaWithFramebuffers(width, height)
            try:
                platform.init_context()
            except Exception as exc:  # PyOpenGL raises several kinds here
                raise RenderBackendError(f"could not create an OSMesa context: {exc!r}") from exc
        platform.make_current()
        self._platform = platform
        self._renderer = self._renderer_class(width, height)

    def render(
        self, scene, width: int, height: int, flags: int, samples: int = 4, out=None
    ) -> np.ndarray:
        """Render ``scene`` at ``width`` x ``height`` with ``samples`` samples a pixel (one of
        :data:`SAMPLE_COUNTS`, on EGL and OSMesa alike);
        (height, width, 3) uint8, colour only, row 0 at the top: ``out`` (a writable RGB or RGBA
        C-contiguous array of that shape) filled, or a new array.

        An EGL context is current to one thread at a time; a render on a thread other than the
        main one (a Dask worker's thread pool) hands the context back when it is done, so the
        next render may come from any thread."""
        return self.draw(scene, width, height, flags, samples, out)[0]

    def draw(
        self, scene, width: int, height: int, flags: int, samples: int = 4, out=None
    ) -> tuple[np.ndarray, int]:
        """:meth:`render`, and the number that names this picture for :meth:`repeat`."""
        if out is not None:
            check_out(out, width, height)
        with _lock, interrupts_held():
            self._renderer.last_read = None
            self._renderer.samples = samples
            self._renderer.out = out
            try:
                image = self._render(scene, width, height, flags)
                # one ask a frame: PyOpenGL's check after every call is off (_platform)
                check_frame_errors("drawing a frame")
            finally:
                self._renderer.out = None
                if threading.current_thread() is not threading.main_thread():
                    self._release_current()
            self._serial += 1
            # kept for repeat(); None when another read-back ran (a benchmark swaps pyrender's
            # own in: colour and depth)
            self._last = self._renderer.last_read
            return image, self._serial

    def repeat(self, serial: int, out=None) -> np.ndarray | None:
        """The picture :meth:`draw` named ``serial`` again (in ``out``, or a new array), if
        nothing was drawn in this context since; else None. It is read again from the
        framebuffer that holds it (no copy is kept per frame)."""
        with _lock:
            if serial != self._serial or self._last is None:
                return None
            with interrupts_held():
                self._platform.make_current()
                try:
                    image = self._renderer.read_again(out)
                    check_frame_errors("reading a frame back")
                    return image
                finally:
                    if threading.current_thread() is not threading.main_thread():
                        self._release_current()

    def _release_current(self) -> None:
        display = getattr(self._platform, "_egl_display", None)
        if display is not None:  # pyrender's EGLPlatform.make_uncurrent() does nothing
            from OpenGL.EGL import EGL_NO_CONTEXT, EGL_NO_SURFACE, eglMakeCurrent

            eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT)

    def _render(self, scene, width: int, height: int, flags: int) -> np.ndarray:
        import pyrender

        # both back ends draw into the renderer's own framebuffers (EGL, and OSMesa through
        # _OSMesaWithFramebuffers), resized with the viewport
        self._platform.make_current()
        self._renderer.viewport_width, self._renderer.viewport_height = width, height
        return self._renderer.render(scene, flags | pyrender.RenderFlags.OFFSCREEN)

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
