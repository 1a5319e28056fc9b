"""pyrender's Renderer as bas draws with it: a chosen sample count, a colour-only read-back
and a lean forward pass.

* **Antialiasing as a choice.** pyrender's offscreen renderer always draws into a 4-sample
  framebuffer; :class:`ColourRenderer` (made by :func:`colour_renderer_class` once the
  platform is fixed) draws into framebuffers of its own with :data:`SAMPLE_COUNTS` samples.
* **Colour-only read-back.** pyrender's offscreen path always reads and linearises the depth
  buffer (~3 ms at 640x480 on llvmpipe); the renderer here returns colour only.
* **The lean forward pass.** pyrender's per-primitive Python is skipped for what bas draws
  (FLAT, untextured opaque materials), and neighbouring static primitives are drawn in one
  call from a merged buffer (:class:`_MergedBuffer`) with the same vertex arithmetic: the
  same pixels as pyrender's own pass.

Importing this module does not import OpenGL (docs/rendering.md, "Cost model").
"""

from __future__ import annotations

import ctypes
import math
import weakref

import numpy as np

from bas.errors import RenderBackendError
from bas.render._passes import (
    _IDENTITY,
    _MATERIAL_UNIFORMS,
    _floats,
    _framebuffer,
    _has_extension,
    _material_values,
    _mergeable,
    _MergedBuffer,
    _Plan,
    _plan_key,
    _read_top_down,
    _Run,
    _same_draw,
    _set_float_uniform,
    _world_pose,
)

__all__ = ["SAMPLE_COUNTS", "check_samples", "colour_renderer_class"]


#: The sample counts a framebuffer may have: 0 draws without multisampling (aliased lines),
#: 2, 4 or 8 samples per pixel resolved into the picture (docs/rendering.md, "Antialiasing").
SAMPLE_COUNTS = (0, 2, 4, 8)


def check_samples(samples) -> int:
    """``samples`` as an int of :data:`SAMPLE_COUNTS`; ValueError otherwise."""
    if isinstance(samples, bool) or samples not in SAMPLE_COUNTS:
        raise ValueError(f"antialias must be one of {SAMPLE_COUNTS} samples, got {samples!r}")
    return int(samples)


