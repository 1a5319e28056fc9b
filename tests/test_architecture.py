"""The house rules that keep bas easy to live in (DESIGN.md)."""

import ast
import functools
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
    "bas.claims",
    "bas.procedural",
    "bas.commands",
    "bas.errors",
    "bas.skills",
    "bas.planning",
    "bas.avoidance",
    "bas.reach",
    "bas.cast",
    "bas.decor",
    "bas.interface",
    "bas.simulate",
    "bas.state",
    "bas.traffic",
    "bas.meshes",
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


@functools.cache
def _tree(path: Path) -> ast.Module:
    """The parsed source of ``path``, once per run (the checks below only read the trees)."""
    return ast.parse(path.read_text())


def _imports(path: Path) -> set[str]:
    tree = _tree(path)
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
        "bas.claims",
        "bas.skeleton",
        "bas.cast",
        "bas.interface",
        "bas.skills",
        "bas.planning",
        "bas.avoidance",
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


def test_exporters_never_import_the_renderer():
    """The exporters share the drawn geometry through :mod:`bas.meshes`, never through the
    renderer (which pulls in OpenGL, and whose private modules may change under them)."""
    for path in (BAS / "export").glob("*.py"):
        bad = {m for m in _imports(path) if m == "bas.render" or m.startswith("bas.render.")}
        assert not bad, f"export/{path.name} imports {sorted(bad)}"


