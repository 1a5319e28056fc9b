"""A pyrender primitive whose vertices change every frame, rewritten in place in one GL buffer.

pyrender uploads a primitive when its mesh enters the renderer's context and deletes it when
the mesh leaves: a new cast mesh per frame means a new vertex array object and vertex buffer
per frame, and on llvmpipe that costs more than drawing them (~1.3 ms a frame at 640x480 on
the bar scene, measured: docs/rendering.md). :class:`StreamPrimitive` stays in the scene; each
frame's vertices are written into a second host array (:meth:`StreamPrimitive.stage`), which
becomes the one drawn when they changed (:meth:`StreamPrimitive.commit`), and the next draw
writes them into the same GL buffer (``glBufferSubData``), growing it (doubling) only when a
frame has more vertices than ever before.

Imports pyrender (hence OpenGL): import only after :func:`bas.render._gl.select_platform`.
"""

from __future__ import annotations

import ctypes

import numpy as np
import pyrender
from OpenGL import GL
from OpenGL.raw.GL.VERSION.GL_1_5 import glBufferSubData

__all__ = ["StreamPrimitive"]

_FLOAT = 4  # bytes


class StreamPrimitive(pyrender.Primitive):
    """Non-indexed lines or triangles with per-vertex RGBA colour, drawn unlit (pyrender's
    FLAT shader: the colour is the vertex colour; the shaded style bakes its light into it).

    The vertex layout is pyrender's own (position at attribute 0, then colour, then the
    instance matrix), so pyrender's shader choice and draw call apply unchanged: it draws
    ``len(self.positions)`` vertices, which :meth:`set_vertices` sets.

    Parameters
    ----------
    mode : int
        ``pyrender.GLTF.LINES`` (vertex pairs) or ``pyrender.GLTF.TRIANGLES`` (vertex triples).
    material : pyrender.Material
    capacity : int
        Initial number of vertices the buffers hold; they grow as needed.
    """

    _WIDTH = 3 + 4  # floats per vertex: position, RGBA

    def __init__(self, mode: int, material, capacity: int = 4096, per_frame: bool = False) -> None:
        #: rewritten every frame (the cast): drawn from its own buffer, never merged with the
        #: static primitives (bas.render._colour)
        self.per_frame = bool(per_frame)
        #: counts the changes of the vertices drawn (a merged copy is written again)
        self.version = 0
        self._host = np.zeros((max(int(capacity), 1), self._WIDTH), dtype=np.float32)
        self._spare = np.zeros_like(self._host)  # the next frame's vertices (stage, commit)
        self._gl_capacity = 0  # vertices the GL buffer holds
        self._dirty = True
        super().__init__(
            positions=self._host[:1, :3], color_0=self._host[:1, 3:], material=material, mode=mode
        )
        self._set_count(0)

    # -- data -----------------------------------------------------------------------------
    def _set_count(self, n: int) -> None:
        # pyrender reads positions (draw count, bounds) and colours (transparency) through
        # these attributes; views of the host array, no copies
        self._positions = self._host[:n, :3]
        self._color_0 = self._host[:n, 3:]
        self._is_transparent = False  # every colour is written with alpha 1
        self._bounds = None

    @property
    def count(self) -> int:
        """Vertices drawn now."""
        return len(self._positions)

    def set_vertices(self, positions: np.ndarray, colours: np.ndarray) -> bool:
        """The vertices to draw from now on: ``positions`` (N, 3) metres, ``colours`` (N, 3)
        or (N, 4) RGB(A) in 0..1 (alpha is drawn as 1).

        The GL buffer is written at the next draw, when the context is current. Returns
        whether anything drawn changed: False when the vertices are those already held, as
        the 32-bit floats drawn (then the buffer is not written again)."""
        n = len(positions)
        block = self.stage(n)
        block[:, :3] = positions
        block[:, 3:6] = np.asarray(colours)[:, :3]
        block[:, 6] = 1.0
        return self.commit(n)

    def stage(self, n: int) -> np.ndarray:
        """A (n, 7) float32 array to write the next vertices into, in place: columns x, y, z
        (metres), r, g, b, a (0..1; a is drawn as 1), then :meth:`commit`. A view of a
        second host array kept for that (no allocation a frame once it is large enough); what
        it holds before it is written is undefined."""
        if n > len(self._spare):  # both grow (doubling), so that they keep one capacity
            capacity = max(n, 2 * len(self._spare))
            host = np.zeros((capacity, self._WIDTH), np.float32)
            host[: self.count] = self._host[: self.count]
            self._host, self._spare = host, np.zeros_like(host)
            self._set_count(self.count)
        return self._spare[:n]

    def commit(self, n: int) -> bool:
        """Draw the ``n`` vertices written into :meth:`stage` from now on; whether anything
        drawn changed (as :meth:`set_vertices`): when they are the vertices already held,
        nothing is swapped and the GL buffer is not written again. Otherwise the staged array
        becomes the one drawn and the one drawn the next stage."""
        staged = self._spare[:n]
        if n == self.count and np.array_equal(staged, self._host[:n]):
            return False
        self._host, self._spare = self._spare, self._host
        self._set_count(n)
        self._dirty = True
        self.version += 1
        return True

    # -- GL ---------------------------------------------------------------------------------
    def _add_to_context(self) -> None:
        if self._vaid is not None:
            raise ValueError("StreamPrimitive is already bound to a context")
        self._vaid = GL.glGenVertexArrays(1)
        GL.glBindVertexArray(self._vaid)
        vertex_buffer = GL.glGenBuffers(1)
        self._buffers.append(vertex_buffer)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, vertex_buffer)
        self._gl_capacity = len(self._host)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, self._host.nbytes, None, GL.GL_DYNAMIC_DRAW)
        sizes = (3, 4)  # position, colour
        offset = 0
        for location, size in enumerate(sizes):
            GL.glVertexAttribPointer(
                location,
                size,
                GL.GL_FLOAT,
                GL.GL_FALSE,
                _FLOAT * self._WIDTH,
                ctypes.c_void_p(_FLOAT * offset),
            )
            GL.glEnableVertexAttribArray(location)
            offset += size
        # one instance, identity model matrix (attributes after the vertex's, as pyrender's)
        model_buffer = GL.glGenBuffers(1)
        self._buffers.append(model_buffer)
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, model_buffer)
        identity = np.eye(4, dtype=np.float32)
        GL.glBufferData(GL.GL_ARRAY_BUFFER, identity.nbytes, identity, GL.GL_STATIC_DRAW)
        for i in range(4):
            location = len(sizes) + i
            GL.glEnableVertexAttribArray(location)
            GL.glVertexAttribPointer(
                location, 4, GL.GL_FLOAT, GL.GL_FALSE, _FLOAT * 16, ctypes.c_void_p(4 * _FLOAT * i)
            )
            GL.glVertexAttribDivisor(location, 1)
        GL.glBindVertexArray(0)
        self._dirty = True

    def _remove_from_context(self) -> None:
        super()._remove_from_context()
        self._gl_capacity = 0

    def _bind(self) -> None:
        super()._bind()
        if not self._dirty:
            return
        GL.glBindBuffer(GL.GL_ARRAY_BUFFER, self._buffers[0])
        if len(self._host) > self._gl_capacity:  # new storage; the VAO keeps the buffer name
            self._gl_capacity = len(self._host)
            GL.glBufferData(GL.GL_ARRAY_BUFFER, self._host.nbytes, None, GL.GL_DYNAMIC_DRAW)
        n = self.count
        if n:  # the raw entry point: the host array's pointer as it is, no conversion
            glBufferSubData(
                GL.GL_ARRAY_BUFFER,
                0,
                n * self._WIDTH * _FLOAT,
                ctypes.c_void_p(self._host.ctypes.data),
            )
        self._dirty = False
