"""What the renderer keeps between frames: a frame drawn as the one before gets that picture
again (and whatever changes what is drawn is drawn), not after another renderer drew; one cast
node and GL vertex array for the whole run, rewritten in place and grown for a crowd."""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
import pytest
from render_frames import PARALLEL, PERSPECTIVE, _moved_glass, make_frame

from bas.render import Renderer
from bas.render.synthetic import stick_actor as make_actor
from bas.state import FrameState, PropState


def _dropped_glass2(frame: FrameState) -> FrameState:
    props = dict(frame.props)
    held = props["glass2"]
    props["glass2"] = PropState("glass2", "glass", held.size, held.colour, held.prop2world)
    return FrameState(frame.frame, 25, frame.actors, MappingProxyType(props), frame.areas)


@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_a_frame_drawn_as_the_one_before_gets_that_picture_again(style):
    with Renderer(160, 120, style=style) as r:
        first = r.render(make_frame(0), PERSPECTIVE)
        again = r.render(make_frame(1), PERSPECTIVE)  # the next frame, nothing moved
        assert r.frames_reused == 1
        assert again is not first and again.flags.writeable
        np.testing.assert_array_equal(again, first)
        again[:] = 0  # the caller's own array: the picture kept is not touched
        np.testing.assert_array_equal(r.render(make_frame(2), PERSPECTIVE), first)
        assert r.frames_reused == 2
        # whatever changes what is drawn is drawn: the camera, a free prop, an actor by a
        # millimetre, each differing from the picture before; a held prop let go where it
        # is (drawn as a prop of its own now, not with the cast: the same lines in wireframe)
        changes = [
            (make_frame(3), PARALLEL),
            (make_frame(4), PERSPECTIVE),
            (_moved_glass(make_frame(5), 0.2), PERSPECTIVE),
            (make_frame(6, shift=0.001), PERSPECTIVE),
            (_dropped_glass2(make_frame(7, shift=0.001)), PERSPECTIVE),
        ]
        before = r.render(make_frame(2), PERSPECTIVE)
        for frame, camera in changes:
            image = r.render(frame, camera)
            assert r.frames_reused == 3, frame.frame  # only the unchanged make_frame(2)
            if frame.frame < 7:
                assert np.any(image != before), frame.frame
            before = image
        r.resize(120, 90)
        assert r.render(_dropped_glass2(make_frame(8, shift=0.001)), PERSPECTIVE).shape == (
            90,
            120,
            3,
        )
        assert r.frames_reused == 3


def test_a_picture_is_not_reused_after_another_renderer_drew():
    with Renderer(160, 120) as r, Renderer(160, 120) as other:
        first = r.render(make_frame(0), PERSPECTIVE)
        other.render(make_frame(0, shift=0.5), PARALLEL)  # the context's last picture now
        np.testing.assert_array_equal(r.render(make_frame(1), PERSPECTIVE), first)
        assert r.frames_reused == 0  # drawn again
        np.testing.assert_array_equal(r.render(make_frame(2), PERSPECTIVE), first)
        assert r.frames_reused == 1


def _crowd(n: int) -> FrameState:
    frame = make_frame()
    actors = {
        f"a{i}": make_actor(
            f"a{i}",
            (0.2, 0.3 + 0.005 * i, 0.5),
            (-2.0 + 0.2 * (i % 20), 0.0, -1.0 + 0.3 * (i // 20)),
            7.0 * i,
        )
        for i in range(n)
    }
    return FrameState(0, 25, MappingProxyType(actors), frame.props, frame.areas)


@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_cast_is_rewritten_in_place_and_grows(style):
    # one cast node and GL vertex array for the whole run; a frame with more vertices than the
    # buffer holds grows it; fewer vertices, or none, after more draw only what is there now
    frames = [
        make_frame(),
        _crowd(120),
        make_frame(shift=0.3),
        FrameState(0, 25, props=make_frame().props, areas=make_frame().areas),
        make_frame(),
    ]
    with Renderer(160, 120, style=style) as r:
        r.render(frames[0], PERSPECTIVE)
        cast, vaid = r._static.cast, r._static.cast._vaid
        images = [r.render(f, PERSPECTIVE) for f in frames]
        assert r._static.cast is cast and cast._vaid == vaid
        # 120 actors: 4,632 line vertices (the buffer doubles to 8,192) or 82,368 box corners
        assert len(cast._host) > 4096 and cast._gl_capacity == len(cast._host)
    for frame, image in zip(frames, images):
        with Renderer(160, 120, style=style) as fresh:
            np.testing.assert_array_equal(fresh.render(frame, PERSPECTIVE), image)
    assert np.any(images[1] != images[0]) and np.any(images[3] != images[0])


def _drawn_block(positions, colours) -> np.ndarray:
    block = np.empty((len(positions), 7), np.float32)
    block[:, :3], block[:, 3:6], block[:, 6] = positions, np.asarray(colours)[:, :3], 1.0
    return block


@pytest.mark.parametrize("scene_name", ["bar", "greetings"])
def test_the_batched_wireframe_cast_is_cast_vertices_to_the_bit(scene_name):
    # write_cast computes the wireframe cast for all actors at once into the staged array:
    # the float32 vertices drawn are cast_vertices' own, every frame (bar: props held)
    from pathlib import Path

    from bas.pipeline import scene_floor_rect
    from bas.render._scene import cast_vertices, write_cast
    from bas.scene import Session, load_scene

    scene = load_scene(Path(__file__).resolve().parents[1] / "scenes" / f"{scene_name}.yaml")
    states = list(Session(scene).frames(scene.spec.length))
    frames = states + [_crowd(7), make_frame(), FrameState(0, 25, props=make_frame().props)]
    with Renderer(32, 24, floor=scene_floor_rect(scene)) as r:
        r.render(states[0], PERSPECTIVE)
        static = r._static
        for frame in frames:
            write_cast(frame, static)
            want = _drawn_block(*cast_vertices(frame, static))
            got = static.cast._host[: static.cast.count]
            assert got.shape == want.shape and got.tobytes() == want.tobytes(), frame.frame
    if scene_name == "bar":
        assert any(p.held_by for s in states for p in s.props.values())
