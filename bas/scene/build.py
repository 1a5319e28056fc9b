"""Scene file -> validated plain data -> a running session (the timeline through the interface)."""

from __future__ import annotations

import difflib
import re
import shlex
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import pydantic

from bas.camera import Camera
from bas.figures import builtin_figure, builtin_names
from bas.interface import Interface
from bas.limits import MAX_FRAMES
from bas.motion import SkillError
from bas.scene._yaml import Located, SceneError, load_located
from bas.scene.model import CameraSpec, Command, Scene, Views
from bas.simulate import World
from bas.skills import SkillLibrary, convert_args
from bas.state import FrameState

__all__ = ["LoadedScene", "load_scene", "scene_from_located", "Session"]

# Parameters of procedural skills that name a thing in the scene ("x,z" points pass too); one
# whose default is "" (none: walk_to's face) may also be given as "".
NAME_PARAMS = {"target", "prop", "on", "to", "face"}


def _near(name: str, names) -> str:
    near = difflib.get_close_matches(name, sorted(names), n=3, cutoff=0.5)
    return f"; did you mean {', '.join(near)}?" if near else ""


def _pydantic_error(loc: Located, err: pydantic.ValidationError, prefix=()) -> SceneError:
    e = err.errors()[0]
    path = prefix + tuple(e["loc"])
    # union and tagged branches add their own names to loc ("str", "tuple[...]"): keep only
    # the keys and indices found in the data (a key may itself hold "[")
    data, real = loc.data, []
    for i, p in enumerate(path):
        if isinstance(data, dict) and p in data:
            data, real = data[p], real + [p]
        elif isinstance(data, list) and isinstance(p, int) and 0 <= p < len(data):
            data, real = data[p], real + [p]
        elif e["type"] == "extra_forbidden" and i == len(path) - 1:
            real.append(p)
        elif isinstance(data, (dict, list)) and not isinstance(p, str):
            break
    if e["type"] == "extra_forbidden" and not real:
        real = [path[-1]] if path else ["?"]
    path = tuple(real)
    if e["type"] == "extra_forbidden":
        key = path[-1]
        model_fields = _fields_at(path[:-1])
        hint = _near(str(key), model_fields) if model_fields else ""
        msg = f"unknown key {key!r}{hint}"
        return loc.error(path, msg, key=True)
    if e["type"] == "missing":
        return loc.error(path, f"missing required key {e['loc'][-1]!r}", key=True)
    return loc.error(
        path,
        f"{e['msg']} (got {e.get('input')!r})"
        if "input" in e and not isinstance(e.get("input"), (dict, list))
        else e["msg"],
    )


def _fields_at(path) -> list[str]:
    """Field names of the model found at a key path of a scene (for "did you mean")."""
    from bas.scene import model as m

    cls = m.Scene
    for p in path:
        if isinstance(p, int):
            continue
        f = cls.model_fields.get(p)
        if f is None:
            return []
        ann = f.annotation
        inner = getattr(ann, "__args__", (ann,))
        nxt = next(
            (a for a in inner if isinstance(a, type) and issubclass(a, pydantic.BaseModel)), None
        )
        if nxt is None:
            inner2 = [x for a in inner for x in getattr(a, "__args__", ())]
            nxt = next(
                (a for a in inner2 if isinstance(a, type) and issubclass(a, pydantic.BaseModel)),
                None,
            )
        if nxt is None:
            return []
        cls = nxt
    return list(cls.model_fields)


@dataclass
class LoadedScene:
    """A validated scene: the data, where it came from, and its cameras (views included)."""

    spec: Scene
    path: Path
    located: Located
    name: str
    cameras: dict[str, Camera] = field(default_factory=dict)
    library: SkillLibrary | None = None

    def error(self, path, message, key=False) -> SceneError:
        return self.located.error(path, message, key)


def _camera(spec: CameraSpec) -> Camera:
    return Camera(spec.name, spec.projection, spec.eye, spec.target, spec.up, spec.fov, spec.scale)


def load_scene(path: str | Path, text: str | None = None) -> LoadedScene:
    """Read, validate and check a scene file; nothing is run or written.

    Raises
    ------
    SceneError
        ``file:line:col: message (at key.path)`` for the first problem found.
    """
    path = Path(path)
    return scene_from_located(load_located(path, text), path)


