"""The semantic checks of a validated scene: what pydantic's types cannot say.

Names are unique and known where used, at the frame they are used (the timeline is walked in
frame order, ``after`` chains after the fixed frames); skills exist and their parameters
convert; every bend and interpreted skill fits the figure of the actor it acts on (a ``figure:
stick`` actor is checked against the stick). Each problem is a :class:`bas.errors.SceneError`
at its key path.
"""

from __future__ import annotations

import inspect

from bas.camera import Camera
from bas.errors import SceneError, SkillError, SkillSyntaxError, did_you_mean
from bas.figure import Figure
from bas.figures import builtin_figure, builtin_names
from bas.scene._yaml import Located
from bas.scene.loaded import LoadedScene
from bas.scene.model import CameraSpec, Command
from bas.skills import SkillLibrary, convert_args
from bas.skills.language import check_against_figure

__all__ = ["check", "checked_camera", "NAME_PARAMS"]

# Parameters of procedural skills that name a thing in the scene ("x,z" points pass too); one
# whose default is "" (none: walk_to's face) may also be given as "".
NAME_PARAMS = {"target", "prop", "on", "to", "face"}
# Their point form: "x,z" on the floor, but "x,y,z" where a skill aims at a point in space.
POINT_FORMS = {("reach", "target"): "x,y,z"}


def camera_of(spec: CameraSpec) -> Camera:
    """The camera a camera entry describes (not yet checked)."""
    return Camera(spec.name, spec.projection, spec.eye, spec.target, spec.up, spec.fov, spec.scale)


def checked_camera(loc: Located, path, spec: CameraSpec) -> Camera:
    """The camera of ``spec``, its view checked (a scene error at ``path`` if degenerate)."""
    try:
        cam = camera_of(spec)
        cam.camera2world()
    except ValueError as e:
        raise loc.error(path, str(e)) from None
    return cam


def check(scene: LoadedScene) -> None:
    """Check a validated scene's meaning: unique names, known figures, props, cameras and
    skills, timeline entries naming what exists at their frame, each actor's bends and
    interpreted skills against that actor's own figure. Sets ``scene.library``.

    Raises
    ------
    SceneError
        At the key path of the first problem (a skill file's error in that file).
    """
    spec, err = scene.spec, scene.error
    names: dict[str, tuple] = {}
    for group in ("areas", "props", "actors"):
        for i, item in enumerate(getattr(spec, group)):
            if item.name in names:
                raise err(
                    (group, i, "name"),
                    f"duplicate name {item.name!r} (first at "
                    f"{'.'.join(map(str, names[item.name]))})",
                )
            names[item.name] = (group, i)
    figures = set(builtin_names())

    def known_figure(path, figure: str) -> str:
        if figure not in figures:
            raise err(path, f"unknown figure {figure!r}; known: {', '.join(sorted(figures))}")
        return figure

    for i, a in enumerate(spec.actors):
        known_figure(("actors", i, "figure"), a.figure)
    props = {p.name: p for p in spec.props}
    for i, p in enumerate(spec.props):
        if p.on is not None and (p.on not in props or p.on == p.name):
            raise err(
                ("props", i, "on"), f"unknown prop {p.on!r} to stand on{did_you_mean(p.on, props)}"
            )
    if spec.camera is not None and spec.camera not in scene.cameras:
        raise err(
            ("camera",), f"unknown camera {spec.camera!r}{did_you_mean(spec.camera, scene.cameras)}"
        )
    human = builtin_figure("human")
    try:
        scene.library = SkillLibrary.default(human, [scene.path.parent / d for d in spec.skills])
    except SkillSyntaxError as e:  # located in that skill file: report it as such
        raise SceneError(e.file, e.line, e.col, e.message) from None
    # Walk the timeline in frame order, keeping track of who exists. Entries chained with
    # 'after' have no fixed frame: they are checked after the fixed ones, in chain order,
    # against everything that exists at the end of their root's frame.
    actors = {a.name for a in spec.actors}
    figure_of = {a.name: a.figure for a in spec.actors}  # who exists, with their figure
    things = set(props) | actors | {a.name for a in spec.areas}
    ids: dict[str, int] = {}
    for k, c in enumerate(spec.timeline):
        if c.id is not None:
            if c.id in ids:
                raise err(
                    ("timeline", k, "id"), f"duplicate id {c.id!r} (first at timeline[{ids[c.id]}])"
                )
            ids[c.id] = k
    for k, c in enumerate(spec.timeline):
        if c.after is not None:
            if c.after not in ids:
                raise err(
                    ("timeline", k, "after"),
                    f"no timeline entry has id {c.after!r}{did_you_mean(c.after, ids)}",
                )
            if spec.timeline[ids[c.after]].action != "skill":
                raise err(
                    ("timeline", k, "after"),
                    f"entry {c.after!r} runs no skill, so nothing ends for 'after' to wait on",
                )

    def root_frame(k: int, seen=()) -> int:
        c = spec.timeline[k]
        if c.at is not None:
            return c.at
        if k in seen:
            raise err(("timeline", k, "after"), "the 'after' entries form a cycle")
        return root_frame(ids[c.after], seen + (k,))

    order = sorted(
        range(len(spec.timeline)), key=lambda k: (root_frame(k), spec.timeline[k].at is None, k)
    )
    for k in order:
        c = spec.timeline[k]
        frame = root_frame(k)
        if frame >= spec.length:
            raise err(
                ("timeline", k, "at"),
                f"frame {frame} is past the scene's end "
                f"(length {spec.length}: frames 0..{spec.length - 1})",
            )
        base = ("timeline", k)
        when = f"frame {c.at}" if c.at is not None else f"its turn (after {c.after!r})"
        if c.actor is not None and c.actor not in actors:
            raise err(
                base + ("actor",),
                f"no actor {c.actor!r} exists at {when}{did_you_mean(c.actor, actors)}",
            )
        act = c.action
        fig = builtin_figure(figure_of[c.actor]) if c.actor is not None else None
        if act == "skill":
            _check_skill(scene, c, base, things, when, fig)
        elif act == "bend":
            limb, axis = str(c.bend["limb"]), str(c.bend["axis"]).upper()
            if limb not in fig.index:
                raise err(base + ("bend", "limb"), fig.unknown_limb_message(limb))
            if axis not in ("X", "Y", "Z") or axis not in fig.dof_axes(limb):
                raise err(
                    base + ("bend", "axis"),
                    f"limb {limb!r} has no {axis} DOF (it has: {fig.dof_axes(limb) or 'none'})",
                )
        elif act == "camera":
            if c.camera not in scene.cameras:
                raise err(
                    base + ("camera",),
                    f"unknown camera {c.camera!r}{did_you_mean(c.camera, scene.cameras)}",
                )
        elif act in ("create_actor", "create_prop"):
            item = c.create_actor or c.create_prop
            if item.name in things:
                raise err(
                    base + (act, "name"), f"the name {item.name!r} is already taken at {when}"
                )
            if act == "create_actor":
                known_figure(base + (act, "figure"), item.figure)
                actors.add(item.name)
                figure_of[item.name] = item.figure
            things.add(item.name)
        elif act == "remove":
            if c.remove not in things:
                raise err(
                    base + ("remove",),
                    f"nothing named {c.remove!r} exists at {when}{did_you_mean(c.remove, things)}",
                )
            things.discard(c.remove)
            actors.discard(c.remove)
            figure_of.pop(c.remove, None)


