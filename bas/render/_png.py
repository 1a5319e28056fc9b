"""PNG encoding of RGB frames with numpy and zlib: what :class:`bas.render.PngSequenceWriter`
writes.

Pillow's PNG encoder chooses a row filter per row (adaptive filtering: it tries all five and
keeps the one whose bytes sum least), which on bas's pictures costs more than the compression
itself and buys little: a rendered frame is mostly runs of one background colour and a few
flat colours, which deflate compresses best unfiltered. Measured on the bar scene's frames at
640x480 (docs/rendering.md, "PNG frames"; CPU a frame): Pillow at its default level 6, 14.9 ms
and 36.2 KiB a wireframe frame, 14.1 ms and 19.6 KiB a shaded one; unfiltered at zlib level 3
(this module's default), 3.3 ms and 33.1 KiB, 2.9 ms and 21.2 KiB.

The file is a plain 8-bit RGB PNG (IHDR, one IDAT, IEND; filter type 0 on every row, no
interlacing, no ancillary chunks), the same bytes for the same picture and level on every
machine that has the same zlib. zlib releases the GIL while it compresses, so a writer thread
compresses while the next frame is drawn.
"""

from __future__ import annotations

import struct
import zlib

import numpy as np

__all__ = ["DEFAULT_LEVEL", "encode_png"]

#: zlib level of PNG frames by default (docs/rendering.md, "PNG frames": sizes and times).
DEFAULT_LEVEL = 3

_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def encode_png(image: np.ndarray, level: int = DEFAULT_LEVEL) -> bytes:
    """The PNG file of ``image`` ((height, width, 3) uint8 RGB, or (height, width, 4) RGBA
    whose alpha is ignored: the same file; row 0 at the top), an RGB PNG, every row
    unfiltered, compressed by zlib at ``level`` (0: stored, 1 fastest .. 9 smallest).

    Raises
    ------
    ValueError
        On another shape or dtype, or a level outside 0-9.
    """
    a = np.asarray(image)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in (3, 4) or 0 in a.shape:
        raise ValueError(
            f"encode_png: want (height, width, 3) or (height, width, 4) uint8, got {a.shape} "
            f"{a.dtype}"
        )
    if isinstance(level, bool) or level not in range(10):
        raise ValueError(f"encode_png: level must be 0-9, got {level!r}")
    height, width, _ = a.shape
    rows = np.zeros((height, 1 + 3 * width), np.uint8)  # a leading 0 a row: filter "None"
    if a.shape[2] == 3:
        rows[:, 1:] = a.reshape(height, 3 * width)
    else:  # RGBA (the renderer reads it fastest): the alpha dropped, a channel at a time
        # (~0.5 ms at 640x480, where one strided copy of a[..., :3] takes ~3 ms)
        pixels = rows[:, 1:].reshape(height, width, 3)
        for c in range(3):
            pixels[..., c] = a[..., c]
    header = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)  # 8 bits, RGB
    return (
        _SIGNATURE
        + _chunk(b"IHDR", header)
        + _chunk(b"IDAT", zlib.compress(rows, level))
        + _chunk(b"IEND", b"")
    )
