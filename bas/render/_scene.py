"""pyrender scene building: the static decor and props once, the cast as one streamed mesh.

Imports pyrender (hence OpenGL): import this module only after
:func:`bas.render._gl.select_platform` has fixed the platform (``Renderer`` does).

Cost model (docs/rendering.md): pyrender spends ~0.2 ms of Python per mesh node per frame, so
the scene holds one node for the floor and areas, one per prop (moved by pose only) and ONE for
the whole cast, all actors' limbs and held props merged: GL_LINES in the wireframe style, lit
boxes (triangles) in the shaded style. The cast's node stays in the scene; its vertices are
rewritten in place each frame (:class:`bas.render._stream.StreamPrimitive`).
"""

from __future__ import annotations

import numpy as np
import pyrender

from bas.camera import Camera
from bas.geometry import look_at
from bas.render import _meshes as gm
from bas.render._stream import StreamPrimitive
from bas.state import FrameState

__all__ = ["StaticScene", "static_key", "pyrender_camera", "cast_vertices", "FLOOR_COLOUR"]

FLOOR_COLOUR = (0.72, 0.72, 0.70)
FLOOR_LINE_COLOUR = (0.62, 0.62, 0.62)
FLOOR_EDGE_COLOUR = (0.35, 0.35, 0.35)
AREA_LIFT_M = 0.004  # areas sit just above the floor so they do not z-fight with it
_GAMMA = 2.2  # pyrender's lit shader writes colour ** (1 / 2.2); its FLAT shader writes it as is


def _material() -> pyrender.MetallicRoughnessMaterial:
    # white: the colour comes from the vertices (color_0 multiplies the lit result)
    return pyrender.MetallicRoughnessMaterial(baseColorFactor=(1.0, 1.0, 1.0, 1.0),
                                              metallicFactor=0.0, roughnessFactor=0.85)


def _colour(colour, lit: bool) -> np.ndarray:
    """RGBA (4,) float32 for the vertices; linearised for the lit shader."""
    c = np.clip(np.asarray(colour, dtype=np.float32)[:3], 0.0, 1.0)
    if lit:
        c = c ** _GAMMA  # so that a fully lit face shows the colour as given
    return np.append(c, np.float32(1.0)).astype(np.float32)


def _rgba(colour, count: int, lit: bool) -> np.ndarray:
    return np.tile(_colour(colour, lit), (count, 1))


def lines_mesh(positions: np.ndarray, colours: np.ndarray) -> pyrender.Mesh:
    """One GL_LINES primitive (mode 1) from vertex pairs (2N, 3) and RGBA colours (2N, 4)."""
    return pyrender.Mesh([pyrender.Primitive(positions=positions, color_0=colours,
                                             material=_material(), mode=pyrender.GLTF.LINES)])


def tris_mesh(tris: gm.Tris, colours: np.ndarray) -> pyrender.Mesh:
    """One triangle primitive with normals and per-vertex RGBA colours."""
    return pyrender.Mesh([pyrender.Primitive(positions=tris.positions, normals=tris.normals,
                                             indices=tris.indices, color_0=colours,
                                             material=_material(),
                                             mode=pyrender.GLTF.TRIANGLES)])


def static_key(frame: FrameState, style: str, floor) -> tuple:
    """What the static scene depends on: style, floor, props' names/kinds/sizes/colours, areas.
    Poses are not in it: they are set per frame."""
    props = tuple((p.name, p.kind, tuple(map(float, p.size)), tuple(map(float, p.colour)))
                  for p in frame.props.values())
    areas = tuple((a.name, tuple(map(float, a.colour)), tuple(map(float, a.rect)))
                  for a in frame.areas)
    return (style, None if floor is None else tuple(map(float, floor)), props, areas)


