"""Variants files: a base scene and a matrix of overrides -> N named, validated variants.

Parsing is kept apart from rendering (``bas.batch.run``): :func:`load_variants` reads the file,
resolves every key path against the base scene (``actors[name=ann].position`` becomes
``actors[0].position``), expands the matrix and draws the seeded random values; a bad file
raises :class:`bas.scene.SceneError` located in the variants file, before anything renders.
:func:`variant_scene` applies one variant's overrides to the base scene's data and validates
the result (an invalid *value* is that variant's failure, not the batch's). docs/batch.md.
"""

from __future__ import annotations

import copy
import hashlib
import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
import pydantic
from pydantic import BaseModel, ConfigDict, Field, PositiveInt, model_validator

from bas.batch._keypath import (
    RENDER_CAMERA,
    key_labels,
    near,
    parse_key_path,
    resolve_key_path,
    set_path,
    variant_name,
)
from bas.scene import LoadedScene, Located, SceneError, load_located, scene_from_located
from bas.scene.model import Colour, Name
from bas.textfile import read_text
from bas.yamlfile import format_path

__all__ = [
    "Batch",
    "Variant",
    "Override",
    "load_variants",
    "variant_scene",
    "variant_digest",
    "parse_key_path",
    "RENDER_CAMERA",
]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RenderDefaults(_Strict):
    format: Literal["png", "mp4"] | None = None
    style: Literal["wireframe", "shaded"] | None = None
    size: tuple[PositiveInt, PositiveInt] | None = None
    camera: Name | None = None
    background: Colour | None = None


class RandomSpec(_Strict):
    """One randomised key: exactly one distribution."""

    uniform: list[Any] | None = Field(None, description="[low, high], scalars or lists")
    normal: list[Any] | None = Field(None, description="[mean, std], scalars or lists")
    integers: tuple[int, int] | None = Field(None, description="[low, high], both included")
    choice: Annotated[list[Any], Field(min_length=1)] | None = None

    @model_validator(mode="after")
    def _one(self):
        given = [
            k for k in ("uniform", "normal", "integers", "choice") if getattr(self, k) is not None
        ]
        if len(given) != 1:
            raise ValueError(
                f"a random entry needs exactly one of uniform, normal, integers, "
                f"choice; got {given or 'none'}"
            )
        return self


class VariantsFile(_Strict):
    base: str = Field(description="the base scene file, relative to the variants file")
    name: Name | None = None
    out: str | None = None
    render: RenderDefaults = RenderDefaults()
    matrix: dict[str, list[Any]] = Field(default_factory=dict)
    include: list[dict[str, Any]] = Field(default_factory=list)
    exclude: list[dict[str, Any]] = Field(default_factory=list)
    seed: int = 0
    random: dict[str, RandomSpec] = Field(default_factory=dict)


@dataclass(frozen=True)
class Override:
    """One value set in a variant: ``key`` as written, ``path`` resolved against the base scene
    (indices only), where it was written in the variants file (1-based ``line``, ``col``)."""

    key: str
    path: tuple
    value: Any
    line: int
    col: int
    source: str  # "render", "matrix", "include" or "random"


@dataclass(frozen=True)
class Variant:
    index: int
    name: str
    overrides: tuple[Override, ...]


@dataclass(frozen=True)
class Batch:
    """An expanded variants file. ``defaults`` (the file's ``render:``) apply to every variant
    before its own overrides."""

    file: Path
    name: str
    base: Path
    base_text: str
    out: Path
    seed: int
    defaults: tuple[Override, ...]
    variants: tuple[Variant, ...]


# -- loading -----------------------------------------------------------------------------------


def _validation_error(loc: Located, err: pydantic.ValidationError) -> SceneError:
    e = err.errors()[0]
    data, path = loc.data, []
    for p in e["loc"]:
        if isinstance(data, dict) and p in data:
            data = data[p]
        elif isinstance(data, list) and isinstance(p, int) and p < len(data):
            data = data[p]
        elif e["type"] == "extra_forbidden" and p == e["loc"][-1]:
            pass
        else:
            break
        path.append(p)
    path = tuple(path)
    if e["type"] == "extra_forbidden":
        model = (
            VariantsFile
            if len(path) == 1
            else RenderDefaults
            if path[0] == "render"
            else RandomSpec
        )
        return loc.error(
            path, f"unknown key {path[-1]!r}{near(path[-1], model.model_fields)}", key=True
        )
    if e["type"] == "missing":
        return loc.error(path, f"missing required key {e['loc'][-1]!r}", key=True)
    got = e.get("input")
    shown = f" (got {got!r})" if "input" in e and not isinstance(got, (dict, list)) else ""
    msg = e["msg"]
    if path[:1] == ("matrix",) and e["type"] == "list_type":
        msg = (
            "a matrix entry takes a list of values, e.g. [wireframe, shaded]; for a "
            "list-valued field write a list of lists, e.g. [[0, 0], [1, 1]]"
        )
    return loc.error(path, msg + shown)


