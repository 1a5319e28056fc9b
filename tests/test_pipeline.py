"""The pipeline behind bas-render: the simulation runs ahead of the drawing in runs of frames,
and what it hands over is exactly what the simulation alone computes."""

import subprocess
import sys
import textwrap
import time
from pathlib import Path

import numpy as np
import pytest

from bas.export.track import read_track
from bas.pipeline import SIMULATE_AHEAD_FRAMES, RenderOptions, render_scene, simulated_ahead
from bas.scene import Session, load_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"


def _logged(n, log, fail_at=None):
    for i in range(n):
        if i == fail_at:
            raise RuntimeError(f"step {i} failed")
        log.append(("made", i))
        yield i


def test_the_simulation_runs_ahead_in_runs_and_gives_every_state_in_order():
    log = []
    for i in simulated_ahead(_logged(7, log), 3):
        log.append(("given", i))
    made = lambda *i: [("made", k) for k in i]  # noqa: E731
    given = lambda *i: [("given", k) for k in i]  # noqa: E731
    assert log == (
        made(0, 1, 2) + given(0, 1, 2) + made(3, 4, 5) + given(3, 4, 5) + made(6) + given(6)
    )


def test_an_error_in_a_run_is_raised_before_its_states_are_given():
    given = []
    with pytest.raises(RuntimeError, match="step 4 failed"):
        for i in simulated_ahead(_logged(9, [], fail_at=4), 3):
            given.append(i)
    assert given == [0, 1, 2]  # frame 3 was made, but its run did not finish


def test_the_rendered_pose_track_is_the_simulations_own(tmp_path):
    # More frames than one run ahead, from a frame inside the first run: every frame asked for
    # carries the simulation's own numbers to the last bit.
    scene = load_scene(SCENES / "greetings.yaml")
    start, stop = 5, SIMULATE_AHEAD_FRAMES * 2 + 3
    track = tmp_path / "t.npz"
    render_scene(
        scene, RenderOptions(out=tmp_path / "o", frames=slice(start, stop), track=track, draw=False)
    )
    z = read_track(track)
    states = list(Session(scene).frames(stop))[start:]
    assert list(z["frames"]) == list(range(start, stop))
    for name in states[0].actors:
        want = np.stack([s.actors[name].limb2world for s in states])
        np.testing.assert_array_equal(z[f"actor/{name}/world"], want)


@pytest.mark.slow  # ffmpeg
def test_the_mp4_from_rgba_pictures_is_the_one_from_rgb_pictures(tmp_path):
    """The pipeline reads the pictures back as RGBA for the MP4 (the framebuffer's own
    layout) and hands them to ffmpeg as rgb0: the file is the same bytes as one written from
    each frame's RGB picture, drawn alone."""
    from bas.camera import default_camera
    from bas.pipeline import MP4_CHANNELS, scene_floor_rect
    from bas.render import Mp4Writer, Renderer

    assert MP4_CHANNELS == 4
    scene = load_scene(SCENES / "greetings.yaml")
    size = (160, 120)
    render_scene(
        scene,
        RenderOptions(out=tmp_path / "a.mp4", format="mp4", size=size, frames=slice(0, 40)),
    )
    fallback = default_camera(scene_floor_rect(scene))
    with Renderer(
        *size, floor=scene_floor_rect(scene), background=scene.spec.render.background
    ) as r:
        with Mp4Writer(tmp_path / "b.mp4", scene.spec.fps, size) as w:
            for state in Session(scene).frames(40):
                w.write(r.render(state, scene.cameras.get(state.camera, fallback)))
    assert (tmp_path / "a.mp4").read_bytes() == (tmp_path / "b.mp4").read_bytes()


@pytest.mark.parametrize("background", [True, False])
def test_the_png_frames_from_rgba_pictures_are_the_ones_from_rgb_pictures(tmp_path, background):
    """PNG frames are read back as RGBA too (in the writer's thread a new array a frame, in
    the render loop's one buffer) and the alpha dropped in the encoder's row copy: each file
    is the same bytes as the PNG of that frame's RGB picture, drawn alone."""
    from bas.camera import default_camera
    from bas.pipeline import PNG_CHANNELS, scene_floor_rect
    from bas.render import Renderer
    from bas.render._png import encode_png

    assert PNG_CHANNELS == 4
    scene = load_scene(SCENES / "bar.yaml")
    size, frames = (96, 72), slice(150, 162)  # figures moving and a prop held
    out = tmp_path / "png"
    render_scene(
        scene,
        RenderOptions(out=out, size=size, frames=frames, background_writes=background),
    )
    fallback = default_camera(scene_floor_rect(scene))
    with Renderer(
        *size, floor=scene_floor_rect(scene), background=scene.spec.render.background
    ) as r:
        states = list(Session(scene).frames(frames.stop))[frames.start :]
        assert any(p.held_by for s in states for p in s.props.values())
        for state in states:
            rgb = r.render(state, scene.cameras.get(state.camera, fallback))
            assert rgb.shape == (size[1], size[0], 3)
            got = (out / f"frame_{state.frame:05d}.png").read_bytes()
            assert got == encode_png(rgb)


def _running(pid: int) -> bool:
    """Whether process ``pid`` exists and has not ended (a zombie has ended)."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return False
    return stat.rsplit(")", 1)[1].split()[0] not in ("Z", "X")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="PR_SET_PDEATHSIG, /proc")
def test_a_killed_render_leaves_no_simulation_process_behind():
    # kill -9 of a render simulating in a process of its own (RenderOptions(
    # simulate_in_process=True)): the simulation's process ends with it (before, it went on,
    # blocked on a full pipe whose reading end it held itself, keeping stdout and stderr open)
    code = textwrap.dedent(f"""\
        import multiprocessing, time
        from bas.pipeline import simulated_in_process
        from bas.scene import Session, load_scene
        scene = load_scene({str(SCENES / "bar.yaml")!r})
        frames = simulated_in_process(Session(scene), scene.spec.length, 8)
        next(frames)
        (child,) = multiprocessing.active_children()
        print(child.pid, flush=True)
        time.sleep(120)
        """)
    proc = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE)
    try:
        child = int(proc.stdout.readline())
        assert _running(child)
    finally:
        proc.kill()
        proc.wait()
    deadline = time.monotonic() + 20
    while _running(child) and time.monotonic() < deadline:
        time.sleep(0.05)
    assert not _running(child)
    proc.stdout.close()
