"""Frame writers: a PNG sequence or an H.264 MP4, both atomic.

Atomic means an interrupted or failed render leaves nothing that looks complete (DESIGN.md,
"never half-written files"):

* :class:`Mp4Writer` streams raw RGB frames through a pipe to ffmpeg (the one bundled with
  imageio-ffmpeg; libx264, yuv420p) into a hidden ``.name.mp4.partial`` in the same folder,
  and renames it to ``name.mp4`` only when the ``with`` block ends normally.
* :class:`PngSequenceWriter` writes ``frame_NNNNN.png``, numbered by the scene frame it is
  given (``bas-render --frames 25:27``: ``frame_00025.png, frame_00026.png``), or 1, 2, ... in
  the order written, into a hidden temporary sibling folder and moves it into place, replacing an
  older output of the same name, only when the ``with`` block ends normally.

On an exception inside the ``with`` block the partial output is removed and the exception
propagates. Frames are (H, W, 3) uint8 RGB arrays, row 0 at the top (what ``Renderer.render``
returns), or (H, W, 4) RGBA whose alpha is ignored (what it reads back fastest: the MP4 writer
with ``channels=4``, the PNG writer always; the same files). No OpenGL here.
"""

from __future__ import annotations

import os
import queue
import shutil
import subprocess
import tempfile
import threading
from fractions import Fraction
from pathlib import Path

import numpy as np

from bas.errors import MachineError
from bas.outfile import folder_mode, make_parents, remove_created
from bas.render._platform import handed_over, interrupts_held
from bas.render._png import DEFAULT_LEVEL, encode_png
from bas.system import usable_cores

__all__ = ["PngSequenceWriter", "Mp4Writer", "encoder_threads"]

#: Frames up to this many pixels (1280x720) are encoded by one x264 thread on any machine.
ONE_THREAD_PIXELS = 1280 * 720


def encoder_threads(size: tuple[int, int], cores: int | None = None) -> int:
    """x264's thread count for frames of ``size`` (width, height) px: 1, or 0 (x264's own
    choice, ~1.5 a core).

    One thread when ``cores`` (default: the cores this process may run on) are two or fewer,
    or for frames of at most :data:`ONE_THREAD_PIXELS`. x264's frame threads buy throughput,
    which the encoder needs only when it is slower than the renderer; one ultrafast thread
    encodes 640x480 at ~1000 frames a second, 1280x720 at ~400 (measured on a 2-core
    machine), faster than the renderer draws. On two cores one thread is faster even at
    1920x1080, since ffmpeg's reading and RGB-to-YUV conversion run on threads of their own,
    and the frame threads' CPU is taken from the renderer (docs/rendering.md, "Benchmark")."""
    if cores is None:
        cores = usable_cores()
    width, height = size
    return 1 if cores <= 2 or width * height <= ONE_THREAD_PIXELS else 0


def _check_frame(
    frame, size: tuple[int, int] | None, who: str, channels: tuple[int, ...] = (3,)
) -> np.ndarray:
    a = np.asarray(frame)
    if a.dtype != np.uint8 or a.ndim != 3 or a.shape[2] not in channels:
        shapes = " or ".join(f"(H, W, {c})" for c in channels)
        raise ValueError(
            f"{who}: a frame must be an {shapes} uint8 array, got shape {a.shape} dtype {a.dtype}"
        )
    if size is not None and (a.shape[1], a.shape[0]) != size:
        raise ValueError(
            f"{who}: frame is {a.shape[1]}x{a.shape[0]} pixels, the writer was "
            f"opened for {size[0]}x{size[1]}"
        )
    return np.ascontiguousarray(a)


