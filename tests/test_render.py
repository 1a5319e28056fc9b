"""Renderer and camera (the frame writers: tests/test_writers.py).

Golden images (tests/golden/*.png, 160x120) are compared with a tolerance that survives a Mesa
minor version: a pixel "differs" when any channel differs by more than GOLDEN_CHANNEL_TOL, and
at most GOLDEN_MAX_FRACTION of the pixels may differ. Regenerate them (then look at them!) with

    BAS_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/test_render.py

On a mismatch the test writes ``<name>_actual.png`` and ``<name>_diff.png`` under its tmp_path
and names them in the assertion message.
"""

from __future__ import annotations

import ctypes.util
import os
import subprocess
import sys
from pathlib import Path
from types import MappingProxyType

import numpy as np
import pytest
from golden_compare import GOLDEN_PLATFORM, compare_with_golden  # noqa: E402

from bas import geometry as g
from bas.camera import Camera, default_camera
from bas.render import RenderBackendError, Renderer
from bas.render.synthetic import STAND
from bas.render.synthetic import stick_actor as make_actor
from bas.state import AreaState, FrameState, PropState

REPO = Path(__file__).resolve().parents[1]

# ---------------------------------------------------------------------------------------------
# Synthetic frame states: stick figures from hand-made joint positions (bas.render.synthetic,
# shared with bench/render_bench.py), a table, a chair, two glasses (one held), two areas.
# ---------------------------------------------------------------------------------------------

# a stride and a right arm reaching forward
_REACH = dict(STAND)
_REACH.update(
    {
        "thigh_l": (4, (0, 0.95, -0.1), (0.2, 0.53, -0.1), 0.08),
        "shin_l": (5, (0.2, 0.53, -0.1), (0.15, 0.08, -0.1), 0.06),
        "foot_l": (6, (0.15, 0.08, -0.1), (0.33, 0.02, -0.1), 0.05),
        "arm_r": (16, (0, 1.42, 0.2), (0.28, 1.30, 0.2), 0.05),
        "forearm_r": (17, (0.28, 1.30, 0.2), (0.55, 1.25, 0.2), 0.04),
        "hand_r": (18, (0.55, 1.25, 0.2), (0.65, 1.24, 0.2), 0.03),
    }
)


def make_frame(frame=0, shift=0.0, glass_colour=(0.3, 0.6, 0.9)) -> FrameState:
    john = make_actor("john", (0.15, 0.3, 0.8), (-1.0 + shift, 0.0, 0.5), 0.0, _REACH)
    mary = make_actor("mary", (0.85, 0.2, 0.25), (1.6, 0.0, -1.0), 135.0)
    bob = make_actor("bob", (0.2, 0.6, 0.25), (-0.5, 0.0, -1.6), -30.0)
    hand = mary.limb("hand_r")
    props = {
        "table": PropState(
            "table",
            "table",
            (1.2, 0.75, 0.8),
            (0.55, 0.35, 0.18),
            g.translation((0.6, 0.0, 0.6)),
            shape="rect",
        ),
        "chair": PropState(
            "chair",
            "chair",
            (0.45, 0.9, 0.45),
            (0.45, 0.3, 0.15),
            g.translation((1.55, 0.0, 0.6)) @ g.rotation_y(180.0),
            shape="rect",
        ),
        "glass": PropState(
            "glass", "glass", (0.08, 0.14, 0.08), glass_colour, g.translation((0.5, 0.75, 0.5))
        ),
        "glass2": PropState(
            "glass2",
            "glass",
            (0.08, 0.14, 0.08),
            (0.9, 0.7, 0.1),
            hand @ g.translation((0.0, -0.12, 0.0)),
            held_by="mary/hand_r",
        ),
    }
    areas = (
        AreaState("bar", (0.9, 0.75, 0.3), (-2.5, -2.5, -0.5, -0.5)),
        AreaState("stage", (0.5, 0.8, 0.9), (1.0, -2.0, 2.5, -0.5)),
    )
    return FrameState(
        frame=frame,
        fps=25,
        actors=MappingProxyType({a.name: a for a in (john, mary, bob)}),
        props=MappingProxyType(props),
        areas=areas,
    )


