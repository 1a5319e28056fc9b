"""pyrender scene building: the static decor and props once, the cast as one streamed mesh.

Imports pyrender (hence OpenGL): import this module only after
:func:`bas.render._gl.select_platform` has fixed the platform (``Renderer`` does).

Cost model (docs/rendering.md): pyrender spends ~0.2 ms of Python per mesh node per frame, so
the scene holds one node for the floor and areas, one per prop (moved by pose only) and ONE for
the whole cast, all actors' limbs and held props merged: GL_LINES in the wireframe style, boxes
(triangles) in the shaded style. The cast's node stays in the scene; its vertices are rewritten
in place each frame (:class:`bas.render._stream.StreamPrimitive`).

Both styles draw with pyrender's FLAT shader (colour = vertex colour). The shaded style's light
is baked into the vertex colours on the CPU (:func:`bas.meshes.lit_colours`: Lambert,
one key light from above-left of the camera plus ambient): per frame for the cast, and for the
floor and a prop only when the camera or the prop's orientation changes. pyrender's own lit
shader (PBR per pixel, a matrix inverse per vertex) cost ~3x the whole frame on llvmpipe.
"""

from __future__ import annotations

import numpy as np
import pyrender

from bas import meshes as gm
from bas.camera import Camera
from bas.render._stream import StreamPrimitive
from bas.state import FrameState

__all__ = [
    "StaticScene",
    "static_key",
    "pyrender_camera",
    "cast_vertices",
    "write_cast",
    "key_light",
    "FLOOR_COLOUR",
]

FLOOR_COLOUR = (0.72, 0.72, 0.70)
FLOOR_LINE_COLOUR = (0.62, 0.62, 0.62)
FLOOR_EDGE_COLOUR = (0.35, 0.35, 0.35)
AREA_LIFT_M = 0.004  # areas sit just above the floor so they do not z-fight with it
# The key light's direction of travel in the camera's frame (x right, y up, -z forward): from
# above and left of the camera, into the view.
KEY_LIGHT_IN_CAMERA = (0.35, -0.6, -1.0)


_MATERIAL = None


def _material() -> pyrender.MetallicRoughnessMaterial:
    """The one material of every primitive (shared, so that the lean forward pass sets its
    uniforms once a frame): white, the colour comes from the vertices (the FLAT shader
    multiplies the two)."""
    global _MATERIAL
    if _MATERIAL is None:
        _MATERIAL = pyrender.MetallicRoughnessMaterial(
            baseColorFactor=(1.0, 1.0, 1.0, 1.0), metallicFactor=0.0, roughnessFactor=0.85
        )
    return _MATERIAL


def _rgba(colour, count: int) -> np.ndarray:
    """(count, 4) float32 copies of ``colour`` (3 floats in 0..1) with alpha 1."""
    return _rgba_rows(np.broadcast_to(np.asarray(colour, dtype=np.float32)[:3], (count, 3)))


def _rgba_rows(rgb: np.ndarray) -> np.ndarray:
    """(N, 4) float32: the rows of ``rgb`` (N, 3), clipped to 0..1, with alpha 1."""
    rgba = np.ones((len(rgb), 4), dtype=np.float32)
    rgba[:, :3] = np.clip(rgb, 0.0, 1.0)
    return rgba


def lines_mesh(positions: np.ndarray, colours: np.ndarray) -> pyrender.Mesh:
    """One GL_LINES primitive (mode 1) from vertex pairs (2N, 3) and RGBA colours (2N, 4)."""
    return pyrender.Mesh(
        [
            pyrender.Primitive(
                positions=positions, color_0=colours, material=_material(), mode=pyrender.GLTF.LINES
            )
        ]
    )


def key_light(camera: Camera) -> np.ndarray:
    """(3,) unit vector, world: from a surface towards the shaded style's key light."""
    travel = camera.camera2world()[:3, :3] @ np.asarray(KEY_LIGHT_IN_CAMERA, dtype=float)
    return -travel / np.linalg.norm(travel)


def static_key(frame: FrameState, style: str, floor) -> tuple:
    """What the static scene depends on: style, floor, props' names/kinds/sizes/colours, areas.
    Poses are not in it: they are set per frame."""
    props = tuple(
        (p.name, p.kind, tuple(map(float, p.size)), tuple(map(float, p.colour)))
        for p in frame.props.values()
    )
    areas = tuple(
        (a.name, tuple(map(float, a.colour)), tuple(map(float, a.rect))) for a in frame.areas
    )
    return (style, None if floor is None else tuple(map(float, floor)), props, areas)


