"""4x4 homogeneous transforms (seed 4.2.1 and equation 3).

Conventions: right-handed, Y up, column vectors (``p' = M @ p``), angles in degrees at the API
(``*_deg``) and radians only inside. Batched variants take arrays of angles of any shape ``S``
and return ``S + (4, 4)`` (or ``S + (3, 3)``).
"""

from __future__ import annotations

import numpy as np

__all__ = [
    "identity",
    "translation",
    "rotation_x",
    "rotation_y",
    "rotation_z",
    "rotations3_x",
    "rotations3_y",
    "rotations3_z",
    "rotations3_from_cos_sin",
    "turn_vectors",
    "rotation_about_axis",
    "rigid_inverse",
    "rigid_inverses",
    "look_at",
    "yaw_deg_of",
]


def identity() -> np.ndarray:
    """The 4x4 identity, float64."""
    return np.eye(4)


def translation(offset) -> np.ndarray:
    """Translation by ``offset`` (3,) metres, as a (4, 4) matrix."""
    m = np.eye(4)
    m[:3, 3] = np.asarray(offset, dtype=float)
    return m


# The plane a rotation about X, Y or Z turns, right-handed: +angle turns its first axis
# towards its second.
_PLANES = ((1, 2), (2, 0), (0, 1))


def rotations3_from_cos_sin(axis: int, c: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Rotations about axis 0, 1 or 2 (X, Y, Z) from the cosines and sines of their angles,
    arrays of shape S: S + (3, 3). The batched traversal builds its rotations this way."""
    out = np.zeros(np.shape(c) + (3, 3))
    i, j = _PLANES[axis]
    out[..., axis, axis] = 1.0
    out[..., i, i] = c
    out[..., j, j] = c
    out[..., i, j] = -s
    out[..., j, i] = s
    return out


def turn_vectors(axis: int, angle_deg, vectors) -> np.ndarray:
    """``vectors`` (3,) or S + (3,) turned about axis 0, 1 or 2 (X, Y, Z) by ``angle_deg``
    (shape S): S + (3,), the same as ``rotations3_*(angle_deg) @ v`` without building the
    matrices."""
    t = np.radians(angle_deg)
    c, s = np.cos(t), np.sin(t)
    i, j = _PLANES[axis]
    v = np.broadcast_to(vectors, np.shape(c) + (3,))
    out = np.array(v, dtype=float)
    out[..., i] = c * v[..., i] - s * v[..., j]
    out[..., j] = s * v[..., i] + c * v[..., j]
    return out


def _rot3(axis: int, angle_rad: np.ndarray) -> np.ndarray:
    angle_rad = np.asarray(angle_rad, dtype=float)
    return rotations3_from_cos_sin(axis, np.cos(angle_rad), np.sin(angle_rad))


def rotations3_x(angle_deg) -> np.ndarray:
    """Rotations about +X by ``angle_deg`` (shape S) as S + (3, 3); +angle turns +Y towards +Z."""
    return _rot3(0, np.radians(angle_deg))


def rotations3_y(angle_deg) -> np.ndarray:
    """Rotations about +Y (up) as S + (3, 3); +angle turns +Z towards +X (counter-clockwise
    seen from above, so a figure facing +x turns towards -z, its left)."""
    return _rot3(1, np.radians(angle_deg))


def rotations3_z(angle_deg) -> np.ndarray:
    """Rotations about +Z as S + (3, 3); +angle turns +X towards +Y."""
    return _rot3(2, np.radians(angle_deg))


def _homogeneous(r3: np.ndarray) -> np.ndarray:
    out = np.zeros(r3.shape[:-2] + (4, 4))
    out[..., :3, :3] = r3
    out[..., 3, 3] = 1.0
    return out


def rotation_x(angle_deg) -> np.ndarray:
    """Rotation about the X axis, (4, 4) (batched: S + (4, 4))."""
    return _homogeneous(rotations3_x(angle_deg))


def rotation_y(angle_deg) -> np.ndarray:
    """Rotation about the Y (up) axis, (4, 4) (batched: S + (4, 4))."""
    return _homogeneous(rotations3_y(angle_deg))


def rotation_z(angle_deg) -> np.ndarray:
    """Rotation about the Z axis, (4, 4) (batched: S + (4, 4))."""
    return _homogeneous(rotations3_z(angle_deg))


def rotation_about_axis(point, direction, angle_deg: float) -> np.ndarray:
    """Rotation by ``angle_deg`` about the line through ``point`` along ``direction``.

    This is the seed's equation 3, ``M = T Ry Rx Rot_z Rx^-1 Ry^-1 T^-1``: translate the axis to
    the origin, align it with world Z by rotations about X and Y, rotate about Z, undo the
    alignment and the translation. Right-hand rule: a positive angle turns counter-clockwise
    when the axis points at the viewer.

    Parameters
    ----------
    point : (3,) float
        A point on the axis, metres.
    direction : (3,) float
        The axis direction (need not be unit length; must not be zero).
    angle_deg : float

    Returns
    -------
    (4, 4) float64

    Raises
    ------
    ValueError
        If ``direction`` is the zero vector.
    """
    d = np.asarray(direction, dtype=float)
    n = np.linalg.norm(d)
    if n == 0.0:
        raise ValueError("rotation_about_axis: the axis direction must not be zero")
    a, b, c = d / n
    # Align the axis with +Z: first about X by alpha (brings it into the x-z plane), then about
    # Y by -beta (onto +Z). Harrington's construction as the seed cites it.
    v = np.hypot(b, c)
    alpha = np.degrees(np.arctan2(b, c)) if v > 0.0 else 0.0
    beta = np.degrees(np.arctan2(a, v))
    t = translation(point)
    align = rotation_y(-beta) @ rotation_x(alpha)  # maps the axis onto +Z
    return t @ align.T @ rotation_z(angle_deg) @ align @ rigid_inverse(t)


def rigid_inverse(m: np.ndarray) -> np.ndarray:
    """Inverse of a rigid transform (rotation + translation), (4, 4), without a general solve."""
    return rigid_inverses(m)


def rigid_inverses(m: np.ndarray) -> np.ndarray:
    """Batched rigid inverse: ``m`` of shape S + (4, 4) gives S + (4, 4)."""
    m = np.asarray(m, dtype=float)
    out = np.zeros_like(m)
    rt = np.swapaxes(m[..., :3, :3], -1, -2)
    out[..., :3, :3] = rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", rt, m[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out


def look_at(eye, target, up=(0.0, 1.0, 0.0)) -> np.ndarray:
    """``camera2world`` for a camera at ``eye`` looking at ``target``.

    The camera looks down its own -Z axis with +Y up, as OpenGL and pyrender expect.

    Raises
    ------
    ValueError
        If ``eye`` equals ``target`` or ``up`` is parallel to the viewing direction.
    """
    eye = np.asarray(eye, dtype=float)
    forward = np.asarray(target, dtype=float) - eye
    nf = np.linalg.norm(forward)
    if nf == 0.0:
        raise ValueError("look_at: eye and target (reference point) coincide")
    z = -forward / nf
    x = np.cross(np.asarray(up, dtype=float), z)
    nx = np.linalg.norm(x)
    if nx < 1e-12:
        raise ValueError("look_at: the view-up vector is parallel to the viewing direction")
    x /= nx
    y = np.cross(z, x)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = x, y, z, eye
    return m


def yaw_deg_of(m: np.ndarray) -> float:
    """Heading of a frame in degrees: the angle of its +X axis in the floor plane, measured
    about +Y (0 faces +x, 90 faces -z). Matches ``rotation_y``."""
    x = np.asarray(m)[:3, 0]
    return float(np.degrees(np.arctan2(-x[2], x[0])))