PERSPECTIVE = Camera(
    "persp", "perspective", eye=(4.8, 3.4, 5.2), target=(0.1, 0.6, -0.2), yfov_deg=45.0
)
PARALLEL = Camera("front", "parallel", eye=(0.3, 6.0, 9.0), target=(0.3, 0.7, -0.3), scale=2.3)
CAMERAS = {"perspective": PERSPECTIVE, "parallel": PARALLEL}


@pytest.fixture(scope="module")
def renderers():
    # the goldens hold on EGL and OSMesa alike (tests/test_backends.py runs them on OSMesa)
    made = {
        style: Renderer(160, 120, style=style, platform=GOLDEN_PLATFORM)
        for style in ("wireframe", "shaded")
    }
    yield made
    for r in made.values():
        r.close()


# ---------------------------------------------------------------------------------------------
# Golden images
# ---------------------------------------------------------------------------------------------


@pytest.mark.parametrize("projection", ["perspective", "parallel"])
@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_golden(renderers, style, projection, tmp_path):
    image = renderers[style].render(make_frame(), CAMERAS[projection])
    assert image.shape == (120, 160, 3) and image.dtype == np.uint8
    compare_with_golden(image, f"{style}_{projection}", tmp_path)


# ---------------------------------------------------------------------------------------------
# Renderer behaviour
# ---------------------------------------------------------------------------------------------


def test_render_is_deterministic_and_colour_only():
    with Renderer(160, 120, style="shaded", reuse=False) as r:  # both drawn
        a = r.render(make_frame(), PERSPECTIVE)
        b = r.render(make_frame(), PERSPECTIVE)
        assert r.frames_reused == 0
    assert a.shape == (120, 160, 3) and a.dtype == np.uint8 and a.flags.writeable
    np.testing.assert_array_equal(a, b)


@pytest.mark.parametrize("antialias", [0, 4])
@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_lean_pass_draws_the_same_pixels_as_pyrenders_own(style, antialias):
    """The lean forward pass (bas.render._colour: the static primitives drawn from one merged
    buffer) against pyrender's own pass (one draw call per node), same frames: equal to the
    byte, in both styles and both projections, with and without multisampling."""
    with Renderer(160, 120, style=style, reuse=False, antialias=antialias) as r:
        gl_renderer = r._context._renderer
        frames = [make_frame(), _moved_glass(make_frame(), 0.2), _moved_glass(make_frame(), -0.3)]
        for camera in CAMERAS.values():
            for frame in frames:  # a free prop moved: the merged buffer is written again
                lean = r.render(frame, camera)
                # the table, the chair and the free glass were drawn in one call
                assert any(run.count > 0 for run in gl_renderer._merged.placed)
                gl_renderer.lean = False
                try:
                    own = r.render(frame, camera)
                finally:
                    gl_renderer.lean = True
                np.testing.assert_array_equal(lean, own)


