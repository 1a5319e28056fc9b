"""Scene file -> validated plain data -> checked scene (:class:`LoadedScene`).

Three jobs, three modules: :mod:`bas.scene._pydantic` translates pydantic's errors into
located ones, :mod:`bas.scene.check` checks the meaning, :mod:`bas.scene.session` runs the
timeline. This module strings the first two together.
"""

from __future__ import annotations

from pathlib import Path

import pydantic

from bas.scene._pydantic import pydantic_error
from bas.scene.check import check, checked_camera
from bas.scene.loaded import LoadedScene
from bas.scene.model import Scene, Views
from bas.yamlfile import Located, load_located

__all__ = ["LoadedScene", "load_scene", "scene_from_located"]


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
        raise pydantic_error(loc, e) from None
    scene = LoadedScene(spec, path, loc, spec.name or path.stem)
    # cameras: the views file first, then the scene's own (which may not repeat a name)
    if spec.views:
        vpath = path.parent / spec.views
        vloc = load_located(vpath)
        try:
            views = Views.model_validate(vloc.data)
        except pydantic.ValidationError as e:
            raise pydantic_error(vloc, e) from None
        for i, c in enumerate(views.views):
            if c.name in scene.cameras:
                raise vloc.error(("views", i, "name"), f"duplicate camera {c.name!r}")
            scene.cameras[c.name] = checked_camera(vloc, ("views", i), c)
    for i, c in enumerate(spec.cameras):
        if c.name in scene.cameras:
            raise loc.error(
                ("cameras", i, "name"),
                f"duplicate camera {c.name!r} (also in the views file)"
                if spec.views
                else f"duplicate camera {c.name!r}",
            )
        scene.cameras[c.name] = checked_camera(loc, ("cameras", i), c)
    check(scene)
    return scene
