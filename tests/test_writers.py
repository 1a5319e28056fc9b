"""Frame writers: the MP4 writer against ffmpeg (frame count, fps, failures, the pipe) and the
PNG sequence writer (atomic replacement, the background thread), both atomic."""

from __future__ import annotations

import shutil
import sys
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from bas.errors import MachineError
from bas.render import Mp4Writer, PngSequenceWriter


def _frames(n, size=(64, 48)):
    rng = np.random.default_rng(7)
    return [rng.integers(0, 256, (size[1], size[0], 3), dtype=np.uint8) for _ in range(n)]


@pytest.mark.parametrize("size, threads", [((64, 48), None), ((75, 41), None), ((64, 48), 0)])
def test_mp4_frame_count_and_fps(tmp_path, size, threads):
    import imageio_ffmpeg

    path = tmp_path / "clip.mp4"
    with Mp4Writer(path, fps=25, size=size, threads=threads) as writer:
        for frame in _frames(30, size):
            writer.write(frame)
        assert not path.exists()  # only the hidden partial file so far
    assert sorted(p.name for p in tmp_path.iterdir()) == ["clip.mp4"]
    n_frames, secs = imageio_ffmpeg.count_frames_and_secs(str(path))
    assert n_frames == 30
    assert abs(n_frames / secs - 25.0) < 0.01
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    reader.close()
    assert meta["size"] == (size[0] + size[0] % 2, size[1] + size[1] % 2)  # even-padded only


def test_mp4_keeps_a_fractional_fps_exact(tmp_path):
    from fractions import Fraction

    import imageio_ffmpeg

    path = tmp_path / "ntsc.mp4"
    with Mp4Writer(path, fps=Fraction(30000, 1001), size=(64, 48)) as writer:
        for frame in _frames(10):
            writer.write(frame)
    reader = imageio_ffmpeg.read_frames(str(path))
    meta = reader.__next__()
    reader.close()
    assert meta["fps"] == pytest.approx(30000 / 1001, abs=1e-3)


def test_mp4_ffmpeg_error_is_raised_with_its_message_and_leaves_nothing(tmp_path, monkeypatch):
    import imageio_ffmpeg

    fake = tmp_path / "bin" / "ffmpeg"
    fake.parent.mkdir()
    fake.write_text(
        "#!/bin/sh\ncat > /dev/null\necho 'first line' >&2\n"
        "echo 'Error opening output: no space left' >&2\nexit 3\n"
    )
    fake.chmod(0o755)
    monkeypatch.setattr(imageio_ffmpeg, "get_ffmpeg_exe", lambda: str(fake))
    out = tmp_path / "out"
    out.mkdir()
    path = out / "clip.mp4"
    path.write_bytes(b"older")
    writer = Mp4Writer(path, fps=25, size=(64, 48))
    for frame in _frames(3):
        writer.write(frame)
    with pytest.raises(
        MachineError,
        match=r"^cannot write .*clip.mp4: ffmpeg: Error opening output: no space left "
        r"\(ffmpeg exited with status 3\)$",
    ):
        writer.close()
    assert sorted(p.name for p in out.iterdir()) == ["clip.mp4"]
    assert path.read_bytes() == b"older"


def test_mp4_rejects_bad_crf_and_threads(tmp_path):
    with pytest.raises(ValueError, match="crf"):
        Mp4Writer(tmp_path / "a.mp4", fps=25, size=(64, 48), crf=52)
    with pytest.raises(ValueError, match="threads"):
        Mp4Writer(tmp_path / "a.mp4", fps=25, size=(64, 48), threads=-1)
    assert list(tmp_path.iterdir()) == []


def test_mp4_ffmpeg_killed_mid_stream_fails_the_next_write(tmp_path):
    path = tmp_path / "clip.mp4"
    writer = Mp4Writer(path, fps=25, size=(320, 240))
    writer.write(_frames(1, (320, 240))[0])
    writer._proc.kill()
    writer._proc.wait()
    with pytest.raises(MachineError, match="ffmpeg stopped reading frames"):
        for frame in _frames(20, (320, 240)):  # more than the pipe holds
            writer.write(frame)
    writer.close()  # already aborted: nothing left to do
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="F_GETPIPE_SZ is Linux's")
def test_mp4_pipe_holds_a_whole_640x480_frame(tmp_path):
    import fcntl

    limit = int(Path("/proc/sys/fs/pipe-max-size").read_text())
    if limit < Mp4Writer.PIPE_BYTES:
        pytest.skip(f"pipe-max-size is {limit}")
    with Mp4Writer(tmp_path / "clip.mp4", fps=25, size=(640, 480)) as writer:
        assert fcntl.fcntl(writer._proc.stdin.fileno(), fcntl.F_GETPIPE_SZ) >= 640 * 480 * 3
        writer.write(np.zeros((480, 640, 3), np.uint8))


