"""The renderer: golden images and what it draws (the pictures reused between frames:
tests/test_render_reuse.py; back ends, platforms, threads and Ctrl-C:
tests/test_render_platforms.py; the camera: tests/test_camera.py; the frame writers:
tests/test_writers.py; the frames drawn: tests/render_frames.py).

Golden images (tests/golden/*.png, 160x120) are compared with a tolerance that survives a Mesa
minor version: a pixel "differs" when any channel differs by more than GOLDEN_CHANNEL_TOL, and
at most GOLDEN_MAX_FRACTION of the pixels may differ. Regenerate them (then look at them!) with

    BAS_UPDATE_GOLDEN=1 .venv/bin/python -m pytest tests/test_render.py

On a mismatch the test writes ``<name>_actual.png`` and ``<name>_diff.png`` under its tmp_path
and names them in the assertion message.
"""

from __future__ import annotations

from types import MappingProxyType

import numpy as np
import pytest
from golden_compare import GOLDEN_PLATFORM, compare_with_golden
from render_frames import CAMERAS, PARALLEL, PERSPECTIVE, _moved_glass, make_frame

from bas import geometry as g
from bas.camera import Camera, default_camera
from bas.render import RenderBackendError, Renderer
from bas.state import FrameState, PropState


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


def _story() -> list[tuple[FrameState, Camera]]:
    """Frames that change the scene every way the renderer meets: the cast moving alone, a
    free prop moved, a prop picked up (drawn with the cast) and put down, the cast gone and
    back, camera cuts; each changed frame followed by one where only the cast moves."""
    base = make_frame()
    held = dict(base.props)
    held["glass"] = PropState(
        "glass",
        "glass",
        (0.08, 0.14, 0.08),
        (0.3, 0.6, 0.9),
        base.actors["john"].limb("hand_r"),
        held_by="john/hand_r",
    )
    picked = FrameState(3, 25, base.actors, MappingProxyType(held), base.areas)
    free = {name: p for name, p in base.props.items() if not p.held_by}
    empty = FrameState(5, 25, MappingProxyType({}), MappingProxyType(free), base.areas)
    frames = [
        base,
        make_frame(1, shift=0.05),
        _moved_glass(make_frame(2, shift=0.1), 0.2),
        _moved_glass(make_frame(2, shift=0.15), 0.2),
        picked,
        make_frame(4, shift=0.2),
        empty,
        make_frame(6, shift=0.25),
        make_frame(7, shift=0.3),
    ]
    cameras = [PERSPECTIVE] * 4 + [PARALLEL] * 3 + [PERSPECTIVE] * 2
    return list(zip(frames, cameras))


@pytest.mark.parametrize("antialias", [0, 4])
@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_a_kept_plan_draws_what_a_new_pass_draws(style, antialias):
    """Frames whose scene changed only in the cast's vertices are drawn from the last lean
    pass's plan (no context update, no per-node Python): the same pixels, to the byte, as a
    new pass every frame, through every kind of change of the scene."""
    with Renderer(160, 120, style=style, reuse=False, antialias=antialias) as r:
        gl_renderer = r._context._renderer
        kept, plans = [], []
        for frame, camera in _story():
            kept.append(r.render(frame, camera))
            plans.append(gl_renderer._plan)
        gl_renderer.keep_plan = False
        try:
            fresh = [r.render(frame, camera) for frame, camera in _story()]
        finally:
            gl_renderer.keep_plan = True
    for k, (a, b) in enumerate(zip(kept, fresh)):
        np.testing.assert_array_equal(a, b, err_msg=f"frame {k}")
    assert all(p is not None for p in plans)
    # the cast moving alone keeps the plan; a moved prop, a pick-up, the cast gone or back
    # and a camera cut each make a new one
    same = [plans[k] is plans[k - 1] for k in range(1, len(plans))]
    assert same == [True, False, True, False, False, False, False, True]


@pytest.mark.parametrize("style", ["wireframe", "shaded"])
def test_uniforms_kept_in_a_program_are_set_again_after_pyrenders_own_pass(style):
    """The lean pass gives a program only the uniforms that differ from what the last lean
    pass left in it. pyrender's own pass sets the same program's uniforms (another camera's
    here): the next lean pass sets them all again, so its picture is the first one's, not a
    picture through the other camera."""
    frame = make_frame()
    with Renderer(160, 120, style=style, reuse=False) as r:
        gl_renderer = r._context._renderer
        first = r.render(frame, PERSPECTIVE)
        gl_renderer.lean = False
        try:
            through_parallel = r.render(frame, PARALLEL)
        finally:
            gl_renderer.lean = True
        again = r.render(frame, PERSPECTIVE)
        np.testing.assert_array_equal(again, first)
        assert not np.array_equal(through_parallel, first)
        # a cast moving alone is drawn from the kept plan, its uniforms already in place
        moved = r.render(make_frame(1, shift=0.05), PERSPECTIVE)
    with Renderer(160, 120, style=style, reuse=False) as fresh:
        np.testing.assert_array_equal(moved, fresh.render(make_frame(1, shift=0.05), PERSPECTIVE))


@pytest.mark.parametrize("size", [(160, 120), (161, 121)])
def test_read_back_into_a_given_array_top_down_either_way(size):
    """The picture read straight into the caller's array (RGB or RGBA), rows turned by the
    driver (GL_MESA_pack_invert) or flipped in numpy, is the same to the byte, row 0 at the
    top (the table's top is nearer the picture's top than its feet are)."""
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
        # RGBA (the framebuffer's own layout, what the pipeline reads for MP4): the same
        # colours, alpha 255, either way
        for invert in (True, False):
            own.pack_invert = invert
            try:
                rgba = np.zeros((height, width, 4), np.uint8)
                assert r.render(make_frame(), PERSPECTIVE, out=rgba) is rgba
            finally:
                own.pack_invert = saved
            np.testing.assert_array_equal(rgba[..., :3], fresh)
            assert (rgba[..., 3] == 255).all()
        # up is up: the background's rows at the top, the floor's lines at the bottom
        background = np.round(np.array(r._static.scene.bg_color[:3]) * 255)
        plain = np.all(np.abs(fresh.astype(int) - background) < 2, axis=2).mean(axis=1)
        assert plain[: height // 8].mean() > plain[-height // 8 :].mean()
        for bad in (
            np.zeros((height, width, 2), np.uint8),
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


def test_other_platform_in_the_same_process_is_refused(renderers):
    with pytest.raises(RenderBackendError, match="already renders with platform='egl'"):
        Renderer(16, 16, platform="osmesa")
