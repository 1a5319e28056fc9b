"""Key paths into a scene file, and the labels that name variants after them.

A key path is dotted keys with ``[i]`` list indices and ``[field=value]`` selectors:
``actors[name=ann].position``. :func:`parse_key_path` turns the text into steps,
:func:`resolve_key_path` checks them against the base scene's data and the scene model and
returns plain keys and indices; :func:`key_labels` and :func:`variant_name` build the readable,
filesystem-safe names of docs/batch.md.
"""

from __future__ import annotations

import copy
import hashlib
import re
import types
import typing
from dataclasses import dataclass
from typing import Annotated, Any

from pydantic import BaseModel

from bas.errors import did_you_mean
from bas.scene.model import Scene
from bas.yamlfile import format_path

__all__ = [
    "Select",
    "RENDER_CAMERA",
    "parse_key_path",
    "resolve_key_path",
    "set_path",
    "key_labels",
    "variant_name",
    "near",
]

# Not a scene field: the camera every frame of the variant is rendered through (bas-render's
# --camera), ignoring the timeline's cuts. The scene field ``camera`` is the one active at frame 0.
RENDER_CAMERA = ("render", "camera")
LABEL_MAX = 96


@dataclass(frozen=True)
class Select:
    """A key path step ``[field=value]``: the one list item whose ``field`` is ``value``."""

    field: str
    value: str


# -- key paths ---------------------------------------------------------------------------------

_SEGMENT = re.compile(r"([A-Za-z_][A-Za-z0-9_]*)((?:\[[^\[\]]*\])*)")


def parse_key_path(text: str) -> tuple:
    """``"actors[name=ann].position[0]"`` -> ``("actors", Select("name", "ann"), "position", 0)``.

    Raises
    ------
    ValueError
        For text that is not dotted keys with ``[i]`` or ``[field=value]`` selectors.
    """
    steps: list = []
    for part in re.split(r"\.(?![^\[]*\])", str(text)):  # dots outside [...]
        m = _SEGMENT.fullmatch(part)
        if not m:
            raise ValueError(
                f"invalid key path {text!r}: expected dotted keys with [index] or "
                "[name=value] selectors, e.g. actors[name=ann].position"
            )
        steps.append(m.group(1))
        for sel in re.findall(r"\[([^\[\]]*)\]", m.group(2)):
            sel = sel.strip()
            if re.fullmatch(r"\d+", sel):
                steps.append(int(sel))
            elif re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*\s*=\s*\S.*", sel):
                field, value = (s.strip() for s in sel.split("=", 1))
                steps.append(Select(field, value))
            else:
                raise ValueError(
                    f"invalid selector [{sel}] in key path {text!r}: expected a "
                    "non-negative index or field=value"
                )
    return tuple(steps)


def _unwrap(ann) -> list:
    """The alternatives of an annotation: Annotated and Optional/Union unwrapped."""
    origin = typing.get_origin(ann)
    if origin is Annotated:
        return _unwrap(typing.get_args(ann)[0])
    if origin in (typing.Union, types.UnionType):
        return [x for a in typing.get_args(ann) for x in _unwrap(a) if a is not type(None)]
    return [ann]


def _model_of(ann):
    return next((a for a in _unwrap(ann) if isinstance(a, type) and issubclass(a, BaseModel)), None)


def _item_of(ann, index: int):
    for a in _unwrap(ann):
        origin, args = typing.get_origin(a), typing.get_args(a)
        if origin is list and args:
            return args[0]
        if origin is tuple and args:
            if len(args) == 2 and args[1] is Ellipsis:
                return args[0]
            return args[index] if index < len(args) else None
    return None


def near(name: str, names) -> str:
    return did_you_mean(name, names)