class _Feeder:
    """A thread that hands queued items to ``fn`` in order, so that the caller's next frame
    overlaps with this one's compression or pipe write (both release the GIL). The queue holds
    at most ``maxsize`` items (memory bound); after the first error the rest are dropped and the
    error is kept in :attr:`error`, for the writer to raise at its next write or close."""

    def __init__(self, fn, maxsize: int, name: str) -> None:
        self._fn = fn
        self._queue: queue.Queue = queue.Queue(maxsize=max(1, int(maxsize)))
        self.error: BaseException | None = None
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def _run(self) -> None:
        while True:
            try:
                # a timeout, not a plain get: a Ctrl-C that lands in the caller's put() while
                # it wakes this thread (Condition.notify is not signal-safe) can lose the
                # wake-up, and a plain get would then wait forever for the item already queued
                item = self._queue.get(timeout=0.1)
            except queue.Empty:
                continue
            if item is None:
                return
            if self.error is not None:
                continue  # drain after a failure
            try:
                self._fn(item)
            except BaseException as exc:  # the writer raises it at its next write or close
                self.error = exc

    def put(self, item) -> None:
        """Queue ``item``, waiting while the queue is full. A Ctrl-C is held while the queue's
        code runs and raised between its calls (:func:`bas.render._platform.handed_over`)."""
        while not handed_over(self._queue, item):
            pass

    def raise_error(self, what: str) -> None:
        """Raise the thread's error if it failed: an OSError as it is (the machine's failure,
        for the program to report on one line), else ``RuntimeError("<what>: <error>")``."""
        if isinstance(self.error, OSError):
            raise self.error
        if self.error is not None:
            raise RuntimeError(f"{what}: {self.error}") from self.error

    def finish(self, error: BaseException | None = None) -> None:
        """Wait for the queued items (all dropped if ``error`` is given, which is kept)."""
        with interrupts_held():  # a Ctrl-C meanwhile is raised once the thread has ended
            if error is not None and self.error is None:
                self.error = error
            self.put(None)
            self._thread.join()


class _Abort(BaseException):
    """The error a writer's feeder keeps when the writer is aborted: the queued items are
    dropped."""


