"""The PNG encoder of the frame writers (bas.render._png): files Pillow reads back to the same
pixels, laid out as the PNG specification says (checked by parsing the chunks here)."""

from __future__ import annotations

import io
import struct
import zlib

import numpy as np
import pytest
from PIL import Image

from bas.render import PngSequenceWriter
from bas.render._png import encode_png


def _picture(height=37, width=53, seed=0) -> np.ndarray:
    """Flat background, a few flat rectangles and a noisy strip: a rendered frame's kinds of
    content, odd sizes (rows not a multiple of 4 bytes)."""
    rng = np.random.default_rng(seed)
    a = np.full((height, width, 3), (237, 237, 237), np.uint8)
    a[5:20, 3:30] = (180, 60, 40)
    a[10:30, 25:50] = (40, 90, 200)
    a[-4:] = rng.integers(0, 256, (4, width, 3), dtype=np.uint8)
    return a


def _chunks(data: bytes) -> list[tuple[bytes, bytes]]:
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    out, i = [], 8
    while i < len(data):
        (n,) = struct.unpack(">I", data[i : i + 4])
        kind, body = data[i + 4 : i + 8], data[i + 8 : i + 8 + n]
        (crc,) = struct.unpack(">I", data[i + 8 + n : i + 12 + n])
        assert crc == zlib.crc32(kind + body), kind
        out.append((kind, body))
        i += 12 + n
    return out


@pytest.mark.parametrize("level", [0, 1, 3, 6, 9])
def test_pillow_reads_back_the_same_pixels(level):
    a = _picture()
    back = np.asarray(Image.open(io.BytesIO(encode_png(a, level))))
    assert back.dtype == np.uint8 and back.shape == a.shape
    assert np.array_equal(back, a)


def test_layout_is_plain_rgb_with_unfiltered_rows():
    a = _picture(height=9, width=7)
    chunks = _chunks(encode_png(a, 3))
    assert [k for k, _ in chunks] == [b"IHDR", b"IDAT", b"IEND"]
    width, height, depth, colour, method, filt, interlace = struct.unpack(">IIBBBBB", chunks[0][1])
    assert (width, height, depth, colour, method, filt, interlace) == (7, 9, 8, 2, 0, 0, 0)
    raw = np.frombuffer(zlib.decompress(chunks[1][1]), np.uint8).reshape(9, 1 + 7 * 3)
    assert (raw[:, 0] == 0).all()  # filter type None on every row
    assert np.array_equal(raw[:, 1:].reshape(9, 7, 3), a)
    assert chunks[2][1] == b""


def test_levels_trade_size_and_are_deterministic():
    a = _picture(height=120, width=160)
    sizes = {level: len(encode_png(a, level)) for level in (0, 1, 9)}
    assert sizes[0] > a.nbytes  # stored: the raw rows and the headers
    assert sizes[9] <= sizes[1] < sizes[0]
    assert encode_png(a, 3) == encode_png(a.copy(), 3)


@pytest.mark.parametrize(
    "bad",
    [np.zeros((4, 4, 2), np.uint8), np.zeros((4, 4, 3), np.float32), np.zeros((0, 4, 3), np.uint8)],
)
def test_refuses_other_arrays(bad):
    with pytest.raises(ValueError, match="encode_png"):
        encode_png(bad)


@pytest.mark.parametrize("level", [-1, 10, True, 2.5])
def test_refuses_other_levels(level, tmp_path):
    with pytest.raises(ValueError, match="level"):
        encode_png(_picture(), level)
    with pytest.raises(ValueError, match="compress_level"):
        PngSequenceWriter(tmp_path / "f", compress_level=level)
    assert not (tmp_path / "f").exists()


@pytest.mark.parametrize("background", [False, True])
def test_sequence_writer_writes_what_pillow_reads(tmp_path, background):
    frames = [_picture(seed=k) for k in range(3)]
    with PngSequenceWriter(tmp_path / "f", compress_level=1, background=background) as w:
        for k, f in enumerate(frames):
            w.write(f, k + 10)
    for k, f in enumerate(frames):
        data = (tmp_path / "f" / f"frame_{k + 10:05d}.png").read_bytes()
        assert data == encode_png(f, 1)
        assert np.array_equal(np.asarray(Image.open(io.BytesIO(data))), f)


def test_an_rgba_picture_gives_the_rgb_pictures_file_whatever_its_alpha():
    rng = np.random.default_rng(7)
    rgb = rng.integers(0, 256, (5, 7, 3), dtype=np.uint8)
    rgba = np.concatenate([rgb, rng.integers(0, 256, (5, 7, 1), dtype=np.uint8)], axis=2)
    assert encode_png(rgba) == encode_png(rgb)
    assert encode_png(rgba, 0) == encode_png(rgb, 0)
    with pytest.raises(ValueError, match="want"):
        encode_png(rgba[..., :2])