@pytest.mark.parametrize("size", [(160, 120), (161, 121)])
def test_read_back_into_a_given_array_top_down_either_way(size):
    """The picture read straight into the caller's array, rows turned by the driver
    (GL_MESA_pack_invert) or flipped in numpy, is the same to the byte, row 0 at the top
    (the table's top is nearer the picture's top than its feet are)."""
    width, height = size
    with Renderer(width, height, reuse=False) as r:
        own = type(r._context._renderer)
        fresh = r.render(make_frame(), PERSPECTIVE)
        out = np.zeros((height, width, 3), np.uint8)
        assert r.render(make_frame(), PERSPECTIVE, out=out) is out
        saved = own.pack_invert
        own.pack_invert = False  # read bottom up, flipped in numpy
        try:
            flipped = r.render(make_frame(), PERSPECTIVE, out=np.zeros_like(out))
        finally:
            own.pack_invert = saved
        np.testing.assert_array_equal(out, fresh)
        np.testing.assert_array_equal(flipped, fresh)
        # up is up: the background's rows at the top, the floor's lines at the bottom
        background = np.round(np.array(r._static.scene.bg_color[:3]) * 255)
        plain = np.all(np.abs(fresh.astype(int) - background) < 2, axis=2).mean(axis=1)
        assert plain[: height // 8].mean() > plain[-height // 8 :].mean()
        for bad in (
            np.zeros((height, width, 4), np.uint8),
            np.zeros((height, width, 3), np.float32),
            np.zeros((width, height, 3), np.uint8),
            np.zeros((height, 2 * width, 3), np.uint8)[:, ::2],
        ):
            with pytest.raises(ValueError, match="out must be"):
                r.render(make_frame(), PERSPECTIVE, out=bad)


def test_drawing_order_does_not_depend_on_the_order_of_pyrenders_set_of_nodes():
    """pyrender keeps a scene's mesh nodes in a set whose order changes from run to run; the
    cast and the decor are at the same distance from the camera (both at the origin), and
    where their lines meet at one depth the first drawn shows. Ties go by name: the cast
    first, the same order whatever the set's."""
    from types import SimpleNamespace

    with Renderer(160, 120) as r:
        r.render(make_frame(), PERSPECTIVE)
        scene = r._static.scene
        nodes = list(scene.mesh_nodes)
        own = r._context._renderer
        orders = []
        for arranged in (nodes, nodes[::-1], nodes[1:] + nodes[:1]):
            fake = SimpleNamespace(
                mesh_nodes=arranged,
                main_camera_node=scene.main_camera_node,
                get_pose=scene.get_pose,
            )
            orders.append([n.name for n in own._sorted_mesh_nodes(fake)])
        assert orders[0] == orders[1] == orders[2]
        names = orders[0]
        assert names.index("cast") < names.index("decor")


def test_antialias_changes_the_picture_and_is_checked():
    frame = make_frame()
    with Renderer(160, 120, antialias=0) as r0, Renderer(160, 120, antialias=4) as r4:
        aliased, smooth = r0.render(frame, PERSPECTIVE), r4.render(frame, PERSPECTIVE)
        # without samples every pixel is either the background or a line's colour: no blends
        # of the two along the lines, which 4 samples make
        background = np.round(np.array(r0._static.scene.bg_color[:3]) * 255)
        grey = np.all(np.abs(aliased - background) < 2, axis=2)
        assert r0.antialias == 0 and r4.antialias == 4
        assert grey.mean() > 0.5 and not np.array_equal(aliased, smooth)
        near_smooth = np.all(np.abs(smooth.astype(int) - background) < 2, axis=2)
        assert near_smooth.sum() < grey.sum()  # the smooth lines' edges blend into it
        with pytest.raises(ValueError, match="antialias"):
            r0.antialias = 3
    with pytest.raises(ValueError, match="antialias"):
        Renderer(16, 12, antialias=True)


def test_more_samples_than_the_machine_offers_is_a_backend_error():
    from OpenGL import GL

    with Renderer(16, 12, antialias=0) as r:
        r.render(make_frame(), PERSPECTIVE)
        most = int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))
        if most >= 8:
            pytest.skip(f"this OpenGL offers {most} samples")
        r.antialias = 8
        with pytest.raises(RenderBackendError, match=f"at most {most}"):
            r.render(make_frame(), PARALLEL)


def _moved_glass(frame: FrameState, x: float) -> FrameState:
    props = dict(frame.props)
    props["glass"] = PropState(
        "glass", "glass", (0.08, 0.14, 0.08), (0.3, 0.6, 0.9), g.translation((x, 0.75, 0.5))
    )
    return FrameState(frame.frame, 25, frame.actors, MappingProxyType(props), frame.areas)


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


def test_static_scene_built_once_and_rebuilt_only_on_change(renderers):
    r = renderers["wireframe"]
    r.render(make_frame(), PERSPECTIVE)
    builds = r.static_builds
    first = r.render(make_frame(1, shift=0.0), PERSPECTIVE)
    moved = r.render(make_frame(2, shift=0.5), PERSPECTIVE)  # actors move: poses only
    assert r.static_builds == builds
    assert np.any(first != moved)
    r.render(make_frame(3, glass_colour=(1.0, 0.0, 0.0)), PERSPECTIVE)  # a prop's colour
    assert r.static_builds == builds + 1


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


