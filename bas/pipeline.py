"""Scene -> frames -> files: the work behind ``bas-render`` and every ``bas-batch`` job.

The simulation runs from frame 0 (a frame's pose depends on all the frames before it); only the
frames asked for are drawn and written. It runs ahead of the drawing by
:data:`SIMULATE_AHEAD_FRAMES` frames at a time, since nothing drawn feeds back into it (the
frame states are immutable), optionally on a thread of its own while frames are drawn
(:func:`simulated_on_thread`, ``RenderOptions(simulate_on_thread=True)``): the renderer
waits for the rasteriser in ``glReadPixels`` and for ffmpeg's pipe with the GIL released,
and the simulation's Python runs meanwhile. Every
output is written atomically, so a failed or interrupted render leaves nothing that looks
complete.
"""

from __future__ import annotations

import contextlib
import io
import itertools
import os
import pickle
import queue
import signal
import sys
import threading
import time
import traceback
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from types import MappingProxyType

import numpy as np

from bas.camera import Camera, default_camera
from bas.export.track import PoseTrack
from bas.scene import LoadedScene, Session
from bas.state import FrameState

__all__ = [
    "RenderOptions",
    "RenderResult",
    "Simulated",
    "render_scene",
    "scene_floor_rect",
    "simulated_ahead",
    "simulated_in_process",
    "simulated_on_thread",
    "SIMULATE_AHEAD_FRAMES",
]

#: Frames simulated in one run before they are drawn. Run after run, the simulation's code and
#: data stay in the CPU's caches, and so do the drawing's: in the bar scene's render, simulating
#: one frame between two drawings cost 1.46 ms a frame and drawing 8.17; in runs of 32, 0.96
#: (what the simulation costs alone) and 7.87 (docs/rendering.md, "Benchmark"). The states
#: held are small (a few kB an actor a frame).
SIMULATE_AHEAD_FRAMES = 32

#: Channels of the pictures handed to the MP4 writer: 4, RGBA read back as the framebuffer
#: holds it (llvmpipe repacks every pixel for RGB: ~1 ms a frame at 640x480) and given to
#: ffmpeg as ``rgb0``; the same file, byte for byte, as from RGB (docs/rendering.md, "The
#: read-back").
MP4_CHANNELS = 4

#: Channels of the pictures handed to the PNG writer: 4 too, RGBA read back (the repacking to
#: RGB saved, ~1 ms a 640x480 frame) and the alpha dropped in the copy the PNG encoder makes
#: of every row anyway: the same PNG files, byte for byte (docs/rendering.md, "The read-back").
PNG_CHANNELS = 4


@dataclass
class RenderOptions:
    """What to render and where. ``out`` is a folder (PNG frames; the MP4 ``<name>.mp4``
    inside it unless ``out`` ends with .mp4)."""

    out: Path
    format: str = "png"
    camera: str | None = None
    style: str = "wireframe"
    size: tuple[int, int] = (640, 480)
    antialias: int = 4  # samples a pixel: 0, 2, 4 or 8 (docs/rendering.md, "Antialiasing")
    frames: slice = field(default_factory=lambda: slice(None))
    track: Path | None = None
    bvh: Path | None = None
    gltf: Path | None = None
    plan_map: Path | None = None
    curves: Path | None = None
    platform: str | None = None
    draw: bool = True  # False: simulate and export only
    # PNG frames compressed and written on a thread while the next frame is drawn (~1.6x
    # faster on two cores); bas-batch's workers write in their own thread instead, since the
    # pool's workers are what spreads a batch over the cores
    background_writes: bool = True
    # True: the simulation on a thread of its own, running ahead of the drawing
    # (simulated_on_thread); False (the default): in the render loop's thread, between runs
    # of drawing. The same frames either way (a test compares the bytes written). Not the
    # default: no gain measured at 0 or 4 samples on two cores shared with other work, and
    # ~1.16x the CPU a frame (the GIL handed over at every GL call; docs/rendering.md,
    # "The frame's budget")
    simulate_on_thread: bool = False
    # True: the simulation in a process of its own (forked), running ahead of the drawing
    # and sending the frame states through a pipe (simulated_in_process): the same frames,
    # to the bit. Not the default: ~6 % of the wall at 0 samples on a quiet 2-core machine,
    # nothing at 4, for ~4 % more CPU (docs/rendering.md, "The frame's budget"). Where the
    # system cannot fork, the loop's own thread simulates
    simulate_in_process: bool = False


