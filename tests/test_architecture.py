"""The house rules that keep bas easy to live in (DESIGN.md)."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

BAS = Path(__file__).resolve().parents[1] / "bas"
CORE = [
    "bas.geometry",
    "bas.figure",
    "bas.skeleton",
    "bas.motion",
    "bas.skills",
    "bas.planning",
    "bas.reach",
    "bas.cast",
    "bas.decor",
    "bas.interface",
    "bas.simulate",
    "bas.state",
    "bas.camera",
    "bas.export.track",
]
FORBIDDEN = [
    "yaml",
    "pydantic",
    "pyrender",
    "OpenGL",
    "imageio",
    "imageio_ffmpeg",
    "matplotlib",
    "pygltflib",
    "dask",
    "distributed",
    "trimesh",
    "PIL",
    "scipy",
]


def test_simulation_core_imports_numpy_only():
    code = (
        "import sys\n"
        + "".join(f"import {m}\n" for m in CORE)
        + f"bad = sorted(m for m in {FORBIDDEN!r} if m in sys.modules)\n"
        "print(','.join(bad))\n"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "", f"the core pulled in: {r.stdout.strip()}"


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.module:
            out.add(node.module)
    return out


@pytest.mark.parametrize("folder", ["render", "export"])
def test_outputs_never_reach_back_into_the_simulation(folder):
    """The renderer and exporters read the frame state; they never call the simulation."""
    sim = {
        "bas.simulate",
        "bas.motion",
        "bas.skeleton",
        "bas.cast",
        "bas.interface",
        "bas.skills",
        "bas.planning",
        "bas.reach",
        "bas.scene",
        "bas.pipeline",
    }
    for path in (BAS / folder).glob("*.py"):
        bad = {m for m in _imports(path) if any(m == s or m.startswith(s + ".") for s in sim)}
        assert not bad, f"{path.name} imports {sorted(bad)}"


def test_cli_is_thin():
    for path in (BAS / "cli").glob("*.py"):
        lines = len(path.read_text().splitlines())
        assert lines < 200, f"{path.name}: {lines} lines; logic belongs in the library"


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(BAS.parent).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def import_graph() -> dict[str, set[str]]:
    """The bas modules each bas module makes Python execute or read from, by its imports at
    any depth (module level, in functions, under ``if TYPE_CHECKING``).

    ``import a.b`` executes ``a`` then ``a.b``; ``from a.b import x`` executes ``a.b`` and,
    when ``a.b.x`` is a module, ``a.b.x``, else it reads the attribute ``x`` of ``a.b`` (so it
    depends on ``a.b`` even when ``a.b`` is the importer's own package). Executing a package
    that encloses the importer is no edge: it is already under way and the importer runs
    inside it.
    """
    paths = {_module_name(p): p for p in BAS.rglob("*.py")}

    def executed(name: str, me: str) -> set[str]:
        parts = name.split(".")
        return {
            n
            for n in (".".join(parts[: i + 1]) for i in range(len(parts)))
            if n in paths and not (me + ".").startswith(n + ".")
        }

    graph = {}
    for me, path in paths.items():
        package = me if path.name == "__init__.py" else me.rpartition(".")[0]
        deps: set[str] = set()
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.Import):
                for alias in node.names:
                    deps |= executed(alias.name, me)
            elif isinstance(node, ast.ImportFrom):
                if node.level:
                    base = package.split(".")[: len(package.split(".")) - node.level + 1]
                    module = ".".join(base + ([node.module] if node.module else []))
                else:
                    module = node.module or ""
                deps |= executed(module, me)
                for alias in node.names:
                    sub = f"{module}.{alias.name}"
                    deps.add(sub if sub in paths else module)
        graph[me] = {d for d in deps if d in paths and d != me}
    return graph


def _find_cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle ``[a, b, ..., a]`` of ``graph``, or None (iterative depth-first search)."""
    colour = dict.fromkeys(graph, 0)  # 0 unseen, 1 on the current path, 2 done
    for root in sorted(graph):
        if colour[root]:
            continue
        path, stack = [root], [iter(sorted(graph[root]))]
        colour[root] = 1
        while stack:
            nxt = next(stack[-1], None)
            if nxt is None:
                colour[path.pop()] = 2
                stack.pop()
            elif colour[nxt] == 1:
                return path[path.index(nxt) :] + [nxt]
            elif colour[nxt] == 0:
                colour[nxt] = 1
                path.append(nxt)
                stack.append(iter(sorted(graph[nxt])))
    return None


def test_the_import_graph_has_no_cycle():
    graph = import_graph()
    assert "bas.simulate" in graph and "bas.cast" in graph["bas.simulate"]  # the graph is real
    cycle = _find_cycle(graph)
    assert cycle is None, "import cycle: " + " -> ".join(cycle)


def test_the_cycle_finder_finds_cycles():
    assert _find_cycle({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": set()}) == ["a", "b", "c", "a"]
    assert _find_cycle({"a": {"b", "c"}, "b": {"c"}, "c": set()}) is None