def _module_of(path: Path) -> str:
    parts = path.relative_to(BAS.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _is_private_module(module: str) -> bool:
    return any(p.startswith("_") and not p.startswith("__") for p in module.split("."))


def _package_of(path: Path) -> str:
    return _module_of(path) if path.name == "__init__.py" else _module_of(path).rpartition(".")[0]


#: Known reaches into another package's privates, to be made public by their owners' work:
#: (importing module, what it imports).
#: (The line-marking YAML loader scene, batch and figure files share is public: bas.yamlfile.)
PRIVATE_IMPORTS_ALLOWED: set[tuple[str, str]] = set()


def test_no_module_reaches_into_another_packages_privates():
    """A private module (``bas/render/_meshes.py``) is imported only from inside its own
    package, and a private name (``_Approach``) only from a private module of the importing
    file's own package: what two packages, or two public modules, share is public."""
    bad = []
    for path in BAS.rglob("*.py"):
        pkg = _package_of(path)
        for node in ast.walk(_tree(path)):
            if isinstance(node, ast.Import):
                mods = [(a.name, []) for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
                mods = [(node.module, [a.name for a in node.names])]
            else:
                continue
            for mod, names in mods:
                if not mod.startswith("bas."):
                    continue
                home = mod.rpartition(".")[0]
                me = _module_of(path)
                if (
                    _is_private_module(mod)
                    and not (home == pkg or home.startswith(pkg + "."))
                    and (me, mod) not in PRIVATE_IMPORTS_ALLOWED
                ):
                    bad.append(f"{me} imports private module {mod}")
                for n in names:
                    if not n.startswith("_") or n.startswith("__"):
                        continue
                    if mod == pkg or (me, f"{mod}.{n}") in PRIVATE_IMPORTS_ALLOWED:
                        continue  # a private module of its own package, or a known reach
                    if not (_is_private_module(mod) and home == pkg):
                        bad.append(f"{me} imports {n} from {mod}")
    assert not bad, "\n".join(sorted(bad))


# -- module-global state ------------------------------------------------------------------
#: Calls that make a mutable container (or an iterator that changes as it is read).
_MUTABLE_CALLS = {
    "dict",
    "list",
    "set",
    "bytearray",
    "defaultdict",
    "OrderedDict",
    "Counter",
    "deque",
    "WeakKeyDictionary",
    "WeakValueDictionary",
    "WeakSet",
    "count",
}
#: Methods that change a container (or, for ``next``, an iterator) in place.
_MUTATORS = {
    "append",
    "extend",
    "insert",
    "pop",
    "popitem",
    "popleft",
    "appendleft",
    "remove",
    "clear",
    "update",
    "setdefault",
    "add",
    "discard",
    "sort",
    "reverse",
    "__setitem__",
    "__delitem__",
}
#: Module globals of the core that are changed after import, and why that holds no simulation
#: state. Anything else a run changes belongs to the world (two worlds in one process must not
#: see each other: the walkers' intents are ``World.walkers``).
GLOBAL_STATE_ALLOWED = {
    # filled by @procedure when a skill module is imported: the code's registry, not a run's
    ("bas.skills.registry", "PROCEDURES"),
    # filled by @claims likewise: the declared claims of procedures, by skill name
    ("bas.skills.claims", "CLAIMS"),
    # a cache of values derived from a figure (immutable), keyed weakly by it
    ("bas.reach._chain", "_CHAINS"),
    # a tie-breaker for moves scheduled at one frame: only the order of its numbers matters,
    # and that is the order of the calls within each world whatever other worlds draw
    ("bas.motion", "_seq"),
}


def _callee(call: ast.Call) -> str | None:
    f = call.func
    return f.attr if isinstance(f, ast.Attribute) else f.id if isinstance(f, ast.Name) else None


def _mutable_globals(tree: ast.Module) -> set[str]:
    """The names a module binds at its top level to a mutable container."""
    out = set()
    for node in tree.body:
        if isinstance(node, ast.Assign):
            targets, value = node.targets, node.value
        elif isinstance(node, ast.AnnAssign) and node.value is not None:
            targets, value = [node.target], node.value
        else:
            continue
        literal = (ast.Dict, ast.List, ast.Set, ast.DictComp, ast.ListComp, ast.SetComp)
        if isinstance(value, literal) or (
            isinstance(value, ast.Call) and _callee(value) in _MUTABLE_CALLS
        ):
            out |= {t.id for t in targets if isinstance(t, ast.Name) and t.id != "__all__"}
    return out


def global_state_changes(sources: dict[str, str]) -> set[tuple[str, str, str]]:
    """Where module globals holding mutable containers are changed at run time.

    ``sources`` maps module names to their source text. A module global is one bound at a
    module's top level to a container display, comprehension or constructor call (``{}``,
    ``weakref.WeakKeyDictionary()``, ``itertools.count()``, ...). It is *changed* where code
    inside a function or class, in any of the modules, stores or deletes an item of it,
    calls one of its mutating methods, advances it with ``next``, or rebinds it through a
    ``global`` statement; the names are followed through ``from M import NAME [as ALIAS]``
    and ``import M as ALIAS; ALIAS.NAME``. Returns ``{(owner module, name, where)}``.
    """
    trees = {m: ast.parse(s) for m, s in sources.items()}
    owned = {m: _mutable_globals(t) for m, t in trees.items()}
    found = set()
    for mod, tree in trees.items():
        names = {n: (mod, n) for n in owned[mod]}  # local name -> (owner, global)
        modules = {}  # local name of an imported module -> its name
        for node in ast.walk(tree):
            if isinstance(node, ast.ImportFrom) and node.module in owned:
                for a in node.names:
                    if a.name in owned[node.module]:
                        names[a.asname or a.name] = (node.module, a.name)
            elif isinstance(node, ast.ImportFrom) and node.module:
                for a in node.names:
                    if f"{node.module}.{a.name}" in owned:
                        modules[a.asname or a.name] = f"{node.module}.{a.name}"
            elif isinstance(node, ast.Import):
                for a in node.names:
                    if a.name in owned and a.asname:
                        modules[a.asname] = a.name

        def ref(expr, names=names, modules=modules):
            if isinstance(expr, ast.Name):
                return names.get(expr.id)
            if (
                isinstance(expr, ast.Attribute)
                and isinstance(expr.value, ast.Name)
                and expr.value.id in modules
                and expr.attr in owned[modules[expr.value.id]]
            ):
                return (modules[expr.value.id], expr.attr)
            return None

        bodies = [
            n
            for n in ast.walk(tree)
            if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda))
        ]
        for body in bodies:
            for n in ast.walk(body):
                hit = None
                if isinstance(n, (ast.Subscript, ast.Attribute)) and isinstance(
                    n.ctx, (ast.Store, ast.Del)
                ):
                    hit = ref(n.value)
                elif isinstance(n, ast.AugAssign):
                    hit = ref(n.target)
                elif isinstance(n, ast.Call) and isinstance(n.func, ast.Attribute):
                    if n.func.attr in _MUTATORS:
                        hit = ref(n.func.value)
                elif isinstance(n, ast.Call) and _callee(n) == "next" and n.args:
                    hit = ref(n.args[0])
                elif isinstance(n, ast.Global):
                    for g in n.names:
                        found.add((mod, g, f"{mod}:{n.lineno} global"))
                if hit is not None:
                    found.add((hit[0], hit[1], f"{mod}:{n.lineno}"))
    return found