def load_variants(path: str | Path, out: str | Path | None = None) -> Batch:
    """Read a variants file and expand it into named variants; nothing is rendered.

    Parameters
    ----------
    out : path, optional
        Overrides the file's ``out`` (default ``out/<name>/`` in the current folder).

    Raises
    ------
    SceneError
        ``variants.yaml:line:col: message`` for a bad file, key path, include or exclude; the
        base scene's own location if the base scene itself is invalid.
    """
    path = Path(path)
    loc = load_located(path)
    if not isinstance(loc.data, dict):
        raise loc.error((), "a variants file must be a mapping (base, matrix, ...)")
    try:
        spec = VariantsFile.model_validate(loc.data)
    except pydantic.ValidationError as e:
        raise _validation_error(loc, e) from None
    base = path.parent / spec.base
    try:
        base_text = read_text(base, SceneError)
    except SceneError as e:
        if (e.line, e.col) != (1, 1):
            raise  # located in the base scene
        raise loc.error(
            ("base",), f"cannot read the base scene {str(base)!r}: {e.message}"
        ) from None
    base_loc = load_located(base, base_text)
    scene_from_located(base_loc, base)  # an invalid base scene fails the whole batch
    batch_name = spec.name or path.stem
    if out is None:
        out = path.parent / spec.out if spec.out else Path("out") / batch_name

    def resolve(where: tuple, key: str) -> tuple:
        try:
            return resolve_key_path(parse_key_path(key), base_loc.data)
        except ValueError as e:
            raise loc.error(where, str(e), key=True) from None

    def override(where: tuple, key: str, value, source: str, concrete=None) -> Override:
        line, col = loc.mark(where)
        return Override(key, concrete or resolve(where, key), value, line, col, source)

    given = spec.render.model_dump(mode="json", exclude_none=True)
    defaults = tuple(
        override(("render", k), f"render.{k}", given[k], "render", ("render", k))
        for k in loc.data.get("render") or {}
    )  # in file order

    # the matrix: keys resolved once, product in key order
    keys = {k: resolve(("matrix", k), k) for k in spec.matrix}
    seen: dict[tuple, str] = {}
    for k, p in keys.items():
        if p in seen:
            raise loc.error(("matrix", k), f"{k!r} is the same field as {seen[p]!r}", key=True)
        seen[p] = k
        if not spec.matrix[k]:
            raise loc.error(("matrix", k), "a matrix entry needs at least one value")
    combos = [
        dict(zip(keys, values))
        for values in itertools.product(*(range(len(v)) for v in spec.matrix.values()))
    ]
    if not spec.matrix and spec.include:
        combos = []  # only the explicit variants (an empty matrix alone is the base scene)
    for j, ex in enumerate(spec.exclude):
        for k in ex:
            p = resolve(("exclude", j, k), k)
            if p not in seen:
                raise loc.error(
                    ("exclude", j, k),
                    f"exclude key {k!r} is not a matrix key; "
                    f"the matrix has: {', '.join(keys) or 'none'}",
                    key=True,
                )
        ex_paths = {resolve(("exclude", j, k), k): v for k, v in ex.items()}

        def hit(combo, ex_paths=ex_paths):
            return all(spec.matrix[seen[p]][combo[seen[p]]] == v for p, v in ex_paths.items())

        if not any(hit(c) for c in combos):
            raise loc.error(
                ("exclude", j),
                "this exclude matches no combination of the matrix (check its values)",
            )
        combos = [c for c in combos if not hit(c)]

    rows: list[list[Override]] = [
        [override(("matrix", k, i), k, spec.matrix[k][i], "matrix", keys[k]) for k, i in c.items()]
        for c in combos
    ]
    for j, inc in enumerate(spec.include):
        if not inc:
            raise loc.error(("include", j), "an include entry needs at least one key: value")
        rows.append([override(("include", j, k), k, v, "include") for k, v in inc.items()])

    # labels from the matrix and include keys (random values do not name a variant)
    label_keys = list(dict.fromkeys(parse_key_path(o.key) for row in rows for o in row))
    labels = key_labels(label_keys)
    random_keys = {k: resolve(("random", k), k) for k in spec.random}
    for k, p in random_keys.items():
        if p in seen:
            raise loc.error(("random", k), f"{k!r} is also a matrix key", key=True)
        _check_random(loc, k, spec.random[k])
    width = max(3, len(str(max(len(rows) - 1, 0))))
    variants = []
    for index, row in enumerate(rows):
        set_paths = {o.path for o in row}
        rng = np.random.default_rng([spec.seed, index])
        drawn = []
        for k, p in random_keys.items():
            value = _draw(rng, spec.random[k])  # drawn even if unused: later keys stay put
            if p not in set_paths:
                drawn.append(override(("random", k), k, value, "random", p))
        name = variant_name(index, width, [(labels[parse_key_path(o.key)], o.value) for o in row])
        variants.append(Variant(index, name, tuple(row) + tuple(drawn)))
    return Batch(path, batch_name, base, base_text, Path(out), spec.seed, defaults, tuple(variants))


