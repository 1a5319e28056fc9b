"""Installs as a new user makes them: the lock, a stale lock refused, a wheel that works anywhere.

These run the project's own installer (``.uv/bin/uv``, which ``make`` pins and installs) on
copies in temporary folders; the project's ``.venv`` is never touched.
"""

import os
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

REPO = Path(__file__).resolve().parents[1]
UV = REPO / ".uv" / "bin" / "uv"

pytestmark = pytest.mark.skipif(
    not UV.exists(), reason="the pinned uv is installed by `make` (.uv/bin/uv); run `make test`"
)


def _run(cmd, cwd, timeout=600, env=None, **kw):
    return subprocess.run(
        [str(c) for c in cmd],
        cwd=cwd,
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        **kw,
    )


def test_the_lock_matches_pyproject():
    done = _run([UV, "lock", "--check", "--offline"], REPO)
    assert done.returncode == 0, done.stdout + done.stderr


def test_make_stops_on_a_lock_out_of_date_and_installs_nothing(tmp_path):
    for name in ("Makefile", "pyproject.toml", "uv.lock", "setup.py", "MANIFEST.in"):
        shutil.copy(REPO / name, tmp_path / name)
    for name in ("bas", "skills", "tools"):
        shutil.copytree(REPO / name, tmp_path / name, ignore=shutil.ignore_patterns("__pycache__"))
    pyproject = tmp_path / "pyproject.toml"
    text = pyproject.read_text()
    assert '    "pillow>=10",\n' in text
    added = '    "pillow>=10",\n    "rich>=13",\n'
    pyproject.write_text(text.replace('    "pillow>=10",\n', added))
    done = _run(["make", "venv", f"UV={UV}"], tmp_path)
    assert done.returncode != 0
    assert "uv.lock does not match pyproject.toml" in done.stderr
    assert "make lock" in done.stderr
    site = list((tmp_path / ".venv").glob("lib/python*/site-packages"))
    installed = [p.name for s in site for p in s.iterdir() if p.name.endswith(".dist-info")]
    assert installed == [], installed
    assert not (tmp_path / ".venv" / ".installed").exists()


SKILL = """\
# A user's own skill, from a folder the scene names.
INSTRUCTION salute
  MOVE 0
    BEND r_arm Z 150 5
END
"""

SCENE = """\
name: elsewhere
fps: 10
length: 14
render: {size: [64, 48]}
floor: {size: [6, 6]}
skills: [my_skills]
actors:
  - {name: ann, position: [0, 0]}
  - {name: bob, position: [1, 1]}
  - {name: cid, position: [-1, 1]}
cameras:
  - {name: front, eye: [5, 1.5, 0], target: [0, 0.9, 0]}
timeline:
  - {at: 0, actor: ann, skill: wave}
  - {at: 0, actor: cid, skill: salute}
  - {at: 0, actor: bob, skill: walk_to, args: ["1,-1"]}
"""


@pytest.mark.slow
def test_a_wheel_installed_elsewhere_renders_with_all_its_skills(tmp_path):
    """Build the wheel (through the sdist, as an index would), install it with the locked
    dependencies into a fresh venv, and from a folder outside the repository render a scene
    that uses an interpreted skill, a procedure and a skill folder of its own."""
    dist = tmp_path / "dist"
    built = _run([UV, "build", "--quiet", "--out-dir", dist], REPO)
    assert built.returncode == 0, built.stderr
    wheels = list(dist.glob("bas-*.whl"))
    assert len(wheels) == 1, list(dist.iterdir())

    venv = tmp_path / "venv"
    made = _run([UV, "venv", "--quiet", "--python", sys.executable, venv], tmp_path)
    assert made.returncode == 0, made.stderr
    reqs = _run([UV, "export", "--frozen", "--no-hashes", "--no-emit-project", "--no-dev"], REPO)
    assert reqs.returncode == 0, reqs.stderr
    (tmp_path / "requirements.txt").write_text(reqs.stdout)
    python = venv / "bin" / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
    installed = _run(
        [UV, "pip", "install", "--quiet", "--python", python, "-r", "requirements.txt", wheels[0]],
        tmp_path,
        env=env,
    )
    assert installed.returncode == 0, installed.stderr

    work = tmp_path / "elsewhere"
    (work / "my_skills").mkdir(parents=True)
    (work / "my_skills" / "salute.skill").write_text(SKILL)
    (work / "scene.yaml").write_text(textwrap.dedent(SCENE))
    bas_render = venv / "bin" / "bas-render"
    version = _run([bas_render, "--version"], work, env=env)
    assert version.returncode == 0 and version.stdout.startswith("bas-render "), version.stderr
    done = _run([bas_render, "scene.yaml", "-o", "frames", "--track", "track.npz"], work, env=env)
    assert done.returncode == 0, done.stdout + done.stderr
    # the installed package, not this checkout, did the work
    where = _run([python, "-c", "import bas; print(bas.__file__)"], work, env=env)
    assert str(venv) in where.stdout and str(REPO) not in where.stdout, where.stdout
    assert len(list((work / "frames").glob("frame_*.png"))) == 14
    z = np.load(work / "track.npz")
    limbs = list(z["actor/bob/limbs"])
    r_arm = limbs.index("r_arm")
    # salute (the scene's own skill): r_arm Z reaches 150 degrees in 5 frames
    assert z["actor/cid/angles"][6, r_arm, 2] == pytest.approx(150.0)
    # wave (a shipped interpreted skill) moves ann's right arm
    assert np.ptp(z["actor/ann/angles"][:, r_arm, :]) > 10.0
    # walk_to (a procedure) moves bob's body over the floor
    body = limbs.index(limbs[0])
    path = z["actor/bob/world"][:, body, :3, 3]
    assert np.linalg.norm(path[-1, [0, 2]] - path[0, [0, 2]]) > 0.1
