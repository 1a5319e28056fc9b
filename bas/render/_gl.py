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
import weakref

import numpy as np

from bas.errors import PlatformNameError, RenderBackendError

__all__ = [
    "PLATFORMS",
    "SAMPLE_COUNTS",
    "RenderBackendError",
    "check_samples",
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


#: The sample counts a framebuffer may have: 0 draws without multisampling (aliased lines),
#: 2, 4 or 8 samples per pixel resolved into the picture (docs/rendering.md, "Antialiasing").
SAMPLE_COUNTS = (0, 2, 4, 8)


def check_samples(samples) -> int:
    """``samples`` as an int of :data:`SAMPLE_COUNTS`; ValueError otherwise."""
    if isinstance(samples, bool) or samples not in SAMPLE_COUNTS:
        raise ValueError(f"antialias must be one of {SAMPLE_COUNTS} samples, got {samples!r}")
    return int(samples)


def _colour_renderer_class():
    """pyrender's Renderer with a chosen sample count and a colour-only read-back (imported
    only after the platform)."""
    import pyrender
    from OpenGL import GL

    class ColourRenderer(pyrender.Renderer):
        """pyrender's Renderer drawing into a framebuffer of :attr:`samples` samples a pixel
        (pyrender's own always has 4) and reading colour only.

        With ``samples == 0`` there is one single-sample framebuffer, drawn into and read
        straight back; otherwise the multisampled one is resolved (blit) into the
        single-sample one and that is read. The framebuffers are made again when the size or
        the sample count changes."""

        # what repeat() may give again: "framebuffer" (the last picture is still in it) or
        # None (another read-back ran)
        last_read = None
        samples = 4
        _main_fb_samples = None

        def _configure_main_framebuffer(self):
            dims = (self.viewport_width, self.viewport_height)
            if self._main_fb is not None and (
                dims != self._main_fb_dims or self.samples != self._main_fb_samples
            ):
                self._delete_main_framebuffer()
            if self._main_fb is not None:
                return
            most = int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))
            if self.samples > most:
                raise RenderBackendError(
                    f"antialias={self.samples} samples: this OpenGL "
                    f"({GL.glGetString(GL.GL_RENDERER).decode(errors='replace')}) offers at "
                    f"most {most}; choose one of "
                    f"{tuple(n for n in SAMPLE_COUNTS if n <= most)}"
                )
            self._main_fb, self._main_cb, self._main_db = _framebuffer(*dims, 0)
            if self.samples:
                self._main_fb_ms, self._main_cb_ms, self._main_db_ms = _framebuffer(
                    *dims, self.samples
                )
            else:  # pyrender draws into _main_fb_ms: the same framebuffer
                self._main_fb_ms, self._main_cb_ms, self._main_db_ms = (
                    self._main_fb,
                    self._main_cb,
                    self._main_db,
                )
            self._main_fb_dims = dims
            self._main_fb_samples = self.samples

        def _delete_main_framebuffer(self):
            if self._main_fb is not None:
                fbs = {self._main_fb, self._main_fb_ms} - {None}
                GL.glDeleteFramebuffers(len(fbs), list(fbs))
                rbs = {self._main_cb, self._main_cb_ms, self._main_db, self._main_db_ms} - {None}
                GL.glDeleteRenderbuffers(len(rbs), list(rbs))
            self._main_fb = self._main_cb = self._main_db = None
            self._main_fb_ms = self._main_cb_ms = self._main_db_ms = None
            self._main_fb_dims = (None, None)
            self._main_fb_samples = None

        def _read_main_framebuffer(self, scene, flags):
            width, height = self._main_fb_dims
            if self._main_fb_ms != self._main_fb:
                GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
                GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
                GL.glBlitFramebuffer(
                    0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR
                )
            self.last_read = "framebuffer"  # the picture stays in _main_fb: read_again()
            return self.read_again()

        def read_again(self) -> np.ndarray:
            """The picture in the single-sample framebuffer (the last one drawn and, with
            samples, resolved), row 0 at the top: a new array."""
            width, height = self._main_fb_dims
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
            return _top_down(_read_rgb(width, height))

        # -- the lean forward pass ----------------------------------------------------------
        _lean_programs: dict | None = None  # buf_flags -> (program, uniform locations)
        lean = True  # False: every frame through pyrender's own pass (a test compares them)

        def _forward_pass(self, scene, flags, seg_node_map=None):
            """pyrender's forward pass for what bas draws (FLAT, offscreen, untextured
            opaque materials), without its per-primitive Python: one program bound while it
            serves, the camera's uniforms set once per program, the material's only when they
            change, the blend, polygon and point state set once a frame, node poses read once,
            uniform locations looked up once per program; the same GL calls in the same order
            otherwise, so the same pixels. Anything else goes to pyrender's own pass."""
            nodes = self._lean_nodes(scene, flags)
            if nodes is None:
                return super()._forward_pass(scene, flags, seg_node_map)
            self._configure_forward_pass_viewport(flags)
            GL.glClearColor(*scene.bg_color)
            GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
            (GL.glEnable if self.samples else GL.glDisable)(GL.GL_MULTISAMPLE)
            V, P = self._get_camera_matrices(scene)
            cam_pos = np.ascontiguousarray(np.linalg.inv(V)[:3, 3], dtype=np.float32)
            V = np.ascontiguousarray(V, dtype=np.float32)
            P = np.ascontiguousarray(P, dtype=np.float32)
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFunc(GL.GL_ONE, GL.GL_ZERO)
            GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
            GL.glDisable(GL.GL_PROGRAM_POINT_SIZE)
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glCullFace(GL.GL_BACK)
            culling = True
            bound = None
            material_set = None
            last_material = None
            for pose, primitive in nodes:
                program, where = self._lean_program(primitive, flags)
                if program is not bound:
                    program._bind()
                    bound, material_set = program, None
                    GL.glUniformMatrix4fv(where["V"], 1, GL.GL_TRUE, V)
                    GL.glUniformMatrix4fv(where["P"], 1, GL.GL_TRUE, P)
                    if where["cam_pos"] >= 0:
                        GL.glUniform3fv(where["cam_pos"], 1, cam_pos)
                GL.glUniformMatrix4fv(where["M"], 1, GL.GL_TRUE, pose)
                material = primitive.material
                if material is not last_material or material_set is None:
                    last_material = material
                    values = _material_values(material)
                    if values != material_set:
                        for name, value in zip(_MATERIAL_UNIFORMS, values):
                            if where[name] >= 0:
                                _set_float_uniform(where[name], value)
                        material_set = values
                cull = not material.doubleSided
                if cull != culling:
                    (GL.glEnable if cull else GL.glDisable)(GL.GL_CULL_FACE)
                    culling = cull
                primitive._bind()
                if primitive.indices is not None:
                    GL.glDrawElementsInstanced(
                        primitive.mode,
                        primitive.indices.size,
                        GL.GL_UNSIGNED_INT,
                        ctypes.c_void_p(0),
                        1 if primitive.poses is None else len(primitive.poses),
                    )
                else:
                    GL.glDrawArraysInstanced(
                        primitive.mode,
                        0,
                        len(primitive.positions),
                        1 if primitive.poses is None else len(primitive.poses),
                    )
            GL.glBindVertexArray(0)
            GL.glUseProgram(0)
            return self._read_main_framebuffer(scene, flags)

        def _lean_nodes(self, scene, flags):
            """[(pose (4, 4) float32, primitive)] of the visible mesh nodes in pyrender's
            drawing order, or None when the lean pass does not serve this frame."""
            lean_flags = pyrender.RenderFlags.OFFSCREEN | pyrender.RenderFlags.FLAT
            if not self.lean or flags != lean_flags or scene.main_camera_node is None:
                return None
            cam_loc = scene.get_pose(scene.main_camera_node)[:3, 3]
            keyed = []
            for node in scene.mesh_nodes:
                mesh = node.mesh
                if mesh.is_transparent:
                    return None
                for primitive in mesh.primitives:
                    m = primitive.material
                    if m.tex_flags or m.alphaMode == "BLEND" or m.wireframe:
                        return None
                if not mesh.is_visible:
                    continue
                pose = scene.get_pose(node)
                keyed.append((-float(np.linalg.norm(pose[:3, 3] - cam_loc)), node, pose))
            keyed.sort(key=lambda k: k[0])  # pyrender's order: farthest first (stable)
            pairs = []
            for _, node, pose in keyed:
                pose32 = np.ascontiguousarray(pose, dtype=np.float32)
                pairs += [(pose32, p) for p in node.mesh.primitives]
            return pairs

        def _lean_program(self, primitive, flags):
            if self._lean_programs is None:
                self._lean_programs = {}
                self._lean_keys = weakref.WeakKeyDictionary()  # primitive -> its key
            key = self._lean_keys.get(primitive)
            if key is None:
                key = (primitive.buf_flags, primitive.mode == pyrender.GLTF.POINTS)
                self._lean_keys[primitive] = key
            entry = self._lean_programs.get(key)
            if entry is None or entry[0]._program_id is None:
                program = self._get_primitive_program(
                    primitive, flags, pyrender.constants.ProgramFlags.USE_MATERIAL
                )
                where = {
                    name: GL.glGetUniformLocation(program._program_id, name)
                    for name in ("M", "V", "P", "cam_pos", *_MATERIAL_UNIFORMS)
                }
                entry = self._lean_programs[key] = (program, where)
            return entry

        def forget(self, meshes) -> None:
            """Free the GL buffers of ``meshes`` if they are in this context."""
            for mesh in set(meshes) & self._meshes:
                for primitive in mesh.primitives:
                    primitive.delete()
                self._meshes.discard(mesh)

    return ColourRenderer