class PngSequenceWriter:
    """Writes ``out_dir/frame_NNNNN.png``; the folder appears only on success.

    Each frame is numbered by the ``number`` given to :meth:`write` (the scene frame, as
    ``bas-render`` and ``bas-session --render`` do), or else by the number after the last one
    written (1 for the first).

    Parameters
    ----------
    out_dir : path
        The folder to create (or replace, on success). Its parent is created if needed.
    compress_level : int
        zlib level 0-9 (:func:`bas.render._png.encode_png`: rows unfiltered; the default 3
        takes ~4.5x less CPU than Pillow's level 6 for files of about the same size,
        docs/rendering.md, "PNG frames").
    background : bool
        Compress and write on a thread, so that the next frame is drawn meanwhile (zlib
        releases the GIL while compressing; ~1.6x faster renders to PNG on two cores). A frame
        passed to :meth:`write` must not be changed afterwards (the renderer returns a new
        array each frame). An error on that thread is raised by the next ``write`` or by
        ``close``; either way nothing is moved into place.

    Raises
    ------
    ValueError
        If ``out_dir`` exists and is not a folder.
    OSError
        If the folder cannot be written (at once, or at a later ``write`` or ``close``), with
        ``filename`` the output folder: the temporary folder and the folders created for it
        are removed. The folder gets the user's umask (0755 under umask 022).
    """

    QUEUE_FRAMES = 8  # frames waiting for the background thread, at most

    def __init__(
        self, out_dir, compress_level: int = DEFAULT_LEVEL, background: bool = False
    ) -> None:
        if isinstance(compress_level, bool) or compress_level not in range(10):
            raise ValueError(
                f"PngSequenceWriter: compress_level must be 0-9, got {compress_level!r}"
            )
        self.path = Path(out_dir)
        if self.path.exists() and not self.path.is_dir():
            raise ValueError(f"PngSequenceWriter: {self.path} exists and is not a folder")
        self._made = make_parents(self.path)
        try:
            self._tmp = Path(
                tempfile.mkdtemp(
                    prefix=f".{self.path.name}.", suffix=".partial", dir=self.path.parent
                )
            )
            os.chmod(self._tmp, folder_mode())  # mkdtemp makes it 0700
        except OSError as exc:
            remove_created(self._made)
            raise OSError(exc.errno, exc.strerror, str(self.path)) from exc
        self._compress_level = int(compress_level)
        self._count = 0
        self._last = 0
        self._numbers: set[int] = set()
        self._size: tuple[int, int] | None = None
        self._done = False
        self._feeder = (
            _Feeder(self._save, self.QUEUE_FRAMES, "bas-png-writer") if background else None
        )

    @property
    def frames_written(self) -> int:
        return self._count

    def _save(self, item) -> None:
        name, a = item
        data = encode_png(a, self._compress_level)
        try:
            with open(self._tmp / name, "wb") as f:
                f.write(data)
        except OSError as exc:  # a full disk, a folder gone: named as the output folder
            raise OSError(exc.errno, exc.strerror or str(exc), str(self.path)) from exc

    def write(self, frame, number: int | None = None) -> Path:
        """Add one frame, (H, W, 3) RGB or (H, W, 4) RGBA (alpha ignored: the same RGB PNG),
        as ``frame_{number:05d}.png``; returns the path it will have once closed.

        Raises
        ------
        ValueError
            ``number`` negative or already written.
        """
        number = self._last + 1 if number is None else int(number)
        if number < 0 or number in self._numbers:
            raise ValueError(
                f"PngSequenceWriter.write: frame number {number} is "
                + ("negative" if number < 0 else "already written")
            )
        if self._done:
            raise RuntimeError("PngSequenceWriter.write: the writer is closed")
        if self._feeder is not None:
            self._feeder.raise_error("PngSequenceWriter: writing a frame failed")
        a = _check_frame(frame, self._size, "PngSequenceWriter", (3, 4))
        self._size = (a.shape[1], a.shape[0])
        self._count += 1
        self._last = number
        self._numbers.add(number)
        name = f"frame_{number:05d}.png"
        if self._feeder is not None:
            self._feeder.put((name, a))
        else:
            self._save((name, a))
        return self.path / name

    def close(self) -> None:
        """Move the finished sequence into place, replacing an older ``out_dir``.

        Raises
        ------
        RuntimeError
            If writing a frame on the background thread failed (nothing is moved then)."""
        if self._done:
            return
        self._done = True
        try:
            if self._feeder is not None:
                self._feeder.finish()
                self._feeder.raise_error("PngSequenceWriter: writing a frame failed")
            old = None
            if self.path.exists():
                old = Path(
                    tempfile.mkdtemp(
                        prefix=f".{self.path.name}.", suffix=".old", dir=self.path.parent
                    )
                )
                os.replace(self.path, old / self.path.name)
            os.replace(self._tmp, self.path)
        except BaseException:
            shutil.rmtree(self._tmp, ignore_errors=True)
            remove_created(self._made)
            raise
        if old is not None:
            shutil.rmtree(old, ignore_errors=True)

    def abort(self) -> None:
        """Throw away what was written; ``out_dir`` (and any older output there) is untouched."""
        try:
            if self._feeder is not None and not self._done:
                self._feeder.finish(error=_Abort())  # drop what is still queued
        finally:  # a second Ctrl-C: raised once this is done
            self._done = True
            shutil.rmtree(self._tmp, ignore_errors=True)
            remove_created(self._made)

    def __enter__(self) -> PngSequenceWriter:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


