"""Pydantic's validation errors translated into located scene errors.

:func:`pydantic_error` turns the first error of a :class:`pydantic.ValidationError` into a
:class:`bas.errors.SceneError` at the key path of the offending value in the YAML file
(``file:line:col: message (at props[2].size)``), with "did you mean" for unknown keys.
"""

from __future__ import annotations

import pydantic

from bas.errors import SceneError, did_you_mean
from bas.scene import model as m
from bas.yamlfile import Located

__all__ = ["pydantic_error"]


def pydantic_error(loc: Located, err: pydantic.ValidationError, prefix=()) -> SceneError:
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
        hint = did_you_mean(str(key), model_fields) if model_fields else ""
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