def colour_renderer_class():
    """pyrender's Renderer with a chosen sample count and a colour-only read-back (imported
    only after the platform)."""
    import pyrender
    from OpenGL import GL
    from OpenGL.raw.GL.VERSION import GL_2_0 as raw  # pointers as they are: no conversion

    class ColourRenderer(pyrender.Renderer):
        """pyrender's Renderer drawing into a framebuffer of :attr:`samples` samples a pixel
        (pyrender's own always has 4) and reading colour only.

        With ``samples == 0`` there is one single-sample framebuffer, drawn into and read
        straight back; otherwise the multisampled one is resolved (blit) into the
        single-sample one and that is read. The framebuffers are made again when the size or
        the sample count changes."""

        # what repeat() may give again: "framebuffer" (the last picture is still in it) or
        # None (another read-back ran)
        last_read = None
        samples = 4
        # the array the next read-back fills ((height, width, 3) uint8, C order), or None: a
        # new one
        out = None
        # GL_MESA_pack_invert: the driver writes the rows top down as it reads them (no flip
        # copy in numpy); None until asked, False to read bottom up and flip (a test does)
        pack_invert = None
        _main_fb_samples = None

        def _configure_main_framebuffer(self):
            dims = (self.viewport_width, self.viewport_height)
            if self._main_fb is not None and (
                dims != self._main_fb_dims or self.samples != self._main_fb_samples
            ):
                self._delete_main_framebuffer()
            if self._main_fb is not None:
                return
            most = int(GL.glGetIntegerv(GL.GL_MAX_SAMPLES))
            if self.samples > most:
                raise RenderBackendError(
                    f"antialias={self.samples} samples: this OpenGL "
                    f"({GL.glGetString(GL.GL_RENDERER).decode(errors='replace')}) offers at "
                    f"most {most}; choose one of "
                    f"{tuple(n for n in SAMPLE_COUNTS if n <= most)}"
                )
            self._main_fb, self._main_cb, self._main_db = _framebuffer(*dims, 0)
            if self.samples:
                self._main_fb_ms, self._main_cb_ms, self._main_db_ms = _framebuffer(
                    *dims, self.samples
                )
            else:  # pyrender draws into _main_fb_ms: the same framebuffer
                self._main_fb_ms, self._main_cb_ms, self._main_db_ms = (
                    self._main_fb,
                    self._main_cb,
                    self._main_db,
                )
            self._main_fb_dims = dims
            self._main_fb_samples = self.samples

        def _delete_main_framebuffer(self):
            if self._main_fb is not None:
                fbs = {self._main_fb, self._main_fb_ms} - {None}
                GL.glDeleteFramebuffers(len(fbs), list(fbs))
                rbs = {self._main_cb, self._main_cb_ms, self._main_db, self._main_db_ms} - {None}
                GL.glDeleteRenderbuffers(len(rbs), list(rbs))
            self._main_fb = self._main_cb = self._main_db = None
            self._main_fb_ms = self._main_cb_ms = self._main_db_ms = None
            self._main_fb_dims = (None, None)
            self._main_fb_samples = None

        def _read_main_framebuffer(self, scene, flags):
            width, height = self._main_fb_dims
            if self._main_fb_ms != self._main_fb:
                GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb_ms)
                GL.glBindFramebuffer(GL.GL_DRAW_FRAMEBUFFER, self._main_fb)
                GL.glBlitFramebuffer(
                    0, 0, width, height, 0, 0, width, height, GL.GL_COLOR_BUFFER_BIT, GL.GL_LINEAR
                )
            self.last_read = "framebuffer"  # the picture stays in _main_fb: read_again()
            return self.read_again(self.out)

        def read_again(self, out: np.ndarray | None = None) -> np.ndarray:
            """The picture in the single-sample framebuffer (the last one drawn and, with
            samples, resolved), row 0 at the top: read into ``out`` ((height, width, 3)
            uint8, C-contiguous) and returned, or into a new array."""
            width, height = self._main_fb_dims
            GL.glBindFramebuffer(GL.GL_READ_FRAMEBUFFER, self._main_fb)
            if self.pack_invert is None:
                type(self).pack_invert = _has_extension("GL_MESA_pack_invert")
            return _read_top_down(width, height, out, self.pack_invert)

        # -- the lean forward pass ----------------------------------------------------------
        _lean_programs: dict | None = None  # buf_flags -> (program, uniform locations)
        lean = True  # False: every frame through pyrender's own pass (a test compares them)
        # the last lean pass's _Plan, drawn again as it is while its key holds
        _plan = None
        # program -> [its GL name, camera key, model matrix bytes, material values] as the
        # lean passes left them (None: none yet); emptied when pyrender's own pass runs
        _uniforms_set: dict | None = None
        keep_plan = True  # False: the plan made again every frame (a test compares them)

        def render(self, scene, flags, seg_node_map=None):
            """pyrender's ``render``; a frame whose scene is unchanged since the last lean
            pass but for the per-frame primitives' vertices (the scene's ``bas_version``,
            which :class:`bas.render._scene.StaticScene` raises on every other change, and
            the same flags, size and sample count) is drawn from that pass's plan
            (:meth:`_draw_plan`): no context update, no per-node Python."""
            plan = self._plan
            if (
                plan is not None
                and self.keep_plan
                and self.lean
                and seg_node_map is None
                and plan.key == _plan_key(self, scene, flags)
            ):
                return self._draw_plan(scene, flags, plan)
            self._plan = None
            return super().render(scene, flags, seg_node_map)

        def _forward_pass(self, scene, flags, seg_node_map=None):
            """pyrender's forward pass for what bas draws (FLAT, offscreen, untextured
            opaque materials), without its per-primitive Python: one program bound while it
            serves, the camera's uniforms set once per program, the material's only when they
            change, the blend, polygon and point state set once a frame, node poses read once,
            uniform locations looked up once per program, and runs of static primitives
            drawn in one call each (:meth:`_lean_steps`); the same vertex arithmetic in the
            same order, so the same pixels. What it draws is kept as a plan (:class:`_Plan`)
            for the next frames while the scene stays as it is (:meth:`render`). Anything
            else goes to pyrender's own pass."""
            nodes = self._lean_nodes(scene, flags)
            if nodes is None:
                self._uniforms_set = {}  # pyrender's pass sets the programs' uniforms itself
                return super()._forward_pass(scene, flags, seg_node_map)
            plan = self._make_plan(scene, flags, nodes)
            if seg_node_map is None and plan.key[1] is not None:
                self._plan = plan
            return self._draw_plan(scene, flags, plan)

        def _make_plan(self, scene, flags, nodes) -> _Plan:
            """The draw calls of ``nodes`` ([(pose, primitive)] in drawing order): each
            step's program, uniforms and culling resolved once."""
            V, P = self._get_camera_matrices(scene)
            cam_pos = np.ascontiguousarray(np.linalg.inv(V)[:3, 3], dtype=np.float32)
            V = np.ascontiguousarray(V, dtype=np.float32)
            P = np.ascontiguousarray(P, dtype=np.float32)
            steps = []
            for step in self._lean_steps(nodes):
                run = step if isinstance(step, _Run) else None
                pose, primitive = (_IDENTITY, run.primitive) if run else step
                program, where = self._lean_program(primitive, flags)
                material = primitive.material
                pose32 = np.ascontiguousarray(pose, dtype=np.float32)
                steps.append(
                    (
                        program,
                        where,
                        _floats(pose32),
                        _material_values(material),
                        not material.doubleSided,
                        run,
                        primitive,
                        pose32.tobytes(),
                    )
                )
            camera = scene.main_camera_node.camera
            return _Plan(
                _plan_key(self, scene, flags),
                tuple(float(c) for c in scene.bg_color),
                V,
                P,
                cam_pos,
                steps,
                (camera.znear, camera.zfar),
            )

        def _draw_plan(self, scene, flags, plan: _Plan):
            """Issue ``plan``'s GL calls: clear, draw its steps, read the picture back. The
            per-frame primitives' vertices are written here (their ``_bind``), and their
            vertex counts read now."""
            self._configure_forward_pass_viewport(flags)
            GL.glClearColor(*plan.background)
            GL.glClear(GL.GL_COLOR_BUFFER_BIT | GL.GL_DEPTH_BUFFER_BIT)
            (GL.glEnable if self.samples else GL.glDisable)(GL.GL_MULTISAMPLE)
            GL.glEnable(GL.GL_BLEND)
            GL.glBlendFunc(GL.GL_ONE, GL.GL_ZERO)
            GL.glPolygonMode(GL.GL_FRONT_AND_BACK, GL.GL_FILL)
            GL.glDisable(GL.GL_PROGRAM_POINT_SIZE)
            GL.glEnable(GL.GL_CULL_FACE)
            GL.glCullFace(GL.GL_BACK)
            culling = True
            bound = None
            if self._uniforms_set is None:
                self._uniforms_set = {}
            kept = self._uniforms_set
            for program, where, pose, values, cull, run, primitive, pose_key in plan.steps:
                if program is not bound:
                    program._bind()
                    bound = program
                    # a program keeps its uniforms' values: set only those that differ from
                    # what the last lean pass left in it
                    held = kept.get(program)
                    if held is None or held[0] != program._program_id:
                        held = kept[program] = [program._program_id, None, None, None]
                    if held[1] != plan.camera_key:
                        raw.glUniformMatrix4fv(where["V"], 1, GL.GL_TRUE, plan.V)
                        raw.glUniformMatrix4fv(where["P"], 1, GL.GL_TRUE, plan.P)
                        if where["cam_pos"] >= 0:
                            raw.glUniform3fv(where["cam_pos"], 1, plan.cam_pos)
                        held[1] = plan.camera_key
                if held[2] != pose_key:
                    raw.glUniformMatrix4fv(where["M"], 1, GL.GL_TRUE, pose)
                    held[2] = pose_key
                if held[3] != values:
                    for name, value in zip(_MATERIAL_UNIFORMS, values):
                        if where[name] >= 0:
                            _set_float_uniform(where[name], value)
                    held[3] = values
                if cull != culling:
                    (GL.glEnable if cull else GL.glDisable)(GL.GL_CULL_FACE)
                    culling = cull
                if run is not None:  # static primitives in one buffer: one draw call
                    GL.glBindVertexArray(self._merged.vao)
                    GL.glDrawArrays(primitive.mode, run.first, run.count)
                    continue
                primitive._bind()
                if primitive.indices is not None:
                    GL.glDrawElementsInstanced(
                        primitive.mode,
                        primitive.indices.size,
                        GL.GL_UNSIGNED_INT,
                        ctypes.c_void_p(0),
                        1 if primitive.poses is None else len(primitive.poses),
                    )
                else:
                    GL.glDrawArraysInstanced(
                        primitive.mode,
                        0,
                        len(primitive.positions),
                        1 if primitive.poses is None else len(primitive.poses),
                    )
            GL.glBindVertexArray(0)
            GL.glUseProgram(0)
            self._latest_znear, self._latest_zfar = plan.depth_range
            return self._read_main_framebuffer(scene, flags)

        # -- static primitives drawn together --------------------------------------------
        merge = True  # False: one draw call per primitive, as pyrender (a test compares them)
        _merged = None  # _MergedBuffer of this context

        def _lean_steps(self, nodes):
            """``nodes`` ([(pose, primitive)] in drawing order) as the steps that draw them:
            each run of two or more neighbours that :func:`_mergeable` lets share one draw
            call becomes a :class:`_Run` of the merged buffer (written again only when what
            it holds changed), every other primitive stays ``(pose, primitive)``."""
            if not self.merge:
                return nodes
            runs, steps, run = [], [], []

            def close():
                if len(run) >= 2:
                    runs.append(list(run))
                    steps.append(len(runs) - 1)
                else:
                    steps.extend(run)
                run.clear()

            for pose, primitive in nodes:
                if not _mergeable(primitive):
                    close()
                    steps.append((pose, primitive))
                    continue
                if run and not _same_draw(run[0][1], primitive):
                    close()
                run.append((pose, primitive))
            close()
            if not runs:
                return steps
            if self._merged is None:
                self._merged = _MergedBuffer()
            placed = self._merged.hold(runs)
            return [placed[s] if isinstance(s, int) else s for s in steps]

        def delete(self):
            self._plan = None
            self._uniforms_set = {}
            if self._merged is not None:
                self._merged.delete()
                self._merged = None
            super().delete()

        def _sorted_mesh_nodes(self, scene):
            """pyrender's drawing order (opaque nodes, then transparent ones, each farthest
            from the camera first) with ties broken by the nodes' names. pyrender leaves them
            in the order of a set of nodes, which changes from run to run: the cast and the
            decor both sit at the origin, and where their lines meet at one depth the first
            drawn shows, so the same scene gave different pictures. By name the cast comes
            before the decor: the figures show over the floor's lines."""
            cam_loc = scene.get_pose(scene.main_camera_node)[:3, 3]
            keyed = [
                (
                    bool(node.mesh.is_transparent),
                    -float(np.linalg.norm(scene.get_pose(node)[:3, 3] - cam_loc)),
                    node.name or "",
                    node,
                )
                for node in scene.mesh_nodes
            ]
            keyed.sort(key=lambda k: k[:3])
            return [k[3] for k in keyed]

        def _lean_nodes(self, scene, flags):
            """[(pose (4, 4) float32, primitive)] of the visible mesh nodes in the drawing
            order of :meth:`_sorted_mesh_nodes`, or None when the lean pass does not serve
            this frame."""
            lean_flags = pyrender.RenderFlags.OFFSCREEN | pyrender.RenderFlags.FLAT
            if not self.lean or flags != lean_flags or scene.main_camera_node is None:
                return None
            cam_loc = scene.get_pose(scene.main_camera_node)[:3, 3]
            keyed = []
            for node in scene.mesh_nodes:
                mesh = node.mesh
                if mesh.is_transparent:
                    return None
                for primitive in mesh.primitives:
                    m = primitive.material
                    if m.tex_flags or m.alphaMode == "BLEND" or m.wireframe:
                        return None
                if not mesh.is_visible:
                    continue
                pose = _world_pose(scene, node)
                offset = pose[:3, 3] - cam_loc
                distance = math.sqrt(offset.dot(offset))  # np.linalg.norm's arithmetic
                keyed.append((-distance, node.name or "", node, pose))
            keyed.sort(key=lambda k: k[:2])  # as _sorted_mesh_nodes
            pairs = []
            for _, _, node, pose in keyed:
                pose32 = np.ascontiguousarray(pose, dtype=np.float32)
                pairs += [(pose32, p) for p in node.mesh.primitives]
            return pairs

        def _lean_program(self, primitive, flags):
            if self._lean_programs is None:
                self._lean_programs = {}
                self._lean_keys = weakref.WeakKeyDictionary()  # primitive -> its key
            key = self._lean_keys.get(primitive)
            if key is None:
                key = (primitive.buf_flags, primitive.mode == pyrender.GLTF.POINTS)
                self._lean_keys[primitive] = key
            entry = self._lean_programs.get(key)
            if entry is None or entry[0]._program_id is None:
                program = self._get_primitive_program(
                    primitive, flags, pyrender.constants.ProgramFlags.USE_MATERIAL
                )
                where = {
                    name: GL.glGetUniformLocation(program._program_id, name)
                    for name in ("M", "V", "P", "cam_pos", *_MATERIAL_UNIFORMS)
                }
                entry = self._lean_programs[key] = (program, where)
            return entry

        def forget(self, meshes) -> None:
            """Free the GL buffers of ``meshes`` if they are in this context."""
            self._plan = None  # it may draw them
            for mesh in set(meshes) & self._meshes:
                for primitive in mesh.primitives:
                    primitive.delete()
                self._meshes.discard(mesh)

    return ColourRenderer