def scene_from_located(loc: Located, path: str | Path) -> LoadedScene:
    """Validate and check already-parsed scene data (``loc.data``, possibly edited, e.g. a
    batch variant) whose marks point into the file ``path``; relative paths in the scene
    (views, skills) are resolved against ``path``'s folder.

    Raises
    ------
    SceneError
    """
    path = Path(path)
    if not isinstance(loc.data, dict):
        raise loc.error((), "a scene file must be a mapping (fps, length, props, actors, ...)")
    try:
        spec = Scene.model_validate(loc.data)
    except pydantic.ValidationError as e:
        raise _pydantic_error(loc, e) from None
    scene = LoadedScene(spec, path, loc, spec.name or path.stem)
    # cameras: the views file first, then the scene's own (which may not repeat a name)
    if spec.views:
        vpath = path.parent / spec.views
        vloc = load_located(vpath)
        try:
            views = Views.model_validate(vloc.data)
        except pydantic.ValidationError as e:
            raise _pydantic_error(vloc, e) from None
        for i, c in enumerate(views.views):
            if c.name in scene.cameras:
                raise vloc.error(("views", i, "name"), f"duplicate camera {c.name!r}")
            scene.cameras[c.name] = _checked_camera(vloc, ("views", i), c)
    for i, c in enumerate(spec.cameras):
        if c.name in scene.cameras:
            raise loc.error(
                ("cameras", i, "name"),
                f"duplicate camera {c.name!r} (also in the views file)"
                if spec.views
                else f"duplicate camera {c.name!r}",
            )
        scene.cameras[c.name] = _checked_camera(loc, ("cameras", i), c)
    _check(scene)
    return scene


def _checked_camera(loc: Located, path, spec: CameraSpec) -> Camera:
    try:
        cam = _camera(spec)
        cam.camera2world()
    except ValueError as e:
        raise loc.error(path, str(e)) from None
    return cam


def _check(scene: LoadedScene) -> None:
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
    for i, a in enumerate(spec.actors):
        if a.figure not in figures:
            raise err(
                ("actors", i, "figure"),
                f"unknown figure {a.figure!r}; known: {', '.join(sorted(figures))}",
            )
    props = {p.name: p for p in spec.props}
    for i, p in enumerate(spec.props):
        if p.on is not None and (p.on not in props or p.on == p.name):
            raise err(("props", i, "on"), f"unknown prop {p.on!r} to stand on{_near(p.on, props)}")
    if spec.camera is not None and spec.camera not in scene.cameras:
        raise err(("camera",), f"unknown camera {spec.camera!r}{_near(spec.camera, scene.cameras)}")
    human = builtin_figure("human")
    for i, d in enumerate(spec.skills):
        folder = scene.path.parent / d
        if not folder.is_dir():
            why = "does not exist" if not folder.exists() else "is not a folder"
            raise err(("skills", i), f"the skill folder {str(folder)!r} {why}")
    try:
        scene.library = SkillLibrary.default(human, [scene.path.parent / d for d in spec.skills])
    except Exception as e:  # a skill file error is located in that file, report it as such
        from bas.skills import SkillSyntaxError

        if isinstance(e, SkillSyntaxError):
            raise SceneError(e.file, e.line, e.col, e.message) from None
        raise
    # Walk the timeline in frame order, keeping track of who exists. Entries chained with
    # 'after' have no fixed frame: they are checked after the fixed ones, in chain order,
    # against everything that exists at the end of their root's frame.
    actors = {a.name for a in spec.actors}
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
                    f"no timeline entry has id {c.after!r}{_near(c.after, ids)}",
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
        if c.actor is not None and c.actor not in actors:
            raise err(
                base + ("actor",), f"no actor {c.actor!r} exists at {when}{_near(c.actor, actors)}"
            )
        act = c.action
        if act == "skill":
            _check_skill(scene, c, base, things, when)
        elif act == "bend":
            fig = human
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
                    f"unknown camera {c.camera!r}{_near(c.camera, scene.cameras)}",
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
                    f"{item.on!r} is none{_near(item.on, props)}",
                )
            things.add(item.name)
            if act == "create_actor":
                actors.add(item.name)
        elif act == "command":
            _check_raw(scene, c.command, base + ("command",), things, actors, when)
        elif act == "remove":
            if c.remove not in things:
                raise err(
                    base + ("remove",),
                    f"nothing named {c.remove!r} exists at {when}{_near(c.remove, things)}",
                )
            things.discard(c.remove)
            actors.discard(c.remove)


def _check_skill(scene: LoadedScene, c: Command, base, things: set[str], when: str) -> None:
    words = [_word(a) for a in c.args]
    named = {k: _word(v) for k, v in c.params.items()}
    _check_skill_words(scene, c.skill, words, named, base, things, when)


