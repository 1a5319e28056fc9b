"""The pieces of :class:`bas.render._colour.ColourRenderer`'s lean pass that need no renderer:
the kept plan of a pass (:class:`_Plan`, :func:`_plan_key`), the merged buffer of neighbouring
static primitives (:class:`_MergedBuffer`), material uniforms, the framebuffers of a sample
count and the colour read-back (:func:`check_out`, :func:`_read_top_down`).

Moved out of ``_colour.py`` as they were (it had grown past 600 lines). Importing this module
does not import OpenGL (docs/rendering.md, "Cost model").
"""

from __future__ import annotations

import ctypes
import weakref

import numpy as np

_IDENTITY = np.eye(4, dtype=np.float32)


def _floats(a: np.ndarray):
    """A ctypes pointer to the data of ``a``, a C-contiguous float32 array (it keeps ``a``
    alive), for PyOpenGL's raw entry points: passed on as it is, where its wrappers convert a
    numpy array at every call (~29 us a matrix uniform against ~4)."""
    return np.ascontiguousarray(a, dtype=np.float32).ctypes.data_as(ctypes.POINTER(ctypes.c_float))


class _Plan:
    """What one lean pass drew, to draw again while ``key`` holds (``ColourRenderer``'s
    ``render``): the clear colour, the camera's uniforms (V, P (4, 4) float32 row by row,
    cam_pos (3,), as :func:`_floats` pointers), the steps ``(program, uniform locations,
    model matrix (a :func:`_floats` pointer), material values, cull, merged run or None,
    primitive, the model matrix's bytes)`` in drawing order, and the camera's (znear,
    zfar). ``camera_key`` is the bytes of V, P and cam_pos: a program that holds them is not
    given them again."""

    __slots__ = ("key", "background", "V", "P", "cam_pos", "steps", "depth_range", "camera_key")

    def __init__(self, key, background, V, P, cam_pos, steps, depth_range) -> None:
        self.key, self.background = key, background
        self.V, self.P, self.cam_pos = _floats(V), _floats(P), _floats(cam_pos)
        self.camera_key = V.tobytes() + P.tobytes() + cam_pos.tobytes()
        self.steps, self.depth_range = steps, depth_range


def _plan_key(renderer, scene, flags) -> tuple:
    """What a kept plan depends on besides the per-frame vertices: the scene (compared by
    identity; held, so that its id is not another's) and its ``bas_version`` (None: a scene
    that does not count its changes, never kept), the flags, the viewport, the sample count
    and the merge switch."""
    return (
        scene,
        getattr(scene, "bas_version", None),
        int(flags),
        renderer.viewport_width,
        renderer.viewport_height,
        renderer.samples,
        renderer.merge,
    )


_FLOAT = 4  # bytes
_MERGED_WIDTH = 3 + 4 + 16  # floats per merged vertex: position, RGBA, the node's pose


def _world_pose(scene, node) -> np.ndarray:
    """``scene.get_pose(node)``: (4, 4) float64, a new array. A node straight under the
    scene's root (every node bas makes) is its own matrix; pyrender's ``get_pose`` multiplies
    it by the identity, the same values at ~4x the cost."""
    path = scene._path_cache.get(node)
    if path is not None and len(path) == 2:
        return node.matrix  # a copy
    return scene.get_pose(node)


_MERGEABLE = weakref.WeakKeyDictionary()  # primitive -> _mergeable's answer


def _mergeable(primitive) -> bool:
    """Whether ``primitive`` may be drawn from the merged buffer: non-indexed lines or
    triangles with positions and colours only, one instance, and not rewritten every frame
    (the cast's ``per_frame``). Asked once per primitive (what it answers from does not
    change in bas's primitives)."""
    answer = _MERGEABLE.get(primitive)
    if answer is None:
        answer = _MERGEABLE[primitive] = _is_mergeable(primitive)
    return answer


def _is_mergeable(primitive) -> bool:
    from pyrender.constants import GLTF, BufFlags

    return (
        primitive.indices is None
        and primitive.poses is None
        and primitive.buf_flags == BufFlags.POSITION | BufFlags.COLOR_0
        and primitive.mode in (GLTF.LINES, GLTF.TRIANGLES)
        and not getattr(primitive, "per_frame", False)
    )


def _same_draw(a, b) -> bool:
    """Whether two mergeable primitives draw with the same program and state."""
    return a.mode == b.mode and a.material is b.material


class _Run:
    """A run of merged primitives: vertices ``first`` to ``first + count`` of the merged
    buffer, drawn as ``primitive`` (the first of them) with the identity model matrix."""

    __slots__ = ("first", "count", "primitive")

    def __init__(self, first: int, count: int, primitive) -> None:
        self.first, self.count, self.primitive = first, count, primitive