def test_held_prop_follows_the_hand_and_free_prop_moves(renderers):
    r = renderers["shaded"]
    frame = make_frame()
    base = r.render(frame, PERSPECTIVE)
    props = dict(frame.props)
    props["glass"] = PropState(
        "glass", "glass", (0.08, 0.14, 0.08), (0.3, 0.6, 0.9), g.translation((0.9, 0.75, 0.7))
    )
    moved = r.render(
        FrameState(1, 25, frame.actors, MappingProxyType(props), frame.areas), PERSPECTIVE
    )
    assert r.static_builds >= 1
    assert np.count_nonzero(np.any(base != moved, axis=2)) > 10


def test_never_reaches_bounds(monkeypatch, renderers):
    import pyrender

    def forbidden(self):
        raise AssertionError("bounds were computed (np.infty on numpy 2 in pyrender 0.1.45)")

    for cls in (pyrender.Mesh, pyrender.Primitive, pyrender.Scene):
        monkeypatch.setattr(cls, "bounds", property(forbidden))
    frame = make_frame(shift=0.2, glass_colour=(0.2, 0.9, 0.9))  # forces a static rebuild
    for r in renderers.values():
        for camera in CAMERAS.values():
            r.render(frame, camera)


def test_baked_light_by_hand():
    from bas.meshes import AMBIENT, KEY_LIGHT, lit_colours

    to_light = np.array([0.0, 0.6, 0.8])
    normals = np.array([[0.0, 0.6, 0.8], [0.0, 1.0, 0.0], [0.0, -0.6, -0.8], [1.0, 0.0, 0.0]])
    got = lit_colours((0.8, 0.4, 0.2), normals, to_light)
    # facing the light: the colour as given; 0.6 of the way: (0.3 + 0.7 * 0.6) ** (1 / 2.2);
    # facing away or edge-on: ambient only
    factors = np.array(
        [1.0, (AMBIENT + KEY_LIGHT * 0.6) ** (1 / 2.2), AMBIENT ** (1 / 2.2), AMBIENT ** (1 / 2.2)]
    )
    np.testing.assert_allclose(got[:, :3], np.outer(factors, (0.8, 0.4, 0.2)), rtol=1e-6)
    np.testing.assert_array_equal(got[:, 3], 1.0)


def test_shaded_faces_show_the_key_light_and_follow_a_turned_prop():
    # A red box seen face-on by a parallel camera looking down -z: the key light comes from
    # above-left of the camera, (-0.35, 0.6, 1) / |.| towards it, so the front face (normal
    # +z) shows (0.3 + 0.7 * 0.821) ** (1 / 2.2) = 0.941 of its red. Turned 90 degrees about
    # y the box shows another face, as lit; turned 45 degrees, two faces, each lit for its
    # own normal (the light is re-baked when a prop turns).
    camera = Camera("front", "parallel", eye=(0.0, 1.0, 10.0), target=(0.0, 1.0, 0.0), scale=2.0)
    to_light = np.array([-0.35, 0.6, 1.0]) / np.linalg.norm([-0.35, 0.6, 1.0])

    def red_of(normal):
        return 255 * (0.3 + 0.7 * max(0.0, float(np.dot(normal, to_light)))) ** (1 / 2.2)

    def frame(turn_deg):
        box = PropState("box", "box", (1.0, 2.0, 1.0), (1.0, 0.0, 0.0), g.rotation_y(turn_deg))
        return FrameState(0, 25, props=MappingProxyType({"box": box}))

    with Renderer(
        160, 120, style="shaded", background=(0.0, 0.0, 0.0), floor=(-0.5, -0.5, 0.5, 0.5)
    ) as r:
        front = r.render(frame(0.0), camera)
        assert abs(int(front[60, 80, 0]) - red_of((0, 0, 1))) <= 2
        turned = r.render(frame(45.0), camera)
        # rotation_y(45) turns the box's -x face to (-cos 45, 0, sin 45), seen at the left,
        # and its +z face to (sin 45, 0, cos 45), seen at the right
        s = np.sqrt(0.5)
        assert abs(int(turned[60, 70, 0]) - red_of((-s, 0, s))) <= 3
        assert abs(int(turned[60, 90, 0]) - red_of((s, 0, s))) <= 3
        assert r.static_builds == 1  # the light was re-baked, the scene not rebuilt