class _LitSolid:
    """A solid of the shaded style whose baked light is redone when the light moves relative
    to it: positions and normals in the node's own frame, one colour, one StreamPrimitive."""

    def __init__(self, tris: gm.Tris, colour) -> None:
        """``colour``: (3,) for the whole solid, or (3T, 3) per unindexed vertex."""
        self.positions, self.normals = gm.unindexed(tris)
        self.colour = np.asarray(colour, dtype=float)[..., :3]
        self.primitive = StreamPrimitive(
            pyrender.GLTF.TRIANGLES, _material(), capacity=len(self.positions)
        )
        self.mesh = pyrender.Mesh([self.primitive])
        self._lit_for = None  # (to_light in the solid's frame) it was last lit for

    def relight(self, to_light_world: np.ndarray, rotation: np.ndarray) -> bool:
        """Bake the light for a node rotated by ``rotation`` (3, 3) into the colours, if the
        light as seen from the solid changed; returns whether the colours drawn changed."""
        local = rotation.T @ to_light_world  # the light in the solid's frame
        if self._lit_for is not None and float(np.abs(local - self._lit_for).max()) < 1e-9:
            return False  # (np.allclose costs ~25 us, this ~4 us: it runs per free prop)
        self._lit_for = local
        return self.primitive.set_vertices(
            self.positions, gm.lit_colours(self.colour, self.normals, local)
        )