def _check_skill_words(
    scene: LoadedScene, skill: str, words, named, base, things, when, raw: str = ""
) -> None:
    """Check a skill's name and parameters as the interface will convert them; ``raw``: the
    raw timeline command they came from (errors then point at it)."""
    lib = scene.library

    def error(key: str, message: str) -> SceneError:
        if raw:
            return scene.error(base, f"{message} (command: {raw})")
        return scene.error(base + (key,), message)

    if skill not in lib:
        raise error("skill", lib.unknown_message(skill))
    fn = lib.lookup(skill)
    if not callable(fn):
        if words or named:
            raise error(
                "args" if words else "params",
                f"skill {skill!r} is interpreted and takes no parameters",
            )
        return
    import inspect

    try:
        args, kwargs = convert_args(fn, words, named)
        bound = inspect.signature(fn).bind(None, *args, **kwargs)
    except SkillError as e:
        raise error("params", str(e)) from None
    except TypeError as e:
        raise error("args", f"skill {skill!r}: {e}") from None
    params = bound.signature.parameters
    for pname, value in list(bound.arguments.items())[1:]:
        if value == "" and params[pname].default == "":
            continue  # the parameter's own "none"
        if pname in NAME_PARAMS and isinstance(value, str) and not _is_point(value):
            if value not in things:
                raise error(
                    "args",
                    f"skill {skill!r}: {pname} {value!r} is "
                    f"no actor, prop or area at {when}{_near(value, things)}",
                )


#: Commands a timeline may not send: the scene's session starts, advances and ends itself.
SESSION_VERBS = ("init", "advance", "finish")


def _check_raw(scene: LoadedScene, text: str, base, things, actors, when: str) -> None:
    """Check a raw ``command:`` timeline entry as the interface will run it: the verb, its
    operands and numbers (finite, within bas.limits), the names it refers to at ``when``;
    creations and removals update ``things`` and ``actors``."""
    from bas.interface import CommandError, Interface, _int, _real, split_command

    need, only = Interface._need, Interface._only
    fig = builtin_figure("human")
    for part in text.split("; "):  # as Session._run sends it

        def error(message: str) -> SceneError:
            return scene.error(base, f"{message} (command: {part})")  # noqa: B023

        def actor(name: str) -> None:
            if name not in actors:
                raise error(f"no actor {name!r} exists at {when}{_near(name, actors)}")

        try:
            parts = split_command(part)
            if parts is None:
                continue
            verb, pos, named = parts
            if verb in SESSION_VERBS:
                raise CommandError(
                    f"{verb!r} cannot be a timeline command: the scene starts, advances and "
                    "ends its session itself"
                )
            if "process" in named:
                _int(named["process"], "process", 10**9)
            if verb == "skill":
                if len(pos) < 2:
                    raise CommandError("usage: skill ACTOR SKILL [ARG ...] [NAME=VALUE ...]")
                actor(pos[0])
                rest = {k: v for k, v in named.items() if k != "process"}
                _check_skill_words(scene, pos[1], pos[2:], rest, base, things, when, raw=part)
            elif verb == "bend":
                need(pos, 5, "bend ACTOR LIMB AXIS DEGREES FRAMES [process=N]")
                only(named, {"process"}, "bend ACTOR LIMB AXIS DEGREES FRAMES [process=N]")
                actor(pos[0])
                limb, axis = pos[1], pos[2].upper()
                if limb not in fig.index:
                    raise CommandError(fig.unknown_limb_message(limb))
                if axis not in ("X", "Y", "Z") or axis not in fig.dof_axes(limb):
                    raise CommandError(
                        f"limb {limb!r} has no {axis} DOF (it has: {fig.dof_axes(limb) or 'none'})"
                    )
                _real(pos[3], "degrees")
                _int(pos[4], "frames", MAX_FRAMES)
            elif verb in ("cancel", "where"):
                need(pos, 1, f"{verb} ACTOR")
                actor(pos[0])
            elif verb == "gesture":
                need(pos, 3, "gesture ACTOR NAME on|off")
                actor(pos[0])
                if pos[1] not in GESTURES:
                    raise CommandError(f"unknown gesture {pos[1]!r}; known: {', '.join(GESTURES)}")
                if pos[2] not in ("on", "off"):
                    raise CommandError(f"gesture state must be on or off, got {pos[2]!r}")
            elif verb == "camera":
                need(pos, 1, "camera NAME")
                if pos[0] not in scene.cameras:
                    raise CommandError(f"unknown camera {pos[0]!r}{_near(pos[0], scene.cameras)}")
            elif verb == "destroy":
                need(pos, 1, "destroy NAME")
                if pos[0] not in things or pos[0] in _areas(scene):
                    raise CommandError(
                        f"no actor or prop {pos[0]!r} exists at {when}{_near(pos[0], things)}"
                    )
                things.discard(pos[0])
                actors.discard(pos[0])
            elif verb == "near":
                need(pos, 3, "near ACTOR TARGET DISTANCE")
                actor(pos[0])
                if pos[1] not in things:
                    raise CommandError(f"nothing named {pos[1]!r} exists at {when}")
                _real(pos[2], "distance")
            elif verb == "who":
                need(pos, 4, "who X0 Z0 X1 Z1 [margin=0]")
                only(named, {"margin"}, "who X0 Z0 X1 Z1 [margin=0]")
                for v in pos + [named.get("margin", "0")]:
                    _real(v, "a corner")
            elif verb in ("area", "create"):
                _check_creation(verb, pos, named, things, actors, when)
        except CommandError as e:
            raise error(str(e)) from None