@dataclass
class Simulated:
    """A scene's frame states simulated beforehand (``bas-batch`` simulates a group of
    variants that differ only in how they are drawn once): ``states`` from frame 0 on, at least
    as many as the render needs, and the ``notes`` of that simulation (failed skills, entries
    not run)."""

    states: list[FrameState]
    notes: list[str] = field(default_factory=list)


@dataclass
class RenderResult:
    frames: int
    seconds: float
    output: Path | None
    outputs: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)  # failed skills, entries not run


def scene_floor_rect(scene: LoadedScene) -> tuple[float, float, float, float]:
    (w, d), (cx, cz) = scene.spec.floor.size, scene.spec.floor.centre
    return (cx - w / 2, cz - d / 2, cx + w / 2, cz + d / 2)


def output_path(scene: LoadedScene, opts: RenderOptions) -> Path:
    if opts.format == "mp4":
        return opts.out if opts.out.suffix == ".mp4" else opts.out / f"{scene.name}.mp4"
    return opts.out


def render_scene(
    scene: LoadedScene,
    opts: RenderOptions,
    renderer=None,
    progress: Callable[[int, int], None] | None = None,
    simulated: Simulated | None = None,
) -> RenderResult:
    """Simulate ``scene`` and write what ``opts`` asks for.

    Parameters
    ----------
    renderer : bas.render.Renderer, optional
        Reused if given (a batch worker keeps one per process); resized to ``opts.size``.
    progress : callable(done, total), optional
    simulated : Simulated, optional
        This scene's frame states, simulated beforehand: drawn instead of simulating again
        (the pose track is written from them; the other exports need the live simulation and
        are refused with them).
    """
    t0 = time.perf_counter()
    length = scene.spec.length
    start, stop, step = opts.frames.indices(length)
    if step != 1:
        raise ValueError("--frames takes A:B (a step is not supported)")
    wanted = range(start, stop)
    if simulated is not None and (opts.bvh or opts.gltf or opts.plan_map or opts.curves):
        raise ValueError("render_scene: only the pose track can be written from Simulated states")
    if simulated is not None and len(simulated.states) < stop:
        raise ValueError(f"render_scene: {len(simulated.states)} simulated states, {stop} needed")
    session = Session(scene) if simulated is None else None
    track = (
        PoseTrack(scene.spec.fps)
        if (opts.track or opts.bvh or opts.gltf or opts.plan_map or opts.curves)
        else None
    )
    writer = None
    out = output_path(scene, opts) if opts.draw else None
    cameras = scene.cameras
    if opts.camera is not None and opts.camera not in cameras:
        raise ValueError(
            f"no camera {opts.camera!r} in {scene.path}; it has: {', '.join(cameras) or 'none'}"
        )
    floor = scene_floor_rect(scene)
    fallback = default_camera(floor)
    if opts.draw:
        from bas.render import Mp4Writer, PngSequenceWriter, Renderer

        if renderer is None:
            renderer = Renderer(
                *opts.size,
                style=opts.style,
                platform=opts.platform,
                background=scene.spec.render.background,
                floor=floor,
                antialias=opts.antialias,
            )
        else:
            renderer.resize(*opts.size)
            renderer.antialias = opts.antialias
        writer = (
            Mp4Writer(out, scene.spec.fps, opts.size, channels=MP4_CHANNELS)
            if opts.format == "mp4"
            else PngSequenceWriter(out, background=opts.background_writes)
        )
    # the picture is read back straight into the buffer the writer takes, when the writer is
    # done with it before the next frame (MP4: into ffmpeg's pipe; PNG written in this thread)
    # or, for PNG frames written on a thread, into a new array a frame; RGBA either way, the
    # framebuffer's layout (PNG_CHANNELS, MP4_CHANNELS)
    buffer = None
    if writer is not None and opts.format == "mp4":
        buffer = np.empty((opts.size[1], opts.size[0], MP4_CHANNELS), np.uint8)
    elif writer is not None and not opts.background_writes:
        buffer = np.empty((opts.size[1], opts.size[0], PNG_CHANNELS), np.uint8)
    fresh = writer is not None and opts.format != "mp4" and opts.background_writes
    states = []
    with writer if writer is not None else contextlib.nullcontext():  # atomic: abort on error
        done = 0
        if simulated is not None:
            source = contextlib.nullcontext(iter(simulated.states[:stop]))
        elif opts.simulate_in_process and can_fork():
            source = contextlib.closing(simulated_in_process(session, stop, SIMULATE_AHEAD_FRAMES))
        elif opts.simulate_on_thread:
            source = contextlib.closing(
                simulated_on_thread(session.frames(stop), SIMULATE_AHEAD_FRAMES)
            )
        else:
            source = contextlib.nullcontext(
                simulated_ahead(session.frames(stop), SIMULATE_AHEAD_FRAMES)
            )
        with source as frames:
            for state in frames:
                if track is not None and state.frame in wanted:
                    track.add(state)
                    states.append(state)
                if state.frame < start:
                    continue
                if writer is not None:
                    cam: Camera = cameras.get(opts.camera or state.camera, fallback)
                    if fresh:  # the writer's thread holds the last ones
                        buffer = np.empty((opts.size[1], opts.size[0], PNG_CHANNELS), np.uint8)
                    image = renderer.render(state, cam, out=buffer)
                    if opts.format == "mp4":
                        writer.write(image)
                    else:  # frame_NNNNN.png, NNNNN the scene frame (--frames 25:27: 25, 26)
                        writer.write(image, state.frame)
                done += 1
                if progress:
                    progress(done, len(wanted))
    outputs = [out] if out else []
    if opts.track:
        outputs.append(track.write(opts.track))
    if simulated is not None:
        return RenderResult(len(wanted), time.perf_counter() - t0, out, outputs, simulated.notes)
    outputs += _exports(scene, opts, states, session.callbacks)
    return RenderResult(len(wanted), time.perf_counter() - t0, out, outputs, session_notes(session))