def test_a_prop_may_be_called_decor():
    # the floor's solid is not one of the props: a prop named "decor" changes nothing
    def frame(name):
        box = PropState(name, "box", (0.5, 0.5, 0.5), (0.2, 0.5, 0.9), g.translation((1, 0, 0)))
        return FrameState(0, 25, props=MappingProxyType({name: box}))

    with Renderer(160, 120, style="shaded") as r:
        named_box = r.render(frame("box"), PERSPECTIVE)
    with Renderer(160, 120, style="shaded") as r:
        np.testing.assert_array_equal(r.render(frame("decor"), PERSPECTIVE), named_box)


def test_parallel_projection_scale_is_half_height_in_metres():
    # a 1 x 2 x 1 m counter seen from the front by a parallel camera: the view spans
    # y in [1 - 2, 1 + 2] and x in +-(2 * 160/120), so the counter fills rows 30..89 and
    # columns 65..94 of a 160x120 image.
    camera = Camera("front", "parallel", eye=(0.0, 1.0, 10.0), target=(0.0, 1.0, 0.0), scale=2.0)
    counter = PropState("counter", "counter", (1.0, 2.0, 1.0), (1.0, 0.0, 0.0), g.identity())
    frame = FrameState(0, 25, props=MappingProxyType({"counter": counter}))
    with Renderer(
        160, 120, style="shaded", background=(0.0, 0.0, 0.0), floor=(-0.5, -0.5, 0.5, 0.5)
    ) as r:
        image = r.render(frame, camera)
    red = (image[..., 0] > 60) & (image[..., 1] < 40) & (image[..., 2] < 40)
    rows, cols = np.nonzero(red)
    assert abs(rows.min() - 30) <= 1 and abs(rows.max() - 89) <= 1
    assert abs(cols.min() - 65) <= 1 and abs(cols.max() - 94) <= 1


def test_resize_odd_sizes_and_empty_frame():
    with Renderer(161, 121, style="wireframe") as r:
        assert r.render(make_frame(), PERSPECTIVE).shape == (121, 161, 3)
        r.resize(97, 55)
        image = r.render(FrameState(0, 25), default_camera((-5, -5, 5, 5)))
        assert image.shape == (55, 97, 3)
        assert r.floor_rect == (-5.0, -5.0, 5.0, 5.0)
        # the image is not garbled by row padding: the top rows are background only
        np.testing.assert_array_equal(image[0], np.broadcast_to(image[0, 0], (97, 3)))


def test_closing_one_renderer_keeps_the_others_working(renderers):
    before = renderers["wireframe"].render(make_frame(), PERSPECTIVE)
    extra = Renderer(64, 48, style="shaded")
    extra.render(make_frame(), PARALLEL)
    extra.close()
    extra.close()
    with pytest.raises(RuntimeError, match="closed"):
        extra.render(make_frame(), PARALLEL)
    np.testing.assert_array_equal(renderers["wireframe"].render(make_frame(), PERSPECTIVE), before)