def test_encoder_threads_one_for_small_frames_or_few_cores():
    from bas.render.writers import encoder_threads

    assert encoder_threads((640, 480), cores=16) == 1
    assert encoder_threads((1280, 720), cores=16) == 1
    assert encoder_threads((1281, 720), cores=16) == 0  # x264's own choice
    assert encoder_threads((1920, 1080), cores=3) == 0
    assert encoder_threads((1920, 1080), cores=2) == 1
    assert encoder_threads((3840, 2160), cores=1) == 1


def test_mp4_failure_inside_with_leaves_no_file(tmp_path):
    path = tmp_path / "clip.mp4"
    with pytest.raises(KeyError):
        with Mp4Writer(path, fps=24, size=(64, 48)) as writer:
            for frame in _frames(5):
                writer.write(frame)
            raise KeyError("interrupted")
    assert list(tmp_path.iterdir()) == []


def test_mp4_rejects_wrong_frames_and_empty_video(tmp_path):
    writer = Mp4Writer(tmp_path / "a.mp4", fps=24, size=(64, 48))
    with pytest.raises(ValueError, match="64x48"):
        writer.write(np.zeros((40, 64, 3), np.uint8))
    with pytest.raises(RuntimeError, match="no video"):
        writer.close()
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="fps"):
        Mp4Writer(tmp_path / "b.mp4", fps=0, size=(64, 48))


@pytest.mark.parametrize("background", [False, True])
def test_png_sequence_replaces_old_output_only_on_success(tmp_path, background):
    out = tmp_path / "frames"
    out.mkdir()
    (out / "frame_00001.png").write_bytes(b"old")
    (out / "stale.txt").write_text("from an older render")
    frames = _frames(3)
    with pytest.raises(ZeroDivisionError):
        with PngSequenceWriter(out, background=background) as writer:
            writer.write(frames[0])
            1 / 0  # noqa: B018 (the error inside the writer)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]
    assert (out / "frame_00001.png").read_bytes() == b"old"
    with PngSequenceWriter(out, background=background) as writer:
        for frame in frames:
            writer.write(frame)
        assert (out / "frame_00001.png").read_bytes() == b"old"  # not yet
    assert sorted(p.name for p in tmp_path.iterdir()) == ["frames"]
    assert sorted(p.name for p in out.iterdir()) == [
        "frame_00001.png",
        "frame_00002.png",
        "frame_00003.png",
    ]
    for i, frame in enumerate(frames, start=1):
        np.testing.assert_array_equal(np.asarray(Image.open(out / f"frame_{i:05d}.png")), frame)


def test_png_frames_are_named_by_the_number_given(tmp_path):
    frames = _frames(3)
    with PngSequenceWriter(tmp_path / "f") as writer:
        assert writer.write(frames[0], 25).name == "frame_00025.png"
        assert writer.write(frames[1], 26).name == "frame_00026.png"
        assert writer.write(frames[2]).name == "frame_00027.png"  # the next one
        with pytest.raises(ValueError, match="26 is already written"):
            writer.write(frames[0], 26)
        with pytest.raises(ValueError, match="negative"):
            writer.write(frames[0], -1)
    names = sorted(p.name for p in (tmp_path / "f").iterdir())
    assert names == ["frame_00025.png", "frame_00026.png", "frame_00027.png"]
    np.testing.assert_array_equal(np.asarray(Image.open(tmp_path / "f" / names[1])), frames[1])


def test_png_written_in_background_is_the_same_and_reports_a_failure(tmp_path):
    frames = _frames(12)
    for name, background in (("sync", False), ("bg", True)):
        with PngSequenceWriter(tmp_path / name, background=background) as writer:
            for frame in frames:
                writer.write(frame)
    for i in range(1, 13):
        assert (tmp_path / "sync" / f"frame_{i:05d}.png").read_bytes() == (
            tmp_path / "bg" / f"frame_{i:05d}.png"
        ).read_bytes()
    # the thread's failure (its folder gone) comes back by close, and nothing appears
    writer = PngSequenceWriter(tmp_path / "broken", background=True)
    shutil.rmtree(writer._tmp)  # its hidden folder is gone: the thread's save fails
    writer.write(frames[0])
    with pytest.raises(OSError, match="No such file") as e:
        writer.close()
    assert e.value.filename == str(tmp_path / "broken")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["bg", "sync"]


def test_png_writer_rejects_bad_frames(tmp_path):
    with pytest.raises(ValueError, match="uint8"):
        with PngSequenceWriter(tmp_path / "f") as writer:
            writer.write(np.zeros((4, 4, 3), np.float32))
    assert list(tmp_path.iterdir()) == []
