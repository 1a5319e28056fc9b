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
