"""Geometry of what is drawn, as plain numpy arrays (no OpenGL): props, floor, areas, limbs.

Shared by the renderer (:mod:`bas.render`) and the glTF exporter (:mod:`bas.export.gltf`), so a
prop looks the same in an image and in a viewer; numpy only.

Two forms of everything, one per style:

* line soups: ``(2N, 3)`` float32 vertex pairs for one GL_LINES primitive (wireframe style);
* triangle meshes: a :class:`Tris` of positions, normals and ``(T, 3)`` indices with outward,
  counter-clockwise faces (shaded style).

Frames: a prop's geometry is in the prop's own frame, origin at the centre of its footprint on
the floor, y up, extents ``size`` along x, y, z (``PropState``). A chair faces its own +x (the
way an actor at orientation 0 faces), so its back is on the -x side. Limbs are built in world
coordinates from ``limb2world`` and ``tip`` (``ActorState``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = [
    "Tris",
    "merge_tris",
    "unindexed",
    "prop_lines",
    "prop_tris",
    "floor_grid_lines",
    "rect_lines",
    "rect_tris",
    "limb_segments",
    "segment_boxes",
    "transform_points",
    "floor_rect",
    "lit_colours",
    "AMBIENT",
    "KEY_LIGHT",
]

# Baked lighting of the shaded style (linear light, then display gamma): a face turned to the
# key light shows its colour as given, a face turned away AMBIENT ** (1 / 2.2) ~ 0.58 of it.
AMBIENT = 0.30
KEY_LIGHT = 0.70
DISPLAY_GAMMA = 2.2


@dataclass(frozen=True)
class Tris:
    """A triangle mesh: positions (V, 3), normals (V, 3) float32, indices (T, 3) uint32."""

    positions: np.ndarray
    normals: np.ndarray
    indices: np.ndarray


def merge_tris(parts: list[Tris]) -> Tris:
    """One mesh from several (indices re-based)."""
    offsets = np.cumsum([0] + [len(p.positions) for p in parts[:-1]])
    return Tris(
        np.concatenate([p.positions for p in parts]).astype(np.float32),
        np.concatenate([p.normals for p in parts]).astype(np.float32),
        np.concatenate([p.indices + o for p, o in zip(parts, offsets)]).astype(np.uint32),
    )


def unindexed(tris: Tris) -> tuple[np.ndarray, np.ndarray]:
    """``(positions (3T, 3), normals (3T, 3))``: the triangles as vertex triples, no indices."""
    corners = tris.indices.reshape(-1)
    return tris.positions[corners], tris.normals[corners]


def lit_colours(colour, normals: np.ndarray, to_light: np.ndarray) -> np.ndarray:
    """Lambert shading baked into vertex colours, (N, 4) float32 RGBA.

    ``colour`` (3,) or (N, 3) in 0..1 is what a face turned to the light shows; ``normals``
    (N, 3) unit, world; ``to_light`` (3,) unit, world, from the surface towards the key light.
    Light adds in linear units, ``AMBIENT + KEY_LIGHT * max(0, n . l)``, and the result is
    brought to display values with ``** (1 / 2.2)``.
    """
    ndotl = np.clip(
        np.asarray(normals, dtype=np.float32) @ np.asarray(to_light, np.float32), 0.0, 1.0
    )
    light = (AMBIENT + KEY_LIGHT * ndotl) ** (1.0 / DISPLAY_GAMMA)
    rgba = np.empty((len(ndotl), 4), dtype=np.float32)
    rgba[:, :3] = np.clip(np.asarray(colour, dtype=np.float32), 0.0, 1.0) * light[:, None]
    rgba[:, 3] = 1.0
    return rgba


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


# A unit box [-0.5, 0.5]^2 x [0, 1] (z is the long axis), 4 vertices per face so normals are
# flat. Faces: +x, -x, +y, -y, +z, -z; each face's corners counter-clockwise seen from outside.
def _unit_box() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    positions, normals, indices = [], [], []
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = np.zeros(3)
            n[axis] = sign
            u = np.zeros(3)
            u[(axis + 1) % 3] = 1.0
            v = np.cross(n, u)
            base = len(positions)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                positions.append(0.5 * (n + a * u + b * v))
                normals.append(n)
            indices += [(base, base + 1, base + 2), (base, base + 2, base + 3)]
    p = np.array(positions)
    p[:, 2] += 0.5
    return (
        _readonly(p),
        _readonly(np.array(normals)),
        _readonly(np.array(indices, dtype=np.uint32)),
    )


_BOX_P, _BOX_N, _BOX_I = _unit_box()
BOX_VERTICES = len(_BOX_P)
# The 12 edges of the unit box as vertex pairs.
_BOX_EDGES = _readonly(
    np.array(
        [[[x0, y0, 0.0], [x0, y0, 1.0]] for x0 in (-0.5, 0.5) for y0 in (-0.5, 0.5)]
        + [[[-0.5, y0, z0], [0.5, y0, z0]] for y0 in (-0.5, 0.5) for z0 in (0.0, 1.0)]
        + [[[x0, -0.5, z0], [x0, 0.5, z0]] for x0 in (-0.5, 0.5) for z0 in (0.0, 1.0)]
    ).reshape(-1, 3)
)

# Prop parts: ("box" | "cylinder", centre_of_base (3,), extents (3,)), in the prop frame.
_Part = tuple[str, tuple[float, float, float], tuple[float, float, float]]


def _legs(sx: float, sz: float, height: float, thick: float) -> list[_Part]:
    inset_x, inset_z = sx / 2.0 - thick / 2.0, sz / 2.0 - thick / 2.0
    return [
        ("box", (ix, 0.0, iz), (thick, height, thick))
        for ix in (-inset_x, inset_x)
        for iz in (-inset_z, inset_z)
    ]


def prop_parts(kind: str, size) -> list[_Part]:
    """The boxes and cylinders a prop of ``kind`` is drawn with (unknown kinds: one box)."""
    sx, sy, sz = (float(s) for s in size)
    if kind == "table":
        top = min(0.05, 0.15 * sy)
        leg = min(0.06, 0.2 * min(sx, sz))
        return [("box", (0.0, sy - top, 0.0), (sx, top, sz))] + _legs(sx, sz, sy - top, leg)
    if kind == "chair":
        seat_h = 0.45 * sy if sy > 0.6 else 0.6 * sy
        seat = min(0.05, 0.1 * sy)
        leg = min(0.04, 0.15 * min(sx, sz))
        back = min(0.05, 0.15 * sx)
        return [
            ("box", (0.0, seat_h - seat, 0.0), (sx, seat, sz)),
            ("box", (-sx / 2.0 + back / 2.0, seat_h, 0.0), (back, sy - seat_h, sz)),
        ] + _legs(sx, sz, seat_h - seat, leg)
    if kind == "stool":
        seat = min(0.05, 0.1 * sy)
        leg = min(0.04, 0.15 * min(sx, sz))
        return [("cylinder", (0.0, sy - seat, 0.0), (sx, seat, sz))] + _legs(
            0.7 * sx, 0.7 * sz, sy - seat, leg
        )
    if kind == "glass":
        return [("cylinder", (0.0, 0.0, 0.0), (sx, sy, sz))]
    # counter, door and wall (thin upright slabs by their size), box and anything else: one box
    return [("box", (0.0, 0.0, 0.0), (sx, sy, sz))]


def _part_matrix(centre, extents) -> np.ndarray:
    """Maps the unit box / cylinder (z long, base at z=0) to a part standing on ``centre``."""
    m = np.zeros((4, 4))
    m[:3, 0] = (extents[0], 0.0, 0.0)  # unit x -> prop x
    m[:3, 1] = (0.0, 0.0, -extents[2])  # unit y -> prop -z (keeps the frame right-handed)
    m[:3, 2] = (0.0, extents[1], 0.0)  # unit z (long axis) -> prop y (up)
    m[:3, 3] = centre
    m[3, 3] = 1.0
    return m


def _unit_cylinder(segments: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Radius 0.5 about z, z in [0, 1]: side with smooth normals, flat caps."""
    t = np.linspace(0.0, 2.0 * np.pi, segments, endpoint=False)
    ring = np.stack([0.5 * np.cos(t), 0.5 * np.sin(t)], axis=1)
    side_p = np.concatenate([np.c_[ring, np.zeros(segments)], np.c_[ring, np.ones(segments)]])
    side_n = np.concatenate([np.c_[2 * ring, np.zeros(segments)]] * 2)
    i = np.arange(segments)
    j = (i + 1) % segments
    side_i = np.concatenate(
        [np.stack([i, j, j + segments], 1), np.stack([i, j + segments, i + segments], 1)]
    )
    cap_p, cap_n, cap_i = [side_p], [side_n], [side_i]
    base = 2 * segments
    for z, sign in ((1.0, 1.0), (0.0, -1.0)):
        centre_index = base + segments
        cap_p.append(np.concatenate([np.c_[ring, np.full(segments, z)], [[0.0, 0.0, z]]]))
        cap_n.append(np.tile([0.0, 0.0, sign], (segments + 1, 1)))
        tri = np.stack([np.full(segments, centre_index), base + i, base + j], 1)
        cap_i.append(tri if sign > 0 else tri[:, ::-1])
        base += segments + 1
    return (np.concatenate(cap_p), np.concatenate(cap_n), np.concatenate(cap_i).astype(np.uint32))