def test_renderer_made_on_one_thread_renders_on_another():
    # An EGL context is current to one thread at a time: one created on a worker thread that
    # never renders there must not stay bound to it (a fresh process: the context is made once)
    script = """
import threading
from bas.camera import default_camera
from bas.render import Renderer
from bas.state import FrameState
made = []
t = threading.Thread(target=lambda: made.append(Renderer(32, 24)))
t.start(); t.join()
out = []
t = threading.Thread(target=lambda: out.append(made[0].render(FrameState(0, 25),
                                                default_camera((-5, -5, 5, 5)))))
t.start(); t.join()
print(out[0].shape)
"""
    r = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, timeout=120, cwd=REPO
    )
    assert r.returncode == 0 and r.stdout.strip() == "(24, 32, 3)", r.stderr[-2000:]


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(width=0, height=10), "width"),
        (dict(width=10, height=2.5), "height"),
        (dict(width=10, height=10, style="toon"), "style"),
        (dict(width=10, height=10, background=(1, 1)), "background"),
        (dict(width=10, height=10, background=(0, 0, 300)), "background"),
        (dict(width=10, height=10, platform="glx"), "platform"),
        (dict(width=10, height=10, floor=(1, 1, 0, 2)), "floor"),
    ],
)
def test_renderer_validation(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Renderer(**kwargs)


def test_other_platform_in_the_same_process_is_refused(renderers):
    with pytest.raises(RenderBackendError, match="already renders with platform='egl'"):
        Renderer(16, 16, platform="osmesa")


def _run_python(code: str) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.pop("PYOPENGL_PLATFORM", None)
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "tests")])
    return subprocess.run(
        [sys.executable, "-c", code],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )


@pytest.mark.parametrize("imported, wanted", [("glx", "egl"), ("osmesa", "egl"), ("egl", "osmesa")])
def test_opengl_imported_with_another_platform_renders_or_is_refused_by_name(imported, wanted):
    """OpenGL imported first under PYOPENGL_PLATFORM=imported, then a Renderer asks for
    ``wanted``: if the platform PyOpenGL loaded can serve ``wanted`` (PyOpenGL 4's one Linux
    platform serves EGL for the 'glx' key too) a frame is drawn; otherwise one clear refusal
    that names the loaded platform and how to choose before starting Python. Asserted on what
    the loaded platform can do, so it holds on PyOpenGL 3.1.x (one class per platform) and 4.x."""
    api = {"egl": "EGL", "osmesa": "OSMesa"}[wanted]
    code = (
        f"import os; os.environ['PYOPENGL_PLATFORM'] = {imported!r}\n"
        "import OpenGL.platform as P\n"
        "try:\n"
        f"    serves = getattr(P.PLATFORM, {api!r}, None) is not None\n"
        "except OSError:\n    serves = False\n"
        "print('LOADED', type(P.PLATFORM).__name__, 'SERVES', serves)\n"
        "from bas.render import Renderer, RenderBackendError\n"
        "from tests.test_render import make_frame, PERSPECTIVE\n"
        f"try:\n    r = Renderer(32, 24, platform={wanted!r})\n"
        "except RenderBackendError as e:\n    print('REFUSED', e)\n"
        "else:\n    print('RENDERED', r.render(make_frame(), PERSPECTIVE).shape)\n"
    )
    done = _run_python(code)
    out = done.stdout
    assert done.returncode == 0 and "LOADED" in out, out + done.stderr
    loaded_class = out.split("LOADED ", 1)[1].split()[0]
    if "SERVES True" in out:
        assert "RENDERED (24, 32, 3)" in out, out + done.stderr
    else:
        name = loaded_class.removesuffix("Platform").lower()
        assert (
            f"REFUSED OpenGL was already imported with the {name!r} platform, so "
            f"platform={wanted!r} cannot be used in this process"
        ) in out, out + done.stderr
        assert f"PYOPENGL_PLATFORM={wanted}" in out