_MATERIAL_UNIFORMS = (
    "material.emissive_factor",
    "material.base_color_factor",
    "material.metallic_factor",
    "material.roughness_factor",
)


def _material_values(material) -> tuple:
    """The values of :data:`_MATERIAL_UNIFORMS` for a MetallicRoughnessMaterial, as floats."""
    return (
        tuple(float(x) for x in material.emissiveFactor),
        tuple(float(x) for x in material.baseColorFactor),
        float(material.metallicFactor),
        float(material.roughnessFactor),
    )


def _set_float_uniform(location: int, value) -> None:
    from OpenGL import GL

    if isinstance(value, float):
        GL.glUniform1f(location, value)
    elif len(value) == 3:
        GL.glUniform3f(location, *value)
    else:
        GL.glUniform4f(location, *value)


def _framebuffer(width: int, height: int, samples: int) -> tuple[int, int, int]:
    """A new framebuffer with an RGBA8 colour and a 24-bit depth renderbuffer of ``samples``
    samples a pixel (0: single-sample): (framebuffer, colour, depth) names."""
    from OpenGL import GL

    colour, depth = GL.glGenRenderbuffers(2)
    for rb, fmt in ((colour, GL.GL_RGBA8), (depth, GL.GL_DEPTH_COMPONENT24)):
        GL.glBindRenderbuffer(GL.GL_RENDERBUFFER, rb)
        if samples:
            GL.glRenderbufferStorageMultisample(GL.GL_RENDERBUFFER, samples, fmt, width, height)
        else:
            GL.glRenderbufferStorage(GL.GL_RENDERBUFFER, fmt, width, height)
    fb = GL.glGenFramebuffers(1)
    GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, fb)
    GL.glFramebufferRenderbuffer(
        GL.GL_DRAW_FRAMEBUFFER, GL.GL_COLOR_ATTACHMENT0, GL.GL_RENDERBUFFER, colour
    )
    GL.glFramebufferRenderbuffer(
        GL.GL_DRAW_FRAMEBUFFER, GL.GL_DEPTH_ATTACHMENT, GL.GL_RENDERBUFFER, depth
    )
    return fb, colour, depth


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

    def render(self, scene, width: int, height: int, flags: int, samples: int = 4) -> np.ndarray:
        """Render ``scene`` at ``width`` x ``height`` with ``samples`` samples a pixel (one of
        :data:`SAMPLE_COUNTS`, on EGL and OSMesa alike);
        (height, width, 3) uint8, colour only, row 0 at the top, a new array.

        An EGL context is current to one thread at a time; a render on a thread other than the
        main one (a Dask worker's thread pool) hands the context back when it is done, so the
        next render may come from any thread."""
        return self.draw(scene, width, height, flags, samples)[0]

    def draw(
        self, scene, width: int, height: int, flags: int, samples: int = 4
    ) -> tuple[np.ndarray, int]:
        """:meth:`render`, and the number that names this picture for :meth:`repeat`."""
        with _lock, interrupts_held():
            self._renderer.last_read = None
            self._renderer.samples = samples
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
        drawn in this context since; else None. It is read again from the framebuffer that
        holds it (no copy is kept per frame)."""
        with _lock:
            if serial != self._serial or self._last is None:
                return None
            with interrupts_held():
                self._platform.make_current()
                try:
                    return self._renderer.read_again()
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