def _core_sources() -> dict[str, str]:
    out = {}
    for path in BAS.rglob("*.py"):
        mod = _module_of(path)
        if any(mod == c or mod.startswith(c + ".") for c in CORE):
            out[mod] = path.read_text()
    return out


def test_no_module_global_holds_simulation_state():
    """What a run changes lives on the world, not in a module: two worlds in one process
    (a batch worker, the tests) never see each other's walkers."""
    changes = global_state_changes(_core_sources())
    bad = sorted(w for m, n, w in changes if (m, n) not in GLOBAL_STATE_ALLOWED)
    assert not bad, "module globals changed at run time: " + ", ".join(
        f"{w} ({m}.{n})" for m, n, w in sorted(changes) if (m, n) not in GLOBAL_STATE_ALLOWED
    )
    # the allow-list names only globals that exist and are changed (none goes stale)
    assert {(m, n) for m, n, _ in changes} >= GLOBAL_STATE_ALLOWED


def test_the_global_state_check_catches_the_walkers_old_dictionaries():
    """The walkers' intents as they were kept before they moved onto the world: a weak
    dictionary in one module, written there, popped there and read in another."""
    walker = (
        "import weakref\n"
        "_INTENTS = weakref.WeakKeyDictionary()\n"
        "_STANDING: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()\n"
        "TABLE = {'a': 1}\n"
        "class W:\n"
        "    def publish(self, a, x):\n"
        "        _INTENTS[a] = x\n"
        "    def swing(self, a):\n"
        "        _STANDING.pop(a, None)\n"
        "        return TABLE['a']\n"
    )
    other = (
        "from pkg.walker import _STANDING as S, TABLE\n"
        "import pkg.walker as w\n"
        "def wait(a, t):\n"
        "    S[a] = t\n"
        "    w._INTENTS.clear()\n"
        "    return TABLE.get('a')\n"
    )
    got = global_state_changes({"pkg.walker": walker, "pkg.other": other})
    assert got == {
        ("pkg.walker", "_INTENTS", "pkg.walker:7"),
        ("pkg.walker", "_STANDING", "pkg.walker:9"),
        ("pkg.walker", "_STANDING", "pkg.other:4"),
        ("pkg.walker", "_INTENTS", "pkg.other:5"),
    }
    # a constant table only read is not state, nor is a function's local of the same name
    local = "def f():\n    _INTENTS = {}\n    _INTENTS[1] = 2\n    return _INTENTS\n"
    got = global_state_changes({"pkg.walker": walker, "pkg.local": local})
    assert not any(where.startswith("pkg.local") for _, _, where in got)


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
        for node in ast.walk(_tree(path)):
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


def test_the_drawing_of_the_house_is_current(capsys):
    """docs/architecture.svg is made from the code by tools/architecture.py; a change to the
    imports between parts must come with the drawing made again."""
    import importlib.util

    tool = Path(__file__).resolve().parents[1] / "tools" / "architecture.py"
    spec = importlib.util.spec_from_file_location("bas_architecture_tool", tool)
    architecture = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(architecture)  # the tool's own check, in this process
    assert architecture.main(["--check"]) == 0, capsys.readouterr().out