_CYL_P, _CYL_N, _CYL_I = (_readonly(a) for a in _unit_cylinder(24))


def _cylinder_edges(segments: int = 16) -> np.ndarray:
    t = np.linspace(0.0, 2.0 * np.pi, segments + 1)
    ring = np.stack([0.5 * np.cos(t), 0.5 * np.sin(t)], axis=1)
    lines = []
    for z in (0.0, 1.0):
        pts = np.c_[ring, np.full(segments + 1, z)]
        lines.append(np.stack([pts[:-1], pts[1:]], axis=1).reshape(-1, 3))
    verticals = ring[: -1 : segments // 4]
    lines.append(
        np.stack([np.c_[verticals, np.zeros(4)], np.c_[verticals, np.ones(4)]], axis=1).reshape(
            -1, 3
        )
    )
    return np.concatenate(lines)


_CYL_EDGES = _readonly(_cylinder_edges())


def transform_points(m: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``m`` (4, 4) applied to ``points`` (N, 3)."""
    return points @ m[:3, :3].T + m[:3, 3]


def _transform_normals(m: np.ndarray, normals: np.ndarray) -> np.ndarray:
    n = normals @ np.linalg.inv(m[:3, :3])  # inverse transpose, rows as vectors
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def prop_tris(kind: str, size) -> Tris:
    """The solid model of a prop in its own frame."""
    parts = []
    for shape, centre, extents in prop_parts(kind, size):
        m = _part_matrix(centre, extents)
        p, n, i = (_BOX_P, _BOX_N, _BOX_I) if shape == "box" else (_CYL_P, _CYL_N, _CYL_I)
        parts.append(Tris(transform_points(m, p), _transform_normals(m, n), i))
    return merge_tris(parts)


def prop_lines(kind: str, size) -> np.ndarray:
    """The wire-frame model of a prop in its own frame, (2N, 3) float32."""
    lines = [
        transform_points(_part_matrix(c, e), _BOX_EDGES if s == "box" else _CYL_EDGES)
        for s, c, e in prop_parts(kind, size)
    ]
    return np.concatenate(lines).astype(np.float32)


def rect_lines(rect, y: float) -> np.ndarray:
    """Outline of a floor rectangle ``(x_min, z_min, x_max, z_max)`` at height ``y``, (8, 3)."""
    x0, z0, x1, z1 = rect
    c = np.array([[x0, y, z0], [x1, y, z0], [x1, y, z1], [x0, y, z1]])
    return np.stack([c, np.roll(c, -1, axis=0)], axis=1).reshape(-1, 3).astype(np.float32)


def rect_tris(rect, y: float) -> Tris:
    """A floor rectangle facing up at height ``y``."""
    x0, z0, x1, z1 = rect
    p = np.array([[x0, y, z0], [x0, y, z1], [x1, y, z1], [x1, y, z0]], dtype=np.float32)
    n = np.tile(np.array([0.0, 1.0, 0.0], dtype=np.float32), (4, 1))
    return Tris(p, n, np.array([[0, 1, 2], [0, 2, 3]], dtype=np.uint32))


def floor_grid_lines(rect, spacing_m: float = 1.0) -> np.ndarray:
    """Grid lines on the floor every ``spacing_m`` metres inside ``rect``, (2N, 3) float32."""
    x0, z0, x1, z1 = rect
    xs = np.arange(np.ceil(x0 / spacing_m), np.floor(x1 / spacing_m) + 1) * spacing_m
    zs = np.arange(np.ceil(z0 / spacing_m), np.floor(z1 / spacing_m) + 1) * spacing_m
    lines = [[[x, 0.0, z0], [x, 0.0, z1]] for x in xs] + [[[x0, 0.0, z], [x1, 0.0, z]] for z in zs]
    return np.array(lines, dtype=np.float32).reshape(-1, 3)


def floor_rect(areas, props, margin_m: float = 1.0) -> tuple[float, float, float, float]:
    """The floor to draw: the areas and prop footprints, ``margin_m`` around, snapped outwards
    to whole metres; (-5, -5, 5, 5) when there is nothing."""
    xs, zs = [], []
    for a in areas:
        xs += [a.rect[0], a.rect[2]]
        zs += [a.rect[1], a.rect[3]]
    for p in props:
        r = 0.5 * float(np.hypot(p.size[0], p.size[2]))
        xs += [p.prop2world[0, 3] - r, p.prop2world[0, 3] + r]
        zs += [p.prop2world[2, 3] - r, p.prop2world[2, 3] + r]
    if not xs:
        return (-5.0, -5.0, 5.0, 5.0)
    return (
        float(np.floor(min(xs) - margin_m)),
        float(np.floor(min(zs) - margin_m)),
        float(np.ceil(max(xs) + margin_m)),
        float(np.ceil(max(zs) + margin_m)),
    )


def limb_segments(actor) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The drawn limbs of an actor: ``(start (K, 3), end (K, 3), width (K,), limb2world
    (K, 4, 4))`` for limbs of non-zero width and length."""
    start = actor.limb2world[:, :3, 3]
    end = np.asarray(actor.tip)
    widths = np.asarray(actor.widths, dtype=float)
    keep = (widths > 0.0) & (np.linalg.norm(end - start, axis=1) > 1e-9)
    return start[keep], end[keep], widths[keep], actor.limb2world[keep]


def segment_boxes(
    start: np.ndarray, end: np.ndarray, width: np.ndarray, frames: np.ndarray
) -> Tris:
    """One box per segment, square cross-section ``width``, from ``start`` to ``end``.

    The box's sides follow the limb's own axes (``frames`` (K, 4, 4)) so it twists with the
    limb; all K boxes come back merged into one mesh (24 vertices and 12 triangles each).
    Segments must have non-zero length (:func:`limb_segments` drops the others).
    """
    k = len(start)
    d = end - start
    length = np.linalg.norm(d, axis=1)
    a = d / length[:, None]
    r = frames[:, :3, :3]
    # the limb axis least aligned with the segment gives the box's first side
    dots = np.abs(np.einsum("kij,ki->kj", r, a))
    ref = r[np.arange(k), :, np.argmin(dots, axis=1)]
    u = ref - np.einsum("ki,ki->k", ref, a)[:, None] * a
    u /= np.linalg.norm(u, axis=1, keepdims=True)
    v = np.cross(a, u)
    basis = np.stack([u * width[:, None], v * width[:, None], d], axis=2)  # (K, 3, 3)
    positions = np.matmul(basis, _BOX_P.T).transpose(0, 2, 1) + start[:, None, :]
    normals = np.matmul(np.stack([u, v, a], axis=2), _BOX_N.T).transpose(0, 2, 1)
    indices = _BOX_I[None] + (BOX_VERTICES * np.arange(k, dtype=np.uint32))[:, None, None]
    return Tris(
        positions.reshape(-1, 3).astype(np.float32),
        normals.reshape(-1, 3).astype(np.float32),
        indices.reshape(-1, 3),
    )
