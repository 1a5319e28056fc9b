"""glTF 2.0 export: the whole scene, animated, as one binary ``.glb`` (pygltflib).

Structure (docs/exports.md):

* **Names**: every node name survives three.js unchanged (``PropertyBinding.sanitizeNodeName``
  turns blanks into ``_`` and drops ``[ ] . : /``, which would rename ``ann/r_foot``) and is
  unique: the parts are joined with ``-``, those characters become ``_`` here, and a name already
  taken gets ``-2``, ``-3`` ... Each node's ``extras`` keep the exact names (``{"actor": ...,
  "limb": ...}``, the mesh's ``{"actor": ..., "part": "mesh"}``, ``{"prop": ...}``,
  ``{"area": ...}``); see :func:`node_name`.
* **Actors**: node ``ACTOR`` (a group with no transform) holds the joint hierarchy, one node
  ``ACTOR-LIMB`` per limb in the limb tree. Each actor has a skin whose joints are those nodes in
  the figure's limb order, and a skinned mesh (node ``mesh-ACTOR``, at the scene root, as the
  spec wants for skinned meshes): one box per limb of non-zero width, of the limb's width, from
  its joint to its tip, each vertex bound to its limb alone (``JOINTS_0`` / ``WEIGHTS_0``
  ``(limb, 0, 0, 0)`` / ``(1, 0, 0, 0)``). The bind pose is the rest pose at the origin; the
  inverse bind matrices are its inverses.
* **Props**: node ``PROP`` with the renderer's model of its kind (:mod:`bas.meshes`), in
  the prop's frame (origin at the centre of its footprint). A prop whose pose changes (a carried
  glass) has its own translation and rotation channels; a still one a fixed node transform.
* **Decor**: node ``floor`` (a grey rectangle at y = 0 around everything) with one child
  ``area-NAME`` per area, a coloured rectangle 2 mm above it.
* **Time**: ``asset.extras`` holds ``fps``, ``frame_start`` and ``frame_end`` (the scene frames
  of the first and last frame state) and ``frame_count``. The animation ``take`` has one sampler
  input shared by all channels, time in seconds from the first frame state, one key per frame
  state: the largest float32 not above ``(frame - frame_start) / fps`` (:func:`key_times`), so
  that a player sampling at ``n / fps`` (float32 or float64) finds key ``n`` itself and a STEP
  channel changes exactly on its frame. Every joint node has a LINEAR translation and rotation
  channel (unit quaternions, xyzw, kept in one hemisphere from key to key so interpolation
  takes the short way). An actor or prop absent from some frame
  states (created later, removed earlier) is hidden there by a STEP scale channel of 0 on its
  node; its pose is held from the nearest frame where it exists.

World units and axes are bas's: metres, Y up, right-handed; glTF's own convention is the same
(it calls +Z the front of an asset, bas actors face +x at orientation 0).

The file is written atomically: a hidden ``.NAME.partial`` in the same folder renamed into place.
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np
import pygltflib as g

from bas.figure import Figure
from bas.geometry import rigid_inverses
from bas.meshes import Tris, floor_rect, prop_tris, rect_tris, segment_boxes
from bas.outfile import write_bytes_atomic
from bas.state import FrameState, figures_of

__all__ = ["write_glb", "glb_bytes", "quaternions_from_matrices", "key_times", "node_name"]

_FLOOR_COLOUR = (0.55, 0.55, 0.52)
_AREA_LIFT_M = 0.002  # areas above the floor so they do not z-fight with it


def quaternions_from_matrices(r: np.ndarray) -> np.ndarray:
    """Unit quaternions, xyzw (glTF's order), of rotation matrices (..., 3, 3).

    Returns (..., 4) float64 with w >= 0.
    """
    r = np.asarray(r, dtype=float)
    m = lambda i, j: r[..., i, j]  # noqa: E731
    # Shepperd's method: divide by the largest of 4w^2, 4x^2, 4y^2, 4z^2 (always >= 1).
    t = np.stack(
        [
            1 + m(0, 0) + m(1, 1) + m(2, 2),
            1 + m(0, 0) - m(1, 1) - m(2, 2),
            1 - m(0, 0) + m(1, 1) - m(2, 2),
            1 - m(0, 0) - m(1, 1) + m(2, 2),
        ],
        axis=-1,
    )
    k = np.argmax(t, axis=-1)
    s = 0.5 / np.sqrt(np.take_along_axis(t, k[..., None], -1)[..., 0])
    d21, d02, d10 = m(2, 1) - m(1, 2), m(0, 2) - m(2, 0), m(1, 0) - m(0, 1)
    s21, s02, s10 = m(2, 1) + m(1, 2), m(0, 2) + m(2, 0), m(1, 0) + m(0, 1)
    big = 0.25 / s
    cases = [
        np.stack([d21 * s, d02 * s, d10 * s, big], -1),  # w largest
        np.stack([big, s10 * s, s02 * s, d21 * s], -1),  # x largest
        np.stack([s10 * s, big, s21 * s, d02 * s], -1),  # y largest
        np.stack([s02 * s, s21 * s, big, d10 * s], -1),
    ]  # z largest
    q = np.choose(k[..., None], cases)
    q = q / np.linalg.norm(q, axis=-1, keepdims=True)
    return np.where(q[..., 3:4] < 0, -q, q)


def key_times(frames: np.ndarray, fps: int) -> np.ndarray:
    """Animation key times (F,) float32, seconds: for each frame the largest float32 not above
    ``(frame - frames[0]) / fps``.

    Rounding to the nearest float32 puts about half the keys a little after their frame's time
    (frame 5 at 25 fps: 0.2 becomes 0.200000003), and a STEP key there is found one frame late
    by a player that samples at ``n / fps``. A key at or below the exact time is found by any
    such sample, whether the player computes it in float64 or in float32 (rounding is
    monotonic). The check is exact: a float32 times a small integer ``fps`` is exact in float64.
    """
    n = np.asarray(frames, dtype=np.int64) - int(frames[0])
    t = (n / fps).astype(np.float32)
    late = t.astype(np.float64) * fps > n
    t[late] = np.nextafter(t[late], np.float32(-np.inf))
    return t


_THREE_RESERVED = re.compile(r"[\[\].:/\s]")


def node_name(*parts: str) -> str:
    """A node name that three.js keeps as it is: ``parts`` joined with ``-``, where blanks and
    the characters three.js's ``PropertyBinding`` reserves (``[ ] . : /``) become ``_``.

    >>> node_name("ann", "r_foot"), node_name("mesh", "bob the 2nd"), node_name("area", "bar.1")
    ('ann-r_foot', 'mesh-bob_the_2nd', 'area-bar_1')
    """
    return "-".join(_THREE_RESERVED.sub("_", p) for p in parts)


def _continuous(q: np.ndarray) -> np.ndarray:
    """Flip quaternions (F, ..., 4) so that consecutive keys lie in one hemisphere."""
    q = q.copy()
    for f in range(1, len(q)):
        flip = np.sum(q[f] * q[f - 1], axis=-1) < 0
        q[f][flip] *= -1
    return q


class _Blob:
    """The binary chunk: one buffer view per accessor, each 4-byte aligned."""

    def __init__(self, gltf: g.GLTF2):
        self.gltf = gltf
        self.parts: list[bytes] = []
        self.size = 0

    def add(
        self, data: np.ndarray, kind: str, target: int | None = None, minmax: bool = False
    ) -> int:
        data = np.ascontiguousarray(data)
        component = {
            np.dtype(np.float32): g.FLOAT,
            np.dtype(np.uint16): g.UNSIGNED_SHORT,
            np.dtype(np.uint32): g.UNSIGNED_INT,
            np.dtype(np.uint8): g.UNSIGNED_BYTE,
        }[data.dtype]
        raw = data.tobytes()
        view = g.BufferView(buffer=0, byteOffset=self.size, byteLength=len(raw), target=target)
        self.parts.append(raw + b"\0" * (-len(raw) % 4))
        self.size += len(raw) + (-len(raw) % 4)
        self.gltf.bufferViews.append(view)
        count = data.shape[0]
        flat = data.reshape(count, -1)
        acc = g.Accessor(
            bufferView=len(self.gltf.bufferViews) - 1,
            byteOffset=0,
            componentType=component,
            count=count,
            type=kind,
        )
        if minmax:
            acc.min = [v.item() for v in flat.min(axis=0)]
            acc.max = [v.item() for v in flat.max(axis=0)]
        self.gltf.accessors.append(acc)
        return len(self.gltf.accessors) - 1

    def bytes(self) -> bytes:
        return b"".join(self.parts)


def _fill_absent(world: np.ndarray, present: np.ndarray) -> np.ndarray:
    """Hold transforms (F, ...) from the nearest present frame where ``present`` is False."""
    idx = np.flatnonzero(present)
    nearest = idx[np.clip(np.searchsorted(idx, np.arange(len(present))), 0, len(idx) - 1)]
    before = idx[np.clip(np.searchsorted(idx, np.arange(len(present))) - 1, 0, len(idx) - 1)]
    use = np.where(
        np.abs(before - np.arange(len(present))) < np.abs(nearest - np.arange(len(present))),
        before,
        nearest,
    )
    return world[use]


def _rest_pose(figure: Figure) -> np.ndarray:
    """The rest pose (all DOFs 0) of a figure standing at the origin facing +x, (L, 4, 4)."""
    L = len(figure.limbs)
    rest = np.tile(np.eye(4), (L, 1, 1))
    for i, limb in enumerate(figure.limbs):  # parents come first
        base = np.zeros(3) if limb.parent < 0 else rest[limb.parent, :3, 3]
        rest[i, :3, 3] = base + np.asarray(limb.offset)
    return rest


def _trs(m: np.ndarray) -> tuple[list[float], list[float]]:
    return ([float(v) for v in m[:3, 3]], [float(v) for v in quaternions_from_matrices(m[:3, :3])])


def glb_bytes(states: Sequence[FrameState], figures: Mapping[str, Figure]) -> bytes:
    """The binary glTF of the scene (see the module docstring for its structure).

    Raises
    ------
    ValueError
        No frame states, frame numbers not strictly increasing, or a figure whose limbs differ
        from its actors'.
    KeyError
        An actor's figure is missing from ``figures``.
    """
    states = list(states)
    if not states:
        raise ValueError("write_glb needs at least one frame state")
    frames = np.array([s.frame for s in states])
    if np.any(np.diff(frames) <= 0):
        raise ValueError(f"frame numbers must increase strictly, got {frames.tolist()[:10]}...")
    fps = states[0].fps
    F = len(states)
    times = key_times(frames, fps)

    gltf = g.GLTF2(
        asset=g.Asset(
            version="2.0",
            generator="bas (Basic Animation System)",
            extras={
                "fps": int(fps),
                "frame_start": int(frames[0]),
                "frame_end": int(frames[-1]),
                "frame_count": F,
            },
        )
    )
    gltf.scene = 0
    blob = _Blob(gltf)
    roots: list[int] = []
    anim = g.Animation(name="take", samplers=[], channels=[])
    t_acc: list[int] = []  # the shared sampler input, made with the first channel

    taken: set[str] = set()

    def node(parts: tuple[str, ...], extras: dict | None = None, **kw) -> int:
        """A node named :func:`node_name` of ``parts``, made unique with -2, -3 ..."""
        name = base = node_name(*parts)
        k = 1
        while name in taken:
            k += 1
            name = f"{base}-{k}"
        taken.add(name)
        gltf.nodes.append(g.Node(name=name, extras=extras or {}, **kw))
        return len(gltf.nodes) - 1

    def material(name: str, colour) -> int:
        rgba = [float(c) for c in colour][:3] + [1.0]
        gltf.materials.append(
            g.Material(
                name=name,
                pbrMetallicRoughness=g.PbrMetallicRoughness(
                    baseColorFactor=rgba, metallicFactor=0.0, roughnessFactor=0.8
                ),
            )
        )
        return len(gltf.materials) - 1

    def mesh(name: str, tris: Tris, mat: int, joints=None, weights=None) -> int:
        pos = np.asarray(tris.positions, dtype=np.float32)
        nrm = np.asarray(tris.normals, dtype=np.float64)
        nrm = (nrm / np.linalg.norm(nrm, axis=1, keepdims=True)).astype(np.float32)
        attrs = g.Attributes(
            POSITION=blob.add(pos, g.VEC3, g.ARRAY_BUFFER, minmax=True),
            NORMAL=blob.add(nrm, g.VEC3, g.ARRAY_BUFFER),
        )
        if joints is not None:
            attrs.JOINTS_0 = blob.add(joints, g.VEC4, g.ARRAY_BUFFER)
            attrs.WEIGHTS_0 = blob.add(weights, g.VEC4, g.ARRAY_BUFFER)
        idx = np.asarray(tris.indices).reshape(-1)
        idx = idx.astype(np.uint16 if len(pos) < 65535 else np.uint32)
        prim = g.Primitive(
            attributes=attrs,
            mode=g.TRIANGLES,
            material=mat,
            indices=blob.add(idx[:, None], g.SCALAR, g.ELEMENT_ARRAY_BUFFER),
        )
        gltf.meshes.append(g.Mesh(name=name, primitives=[prim]))
        return len(gltf.meshes) - 1

    def channel(
        target: int, path: str, values: np.ndarray, kind: str, interpolation: str = g.ANIM_LINEAR
    ) -> None:
        if not t_acc:
            t_acc.append(blob.add(times[:, None], g.SCALAR, minmax=True))
        out = blob.add(values.astype(np.float32), kind)
        anim.samplers.append(
            g.AnimationSampler(input=t_acc[0], output=out, interpolation=interpolation)
        )
        anim.channels.append(
            g.AnimationChannel(
                sampler=len(anim.samplers) - 1,
                target=g.AnimationChannelTarget(node=target, path=path),
            )
        )

    def visibility(target: int, present: np.ndarray) -> None:
        if not present.all():
            s = np.repeat(present.astype(np.float32)[:, None], 3, axis=1)
            channel(target, "scale", s, g.VEC3, g.ANIM_STEP)

    # -- actors ---------------------------------------------------------------------------
    actors: dict[str, object] = {}
    for s in states:
        for name, a in s.actors.items():
            actors.setdefault(name, a)
    xs, zs = [], []
    for name, first in actors.items():
        if first.figure not in figures:
            raise KeyError(
                f"actor {name!r} uses figure {first.figure!r}, not in figures "
                f"({', '.join(figures) or 'none'})"
            )
        fig = figures[first.figure]
        if tuple(first.limbs) != tuple(fig.names):
            raise ValueError(
                f"actor {name!r} has limbs {first.limbs}, figure {fig.name!r} has {fig.names}"
            )
        L = len(fig.limbs)
        present = np.array([name in s.actors for s in states])
        world = np.zeros((F, L, 4, 4))
        for k, s in enumerate(states):
            if present[k]:
                world[k] = s.actors[name].limb2world
        world = _fill_absent(world, present)
        xs += list(world[present, fig.root, 0, 3])
        zs += list(world[present, fig.root, 2, 3])
        local = world.copy()
        nonroot = fig.parents >= 0
        local[:, nonroot] = rigid_inverses(world[:, fig.parents[nonroot]]) @ world[:, nonroot]
        quat = _continuous(quaternions_from_matrices(local[..., :3, :3]))
        rest = _rest_pose(fig)
        rest_local = rest.copy()
        rest_local[nonroot] = rigid_inverses(rest[fig.parents[nonroot]]) @ rest[nonroot]

        group = node((name,), {"actor": name}, children=[])
        roots.append(group)
        joint_nodes = []
        for i, limb in enumerate(fig.limbs):
            t, r = _trs(local[0, i])
            joint_nodes.append(
                node(
                    (name, limb.name),
                    {"actor": name, "limb": limb.name},
                    translation=t,
                    rotation=r,
                    children=[],
                )
            )
            if limb.parent < 0:
                gltf.nodes[group].children.append(joint_nodes[-1])
            else:
                gltf.nodes[joint_nodes[limb.parent]].children.append(joint_nodes[-1])
        for i, n in enumerate(joint_nodes):
            if not gltf.nodes[n].children:
                gltf.nodes[n].children = None
            channel(n, "translation", local[:, i, :3, 3], g.VEC3)
            channel(n, "rotation", quat[:, i], g.VEC4)
        visibility(group, present)

        # Limb boxes in the bind (rest) pose, each bound to its own joint.
        widths = np.asarray(fig.widths, dtype=float)
        start, end = rest[:, :3, 3], rest[:, :3, 3] + fig.tips
        keep = np.flatnonzero((widths > 0) & (np.linalg.norm(fig.tips, axis=1) > 1e-9))
        ibm = rigid_inverses(rest).astype(np.float32)
        skin = g.Skin(
            name=name,
            joints=joint_nodes,
            skeleton=joint_nodes[fig.root],
            inverseBindMatrices=blob.add(np.swapaxes(ibm, 1, 2).reshape(L, 16), g.MAT4),
        )  # column-major
        gltf.skins.append(skin)
        if keep.size:
            boxes = segment_boxes(start[keep], end[keep], widths[keep], rest[keep])
            per = len(boxes.positions) // keep.size
            joints = np.zeros((len(boxes.positions), 4), dtype=np.uint8 if L < 256 else np.uint16)
            joints[:, 0] = np.repeat(keep, per)
            weights = np.zeros((len(boxes.positions), 4), dtype=np.float32)
            weights[:, 0] = 1.0
            m = mesh(f"{name} limbs", boxes, material(name, first.colour), joints, weights)
            roots.append(
                node(
                    ("mesh", name),
                    {"actor": name, "part": "mesh"},
                    mesh=m,
                    skin=len(gltf.skins) - 1,
                )
            )

    # -- props ----------------------------------------------------------------------------
    props: dict[str, object] = {}
    for s in states:
        for name, p in s.props.items():
            props.setdefault(name, p)
    for name, first in props.items():
        present = np.array([name in s.props for s in states])
        world = np.zeros((F, 4, 4))
        for k, s in enumerate(states):
            if present[k]:
                world[k] = s.props[name].prop2world
        world = _fill_absent(world, present)
        r = np.hypot(first.size[0], first.size[2]) / 2
        xs += list(world[present, 0, 3] - r) + list(world[present, 0, 3] + r)
        zs += list(world[present, 2, 3] - r) + list(world[present, 2, 3] + r)
        m = mesh(name, prop_tris(first.kind, first.size), material(name, first.colour))
        t, q = _trs(world[0])
        n = node((name,), {"prop": name}, mesh=m, translation=t, rotation=q)
        roots.append(n)
        if np.abs(world - world[0]).max() > 1e-9:
            channel(n, "translation", world[:, :3, 3], g.VEC3)
            channel(n, "rotation", _continuous(quaternions_from_matrices(world[:, :3, :3])), g.VEC4)
        visibility(n, present)

    # -- floor and areas ------------------------------------------------------------------
    areas: dict[str, object] = {}
    for s in states:
        for a in s.areas:
            areas.setdefault(a.name, a)
    x0, z0, x1, z1 = floor_rect(list(areas.values()), [])
    if xs:
        x0, x1 = min(x0, np.floor(min(xs) - 1.0)), max(x1, np.ceil(max(xs) + 1.0))
        z0, z1 = min(z0, np.floor(min(zs) - 1.0)), max(z1, np.ceil(max(zs) + 1.0))
    floor_mesh = mesh("floor", rect_tris((x0, z0, x1, z1), 0.0), material("floor", _FLOOR_COLOUR))
    area_nodes = [
        node(
            ("area", a.name),
            {"area": a.name},
            mesh=mesh(
                f"area:{a.name}",
                rect_tris(a.rect, _AREA_LIFT_M),
                material(f"area:{a.name}", a.colour),
            ),
        )
        for a in areas.values()
    ]
    roots.append(node(("floor",), mesh=floor_mesh, children=area_nodes or None))

    gltf.scenes.append(g.Scene(name="bas", nodes=roots))
    if anim.channels:
        gltf.animations.append(anim)
    data = blob.bytes()
    gltf.buffers.append(g.Buffer(byteLength=len(data)))
    gltf.set_binary_blob(data)
    return b"".join(gltf.save_to_bytes())


def write_glb(
    path: str | Path, states: Iterable[FrameState], figures: Mapping[str, Figure] | None = None
) -> Path:
    """Write the scene of ``states`` as one binary glTF 2.0 file, atomically.

    Parameters
    ----------
    path : path of the ``.glb`` (its folder is created)
    states : frame states in time order (frame numbers strictly increasing)
    figures : mapping of figure name (:attr:`ActorState.figure`) -> Figure, optional
        By default the ones the states carry (:attr:`FrameState.figures`).

    Returns
    -------
    Path

    Raises
    ------
    ValueError, KeyError
        As :func:`glb_bytes`.
    """
    states = list(states)
    if figures is None:
        figures = figures_of(states)
    return write_bytes_atomic(Path(path), glb_bytes(states, figures))
