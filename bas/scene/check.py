"""The semantic checks of a validated scene: what pydantic's types cannot say.

Names are unique and known where used, at the frame they are used (the timeline is walked in
frame order, ``after`` chains after the fixed frames); skills exist and their parameters
convert; every bend and interpreted skill fits the figure of the actor it acts on (a ``figure:
stick`` actor is checked against the stick). Each problem is a :class:`bas.errors.SceneError`
at its key path.
"""

from __future__ import annotations

import inspect
import re

from bas import commands as cmd
from bas.camera import Camera
from bas.cast import PROP_KINDS
from bas.errors import CommandError, SceneError, SkillError, SkillSyntaxError, did_you_mean
from bas.figure import Figure
from bas.figures import builtin_figure, builtin_names
from bas.scene.loaded import LoadedScene
from bas.scene.model import CameraSpec, Command
from bas.skills import ChoiceError, SkillLibrary, convert_args
from bas.skills.language import check_against_figure
from bas.yamlfile import Located

__all__ = ["check", "checked_camera", "NAME_PARAMS", "SESSION_VERBS"]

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
    for i, d in enumerate(spec.skills):
        folder = scene.path.parent / d
        if not folder.is_dir():
            why = "does not exist" if not folder.exists() else "is not a folder"
            raise err(("skills", i), f"the skill folder {str(folder)!r} {why}")
    try:
        scene.library = SkillLibrary.default(human, [scene.path.parent / d for d in spec.skills])
    except SkillSyntaxError as e:  # located in that skill file: report it as such
        raise SceneError(e.file, e.line, e.col, e.message) from None
    # Walk the timeline in frame order, keeping track of who exists. Entries chained with
    # 'after' have no fixed frame: they are checked after the fixed ones, in chain order,
    # against everything that exists at the end of their root's frame.
    figure_of = {a.name: a.figure for a in spec.actors}  # the actors that exist, their figure
    things = set(props) | set(figure_of) | {a.name for a in spec.areas}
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

    roots: dict[int, int] = {}

    def root_frame(k: int) -> int:
        """The frame of the fixed entry at the root of ``k``'s chain (iterative: a chain may
        be as long as the timeline)."""
        chain, seen = [], set()
        while k not in roots:
            c = spec.timeline[k]
            if c.at is not None:
                roots[k] = c.at
                break
            if k in seen:
                raise err(("timeline", k, "after"), "the 'after' entries form a cycle")
            seen.add(k)
            chain.append(k)
            k = ids[c.after]
        for j in chain:
            roots[j] = roots[k]
        return roots[k]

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
        if c.actor is not None and c.actor not in figure_of:
            raise err(
                base + ("actor",),
                f"no actor {c.actor!r} exists at {when}{did_you_mean(c.actor, figure_of)}",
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
            if act == "create_prop" and item.on is not None and item.on not in props:
                raise err(
                    base + (act, "on"),
                    f"a prop created in the timeline stands on a prop of 'props'; "
                    f"{item.on!r} is none{did_you_mean(item.on, props)}",
                )
            if act == "create_actor":
                known_figure(base + (act, "figure"), item.figure)
                figure_of[item.name] = item.figure
            things.add(item.name)
        elif act == "command":
            _check_raw(scene, c.command, base + ("command",), things, figure_of, when)
        elif act == "remove":
            if c.remove not in things:
                raise err(
                    base + ("remove",),
                    f"nothing named {c.remove!r} exists at {when}{did_you_mean(c.remove, things)}",
                )
            things.discard(c.remove)
            figure_of.pop(c.remove, None)


def _check_skill(
    scene: LoadedScene, c: Command, base, things: set[str], when: str, figure: Figure
) -> None:
    _check_skill_words(
        scene, c.skill, list(c.args), dict(c.params), base, things, when, c.actor, figure
    )


def _check_skill_words(
    scene: LoadedScene,
    skill: str,
    args: list,
    params: dict,
    base,
    things: set[str],
    when: str,
    actor: str,
    figure: Figure,
    raw: str = "",
) -> None:
    """Check a skill's name and parameters as the interface will convert them, and an
    interpreted skill against ``actor``'s ``figure``; ``raw``: the raw timeline command they
    came from (errors then point at it and quote it)."""
    lib = scene.library

    def error(key, message: str) -> SceneError:
        if raw:
            return scene.error(base, f"{message} (command: {raw})")
        return scene.error(base + (key if isinstance(key, tuple) else (key,)), message)

    if skill not in lib:
        raise error("skill", lib.unknown_message(skill))
    fn = lib.lookup(skill)
    if not callable(fn):
        if args or params:
            raise error(
                "args" if args else "params",
                f"skill {skill!r} is interpreted and takes no parameters",
            )
        if figure is not lib.figure and figure.name != lib.figure.name:
            try:  # the library checked it against its figure; this actor may have another
                check_against_figure(fn, figure)
            except SkillSyntaxError as e:
                raise error(
                    "skill",
                    f"skill {skill!r} does not fit actor {actor!r} of figure "
                    f"{figure.name!r}: {e.message} (at {e.file}:{e.line}:{e.col})",
                ) from None
        return
    try:
        args, kwargs = convert_args(fn, args, params)
        bound = inspect.signature(fn).bind(None, *args, **kwargs)
    except ChoiceError as e:  # at the value: params' key, or the arg's place in args
        names = list(inspect.signature(fn).parameters)[1:]
        at = (
            ("params", e.parameter) if e.parameter in params else ("args", names.index(e.parameter))
        )
        raise error(at, str(e)) from None
    except SkillError as e:
        raise error("params", str(e)) from None
    except TypeError as e:
        raise error("args", f"skill {skill!r}: {e}") from None
    sig = bound.signature.parameters
    for pname, value in list(bound.arguments.items())[1:]:
        if value == "" and sig[pname].default == "":
            continue  # the parameter's own "none"
        form = POINT_FORMS.get((skill, pname), "x,z")
        if skill == "walk_to" and pname == "target" and isinstance(value, str):
            if _is_point(value):
                x, z = (float(v) for v in value.split(","))
                x0, z0, x1, z1 = floor_rect(scene.spec.floor)
                if not (x0 <= x <= x1 and z0 <= z <= z1):
                    raise error(
                        "args",
                        f"skill 'walk_to': target {value!r} is off the floor (x {x0:g} to"
                        f" {x1:g}, z {z0:g} to {z1:g})",
                    )
        if pname in NAME_PARAMS and isinstance(value, str) and not _is_point(value, form):
            if value not in things:
                raise error(
                    "args",
                    f"skill {skill!r}: {pname} {value!r} is no actor, prop or area at "
                    f"{when}, nor a point {form!r}{did_you_mean(value, things)}",
                )


def floor_rect(floor) -> tuple[float, float, float, float]:
    """The scene's floor as ``(x_min, z_min, x_max, z_max)``, metres."""
    (sx, sz), (cx, cz) = floor.size, floor.centre
    return (cx - sx / 2.0, cz - sz / 2.0, cx + sx / 2.0, cz + sz / 2.0)


#: Commands a timeline may not send: the scene's session starts, advances and ends itself,
#: and reads its skills from the scene's ``skills:`` (``load`` would read a file mid-run).
SESSION_VERBS = ("init", "advance", "finish", "load")

# The names the cast accepts for actors, props and areas.
_NAME_RULE = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")


def _check_raw(
    scene: LoadedScene, text: str, base, things: set[str], figure_of: dict[str, str], when: str
) -> None:
    """Check a raw ``command:`` timeline entry as the interface will run it: each command
    (``; ``-separated, as the session sends them) read by :func:`bas.commands.parse_words`
    (the verb, its operands, numbers finite and within :mod:`bas.limits`), then the names it
    refers to at ``when``; creations and removals update ``things`` and ``figure_of`` (the
    actors that exist, with their figure)."""
    for part in text.split("; "):  # as the session sends it

        def error(message: str) -> SceneError:
            return scene.error(base, f"{message} (command: {part})")  # noqa: B023

        def actor(name: str) -> Figure:
            if name not in figure_of:
                raise error(f"no actor {name!r} exists at {when}{did_you_mean(name, figure_of)}")
            return builtin_figure(figure_of[name])

        try:
            words = cmd.split(part)
            if not words:
                continue
            verb = words[0].lower()
            if verb == "load":
                raise CommandError(
                    "'load' cannot be a timeline command: a scene's skills come from its "
                    "'skills:', read before it runs"
                )
            if verb in SESSION_VERBS:
                raise CommandError(
                    f"{verb!r} cannot be a timeline command: the scene starts, advances and "
                    "ends its session itself"
                )
            c = cmd.parse_words(verb, words[1:])
            if isinstance(c, cmd.CreateCamera):
                raise CommandError(
                    "'create camera' cannot be a timeline command: a scene's cameras are its "
                    "'cameras:' (the renderer draws through those); switch with 'camera NAME'"
                )
            if isinstance(c, cmd.Skill):
                fig = actor(c.actor)
                _check_skill_words(
                    scene,
                    c.skill,
                    list(c.args),
                    dict(c.params),
                    base,
                    things,
                    when,
                    c.actor,
                    fig,
                    raw=part,
                )
            elif isinstance(c, cmd.Bend):
                fig = actor(c.actor)
                axis = c.axis.upper()
                if c.limb not in fig.index:
                    raise CommandError(fig.unknown_limb_message(c.limb))
                if axis not in ("X", "Y", "Z") or axis not in fig.dof_axes(c.limb):
                    raise CommandError(
                        f"limb {c.limb!r} has no {axis} DOF "
                        f"(it has: {fig.dof_axes(c.limb) or 'none'})"
                    )
            elif isinstance(c, (cmd.Cancel, cmd.Holding, cmd.ProcessState)):
                actor(c.actor)
            elif isinstance(c, (cmd.Where, cmd.PropInfo)):
                name = c.actor if isinstance(c, cmd.Where) else c.name
                if name not in things:
                    raise CommandError(
                        f"nothing named {name!r} exists at {when}{did_you_mean(name, things)}"
                    )
            elif isinstance(c, cmd.Gesture):
                actor(c.actor)
                if c.name not in GESTURES:
                    raise CommandError(f"unknown gesture {c.name!r}; known: {', '.join(GESTURES)}")
            elif isinstance(c, cmd.SwitchCamera):
                if c.name not in scene.cameras:
                    raise CommandError(
                        f"unknown camera {c.name!r}{did_you_mean(c.name, scene.cameras)}"
                    )
            elif isinstance(c, cmd.Destroy):
                if c.name not in things or c.name in {a.name for a in scene.spec.areas}:
                    raise CommandError(
                        f"no actor or prop {c.name!r} exists at {when}"
                        f"{did_you_mean(c.name, things)}"
                    )
                things.discard(c.name)
                figure_of.pop(c.name, None)
            elif isinstance(c, cmd.Near):
                actor(c.actor)
                if c.target not in things:
                    raise CommandError(f"nothing named {c.target!r} exists at {when}")
            elif isinstance(c, (cmd.Area, cmd.CreateActor, cmd.CreateProp)):
                _check_creation(c, things, figure_of, when)
        except CommandError as e:
            raise error(str(e)) from None


#: The gestures every actor has (:class:`bas.cast.Actor`'s ``gestures``).
GESTURES = ("l_arm_swing", "r_arm_swing")


def _check_creation(
    c: cmd.Area | cmd.CreateActor | cmd.CreateProp,
    things: set[str],
    figure_of: dict[str, str],
    when: str,
) -> None:
    """Check a raw ``area`` or ``create actor|prop`` command's values the parser leaves to
    the world (the rectangle's order, the figure, the prop's kind, colours, the name)."""
    if isinstance(c, cmd.Area):
        x0, z0, x1, z1 = c.rect
        if x1 <= x0 or z1 <= z0:
            raise CommandError("rect must be X0 Z0 X1 Z1 with min < max")
    elif isinstance(c, cmd.CreateActor):
        if c.figure is not None and c.figure not in builtin_names():
            raise CommandError(
                f"unknown figure {c.figure!r}; known: {', '.join(sorted(builtin_names()))}"
            )
    elif c.kind not in PROP_KINDS:
        raise CommandError(f"unknown prop kind {c.kind!r}; known: {', '.join(PROP_KINDS)}")
    elif c.on is not None and c.on not in things:
        raise CommandError(
            f"on={c.on}: no prop {c.on!r} exists at {when}{did_you_mean(c.on, things)}"
        )
    if c.colour is not None and not all(0 <= v <= 1 for v in c.colour):
        colour = ",".join(cmd.format_number(v) for v in c.colour)
        raise CommandError(f"colour must be 3 numbers in 0..1, got {colour}")
    if not _NAME_RULE.match(c.name):
        raise CommandError(f"invalid name {c.name!r}: letters, digits, _ . -")
    if c.name in things:
        raise CommandError(f"the name {c.name!r} is already taken at {when}")
    things.add(c.name)
    if isinstance(c, cmd.CreateActor):
        figure_of[c.name] = c.figure or "human"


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