class StaticScene:
    """A pyrender Scene with the decor and props built once, and the per-frame slots."""

    def __init__(self, frame: FrameState, style: str, floor, background) -> None:
        self.style = style
        self.solid = style == "shaded"
        self.scene = pyrender.Scene(
            bg_color=np.array(background, dtype=float), ambient_light=np.zeros(3)
        )
        # raised on every change of the scene but the cast's vertices (nodes, poses,
        # visibility, the camera, baked light): the renderer draws an unchanged scene again
        # from the plan of its last pass (bas.render._colour.ColourRenderer.render)
        self.scene.bas_version = 0
        rect = (
            tuple(floor) if floor is not None else gm.floor_rect(frame.areas, frame.props.values())
        )
        self.floor_rect = rect
        self._prop_models: dict[tuple, object] = {}
        self._decor_solid: _LitSolid | None = None  # shaded: the floor and areas
        self._solids: dict[str, _LitSolid] = {}  # shaded: each prop, by name
        self.scene.add(self._decor_mesh(rect, frame.areas), name="decor")
        self.prop_nodes: dict[str, pyrender.Node] = {}
        for prop in frame.props.values():
            self.prop_nodes[prop.name] = self.scene.add(
                self._prop_mesh(prop), name=f"prop:{prop.name}", pose=np.asarray(prop.prop2world)
            )
        self._prop_poses: dict[str, bytes | None] = {}  # per prop: its pose drawn, None: held
        self.camera_node = self.scene.add(pyrender.PerspectiveCamera(yfov=1.0), name="camera")
        self._camera_key = None
        self.to_light = np.array([0.0, 1.0, 0.0])
        mode = pyrender.GLTF.TRIANGLES if self.solid else pyrender.GLTF.LINES
        self.cast = StreamPrimitive(mode, _material(), per_frame=True)
        self.cast_node = self.scene.add(pyrender.Mesh([self.cast]), name="cast")
        self._limb_colours_key = None  # cast_limbs: the actors its colours are for
        self._limb_colours = None
        self._rgb32: dict[tuple, np.ndarray] = {}  # rgb32: colour -> its row

    # -- static geometry --------------------------------------------------------------------
    def _decor_mesh(self, rect, areas) -> pyrender.Mesh:
        if self.solid:
            parts = [gm.rect_tris(rect, 0.0)] + [gm.rect_tris(a.rect, AREA_LIFT_M) for a in areas]
            colours = [FLOOR_COLOUR] + [a.colour for a in areas]
            per_vertex = np.repeat(
                np.array([c[:3] for c in colours], dtype=float),
                [3 * len(p.indices) for p in parts],
                axis=0,
            )
            self._decor_solid = _LitSolid(gm.merge_tris(parts), per_vertex)
            return self._decor_solid.mesh
        parts = [gm.floor_grid_lines(rect), gm.rect_lines(rect, 0.0)]
        parts += [gm.rect_lines(a.rect, AREA_LIFT_M) for a in areas]
        colours = [FLOOR_LINE_COLOUR, FLOOR_EDGE_COLOUR] + [a.colour for a in areas]
        rgba = np.concatenate([_rgba(c, len(p)) for p, c in zip(parts, colours)])
        return lines_mesh(np.concatenate(parts), rgba)

    def prop_model(self, prop):
        """The prop's geometry in its own frame (cached): Tris when shaded, lines otherwise."""
        key = (prop.kind, tuple(map(float, prop.size)))
        model = self._prop_models.get(key)
        if model is None:
            model = (gm.prop_tris if self.solid else gm.prop_lines)(prop.kind, prop.size)
            self._prop_models[key] = model
        return model

    def _prop_mesh(self, prop) -> pyrender.Mesh:
        model = self.prop_model(prop)
        if self.solid:
            solid = _LitSolid(model, prop.colour)
            self._solids[prop.name] = solid
            return solid.mesh
        return lines_mesh(model, _rgba(prop.colour, len(model)))

    def cast_limbs(self, actors) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Every limb of ``actors`` (ActorStates) in order, one batch: ``(start (L, 3), end
        (L, 3), width (L,), colour (L, 3) float32)``, the start each limb's proximal joint,
        the colour its actor's clipped to 0..1. The colours are made again only when the
        actors (names, colours, limb counts) change."""
        key = tuple((a.name, tuple(map(float, a.colour)), len(a.limbs)) for a in actors)
        if key != self._limb_colours_key:
            per_actor = np.array([np.asarray(a.colour, float)[:3] for a in actors])
            counts = [len(a.limbs) for a in actors]
            self._limb_colours = np.clip(np.repeat(per_actor, counts, axis=0), 0.0, 1.0).astype(
                np.float32
            )
            self._limb_colours_key = key
        if len(actors) == 1:
            a = actors[0]
            return (
                a.limb2world[:, :3, 3],
                np.asarray(a.tip),
                np.asarray(a.widths, float),
                (self._limb_colours),
            )
        start = np.concatenate([a.limb2world[:, :3, 3] for a in actors])
        end = np.concatenate([a.tip for a in actors])
        widths = np.concatenate([a.widths for a in actors]).astype(float, copy=False)
        return start, end, widths, self._limb_colours

    def rgb32(self, colour) -> np.ndarray:
        """(3,) float32: ``colour``'s RGB clipped to 0..1, as :func:`_rgba` gives it (kept per
        colour: a held prop's rows take it every frame)."""
        key = tuple(map(float, colour))
        rgb = self._rgb32.get(key)
        if rgb is None:
            rgb = self._rgb32[key] = _rgba(colour, 1)[0, :3]
        return rgb

    # -- per frame --------------------------------------------------------------------------
    def update(self, frame: FrameState, camera: Camera, width: int, height: int) -> bool:
        """Put the camera (and the shaded style's light), move the props, and write this
        frame's cast vertices. Returns whether anything drawn changed since the last update:
        False when this frame draws exactly as the last did (the same camera and size, every
        prop where it was, the same cast vertices)."""
        camera_key = (camera, width, height)
        static_changed = camera_moved = camera_key != self._camera_key
        if camera_moved:
            self.camera_node.camera = pyrender_camera(camera, width, height)
            self.scene.set_pose(self.camera_node, camera.camera2world())
            self.to_light = key_light(camera)
            self._camera_key = camera_key
            if self._decor_solid is not None:
                self._decor_solid.relight(self.to_light, np.eye(3))
        for prop in frame.props.values():
            held = bool(prop.held_by)
            prop2world = None if held else np.asarray(prop.prop2world, dtype=float)
            pose = None if held else prop2world.tobytes()
            moved = pose != self._prop_poses.get(prop.name, b"")
            if moved:
                static_changed = True
                self._prop_poses[prop.name] = pose
                node = self.prop_nodes[prop.name]
                node.mesh.is_visible = not held
                if not held:
                    self.scene.set_pose(node, prop2world)
            if self.solid and not held and (moved or camera_moved):  # the light is the camera's
                static_changed |= self._solids[prop.name].relight(self.to_light, prop2world[:3, :3])
        changed = write_cast(frame, self)
        visible = self.cast.count > 0
        if visible != self.cast_node.mesh.is_visible:
            self.cast_node.mesh.is_visible = visible
            static_changed = True
        if static_changed:
            self.scene.bas_version += 1
        return changed or static_changed


def pyrender_camera(camera: Camera, width: int, height: int) -> pyrender.Camera:
    """Perspective -> PerspectiveCamera(yfov); parallel -> OrthographicCamera(xmag=scale *
    aspect, ymag=scale), so ``scale`` is half the visible height in metres."""
    if camera.projection == "perspective":
        return pyrender.PerspectiveCamera(
            yfov=np.radians(camera.yfov_deg),
            znear=camera.znear,
            zfar=camera.zfar,
            aspectRatio=width / height,
        )
    return pyrender.OrthographicCamera(
        xmag=camera.scale * width / height, ymag=camera.scale, znear=camera.znear, zfar=camera.zfar
    )