GESTURES = ("l_arm_swing", "r_arm_swing")


def _areas(scene: LoadedScene) -> set[str]:
    return {a.name for a in scene.spec.areas}


def _check_creation(verb: str, pos, named, things, actors, when: str) -> None:
    """Check a raw ``area`` or ``create actor|prop`` command (names, numbers, operands)."""
    from bas.interface import CommandError, Interface, _floats, _real
    from bas.scene.model import PROP_KINDS

    need, only = Interface._need, Interface._only
    name_rule = re.compile(r"^[A-Za-z_][A-Za-z0-9_.-]*$")
    if verb == "area":
        usage = "area NAME X0 Z0 X1 Z1 [colour=R,G,B]"
        need(pos, 5, usage)
        only(named, {"colour"}, usage)
        x0, z0, x1, z1 = (_real(v, "the area's corner") for v in pos[1:5])
        if x1 <= x0 or z1 <= z0:
            raise CommandError("rect must be X0 Z0 X1 Z1 with min < max")
    elif not pos or pos[0] not in ("actor", "prop"):
        raise CommandError("usage: create actor NAME ... | create prop NAME KIND ...")
    elif pos[0] == "actor":
        usage = "create actor NAME [figure=human] [x=0] [z=0] [facing=0] [colour=R,G,B]"
        need(pos, 2, usage)
        only(named, {"figure", "x", "z", "facing", "colour"}, usage)
        if named.get("figure", "human") not in builtin_names():
            raise CommandError(f"unknown figure {named['figure']!r}")
        for k in ("x", "z", "facing"):
            _real(named.get(k, "0"), k)
    else:
        usage = "create prop NAME KIND [size=W,H,D] [x=0] [z=0] [height=0] [facing=0]"
        need(pos, 3, usage)
        only(named, {"size", "x", "z", "height", "facing", "colour"}, usage)
        if pos[2] not in PROP_KINDS:
            raise CommandError(f"unknown prop kind {pos[2]!r}; known: {', '.join(PROP_KINDS)}")
        if "size" in named and min(_floats(named["size"], 3, "size")) <= 0:
            raise CommandError(f"size must be positive, got {named['size']}")
        for k in ("x", "z", "height", "facing"):
            _real(named.get(k, "0"), k)
    if "colour" in named:
        if not all(0 <= v <= 1 for v in _floats(named["colour"], 3, "colour")):
            raise CommandError(f"colour must be 3 numbers in 0..1, got {named['colour']}")
    name = pos[1] if verb == "create" else pos[0]
    if not name_rule.match(name):
        raise CommandError(f"invalid name {name!r}: letters, digits, _ . -")
    if name in things:
        raise CommandError(f"the name {name!r} is already taken at {when}")
    things.add(name)
    if verb == "create" and pos[0] == "actor":
        actors.add(name)


def _is_point(text: str) -> bool:
    try:
        x, z = (float(v) for v in text.split(","))
    except ValueError:
        return False
    return True


def _word(v) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)


def _colour(c) -> str:
    return ",".join(f"{v:g}" for v in c)


