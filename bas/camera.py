"""The virtual camera (seed 4.3.3): parallel or perspective projection, set up by its centre of
projection (``eye``), reference point (``target``) and view-up vector (``up``).

Conventions: world right-handed, Y up, floor the x-z plane, metres. The camera looks from
``eye`` towards ``target``; in its own frame it looks down -Z with +Y up (OpenGL, pyrender),
which is what :meth:`Camera.camera2world` returns. Angles in degrees.

This module imports numpy and the standard library only: scene files and the CLI build cameras
without touching the renderer.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from bas.geometry import look_at

__all__ = ["Camera", "PROJECTIONS", "default_camera"]

PROJECTIONS = ("perspective", "parallel")


def _vec3(name: str, value) -> tuple[float, float, float]:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"Camera.{name} must be 3 numbers (metres), got {value!r}") from exc
    if a.shape != (3,) or not np.all(np.isfinite(a)):
        raise ValueError(f"Camera.{name} must be 3 finite numbers (metres), got {value!r}")
    return (float(a[0]), float(a[1]), float(a[2]))


@dataclass(frozen=True)
class Camera:
    """A virtual camera: one of the seed's predefined views.

    Parameters
    ----------
    name : str
    projection : {"perspective", "parallel"}
    eye : (3,) float
        Centre of projection, metres (for ``parallel``, the viewing direction is
        ``target - eye`` and the distance only matters for the clip planes).
    target : (3,) float
        Reference point the camera looks at, metres.
    up : (3,) float
        View-up vector; need not be unit length nor perpendicular to the view direction, but
        must not be parallel to it.
    yfov_deg : float
        Vertical field of view of a perspective camera, degrees, in (0, 180).
    scale : float
        Half the visible height of a parallel camera, metres (the horizontal half-width is
        ``scale * width / height``).
    znear, zfar : float
        Clip distances along the viewing direction, metres, ``0 < znear < zfar``.

    Raises
    ------
    ValueError
        On an unknown projection, non-finite or wrongly shaped vectors, ``eye == target``, ``up``
        parallel to the viewing direction, or a field of view, scale or clip range out of range.
    """

    name: str
    projection: str
    eye: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 1.0, 0.0)
    yfov_deg: float = 50.0
    scale: float = 5.0
    znear: float = 0.05
    zfar: float = 200.0

    def __post_init__(self) -> None:
        if self.projection not in PROJECTIONS:
            raise ValueError(
                f"Camera {self.name!r}: projection must be one of {PROJECTIONS}, "
                f"got {self.projection!r}"
            )
        for field_name in ("eye", "target", "up"):
            object.__setattr__(self, field_name, _vec3(field_name, getattr(self, field_name)))
        for field_name in ("yfov_deg", "scale", "znear", "zfar"):
            value = getattr(self, field_name)
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(
                    f"Camera {self.name!r}: {field_name} must be a finite number, got {value!r}"
                )
            object.__setattr__(self, field_name, float(value))
        if not 0.0 < self.yfov_deg < 180.0:
            raise ValueError(
                f"Camera {self.name!r}: yfov_deg must be in (0, 180) degrees, got {self.yfov_deg}"
            )
        if self.scale <= 0.0:
            raise ValueError(
                f"Camera {self.name!r}: scale (half the visible height, metres) must be > 0, "
                f"got {self.scale}"
            )
        if not 0.0 < self.znear < self.zfar:
            raise ValueError(
                f"Camera {self.name!r}: need 0 < znear < zfar, got znear={self.znear}, "
                f"zfar={self.zfar}"
            )
        try:
            look_at(self.eye, self.target, self.up)
        except ValueError as exc:
            raise ValueError(f"Camera {self.name!r}: {exc}") from exc

    def camera2world(self) -> np.ndarray:
        """The camera's pose, (4, 4) float64: it looks down its own -Z, +Y up."""
        return look_at(self.eye, self.target, self.up)


def default_camera(
    bounds, name: str = "default", yfov_deg: float = 50.0, figure_height_m: float = 1.8
) -> Camera:
    """A 3/4 perspective view that frames a floor rectangle with people standing on it.

    The eye is in front of and to the right of a figure facing +x (azimuth 45 degrees between
    +x and +z), 30 degrees above the floor, far enough back that a sphere around the rectangle
    and ``figure_height_m`` above it roughly fills the vertical field of view.

    Parameters
    ----------
    bounds : (4,) float
        ``(x_min, z_min, x_max, z_max)`` of the floor rectangle, metres (the layout of
        ``AreaState.rect``).
    name : str
    yfov_deg : float
    figure_height_m : float

    Raises
    ------
    ValueError
        If ``bounds`` is not 4 finite numbers with ``x_min <= x_max`` and ``z_min <= z_max``.
    """
    try:
        b = np.asarray(bounds, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"default_camera: bounds must be 4 numbers, got {bounds!r}") from exc
    if b.shape != (4,) or not np.all(np.isfinite(b)) or b[0] > b[2] or b[1] > b[3]:
        raise ValueError(
            "default_camera: bounds must be (x_min, z_min, x_max, z_max) with min <= max, "
            f"got {bounds!r}"
        )
    centre = np.array([(b[0] + b[2]) / 2.0, figure_height_m / 2.0, (b[1] + b[3]) / 2.0])
    radius = 0.5 * math.sqrt((b[2] - b[0]) ** 2 + (b[3] - b[1]) ** 2 + figure_height_m**2)
    radius = max(radius, 1.0)
    # A sphere round the rectangle fits the view at radius / sin(fov / 2); seen at 30 degrees
    # the floor projects much smaller than that sphere, so come in closer.
    distance = 0.8 * radius / math.tan(math.radians(yfov_deg) / 2.0)
    elevation, azimuth = math.radians(30.0), math.radians(45.0)
    direction = np.array(
        [
            math.cos(elevation) * math.cos(azimuth),
            math.sin(elevation),
            math.cos(elevation) * math.sin(azimuth),
        ]
    )
    eye = centre + distance * direction
    return Camera(
        name=name,
        projection="perspective",
        eye=tuple(eye),
        target=tuple(centre),
        yfov_deg=yfov_deg,
        zfar=max(200.0, 4.0 * distance),
    )