def cast_vertices(frame: FrameState, static: StaticScene) -> tuple[np.ndarray, np.ndarray]:
    """All actors' limbs and all held props of ``frame`` as one vertex list.

    Returns ``(positions (N, 3), colours (N, 4))``: vertex pairs for GL_LINES in the wireframe
    style; vertex triples (non-indexed triangles) with the key light baked into the colours in
    the shaded style; N may be 0. The limbs of all actors are gathered first and turned into
    lines or boxes in one batch, so the per-frame numpy cost stays small with many actors.
    """
    solid = static.solid
    starts, ends, widths, frames, seg_colours = [], [], [], [], []
    for actor in frame.actors.values():
        start, end, width, limb_frames = gm.limb_segments(actor)
        if len(start):
            starts.append(start)
            ends.append(end)
            widths.append(width)
            frames.append(limb_frames)
            seg_colours.append(
                np.broadcast_to(np.asarray(actor.colour, float)[:3], (len(start), 3))
            )
    positions, colours = [], []
    if starts:
        seg_colour = np.concatenate(seg_colours)
        if solid:
            boxes = gm.segment_boxes(
                np.concatenate(starts),
                np.concatenate(ends),
                np.concatenate(widths),
                np.concatenate(frames),
            )
            p, n = gm.unindexed(boxes)
            positions.append(p)
            per_box = len(p) // len(seg_colour)  # 12 triangles
            colours.append(
                gm.lit_colours(np.repeat(seg_colour, per_box, axis=0), n, static.to_light)
            )
        else:
            start, end = np.concatenate(starts), np.concatenate(ends)
            positions.append(np.stack([start, end], axis=1).reshape(-1, 3))
            colours.append(_rgba_rows(np.repeat(seg_colour, 2, axis=0)))
    for prop in frame.props.values():
        if not prop.held_by:
            continue
        model, prop2world = static.prop_model(prop), np.asarray(prop.prop2world, dtype=float)
        if solid:
            p, n = gm.unindexed(model)
            positions.append(gm.transform_points(prop2world, p))
            colours.append(
                gm.lit_colours(prop.colour, n @ prop2world[:3, :3].T, static.to_light)
            )  # rigid: rotate the normals
        else:
            positions.append(gm.transform_points(prop2world, model))
            colours.append(_rgba(prop.colour, len(model)))
    if not positions:
        return np.zeros((0, 3)), np.zeros((0, 4))
    return np.concatenate(positions), np.concatenate(colours)


def write_cast(frame: FrameState, static: StaticScene) -> bool:
    """Write ``frame``'s cast into ``static.cast`` (its :class:`StreamPrimitive`); whether
    anything drawn changed. The vertices are :func:`cast_vertices`' to the bit (a test
    compares them): in the wireframe style computed in one batch over all actors' limbs
    straight into the primitive's staged array, the limbs' colours kept while the cast is
    the same actors (no per-actor arrays, no concatenated copies a frame); the shaded style
    goes through :func:`cast_vertices`."""
    cast = static.cast
    if static.solid:
        return cast.set_vertices(*cast_vertices(frame, static))
    actors = tuple(frame.actors.values())
    held = [p for p in frame.props.values() if p.held_by]
    k = 0
    if actors:
        start, end, widths, colours = static.cast_limbs(actors)
        keep = (widths > 0.0) & (np.linalg.norm(end - start, axis=1) > 1e-9)  # limb_segments
        if not keep.all():
            start, end, colours = start[keep], end[keep], colours[keep]
        k = len(start)
    models = [static.prop_model(p) for p in held]
    n = 2 * k + sum(len(m) for m in models)
    block = static.cast.stage(n)
    if k:
        pairs = block[: 2 * k].reshape(k, 2, StreamPrimitive._WIDTH)
        pairs[:, 0, :3] = start
        pairs[:, 1, :3] = end
        pairs[:, :, 3:6] = colours[:, None, :]
    first = 2 * k
    for prop, model in zip(held, models):
        rows = block[first : first + len(model)]
        rows[:, :3] = gm.transform_points(np.asarray(prop.prop2world, dtype=float), model)
        rows[:, 3:6] = static.rgb32(prop.colour)
        first += len(model)
    block[:, 6] = 1.0
    return cast.commit(n)