def session_notes(session: Session) -> list[str]:
    """What went wrong in a simulation that did not stop it: failed skills, entries not run."""
    return [
        f"{c.actor}: {c.skill} (process {c.process}) failed at frame {c.frame}: {c.reason}"
        for c in session.callbacks
        if not c.ok
    ] + session.skipped


def simulated_ahead(frames: Iterator[FrameState], n: int) -> Iterator[FrameState]:
    """The states of ``frames`` in order, ``n`` of them computed before the first of them is
    given (the simulation runs in runs of ``n`` frames; an error in it is raised before the
    states of its run are given)."""
    while True:
        run = list(itertools.islice(frames, n))
        if not run:
            return
        yield from run


#: Runs of :data:`SIMULATE_AHEAD_FRAMES` states :func:`simulated_on_thread` holds ready at most.
THREAD_RUNS_AHEAD = 2


def simulated_on_thread(
    frames: Iterator[FrameState], n: int, runs_ahead: int = THREAD_RUNS_AHEAD
) -> Iterator[FrameState]:
    """The states of ``frames`` in order, computed on a thread of their own in runs of ``n``
    (as :func:`simulated_ahead`), at most ``runs_ahead`` runs ahead of the one being given.

    The simulation is single-threaded as ever (the one thread steps it, in order), so the
    states are those :func:`simulated_ahead` gives, to the bit. What it buys: the consumer's
    waits with the GIL released (``glReadPixels`` while the rasteriser's threads draw, a
    blocking write to ffmpeg's pipe) are spent simulating (docs/rendering.md, "The frame's
    budget"). An error in the simulation is raised, with its traceback, after the states of
    the runs completed before it (as :func:`simulated_ahead`). Closing the generator (an
    error in the drawing, Ctrl-C) stops the thread after the run it is in and waits for it,
    so nothing steps the simulation once this returns or raises."""
    from bas.render._platform import interrupts_held, taken  # neither imports OpenGL

    ready: queue.Queue = queue.Queue(maxsize=max(1, int(runs_ahead)))
    stop = threading.Event()
    end, empty = object(), object()

    def put(item) -> bool:
        while not stop.is_set():
            try:
                ready.put(item, timeout=0.05)
                return True
            except queue.Full:
                continue
        return False

    def produce() -> None:
        try:
            while not stop.is_set():
                run = list(itertools.islice(frames, n))
                if not run:
                    break
                if not put(run):
                    return
        except BaseException as exc:  # handed to the consumer, raised there
            put(exc)
            return
        put(end)

    worker = threading.Thread(target=produce, name="bas-simulation", daemon=True)
    worker.start()
    try:
        while True:
            # SIGINT held inside the queue's code (a KeyboardInterrupt there can leave its
            # lock taken, and the thread's next put, hence the join below, waits forever);
            # raised between the waits of at most 0.1 s
            item = taken(ready, empty=empty)
            if item is empty:
                continue
            if item is end:
                break
            if isinstance(item, BaseException):
                raise item
            yield from item
    finally:
        with interrupts_held():  # a second Ctrl-C: raised once the thread has ended
            stop.set()
            worker.join()