class Session:
    """A scene being run: the world, driven frame by frame through the interface."""

    def __init__(self, scene: LoadedScene):
        self.scene = scene
        spec = scene.spec
        figures = {n: builtin_figure(n) for n in builtin_names()}
        figures = {"human": figures.pop("human"), **figures}
        self.interface = Interface(lambda fps: World(fps, figures, scene.library))
        self.interface.cameras = set(scene.cameras)
        self.callbacks: list = []
        self._run("init", f"init fps={spec.fps}", ())
        for i, a in enumerate(spec.areas):
            self._run(
                f"area {a.name}",
                "area "
                + " ".join([shlex.quote(a.name)] + [f"{v:g}" for v in a.rect])
                + f" colour={_colour(a.colour)}",
                ("areas", i),
            )
        tops = {}
        for i, p in enumerate(spec.props):
            self._run(p.name, self._prop_command(p, tops), ("props", i))
        for i, a in enumerate(spec.actors):
            self._run(a.name, self._actor_command(a), ("actors", i))
        first = spec.camera or (
            spec.cameras[0].name if spec.cameras else next(iter(scene.cameras), None)
        )
        if first:  # the scene's own first camera, else the first view
            self._run("camera", f"camera {first}", ("camera",))
        self._tops = tops
        self._by_frame: dict[int, list[tuple[int, str]]] = {}
        self._after: dict[str, list[int]] = {}  # id -> entries waiting for its skill
        self._process_of: dict[int, str] = {}  # process number -> id of its entry
        self.skipped: list[str] = []  # entries not run because what they waited for failed
        for k, c in enumerate(spec.timeline):
            if c.at is not None:
                self._by_frame.setdefault(c.at, []).append((k, self._command(c)))
            else:
                self._after.setdefault(c.after, []).append(k)

    @property
    def world(self) -> World:
        return self.interface.world

    def _prop_command(self, p, tops) -> str:
        height = p.height
        if p.on is not None:
            base = next(q for q in self.scene.spec.props if q.name == p.on)
            height = tops.get(base.name, base.height + base.resolved_size[1])
        tops[p.name] = height + p.resolved_size[1]
        return (
            f"create prop {shlex.quote(p.name)} {p.kind} size={_colour(p.resolved_size)} "
            f"x={p.position[0]:g} z={p.position[1]:g} height={height:g} "
            f"facing={p.facing:g} colour={_colour(p.resolved_colour)}"
        )

    @staticmethod
    def _actor_command(a) -> str:
        return (
            f"create actor {shlex.quote(a.name)} figure={a.figure} x={a.position[0]:g} "
            f"z={a.position[1]:g} facing={a.facing:g} colour={_colour(a.colour)}"
        )

    def _command(self, c: Command) -> str:
        act = c.action
        q = shlex.quote
        if act == "skill":
            words = [q(_word(a)) for a in c.args] + [
                f"{k}={q(_word(v))}" for k, v in c.params.items()
            ]
            return " ".join(["skill", q(c.actor), q(c.skill), *words])
        if act == "bend":
            b = c.bend
            return f"bend {q(c.actor)} {b['limb']} {b['axis']} {b['angle']} {b['frames']}"
        if act == "gesture":
            return "; ".join(
                f"gesture {q(c.actor)} {k} {'on' if v else 'off'}" for k, v in c.gesture.items()
            )
        if act == "create_actor":
            return self._actor_command(c.create_actor)
        if act == "create_prop":
            return self._prop_command(c.create_prop, self._tops)
        if act == "remove":
            return f"destroy {q(c.remove)}"
        if act == "camera":
            return f"camera {q(c.camera)}"
        return c.command

    def _run(self, what: str, command: str, path) -> None:
        for part in command.split("; "):
            reply = self.interface.execute(part)
            if not reply.ok:
                raise self.scene.error(path, f"{reply.error} (command: {part})")
            self._completed(reply.callbacks)
            if len(path) == 2 and path[0] == "timeline" and reply.values[:1] == ["process"]:
                entry = self.scene.spec.timeline[path[1]]
                if entry.id is not None:
                    self._process_of[int(reply.values[1])] = entry.id

    def _completed(self, callbacks) -> None:
        """Record callbacks; schedule the entries chained after the skills that ended."""
        self.callbacks += callbacks
        for c in callbacks:
            ident = self._process_of.pop(c.process, None)
            for k in self._after.pop(ident, ()) if ident else ():
                entry = self.scene.spec.timeline[k]
                if not c.ok:
                    self.skipped.append(f"timeline[{k}] not run: {ident!r} failed: {c.reason}")
                    self._after.pop(entry.id, None) if entry.id else None
                    continue
                self._by_frame.setdefault(c.frame + 1 + entry.wait, []).append(
                    (k, self._command(entry))
                )

    def frames(self, stop: int | None = None) -> Iterator[FrameState]:
        """Run the timeline and yield the state of frames 0 .. ``stop``-1 (default: length)."""
        stop = self.scene.spec.length if stop is None else min(stop, self.scene.spec.length)
        for f in range(stop):
            for k, command in self._by_frame.get(f, ()):
                self._run(command, command, ("timeline", k))
            reply = self.interface.execute("advance")
            if not reply.ok:
                raise RuntimeError(reply.error)
            self._completed(reply.callbacks)
            yield reply.states[0]