class Mp4Writer:
    """Streams frames to an H.264 (libx264, yuv420p) MP4 at ``fps``; the file appears on success.

    Parameters
    ----------
    path : path
        The ``.mp4`` to create (replaced on success if it exists). Its folder is created if
        needed.
    fps : positive int, float or Fraction
        Frame rate stored in the file, as a fraction (a float as the simplest one within
        1e-6, so 29.97 is 2997/100; ``Fraction(30000, 1001)`` stays exact).
    size : (width, height) int
        Frame size in pixels; every frame must have it. Sizes not divisible by 16 are encoded as
        they are (no silent resize). yuv420p needs even sizes, so an odd width or height is
        padded with one black column or row at the right or bottom.
    crf : int
        x264 constant rate factor (0 lossless .. 51 worst; 18 looks lossless for these images).
    threads : int, optional
        x264's threads (0: its own choice); default :func:`encoder_threads` of ``size``.
    channels : {3, 4}
        The frames' channels: 3 RGB, or 4 RGBA whose alpha is ignored (what the renderer
        reads back fastest; ffmpeg converts either to the same YUV, so the file is the same
        bytes).

    Raises
    ------
    ValueError
        On a bad fps, size, crf or thread count.

    Notes
    -----
    ffmpeg is the one bundled with imageio-ffmpeg (``imageio_ffmpeg.get_ffmpeg_exe``), started
    here rather than through ``imageio_ffmpeg.write_frames`` so that its stdin pipe can be
    enlarged to hold a whole frame, and frames are written to it from the caller's thread:
    the render loop then hands a frame over in one copy and goes on while ffmpeg reads it. A
    writer thread with a queue, as before, cost ~1 ms a frame at 640x480 on two cores, most
    of it in handing the GIL back and forth with the renderer (docs/rendering.md,
    "Benchmark"). ffmpeg's errors are kept and raised with its last lines.
    """

    #: Capacity asked for ffmpeg's stdin pipe, bytes (Linux's default limit for a user; one
    #: 640x480 frame is 921600). Where it cannot be set the system's default (64 KiB) serves.
    PIPE_BYTES = 2**20

    def __init__(
        self, path, fps, size, crf: int = 18, threads: int | None = None, channels: int = 3
    ) -> None:
        import imageio_ffmpeg

        self.path = Path(path)
        if not isinstance(fps, (int, float, Fraction)) or isinstance(fps, bool) or not fps > 0:
            raise ValueError(f"Mp4Writer: fps must be a positive number, got {fps!r}")
        try:
            width, height = (int(s) for s in size)
        except (TypeError, ValueError) as exc:
            raise ValueError(f"Mp4Writer: size must be (width, height), got {size!r}") from exc
        if width <= 0 or height <= 0:
            raise ValueError(f"Mp4Writer: size must be positive, got {size!r}")
        if not 0 <= int(crf) <= 51:
            raise ValueError(f"Mp4Writer: crf must be 0 (lossless) .. 51, got {crf!r}")
        if isinstance(channels, bool) or channels not in (3, 4):
            raise ValueError(f"Mp4Writer: channels must be 3 (RGB) or 4 (RGBA), got {channels!r}")
        self.channels = int(channels)
        threads = encoder_threads((width, height)) if threads is None else int(threads)
        if threads < 0:
            raise ValueError(f"Mp4Writer: threads must be 0 (x264's choice) or more, got {threads}")
        self.fps, self.size = fps, (width, height)
        self._made = make_parents(self.path)
        self._partial = self.path.with_name(f".{self.path.name}.partial")
        rate = fps if isinstance(fps, Fraction) else Fraction(fps).limit_denominator()
        # ultrafast: a fraction of x264's default encoder time (larger files at the same crf),
        # so the encoder keeps up with the renderer on a 2-core machine (docs/rendering.md)
        cmd = [
            imageio_ffmpeg.get_ffmpeg_exe(),
            "-hide_banner",
            "-loglevel",
            "error",
            "-y",
            "-f",
            "rawvideo",
            "-pix_fmt",
            "rgb24" if self.channels == 3 else "rgb0",  # rgb0: the fourth byte unread
            "-s",
            f"{width}x{height}",
            "-r",
            f"{rate.numerator}/{rate.denominator}",
            "-i",
            "pipe:0",
            "-an",
            "-c:v",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-crf",
            str(int(crf)),
            "-preset",
            "ultrafast",
            "-threads",
            str(threads),
        ]
        if width % 2 or height % 2:
            cmd += ["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]
        cmd += ["-f", "mp4", str(self._partial)]
        self._stderr = tempfile.TemporaryFile()  # a file, so a chatty ffmpeg never blocks
        # its own process group (POSIX): a Ctrl-C at the terminal reaches bas, which then
        # kills ffmpeg (abort), instead of ffmpeg ending the file on its own
        try:
            self._proc = subprocess.Popen(
                cmd,
                stdin=subprocess.PIPE,
                stdout=subprocess.DEVNULL,
                stderr=self._stderr,
                bufsize=0,
                process_group=0 if os.name == "posix" else None,
            )
        except OSError as exc:
            self._stderr.close()
            remove_created(self._made)
            raise MachineError(f"cannot start ffmpeg ({cmd[0]}): {exc.strerror or exc}") from exc
        _enlarge_pipe(self._proc.stdin.fileno(), self.PIPE_BYTES)
        self._count = 0
        self._done = False

    @property
    def frames_written(self) -> int:
        return self._count

    def write(self, frame) -> None:
        """Send one (height, width, channels) uint8 frame to ffmpeg; returns once the pipe
        holds it.

        Raises
        ------
        RuntimeError
            If ffmpeg has stopped (with its last lines); the writer is then aborted.
        """
        if self._done:
            raise RuntimeError("Mp4Writer.write: the writer is closed")
        data = memoryview(_check_frame(frame, self.size, "Mp4Writer", (self.channels,))).cast("B")
        try:
            while data:  # a blocking pipe takes it all at once unless a signal came
                data = data[self._proc.stdin.write(data) :]
        except OSError as exc:  # BrokenPipeError: ffmpeg is gone
            message = self._failure("ffmpeg stopped reading frames")
            self.abort()
            raise MachineError(message) from exc
        self._count += 1

    def close(self) -> None:
        """Finish the file and rename it into place.

        Raises
        ------
        RuntimeError
            If no frame was written or ffmpeg failed (the partial file is removed).
        """
        if self._done:
            return
        self._done = True
        try:
            try:
                self._proc.stdin.close()
            except OSError:  # ffmpeg already gone: its status says why
                pass
            status = self._proc.wait()
            if status != 0:  # valid frames: the machine failed (a full disk, no folder)
                raise MachineError(self._failure(f"ffmpeg exited with status {status}"))
            if self._count == 0 or not self._partial.is_file() or self._partial.stat().st_size == 0:
                raise RuntimeError(
                    f"Mp4Writer: no video written to {self.path} "
                    f"({self._count} frames sent; ffmpeg produced no file)"
                )
            os.replace(self._partial, self.path)
        except BaseException:
            self._kill()
            self._partial.unlink(missing_ok=True)
            remove_created(self._made)
            raise
        finally:
            self._stderr.close()

    def abort(self) -> None:
        """Stop ffmpeg and delete the partial file; ``path`` is untouched."""
        if self._done:
            return
        self._done = True
        try:
            self._kill()
        finally:
            self._partial.unlink(missing_ok=True)
            self._stderr.close()
            remove_created(self._made)

    def _kill(self) -> None:
        if self._proc.poll() is None:
            self._proc.kill()
        self._proc.wait()
        try:
            self._proc.stdin.close()
        except OSError:  # the pipe's last bytes had no reader
            pass

    def _failure(self, what: str) -> str:
        """``cannot write <path>: ffmpeg: <its last error line> (<what>)``, one line."""
        self._stderr.seek(0)
        lines = self._stderr.read().decode(errors="replace").strip().splitlines()[-1:]
        why = f"ffmpeg: {lines[0].strip()}" if lines else "ffmpeg said nothing"
        return f"cannot write {self.path}: {why} ({what})"

    def __enter__(self) -> Mp4Writer:
        return self

    def __exit__(self, exc_type, exc, tb) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()


def _enlarge_pipe(fd: int, size: int) -> None:
    """Ask for ``size`` bytes of capacity in the pipe ``fd`` (Linux only; the kernel rounds
    it up to pages and refuses more than ``/proc/sys/fs/pipe-max-size``, 1 MiB by default,
    then the pipe keeps its default size, 64 KiB)."""
    try:
        import fcntl

        fcntl.fcntl(fd, fcntl.F_SETPIPE_SZ, size)
    except (ImportError, AttributeError, OSError):  # not Linux, or over the limit
        pass