def resolve_key_path(steps: tuple, data: Any) -> tuple:
    """Resolve ``steps`` against the base scene's ``data`` and the scene model: a tuple of keys
    and indices. A key absent from the data is fine if the model has that field (it is created
    when set); a list item must exist.

    Raises
    ------
    ValueError
        With what is wrong and what exists.
    """
    if steps == RENDER_CAMERA:
        return RENDER_CAMERA
    out: list = []
    ann, node, present = Scene, data, True
    for step in steps:
        where = format_path(tuple(out)) or "the scene"
        if isinstance(step, str):
            mapping = next((a for a in _unwrap(ann) if typing.get_origin(a) is dict), None)
            if mapping is not None:  # a free mapping such as a timeline entry's params
                ann = typing.get_args(mapping)[1] if typing.get_args(mapping) else Any
                if present and isinstance(node, dict) and step in node:
                    node = node[step]
                else:
                    present, node = False, None
                out.append(step)
                continue
            model = _model_of(ann)
            if model is None or step not in model.model_fields:
                fields = list(model.model_fields) if model else []
                if out == ["render"]:
                    fields.append("camera")
                raise ValueError(
                    f"{where} has no field {step!r}"
                    + (near(step, fields) if fields else " (it is a value)")
                )
            ann = model.model_fields[step].annotation
            if present and isinstance(node, dict) and step in node:
                node = node[step]
            else:
                present, node = False, None
            out.append(step)
            continue
        if not present:
            raise ValueError(
                f"{where} is not in the base scene, so it has no items to select "
                f"(set {where} whole instead)"
            )
        if not isinstance(node, list):
            raise ValueError(f"{where} is not a list in the base scene")
        if isinstance(step, int):
            if step >= len(node):
                raise ValueError(
                    f"{where}[{step}]: index out of range; {where} has {len(node)} item(s)"
                )
            index = step
        else:
            hits = [
                i
                for i, item in enumerate(node)
                if isinstance(item, dict) and str(item.get(step.field)) == step.value
            ]
            if len(hits) != 1:
                have = [
                    str(item.get(step.field))
                    for item in node
                    if isinstance(item, dict) and step.field in item
                ]
                what = "no item" if not hits else f"{len(hits)} items"
                raise ValueError(
                    f"{where}[{step.field}={step.value}]: {what} with "
                    f"{step.field} {step.value!r}; {where} has "
                    f"{step.field}s: {', '.join(have) or 'none'}" + near(step.value, have)
                )
            index = hits[0]
        ann = _item_of(ann, index)
        if ann is None:
            raise ValueError(f"{where} has no item [{index}] in the scene format")
        node = node[index]
        out.append(index)
    return tuple(out)


def set_path(data: dict, path: tuple, value: Any) -> None:
    node = data
    for step in path[:-1]:
        if isinstance(step, str) and (step not in node or node[step] is None):
            node[step] = {}
        node = node[step]
    node[path[-1]] = copy.deepcopy(value)


# -- names -------------------------------------------------------------------------------------


def _item_key(steps: tuple) -> bool:
    """Whether the key's last word is a field of a list item (``actors[name=bob].position``)."""
    last = max(i for i, s in enumerate(steps) if isinstance(s, str))
    return last > 0 and not isinstance(steps[last - 1], str)


def _words(steps: tuple) -> list[str]:
    words: list[str] = []
    for s in steps:
        if isinstance(s, int) and words:
            words[-1] += str(s)
        elif isinstance(s, Select) and words:
            words[-1] = s.value
        else:
            words.append(str(s))
    return words


def key_labels(keys: list[tuple]) -> dict[tuple, str]:
    """Short, unique labels: the last word of each key path (with the list item it is in, e.g.
    ``bob.position``), more words where two collide."""
    depth = {k: min(2 if _item_key(k) else 1, len(_words(k))) for k in keys}
    while True:
        labels = {k: ".".join(_words(k)[-depth[k] :]) for k in keys}
        clash = [
            k
            for k in keys
            if list(labels.values()).count(labels[k]) > 1 and depth[k] < len(_words(k))
        ]
        if not clash:
            return labels
        for k in clash:
            depth[k] += 1


def _value_label(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if v is None:
        return "none"
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return "x".join(_value_label(x) for x in v)
    if isinstance(v, dict):
        return "+".join(f"{k}={_value_label(x)}" for k, x in v.items())
    return str(v)


def _safe(text: str) -> str:
    text = re.sub(r"[^A-Za-z0-9._-]+", "-", text)
    return text.strip(".") or "x"


def variant_name(index: int, width: int, parts: list[tuple[str, Any]]) -> str:
    """``v{index}_{label}-{value}_...``: ``parts`` are (label, value) pairs in key order; the
    index is zero-padded to ``width``; characters outside ``A-Za-z0-9._-`` become ``-``."""
    label = "_".join(_safe(f"{k}-{_value_label(v)}") for k, v in parts) or "base"
    if len(label) > LABEL_MAX:
        label = label[: LABEL_MAX - 9] + "-" + hashlib.sha256(label.encode()).hexdigest()[:8]
    return f"v{index:0{width}d}_{label}"