def test_osmesa_renders_where_libosmesa_is_and_says_what_is_missing_elsewhere():
    """With libOSMesa (``make system-deps`` installs it) OSMesa must draw; without it the
    refusal names the library and the package. The missing case is made by hiding the
    library from the loader: the check looks it up by name, as PyOpenGL does."""
    code = (
        "import sys, ctypes, ctypes.util\n"
        "if sys.argv[1] == 'hide':\n"
        "    ctypes.util.find_library = lambda name: None\n"
        "    real = ctypes.CDLL.__init__\n"
        "    def cdll(self, name, *a, **k):\n"
        "        if name and 'OSMesa' in str(name):\n"
        "            raise OSError(name + ': cannot open shared object file')\n"
        "        real(self, name, *a, **k)\n"
        "    ctypes.CDLL.__init__ = cdll\n"
        "from bas.render import Renderer, RenderBackendError\n"
        "from tests.test_render import make_frame, PERSPECTIVE\n"
        "try:\n    r = Renderer(32, 24, platform='osmesa')\n"
        "except RenderBackendError as e:\n    print('MISSING', e)\n"
        "else:\n    print('RENDERED', r.render(make_frame(), PERSPECTIVE).shape)\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "PYOPENGL_PLATFORM"}
    env["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "tests")])
    hidden = subprocess.run(
        [sys.executable, "-c", code, "hide"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )
    assert "MISSING platform='osmesa' needs the system library libOSMesa" in hidden.stdout, (
        hidden.stdout + hidden.stderr
    )
    assert "apt-get install libosmesa6" in hidden.stdout
    if ctypes.util.find_library("OSMesa") is None and not os.environ.get("CI"):
        pytest.skip("libOSMesa is not installed here (`make system-deps`)")
    done = subprocess.run(
        [sys.executable, "-c", code, "keep"],
        capture_output=True,
        text=True,
        env=env,
        timeout=120,
        cwd=str(REPO),
    )
    assert "RENDERED (24, 32, 3)" in done.stdout, done.stdout + done.stderr


# ---------------------------------------------------------------------------------------------
# Camera
# ---------------------------------------------------------------------------------------------


def test_camera2world_looks_at_target():
    m = PERSPECTIVE.camera2world()
    forward = -m[:3, 2]
    to_target = np.subtract(PERSPECTIVE.target, PERSPECTIVE.eye)
    np.testing.assert_allclose(forward, to_target / np.linalg.norm(to_target), atol=1e-12)
    assert m[:3, 1][1] > 0.0  # up stays up


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(projection="fisheye"), "projection"),
        (dict(eye=(0, 0)), "eye"),
        (dict(target=(0, float("nan"), 0)), "target"),
        (dict(eye=(1, 2, 3), target=(1, 2, 3)), "coincide"),
        (dict(eye=(0, 5, 0), target=(0, 0, 0)), "parallel"),
        (dict(yfov_deg=180.0), "yfov_deg"),
        (dict(scale=0.0), "scale"),
        (dict(znear=1.0, zfar=0.5), "znear"),
    ],
)
def test_camera_validation(kwargs, message):
    args = dict(name="c", projection="perspective", eye=(5, 2, 5), target=(0, 1, 0))
    args.update(kwargs)
    with pytest.raises(ValueError, match=message):
        Camera(**args)


def test_default_camera_frames_the_floor():
    camera = default_camera((-3, -2, 5, 2))
    assert camera.projection == "perspective"
    np.testing.assert_allclose(camera.target, (1.0, 0.9, 0.0))
    assert camera.eye[0] > 1.0 and camera.eye[1] > 0.9 and camera.eye[2] > 0.0
    with pytest.raises(ValueError, match="bounds"):
        default_camera((1, 1, 0, 0))


def test_a_ctrl_c_during_gl_work_is_held_until_the_block_ends():
    # a SIGINT inside the block would surface from a ctypes argument conversion as
    # ctypes.ArgumentError (and be lost); held, it is raised as KeyboardInterrupt after it
    import signal
    import threading

    from bas.render._gl import interrupts_held

    # Python's own handler, whatever this process was started with (a shell starts a
    # background job with SIGINT ignored, and then there is nothing to hold)
    started_with = signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        before = signal.getsignal(signal.SIGINT)
        ran_on = []
        with pytest.raises(KeyboardInterrupt):
            with interrupts_held():
                os.kill(os.getpid(), signal.SIGINT)
                for _ in range(1000):  # Python runs the handler at one of these
                    ran_on.append(1)
                assert len(ran_on) == 1000  # not interrupted inside
        assert signal.getsignal(signal.SIGINT) is before
        with interrupts_held():  # nothing pending: nothing raised
            pass

        def off_main():  # handlers belong to the main thread: off it, the block just runs
            with interrupts_held():
                ran_on.append(threading.current_thread().name)

        t = threading.Thread(target=off_main, name="worker")
        t.start()
        t.join()
        assert ran_on[-1] == "worker" and signal.getsignal(signal.SIGINT) is before
    finally:
        signal.signal(signal.SIGINT, started_with)