def can_fork() -> bool:
    """Whether :func:`simulated_in_process` can run here (a POSIX system that forks)."""
    import multiprocessing

    return "fork" in multiprocessing.get_all_start_methods()


def _mappingproxy(items: dict) -> MappingProxyType:
    return MappingProxyType(items)


def _dumps(obj) -> bytes:
    """``obj`` pickled, the frame states' read-only mappings (``MappingProxyType``, which
    pickle refuses) as mappings of the same items."""
    buffer = io.BytesIO()
    pickler = pickle.Pickler(buffer, pickle.HIGHEST_PROTOCOL)
    pickler.dispatch_table = {MappingProxyType: lambda m: (_mappingproxy, (dict(m),))}
    pickler.dump(obj)
    return buffer.getvalue()


def _simulate_into(conn, session: Session, stop: int, n: int, parents_end, parent: int) -> None:
    """The forked child of :func:`simulated_in_process`: ``session``'s frames up to ``stop``,
    sent in runs of ``n`` (pickled lists of states), then ``("end", callbacks, skipped)``, or
    ``("error", exception or None, its traceback)``. Ctrl-C is the parent's to handle (it
    ends this process). The parent's end of the pipe (``parents_end``, inherited by the fork)
    is closed here, so that a send fails once the parent has gone; on Linux this process is
    also killed when the parent (process id ``parent``) dies: after a ``kill -9`` of
    ``bas-render`` nothing is left blocked on a full pipe holding its outputs open."""
    _die_with(parent)
    parents_end.close()
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        frames = session.frames(stop)
        while True:
            run = list(itertools.islice(frames, n))
            if not run:
                break
            conn.send_bytes(_dumps(("run", run)))
        conn.send_bytes(_dumps(("end", session.callbacks, session.skipped)))
    except BaseException as exc:  # handed to the parent, raised there
        text = traceback.format_exc()
        try:
            message = _dumps(("error", exc, text))
        except Exception:  # an exception that cannot be pickled: its text
            message = _dumps(("error", None, text))
        with contextlib.suppress(OSError):
            conn.send_bytes(message)
    finally:
        conn.close()


def simulated_in_process(session: Session, stop: int, n: int) -> Iterator[FrameState]:
    """The states of ``session.frames(stop)`` in order, computed in a forked process of their
    own in runs of ``n`` and sent through a pipe, while this process draws the ones before.

    The child steps the simulation alone, in order, so the states are those
    :func:`simulated_ahead` gives, to the bit (pickled floats are the same bits); at the end
    ``session.callbacks`` and ``session.skipped`` here are set to the child's, for the notes
    and the exports. An error in the simulation is raised here after the states of the runs
    before it (the exception itself where it can be pickled, else a RuntimeError; the child's
    traceback in its notes). Closing the generator (an error in the drawing, Ctrl-C) ends the
    child and waits for it. What it costs and buys: docs/rendering.md, "The frame's budget"."""
    import multiprocessing

    context = multiprocessing.get_context("fork")
    mine, theirs = context.Pipe(duplex=False)
    child = context.Process(
        target=_simulate_into,
        args=(theirs, session, stop, n, mine, os.getpid()),
        name="bas-simulation",
    )
    child.daemon = True
    child.start()
    theirs.close()
    try:
        while True:
            try:
                message = pickle.loads(mine.recv_bytes())
            except EOFError:
                raise RuntimeError(
                    f"the simulation process ended without a word (exit code {child.exitcode})"
                ) from None
            if message[0] == "run":
                yield from message[1]
            elif message[0] == "end":
                session.callbacks[:], session.skipped[:] = message[1], message[2]
                return
            else:
                _, exc, text = message
                if exc is None:
                    raise RuntimeError(f"the simulation failed:\n{text}")
                exc.add_note(f"in the simulation process:\n{text}")
                raise exc
    finally:
        with _interrupts_held():  # a second Ctrl-C: raised once the child has ended
            if child.is_alive():
                child.kill()
            child.join()
            mine.close()


