"""Rendering: frame states to images (pyrender, headless) and images to files.

``Renderer`` draws a :class:`bas.state.FrameState` through a :class:`bas.camera.Camera` into an
(H, W, 3) uint8 image, in the seed's wire-frame style or shaded. ``PngSequenceWriter`` and
``Mp4Writer`` write those images atomically. See docs/rendering.md.

Importing this package does not import OpenGL or pyrender: the GL platform is fixed when the
first ``Renderer`` is made (its ``platform`` option), in ``bas.render._gl``.
"""

from bas.render._gl import PLATFORMS, SAMPLE_COUNTS, RenderBackendError
from bas.render._pyrender import DEFAULT_ANTIALIAS, STYLES, Renderer
from bas.render.writers import Mp4Writer, PngSequenceWriter

__all__ = [
    "Renderer",
    "RenderBackendError",
    "STYLES",
    "PLATFORMS",
    "SAMPLE_COUNTS",
    "DEFAULT_ANTIALIAS",
    "PngSequenceWriter",
    "Mp4Writer",
]
