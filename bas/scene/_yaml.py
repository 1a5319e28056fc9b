"""Safe YAML loading that remembers where every key and value came from (line and column)."""

from __future__ import annotations

import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from bas.errors import SceneError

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
    put_down parameter) and values such as ``no`` stay strings."""


_Loader.yaml_implicit_resolvers = {
    k: [(tag, rx) for tag, rx in v if tag != "tag:yaml.org,2002:bool"]
    for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()
}
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"), list("tTfF")
)


def _walk(node: yaml.Node, path: Path_, loc: Located) -> None:
    loc.values[path] = (node.start_mark.line + 1, node.start_mark.column + 1)
    if isinstance(node, yaml.MappingNode):
        seen: dict[Any, int] = {}
        for knode, vnode in node.value:
            key = knode.value if isinstance(knode, yaml.ScalarNode) else str(knode.value)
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
            _walk(vnode, path + (key,), loc)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _walk(item, path + (i,), loc)


def load_located(path: str | Path, text: str | None = None) -> Located:
    """Load one YAML document safely (no object construction from tags) with its marks.

    Raises
    ------
    SceneError
        Unreadable file, invalid YAML, duplicate keys; located where the problem is.
    """
    file = str(path)
    if text is None:
        try:
            text = Path(path).read_text(encoding="utf-8")
        except OSError as e:
            raise SceneError(file, 1, 1, f"cannot read the file: {e.strerror}") from e
    loader = _Loader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            raise SceneError(file, 1, 1, "the file is empty: expected a mapping")
        loc = Located(file, None)
        _walk(node, (), loc)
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
