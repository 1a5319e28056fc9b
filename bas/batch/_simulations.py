"""Simulate once, render many: the variants of a batch whose simulations are equal.

Variants that differ only in how they are drawn (style, camera, size, format, background,
antialiasing) or in colours have the same frame states but for colours: they share one
:func:`simulation_key`. :func:`grouped` simulates each group of two or more once, in the batch
process, and stores the states (:func:`store_simulation`); each variant of the group is then
rendered from them (:func:`load_simulation`), with its own colours (:func:`recoloured`).
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
import os
import tempfile
from pathlib import Path
from typing import TYPE_CHECKING

from bas.batch.variants import variant_scene
from bas.scene import SceneError

if TYPE_CHECKING:
    from bas.batch._job import Job

_SIMULATIONS: dict[str, object] = {}  # the stored simulation last loaded, by path

#: The colours of a scene: what a group's variants may differ in besides how they are drawn.
_COLOURED = ("actors", "props", "areas")


def simulation_key(scene) -> str:
    """sha256 of what a scene's simulation depends on: the scene file's fields but ``render``
    (style, camera, size, format, background, antialias), ``name`` and every colour (actors',
    props', areas', the floor's), and the scene's own path (its skills and views are read from
    its folder). Variants with equal keys have the same frame states but for colours."""
    data = scene.spec.model_dump(mode="json")
    data.pop("render", None)
    data.pop("name", None)
    data.get("floor", {}).pop("colour", None)
    for kind in _COLOURED:
        for item in data.get(kind) or []:
            item.pop("colour", None)
    data["path"] = str(Path(scene.path).resolve())
    return hashlib.sha256(json.dumps(data, sort_keys=True).encode()).hexdigest()


def _colour_of(c) -> tuple[float, ...]:
    # what the session's interface commands make of a colour (bas.scene.build: "%g")
    return tuple(float(f"{v:g}") for v in c)


def recoloured(simulated, scene):
    """``simulated`` (bas.pipeline.Simulated) with the colours of ``scene``'s actors, props
    and areas (by name; others, such as props created on the timeline, as they are)."""
    from types import MappingProxyType

    spec = scene.spec
    actors = {a.name: _colour_of(a.colour) for a in spec.actors}
    props = {p.name: _colour_of(p.resolved_colour) for p in spec.props}
    areas = {a.name: _colour_of(a.colour) for a in spec.areas}

    def paint(items, colours):
        return {
            name: (
                dataclasses.replace(x, colour=colours[name])
                if name in colours and tuple(x.colour) != colours[name]
                else x
            )
            for name, x in items.items()
        }

    states = []
    for s in simulated.states:
        area_list = tuple(
            dataclasses.replace(a, colour=areas[a.name])
            if a.name in areas and tuple(a.colour) != areas[a.name]
            else a
            for a in s.areas
        )
        states.append(
            dataclasses.replace(
                s,
                actors=MappingProxyType(paint(s.actors, actors)),
                props=MappingProxyType(paint(s.props, props)),
                areas=area_list,
            )
        )
    return dataclasses.replace(simulated, states=states)


def store_simulation(scene, path: Path) -> None:
    """Simulate ``scene`` (all its frames) and store the states and notes at ``path``
    (pickle, written atomically; read back by :func:`load_simulation`)."""
    import pickle

    from bas.pipeline import SIMULATE_AHEAD_FRAMES, session_notes, simulated_ahead
    from bas.scene import Session

    session = Session(scene)
    states = list(simulated_ahead(session.frames(scene.spec.length), SIMULATE_AHEAD_FRAMES))
    plain = [  # FrameState's mappings are read-only proxies, which pickle refuses
        (s.frame, s.fps, tuple(s.actors.values()), tuple(s.props.values()), s.areas, s.camera)
        for s in states
    ]
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".partial", dir=path.parent)
    try:
        with os.fdopen(fd, "wb") as fh:
            pickle.dump((plain, session_notes(session)), fh, protocol=pickle.HIGHEST_PROTOCOL)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def load_simulation(path: str):
    """The bas.pipeline.Simulated stored at ``path`` (the last one loaded is kept)."""
    if path not in _SIMULATIONS:
        import pickle
        from types import MappingProxyType

        from bas.pipeline import Simulated
        from bas.state import FrameState

        with open(path, "rb") as fh:
            plain, notes = pickle.load(fh)
        states = [
            FrameState(
                frame,
                fps,
                MappingProxyType({a.name: a for a in actors}),
                MappingProxyType({p.name: p for p in props}),
                areas,
                camera,
            )
            for frame, fps, actors, props, areas, camera in plain
        ]
        _SIMULATIONS.clear()
        _SIMULATIONS[path] = Simulated(states, notes)
    return _SIMULATIONS[path]


def forget_simulations() -> None:
    """Drop the simulation kept by :func:`load_simulation` (when a batch ends)."""
    _SIMULATIONS.clear()


def grouped(jobs: list[Job], folder: Path) -> tuple[list[Job], int]:
    """``jobs`` with each group of two or more whose simulations are equal
    (:func:`simulation_key`) given one stored simulation (in ``folder``), simulated here; and
    how many simulations the batch then runs. A job whose scene is invalid, or whose group's
    simulation fails, is left to run alone (and report its own error)."""
    keys: dict[str, list[int]] = {}
    for i, job in enumerate(jobs):
        try:
            scene, _ = variant_scene(job.base, job.base_text, job.variants_file, job.overrides)
        except SceneError:
            continue
        keys.setdefault(simulation_key(scene), []).append(i)
    out = list(jobs)
    stored = 0
    for key, members in keys.items():
        if len(members) < 2:
            continue
        first = jobs[members[0]]
        path = folder / f"{key[:24]}.pickle"
        try:
            scene, _ = variant_scene(
                first.base, first.base_text, first.variants_file, first.overrides
            )
            folder.mkdir(parents=True, exist_ok=True)
            store_simulation(scene, path)
        except Exception:  # each variant of it runs alone and says what went wrong
            continue
        stored += 1
        for i in members:
            out[i] = dataclasses.replace(jobs[i], simulation=str(path))
    alone = sum(1 for job in out if job.simulation is None)
    return out, stored + alone