class _MergedBuffer:
    """One vertex buffer holding runs of static primitives in drawing order, each vertex
    with its node's pose as pyrender's per-instance model matrix (``inst_m``, here per
    vertex). Drawn with the model matrix uniform ``M`` the identity, the vertex shader's
    ``P * V * M * inst_m * position`` is, to the bit, what one draw call per node with ``M``
    its pose and ``inst_m`` the identity gives (a product with the identity is exact), so the
    pixels are the same. Written again only when the runs hold other primitives, poses or
    vertices (a primitive's ``version``) than it holds."""

    def __init__(self) -> None:
        from OpenGL import GL

        self.vao = GL.glGenVertexArrays(1)
        self.vbo = GL.glGenBuffers(1)
        self.capacity = 0
        self.key = None
        self.placed = None
        GL.glBindVertexArray(self.vao)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        stride = _MERGED_WIDTH * _FLOAT
        for location, (size, offset) in enumerate(
            [(3, 0), (4, 3)] + [(4, 7 + 4 * i) for i in range(4)]
        ):
            GL.glVertexAttribPointer(
                location, size, GL.GL_FLOAT, GL.GL_FALSE, stride, ctypes.c_void_p(offset * _FLOAT)
            )
            GL.glEnableVertexAttribArray(location)
        GL.glBindVertexArray(0)

    def hold(self, runs) -> list[_Run]:
        """Hold ``runs`` ([[(pose (4, 4) float32, primitive)]]); returns the runs to draw."""
        key = tuple(
            (len(run), tuple((p, getattr(p, "version", 0), pose.tobytes()) for pose, p in run))
            for run in runs
        )
        if key == self.key:
            return self.placed
        from OpenGL import GL

        blocks, placed, first = [], [], 0
        for run in runs:
            count = 0
            for pose, p in run:
                n = len(p.positions)
                block = np.empty((n, _MERGED_WIDTH), np.float32)
                block[:, :3] = p.positions
                block[:, 3:7] = p.color_0
                block[:, 7:] = pose.T.reshape(16)  # column by column, as pyrender's inst_m
                blocks.append(block)
                count += n
            placed.append(_Run(first, count, run[0][1]))
            first += count
        data = np.ascontiguousarray(np.concatenate(blocks))
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self.vbo)
        if len(data) > self.capacity:
            self.capacity = max(len(data), 2 * self.capacity)
            GL.glBufferData(
                GL.GL_ARRAY_BUFFER, self.capacity * _MERGED_WIDTH * _FLOAT, None, GL.GL_DYNAMIC_DRAW
            )
        GL.glBufferSubData(GL.GL_ARRAY_BUFFER, 0, data.nbytes, data)
        self.key, self.placed = key, placed
        return placed

    def delete(self) -> None:
        from OpenGL import GL

        GL.glDeleteBuffers(1, [self.vbo])
        GL.glDeleteVertexArrays(1, [self.vao])
        self.key = self.placed = None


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


#: GL_MESA_pack_invert's pixel-store parameter: read-backs give the top row first.
GL_PACK_INVERT_MESA = 0x8758


def _has_extension(name: str) -> bool:
    """Whether the current context offers the OpenGL extension ``name``."""
    from OpenGL import GL

    count = int(GL.glGetIntegerv(GL.GL_NUM_EXTENSIONS))
    wanted = name.encode()
    return any(GL.glGetStringi(GL.GL_EXTENSIONS, i) == wanted for i in range(count))


def check_out(out, width: int, height: int) -> np.ndarray:
    """``out`` if it is a writable C-contiguous (height, width, 3) or (height, width, 4) uint8
    array; ValueError otherwise."""
    if (
        not isinstance(out, np.ndarray)
        or out.dtype != np.uint8
        or out.shape not in ((height, width, 3), (height, width, 4))
        or not out.flags.c_contiguous
        or not out.flags.writeable
    ):
        got = f"{type(out).__name__} {getattr(out, 'shape', '')} {getattr(out, 'dtype', '')}"
        raise ValueError(
            f"out must be a writable C-contiguous ({height}, {width}, 3) or "
            f"({height}, {width}, 4) uint8 array, got {got}"
        )
    return out


def _read_top_down(width: int, height: int, out, invert: bool) -> np.ndarray:
    """The bound read framebuffer's colour into ``out`` (or a new RGB array), (height, width,
    3) RGB or (height, width, 4) RGBA uint8 as ``out`` is, row 0 at the top (GL's origin is
    the bottom-left corner).

    With ``invert`` (GL_MESA_pack_invert) the driver writes the rows top down as it reads
    them; otherwise they are read bottom up into a scratch array and flipped into ``out``.
    Reading into our own array skips PyOpenGL's bytes round trip (~1.5 ms at 640x480). RGBA
    is the framebuffer's own layout: llvmpipe copies it (~0.13 ms at 640x480) where RGB
    repacks every pixel (~1.1 ms), the same values (docs/rendering.md, "The read-back")."""
    from OpenGL import GL

    out = np.empty((height, width, 3), np.uint8) if out is None else check_out(out, width, height)
    from OpenGL.raw.GL.VERSION.GL_1_0 import glReadPixels  # the pointer as it is

    fmt = GL.GL_RGBA if out.shape[2] == 4 else GL.GL_RGB
    GL.glPixelStorei(GL.GL_PACK_ALIGNMENT, 1)  # rows of odd widths are not 4-byte padded
    if invert:
        GL.glPixelStorei(GL_PACK_INVERT_MESA, 1)
        try:
            glReadPixels(
                0, 0, width, height, fmt, GL.GL_UNSIGNED_BYTE, ctypes.c_void_p(out.ctypes.data)
            )
        finally:  # pyrender's own read-backs flip for themselves
            GL.glPixelStorei(GL_PACK_INVERT_MESA, 0)
        return out
    bottom_up = np.empty(out.shape, np.uint8)
    glReadPixels(
        0, 0, width, height, fmt, GL.GL_UNSIGNED_BYTE, ctypes.c_void_p(bottom_up.ctypes.data)
    )
    out[...] = bottom_up[::-1]
    return out
