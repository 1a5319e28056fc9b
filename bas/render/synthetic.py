"""Hand-made stick figures as frame states, for the renderer's tests and benchmarks.

A figure here is not simulated: its limbs are placed from a table of joint positions in the
figure's own frame (x forward, y up, z the figure's right; metres), turned by a heading and
moved to a position. :data:`STAND` is a standing human of 20 limbs; :func:`swung` turns the
legs and arms of such a table about the hips and shoulders; :func:`stick_actor` makes the
:class:`bas.state.ActorState`. ``tests/render_frames.py`` and ``bench/render_bench.py`` build
their frames from these (no OpenGL here).
"""

from __future__ import annotations

import numpy as np

from bas import geometry as g
from bas.state import ActorState

__all__ = ["STAND", "SWING", "stick_actor", "swung"]

#: limb: (parent index, proximal joint (3,), tip (3,), width m) of a standing figure facing +x,
#: +z its right; the body is the root (parent -1) and has no extent.
STAND = {
    "body": (-1, (0, 0.95, 0), (0, 0.95, 0), 0.0),
    "spine": (0, (0, 0.95, 0), (0, 1.45, 0), 0.10),
    "neck": (1, (0, 1.45, 0), (0, 1.55, 0), 0.05),
    "head": (2, (0, 1.55, 0), (0.02, 1.78, 0), 0.16),
    "hip_l": (0, (0, 0.95, 0), (0, 0.95, -0.1), 0.06),
    "thigh_l": (4, (0, 0.95, -0.1), (0, 0.50, -0.1), 0.08),
    "shin_l": (5, (0, 0.50, -0.1), (0, 0.08, -0.1), 0.06),
    "foot_l": (6, (0, 0.08, -0.1), (0.18, 0.02, -0.1), 0.05),
    "hip_r": (0, (0, 0.95, 0), (0, 0.95, 0.1), 0.06),
    "thigh_r": (8, (0, 0.95, 0.1), (0, 0.50, 0.1), 0.08),
    "shin_r": (9, (0, 0.50, 0.1), (0, 0.08, 0.1), 0.06),
    "foot_r": (10, (0, 0.08, 0.1), (0.18, 0.02, 0.1), 0.05),
    "shoulder_l": (1, (0, 1.45, 0), (0, 1.42, -0.2), 0.05),
    "arm_l": (12, (0, 1.42, -0.2), (0, 1.12, -0.22), 0.05),
    "forearm_l": (13, (0, 1.12, -0.22), (0, 0.85, -0.22), 0.04),
    "hand_l": (14, (0, 0.85, -0.22), (0, 0.75, -0.22), 0.03),
    "shoulder_r": (1, (0, 1.45, 0), (0, 1.42, 0.2), 0.05),
    "arm_r": (16, (0, 1.42, 0.2), (0, 1.12, 0.22), 0.05),
    "forearm_r": (17, (0, 1.12, 0.22), (0, 0.85, 0.22), 0.04),
    "hand_r": (18, (0, 0.85, 0.22), (0, 0.75, 0.22), 0.03),
}

#: The limbs :func:`swung` turns, and which way: +1 forward with the left leg and right arm.
SWING = {
    "thigh_l": 1.0,
    "shin_l": 1.0,
    "foot_l": 1.0,
    "thigh_r": -1.0,
    "shin_r": -1.0,
    "foot_r": -1.0,
    "arm_l": -1.0,
    "forearm_l": -1.0,
    "hand_l": -1.0,
    "arm_r": 1.0,
    "forearm_r": 1.0,
    "hand_r": 1.0,
}

_LEG = ("thigh", "shin", "foot")
HIP_HEIGHT, SHOULDER_HEIGHT = 0.95, 1.42  # m, the swing's pivots


def swung(pose: dict, degrees: float) -> dict:
    """``pose`` (a table as :data:`STAND`) with each limb of :data:`SWING` turned about the
    figure's z axis through the hip (legs) or the shoulder (arms) by ``degrees`` times its
    sign: a walk in place."""
    out = dict(pose)
    for name, sign in SWING.items():
        parent, start, end, width = pose[name]
        pivot = HIP_HEIGHT if name.split("_")[0] in _LEG else SHOULDER_HEIGHT
        turn = g.rotation_about_axis((0, pivot, 0), (0, 0, 1), sign * degrees)
        out[name] = (
            parent,
            tuple((turn @ np.append(start, 1.0))[:3]),
            tuple((turn @ np.append(end, 1.0))[:3]),
            width,
        )
    return out


def stick_actor(name: str, colour, position, heading_deg: float, pose=STAND) -> ActorState:
    """An actor of the human figure whose limbs are ``pose``'s (a table as :data:`STAND`),
    turned by ``heading_deg`` about y and moved to ``position`` (3,) m. Each limb's frame is
    the figure's, at the limb's proximal joint (the limbs need no rotation of their own)."""
    figure2world = g.translation(position) @ g.rotation_y(heading_deg)
    limbs = tuple(pose)
    n = len(limbs)
    limb2world = np.empty((n, 4, 4))
    tip = np.empty((n, 3))
    for i, (_, start, end, _) in enumerate(pose.values()):
        limb2world[i] = figure2world @ g.translation(start)
        tip[i] = (figure2world @ np.append(end, 1.0))[:3]
    return ActorState(
        name=name,
        figure="human",
        colour=tuple(colour),
        limbs=limbs,
        parents=np.array([v[0] for v in pose.values()]),
        limb2world=limb2world,
        tip=tip,
        fixed=np.zeros(n, bool),
        angles=np.zeros((n, 3)),
        widths=np.array([v[3] for v in pose.values()]),
    )
