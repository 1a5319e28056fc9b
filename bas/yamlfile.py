"""Safe YAML loading that remembers where every key and value came from (line and column):
the one loader of the YAML files a user writes (scenes, views, variants, figures).

The text is read by :func:`bas.textfile.read_text` (regular files only, size-limited, UTF-8,
no control characters). The loader builds plain types only (mappings, lists, strings,
numbers, ``true``/``false``, null): any explicit tag (``!!float``, ``!!binary``, ``!foo``) is
refused where it is written; dates stay strings. It bounds the work a document can ask for:
nesting depth (:data:`bas.limits.MAX_YAML_DEPTH`), aliases (``MAX_YAML_ALIASES``), values
with aliases expanded (``MAX_YAML_NODES``: an alias bomb fails at once) and digits of an
integer (``MAX_INT_DIGITS``). Every refusal is a :class:`SceneError` at ``file:line:col``.
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from bas.errors import SceneError
from bas.limits import MAX_INT_DIGITS, MAX_YAML_ALIASES, MAX_YAML_DEPTH, MAX_YAML_NODES
from bas.textfile import check_text, read_text

__all__ = ["SceneError", "Located", "load_located"]

Path_ = tuple  # a key path: ("props", 2, "size")


def format_path(path: Path_) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out


@dataclass
class Located:
    """Parsed YAML data plus the marks of its nodes: ``keys[path]`` is where a mapping key was
    written, ``values[path]`` where its value (or a list item) starts; both ``(line, col)``."""

    file: str
    data: Any
    keys: dict[Path_, tuple[int, int]] = field(default_factory=dict)
    values: dict[Path_, tuple[int, int]] = field(default_factory=dict)

    def mark(self, path: Path_, key: bool = False) -> tuple[int, int]:
        """The position of ``path`` or of its nearest ancestor."""
        path = tuple(path)
        while True:
            table = (self.keys, self.values) if key else (self.values, self.keys)
            for t in table:
                if path in t:
                    return t[path]
            if not path:
                return (1, 1)
            path = path[:-1]

    def error(self, path: Path_, message: str, key: bool = False) -> SceneError:
        line, col = self.mark(path, key)
        return SceneError(self.file, line, col, message, format_path(path))


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 booleans: only true/false, so keys such as ``on`` (a
    put_down parameter) and values such as ``no`` stay strings; no timestamps (dates stay
    strings); no explicit tags; bounded depth, aliases and integer digits."""

    def __init__(self, text: str, file: str):
        super().__init__(text)
        self.file = file
        self._depth = 0
        self._aliases = 0

    def _refuse(self, mark, message: str) -> SceneError:
        return SceneError(self.file, mark.line + 1, mark.column + 1, message)

    def compose_node(self, parent, index):
        event = self.peek_event()
        if isinstance(event, yaml.AliasEvent):
            self._aliases += 1
            if self._aliases > MAX_YAML_ALIASES:
                raise self._refuse(
                    event.start_mark, f"more than {MAX_YAML_ALIASES:,} aliases in one file"
                )
        else:
            tag = getattr(event, "tag", None)
            if tag is not None:
                shown = tag.replace("tag:yaml.org,2002:", "!!")
                raise self._refuse(
                    event.start_mark,
                    f"YAML tags are not allowed ({shown}): write the plain value "
                    "(quote it to make it a string)",
                )
        self._depth += 1
        if self._depth > MAX_YAML_DEPTH:
            raise self._refuse(event.start_mark, f"nested more than {MAX_YAML_DEPTH} levels deep")
        try:
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_yaml_int(self, node):
        digits = sum(c.isdigit() for c in node.value)
        if digits > MAX_INT_DIGITS:
            raise yaml.constructor.ConstructorError(
                None, None, f"an integer of more than {MAX_INT_DIGITS} digits", node.start_mark
            )
        return super().construct_yaml_int(node)


_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)
_Loader.yaml_implicit_resolvers = {
    k: [
        (tag, rx)
        for tag, rx in v
        if tag not in ("tag:yaml.org,2002:bool", "tag:yaml.org,2002:timestamp")
    ]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)


def _walk(node: yaml.Node, path: Path_, loc: Located, budget: list[int]) -> None:
    mark = (node.start_mark.line + 1, node.start_mark.column + 1)
    budget[0] -= 1
    if budget[0] < 0:  # blamed on the top-level value that holds the expansion
        top = path[:1]
        raise SceneError(
            loc.file,
            *loc.values.get(top, mark),
            f"the document expands to more than {MAX_YAML_NODES:,} values (aliases?)",
            format_path(top),
        )
    if len(path) > MAX_YAML_DEPTH:  # only an alias to an enclosing collection gets here
        raise SceneError(loc.file, *mark, "an alias refers to a collection that contains it")
    loc.values[path] = mark
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for knode, vnode in node.value:
            if not isinstance(knode, yaml.ScalarNode):
                raise SceneError(
                    loc.file,
                    knode.start_mark.line + 1,
                    knode.start_mark.column + 1,
                    "a key must be a plain word, not a list or a mapping",
                    format_path(path),
                )
            key = knode.value
            if key in seen:
                raise SceneError(
                    loc.file,
                    knode.start_mark.line + 1,
                    knode.start_mark.column + 1,
                    f"duplicate key {key!r} (first at line {seen[key]})",
                    format_path(path + (key,)),
                )
            seen[key] = knode.start_mark.line + 1
            loc.keys[path + (key,)] = (knode.start_mark.line + 1, knode.start_mark.column + 1)
            _walk(vnode, path + (key,), loc, budget)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, path + (i,), loc, budget)


def load_located(path: str | Path, text: str | None = None) -> Located:
    """Load one YAML document safely (plain types only, bounded work) with its marks.

    ``text``, if given, is used instead of reading ``path`` (and checked the same way).

    Raises
    ------
    SceneError
        Unreadable file, invalid YAML, a tag, duplicate keys, past a limit; located where the
        problem is.
    """
    file = str(path)
    text = read_text(path, SceneError) if text is None else check_text(text, file, SceneError)
    loader = _Loader(text, file)
    try:
        node = loader.get_single_node()
        if node is None:
            raise SceneError(file, 1, 1, "the file is empty: expected a mapping")
        loc = Located(file, None)
        _walk(node, (), loc, [MAX_YAML_NODES])
        loc.data = loader.construct_document(node)
    except yaml.MarkedYAMLError as e:
        m = e.problem_mark or e.context_mark
        line, col = (m.line + 1, m.column + 1) if m else (1, 1)
        raise SceneError(file, line, col, f"invalid YAML: {e.problem or e.context}") from e
    except yaml.YAMLError as e:
        raise SceneError(file, 1, 1, f"invalid YAML: {e}") from e
    finally:
        loader.dispose()
    return loc