def _check_skill(
    scene: LoadedScene, c: Command, base, things: set[str], when: str, figure: Figure
) -> None:
    lib = scene.library
    if c.skill not in lib:
        raise scene.error(base + ("skill",), lib.unknown_message(c.skill))
    fn = lib.lookup(c.skill)
    if not callable(fn):
        if c.args or c.params:
            raise scene.error(
                base + ("args" if c.args else "params",),
                f"skill {c.skill!r} is interpreted and takes no parameters",
            )
        if figure is not lib.figure and figure.name != lib.figure.name:
            try:  # the library checked it against its figure; this actor may have another
                check_against_figure(fn, figure)
            except SkillSyntaxError as e:
                raise scene.error(
                    base + ("skill",),
                    f"skill {c.skill!r} does not fit actor {c.actor!r} of figure "
                    f"{figure.name!r}: {e.message} (at {e.file}:{e.line}:{e.col})",
                ) from None
        return
    try:
        args, kwargs = convert_args(fn, list(c.args), dict(c.params))
        bound = inspect.signature(fn).bind(None, *args, **kwargs)
    except SkillError as e:
        raise scene.error(base + ("params",), str(e)) from None
    except TypeError as e:
        raise scene.error(base + ("args",), f"skill {c.skill!r}: {e}") from None
    params = bound.signature.parameters
    for pname, value in list(bound.arguments.items())[1:]:
        if value == "" and params[pname].default == "":
            continue  # the parameter's own "none"
        form = POINT_FORMS.get((c.skill, pname), "x,z")
        if c.skill == "walk_to" and pname == "target" and isinstance(value, str):
            if _is_point(value):
                x, z = (float(v) for v in value.split(","))
                x0, z0, x1, z1 = floor_rect(scene.spec.floor)
                if not (x0 <= x <= x1 and z0 <= z <= z1):
                    raise scene.error(
                        base + ("args",),
                        f"skill 'walk_to': target {value!r} is off the floor (x {x0:g} to"
                        f" {x1:g}, z {z0:g} to {z1:g})",
                    )
        if pname in NAME_PARAMS and isinstance(value, str) and not _is_point(value, form):
            if value not in things:
                raise scene.error(
                    base + ("args",),
                    f"skill {c.skill!r}: {pname} {value!r} is no actor, prop or area at "
                    f"{when}, nor a point {form!r}{did_you_mean(value, things)}",
                )


def floor_rect(floor) -> tuple[float, float, float, float]:
    """The scene's floor as ``(x_min, z_min, x_max, z_max)``, metres."""
    (sx, sz), (cx, cz) = floor.size, floor.centre
    return (cx - sx / 2.0, cz - sz / 2.0, cx + sx / 2.0, cz + sz / 2.0)


def _is_point(text: str, form: str = "x,z") -> bool:
    """Whether ``text`` is a point of ``form`` ("x,z" or "x,y,z"): that many numbers."""
    parts = text.split(",")
    if len(parts) != len(form.split(",")):
        return False
    try:
        [float(v) for v in parts]
    except ValueError:
        return False
    return True