def _check_random(loc: Located, key: str, r: RandomSpec) -> None:
    if r.uniform is not None or r.normal is not None:
        kind = "uniform" if r.uniform is not None else "normal"
        if len(getattr(r, kind)) != 2:
            raise loc.error(
                ("random", key, kind),
                f"{kind} takes "
                f"{'[low, high]' if kind == 'uniform' else '[mean, std]'}, got "
                f"{getattr(r, kind)!r}",
            )
        a, b = getattr(r, kind)
        try:
            lo, hi = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
        except (TypeError, ValueError):
            lo = hi = None
        if lo is None or lo.shape != hi.shape:
            raise loc.error(
                ("random", key, kind),
                f"{kind} takes two numbers or two lists of the same length, got {a!r} and {b!r}",
            )
        if kind == "uniform" and np.any(lo > hi):
            raise loc.error(
                ("random", key, kind), f"uniform needs low <= high, got {a!r} and {b!r}"
            )
        if kind == "normal" and np.any(hi < 0):
            raise loc.error(("random", key, kind), f"normal needs std >= 0, got {b!r}")
    if r.integers is not None and r.integers[0] > r.integers[1]:
        raise loc.error(
            ("random", key, "integers"), f"integers needs low <= high, got {list(r.integers)}"
        )


def _draw(rng: np.random.Generator, r: RandomSpec) -> Any:
    """One value: floats rounded to 6 decimals (micrometres, degrees/1e6) so that listings stay
    readable; the same seed and variant index always give the same value."""
    if r.choice is not None:
        return copy.deepcopy(r.choice[int(rng.integers(len(r.choice)))])
    if r.integers is not None:
        return int(rng.integers(r.integers[0], r.integers[1], endpoint=True))
    if r.uniform is not None:
        v = rng.uniform(np.asarray(r.uniform[0], float), np.asarray(r.uniform[1], float))
    else:
        v = rng.normal(np.asarray(r.normal[0], float), np.asarray(r.normal[1], float))
    return np.round(v, 6).tolist()


# -- one variant's scene -----------------------------------------------------------------------


def variant_digest(defaults: tuple[Override, ...], variant: Variant) -> str:
    """sha256 of what the variant sets (resolved paths and values, defaults included): the
    resume marker's ``overrides_sha256``."""
    items = [[format_path(o.path), o.value] for o in defaults + variant.overrides]
    return hashlib.sha256(
        json.dumps(items, sort_keys=True, separators=(",", ":")).encode()
    ).hexdigest()


def _blame(key_path: str, overrides) -> Override | None:
    """The override an error at ``key_path`` (a scene key path) comes from, if any."""

    def under(a: str, b: str) -> bool:
        return a == b or (a.startswith(b) and a[len(b)] in ".[")

    hits = [
        o
        for o in overrides
        if key_path
        and (under(key_path, format_path(o.path)) or under(format_path(o.path), key_path))
    ]
    return max(hits, key=lambda o: len(o.path), default=None)


def variant_scene(
    base: str | Path, base_text: str, variants_file: str | Path, overrides: tuple[Override, ...]
) -> tuple[LoadedScene, str | None]:
    """The base scene with ``overrides`` applied, validated; and the ``render.camera`` to
    render every frame through (None: follow the timeline).

    Raises
    ------
    SceneError
        Located at the override in the variants file when an overridden value is invalid,
        else in the base scene.
    """
    base_loc = load_located(base, base_text)
    data = copy.deepcopy(base_loc.data)
    camera = None
    for o in overrides:
        if o.path == RENDER_CAMERA:
            camera = o
        else:
            set_path(data, o.path, o.value)
    loc = Located(base_loc.file, data, base_loc.keys, base_loc.values)
    try:
        scene = scene_from_located(loc, base)
    except SceneError as e:
        o = _blame(e.key_path, overrides)
        if o is None:
            raise
        raise SceneError(
            str(variants_file), o.line, o.col, f"{e.message}; set by {o.key}", e.key_path
        ) from None
    if camera is not None and camera.value not in scene.cameras:
        raise SceneError(
            str(variants_file),
            camera.line,
            camera.col,
            f"unknown camera {camera.value!r}; the scene has: "
            f"{', '.join(scene.cameras) or 'none'}"
            f"{near(camera.value, scene.cameras)}",
            "render.camera",
        )
    return scene, (camera.value if camera is not None else None)
