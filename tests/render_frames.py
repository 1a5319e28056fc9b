"""The synthetic frame states and cameras the renderer's tests draw (tests/test_render.py,
tests/test_render_reuse.py, tests/test_render_platforms.py; the last also from subprocesses,
``from render_frames import make_frame, PERSPECTIVE`` with tests/ on PYTHONPATH): stick figures
from hand-made joint positions (bas.render.synthetic, shared with bench/render_bench.py), a
table, a chair, two glasses (one held by mary's right hand), two areas; a perspective and a
parallel camera."""

from __future__ import annotations

from types import MappingProxyType

from bas import geometry as g
from bas.camera import Camera
from bas.render.synthetic import STAND
from bas.render.synthetic import stick_actor as make_actor
from bas.state import AreaState, FrameState, PropState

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


def _moved_glass(frame: FrameState, x: float) -> FrameState:
    props = dict(frame.props)
    props["glass"] = PropState(
        "glass", "glass", (0.08, 0.14, 0.08), (0.3, 0.6, 0.9), g.translation((x, 0.75, 0.5))
    )
    return FrameState(frame.frame, 25, frame.actors, MappingProxyType(props), frame.areas)