def _die_with(parent: int) -> None:
    """Linux: have this (forked) process killed when its parent, process ``parent``, ends
    (``PR_SET_PDEATHSIG``), and end it now if that one has gone already; elsewhere nothing
    (the pipe's broken end then stops it at its next send)."""
    if not sys.platform.startswith("linux"):
        return
    import ctypes

    with contextlib.suppress(OSError, AttributeError):
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, signal.SIGKILL, 0, 0, 0)  # 1: PR_SET_PDEATHSIG
    if os.getppid() != parent:  # it died before the call
        os._exit(1)


def _interrupts_held():
    from bas.render._platform import interrupts_held  # does not import OpenGL

    return interrupts_held()


def _exports(scene: LoadedScene, opts: RenderOptions, states, callbacks) -> list[Path]:
    """Write the exports ``opts`` asks for from the frame ``states`` and the run's record of
    the skills that ended (``callbacks``, :class:`bas.motion.Completion`): the figures, the
    planned paths and the skills still running are in the states; nothing here reads the
    world."""
    out: list[Path] = []
    if not states:
        return out
    if opts.bvh:
        from bas.export.bvh import write_bvh_dir

        write_bvh_dir(opts.bvh, states)
        out.append(opts.bvh)
    if opts.gltf:
        from bas.export.gltf import write_glb

        write_glb(opts.gltf, states)
        out.append(opts.gltf)
    if opts.plan_map:
        from bas.export.planmap import write_plan_map

        paths = {n: list(a.planned_path) for n, a in states[-1].actors.items()}
        write_plan_map(opts.plan_map, states, planned_paths=paths)
        out.append(opts.plan_map)
    if opts.curves:
        from bas.export.curves import write_curves

        actor = next(iter(states[0].actors), None)
        if actor is not None:
            spans = skill_spans(callbacks, states[-1], actor)
            write_curves(
                opts.curves, states, actor, _default_dofs(states[0].actors[actor]), spans=spans
            )
            out.append(opts.curves)
    return out


def skill_spans(callbacks, last: FrameState, actor: str) -> list[tuple[str, int, int]]:
    """The skills ``actor`` ran as ``(skill, first frame, last frame)``: those that ended
    (``callbacks``, in the order they ended), then those still running at the ``last`` frame
    state (ending there)."""
    spans = [(c.skill, c.start, c.frame) for c in callbacks if c.actor == actor]
    a = last.actors.get(actor)
    if a is not None:
        spans += [(skill, invoked, last.frame) for skill, invoked in a.running]
    return spans


def _default_dofs(actor) -> list[str]:
    wanted = ["body.Y", "l_femur.Z", "r_femur.Z", "l_tibia.Z", "r_arm.Z", "r_biceps.Z"]
    return [d for d in wanted if d.split(".")[0] in actor.limbs]


def tty_progress(stream=None) -> Callable[[int, int], None] | None:
    """A one-line progress bar on a terminal (``stream``, default: the current
    ``sys.stderr``), or None when it is not one."""
    stream = sys.stderr if stream is None else stream
    if not stream.isatty():
        return None
    t0 = time.perf_counter()

    def show(done: int, total: int) -> None:
        width = 30
        k = int(width * done / max(total, 1))
        fps = done / max(time.perf_counter() - t0, 1e-9)
        stream.write(f"\r[{'#' * k}{'.' * (width - k)}] {done}/{total} frames {fps:5.1f} fps")
        if done == total:
            stream.write("\n")
        stream.flush()

    return show