class StaticScene:
    """A pyrender Scene with the decor and props built once, and the per-frame slots."""

    def __init__(self, frame: FrameState, style: str, floor, background) -> None:
        self.style = style
        self.lit = style == "shaded"
        self.scene = pyrender.Scene(bg_color=np.array(background, dtype=float),
                                    ambient_light=np.full(3, 0.35 if self.lit else 0.0))
        rect = tuple(floor) if floor is not None else gm.floor_rect(frame.areas,
                                                                     frame.props.values())
        self.floor_rect = rect
        self.scene.add(self._decor_mesh(rect, frame.areas), name="decor")
        self.prop_nodes: dict[str, pyrender.Node] = {}
        self._prop_models: dict[str, tuple] = {}
        for prop in frame.props.values():
            mesh = self._prop_mesh(prop)
            self.prop_nodes[prop.name] = self.scene.add(mesh, name=f"prop:{prop.name}",
                                                        pose=np.asarray(prop.prop2world))
        self.camera_node = self.scene.add(pyrender.PerspectiveCamera(yfov=1.0), name="camera")
        self._camera_key = None
        self.light_node = None
        if self.lit:
            light = pyrender.DirectionalLight(color=np.ones(3), intensity=2.6)
            self.light_node = self.scene.add(light, name="key_light")
        mode = pyrender.GLTF.TRIANGLES if self.lit else pyrender.GLTF.LINES
        self.cast = StreamPrimitive(mode, self.lit, _material())
        self.cast_node = self.scene.add(pyrender.Mesh([self.cast]), name="cast")

    # -- static geometry --------------------------------------------------------------------
    def _decor_mesh(self, rect, areas) -> pyrender.Mesh:
        if self.lit:
            parts = [gm.rect_tris(rect, 0.0)] + [gm.rect_tris(a.rect, AREA_LIFT_M) for a in areas]
            colours = [FLOOR_COLOUR] + [a.colour for a in areas]
            rgba = np.concatenate([_rgba(c, len(p.positions), True)
                                   for p, c in zip(parts, colours)])
            return tris_mesh(gm.merge_tris(parts), rgba)
        parts = [gm.floor_grid_lines(rect), gm.rect_lines(rect, 0.0)]
        parts += [gm.rect_lines(a.rect, AREA_LIFT_M) for a in areas]
        colours = [FLOOR_LINE_COLOUR, FLOOR_EDGE_COLOUR] + [a.colour for a in areas]
        rgba = np.concatenate([_rgba(c, len(p), False) for p, c in zip(parts, colours)])
        return lines_mesh(np.concatenate(parts), rgba)

    def prop_model(self, prop):
        """The prop's geometry in its own frame (cached): Tris when shaded, lines otherwise."""
        key = (prop.kind, tuple(map(float, prop.size)))
        model = self._prop_models.get(key)
        if model is None:
            model = (gm.prop_tris if self.lit else gm.prop_lines)(prop.kind, prop.size)
            self._prop_models[key] = model
        return model

    def _prop_mesh(self, prop) -> pyrender.Mesh:
        model = self.prop_model(prop)
        if self.lit:
            return tris_mesh(model, _rgba(prop.colour, len(model.positions), True))
        return lines_mesh(model, _rgba(prop.colour, len(model), False))

    # -- per frame --------------------------------------------------------------------------
    def update(self, frame: FrameState, camera: Camera, width: int, height: int) -> None:
        """Move the props, put the camera and light, and write this frame's cast vertices."""
        for prop in frame.props.values():
            node = self.prop_nodes[prop.name]
            held = bool(prop.held_by)
            node.mesh.is_visible = not held
            if not held:
                self.scene.set_pose(node, np.asarray(prop.prop2world, dtype=float))
        camera_key = (camera, width, height)
        if camera_key != self._camera_key:
            self.camera_node.camera = pyrender_camera(camera, width, height)
            camera2world = camera.camera2world()
            self.scene.set_pose(self.camera_node, camera2world)
            if self.light_node is not None:
                # key light from above and left of the camera, into the view
                light2camera = look_at((0.0, 0.0, 0.0), (0.35, -0.6, -1.0))
                self.scene.set_pose(self.light_node, camera2world @ light2camera)
            self._camera_key = camera_key
        positions, colours, normals = cast_vertices(frame, self)
        self.cast.set_vertices(positions, colours, normals)
        self.cast_node.mesh.is_visible = self.cast.count > 0


def pyrender_camera(camera: Camera, width: int, height: int) -> pyrender.Camera:
    """Perspective -> PerspectiveCamera(yfov); parallel -> OrthographicCamera(xmag=scale *
    aspect, ymag=scale), so ``scale`` is half the visible height in metres."""
    if camera.projection == "perspective":
        return pyrender.PerspectiveCamera(yfov=np.radians(camera.yfov_deg), znear=camera.znear,
                                          zfar=camera.zfar, aspectRatio=width / height)
    return pyrender.OrthographicCamera(xmag=camera.scale * width / height, ymag=camera.scale,
                                       znear=camera.znear, zfar=camera.zfar)


def cast_vertices(frame: FrameState, static: StaticScene):
    """All actors' limbs and all held props of ``frame`` as one vertex list.

    Returns ``(positions (N, 3), colours (N, 4), normals (N, 3) or None)``: vertex pairs for
    GL_LINES in the wireframe style, vertex triples (non-indexed triangles, with normals) in the
    shaded style; N may be 0. The limbs of all actors are gathered first and turned into lines
    or boxes in one batch, so the per-frame numpy cost stays small with many actors.
    """
    lit = static.lit
    starts, ends, widths, frames, seg_colours = [], [], [], [], []
    for actor in frame.actors.values():
        start, end, width, limb_frames = gm.limb_segments(actor)
        if len(start):
            starts.append(start)
            ends.append(end)
            widths.append(width)
            frames.append(limb_frames)
            seg_colours.append(np.broadcast_to(_colour(actor.colour, lit), (len(start), 4)))
    parts, colours = [], []
    if starts:
        seg_rgba = np.concatenate(seg_colours)
        if lit:
            parts.append(gm.segment_boxes(np.concatenate(starts), np.concatenate(ends),
                                          np.concatenate(widths), np.concatenate(frames)))
            colours.append(np.repeat(seg_rgba, gm.BOX_VERTICES, axis=0))
        else:
            start, end = np.concatenate(starts), np.concatenate(ends)
            parts.append(np.stack([start, end], axis=1).reshape(-1, 3))
            colours.append(np.repeat(seg_rgba, 2, axis=0))
    for prop in frame.props.values():
        if not prop.held_by:
            continue
        model, prop2world = static.prop_model(prop), np.asarray(prop.prop2world, dtype=float)
        if lit:
            n = model.normals @ prop2world[:3, :3].T  # rigid: rotate the normals
            parts.append(gm.Tris(gm.transform_points(prop2world, model.positions), n,
                                 model.indices))
            colours.append(_rgba(prop.colour, len(model.positions), True))
        else:
            parts.append(gm.transform_points(prop2world, model))
            colours.append(_rgba(prop.colour, len(model), False))
    if not parts:
        return np.zeros((0, 3)), np.zeros((0, 4)), (np.zeros((0, 3)) if lit else None)
    rgba = np.concatenate(colours)
    if not lit:
        return np.concatenate(parts), rgba, None
    tris = gm.merge_tris(parts)
    corners = tris.indices.reshape(-1)  # indexed -> non-indexed triangles
    return tris.positions[corners], rgba[corners], tris.normals[corners]
