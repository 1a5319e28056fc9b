"""bas-batch: variants files, expansion, resume, failures, local pool against Dask.

Every scene here is tiny (64x48 pixels, 10-40 frames) and written into tmp_path.
"""

import json
import os
import re
import signal
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import numpy as np
import pytest

from bas.batch import RENDER_CAMERA, format_table, load_variants, run_batch, variant_scene
from bas.cli.batch import main as batch_main
from bas.export.track import read_track

SCENE = """\
name: tiny
fps: 10
length: {length}
render: {{size: [64, 48]}}
floor: {{size: [4, 4]}}
actors:
  - {{name: ann, position: [-0.5, 0]}}
  - {{name: bob, position: [0.5, 0]}}
cameras:
  - {{name: front, eye: [4, 1.5, 0], target: [0, 0.9, 0]}}
  - {{name: top, projection: parallel, eye: [0, 6, 0.01], target: [0, 0, 0], scale: 2.5}}
timeline:
  - {{at: 0, actor: ann, skill: wave}}
"""

SAFE = re.compile(r"^v\d{3}_[A-Za-z0-9._-]+$")


def _files(tmp_path, variants: str, length: int = 10) -> Path:
    (tmp_path / "tiny.yaml").write_text(SCENE.format(length=length))
    p = tmp_path / "variants.yaml"
    p.write_text(variants)
    return p


def _statuses(report) -> dict[str, str]:
    return {r.name: r.status for r in report.results}


# -- expansion ---------------------------------------------------------------------------------

MATRIX = """\
base: tiny.yaml
render: {style: wireframe}
matrix:
  render.style: [wireframe, shaded]
  actors[name=bob].position: [[0, 0], [1, -1.5]]
  camera: [front, top]
exclude:
  - {render.style: shaded, camera: top}
include:
  - {fps: 12}
  - {"actors[0].facing": 90, render.camera: top}   # flow mappings: quote keys with [ ]
"""


def test_matrix_expands_in_key_order_with_exclude_and_include(tmp_path):
    batch = load_variants(_files(tmp_path, MATRIX), out=tmp_path / "out")
    names = [v.name for v in batch.variants]
    assert len(names) == 2 * 2 * 2 - 2 + 2
    assert names[:3] == [
        "v000_style-wireframe_bob.position-0x0_camera-front",
        "v001_style-wireframe_bob.position-0x0_camera-top",
        "v002_style-wireframe_bob.position-1x-1.5_camera-front",
    ]
    # render.camera and camera would both be "camera": the clash takes the longer label
    assert names[-2:] == ["v006_fps-12", "v007_actors0.facing-90_render.camera-top"]
    assert all(SAFE.match(n) for n in names) and len(set(names)) == len(names)
    # the excluded combination is gone, the others stay
    combos = [{o.key: o.value for o in v.overrides} for v in batch.variants[:6]]
    assert not any(c["render.style"] == "shaded" and c["camera"] == "top" for c in combos)
    # key paths resolve to indices: [name=bob] is actors[1]; render.camera is an option
    v = batch.variants[2]
    assert [o.path for o in v.overrides] == [
        ("render", "style"),
        ("actors", 1, "position"),
        ("camera",),
    ]
    assert batch.variants[7].overrides[1].path == RENDER_CAMERA
    assert batch.name == "variants" and [o.key for o in batch.defaults] == ["render.style"]
    scene, camera = variant_scene(
        batch.base, batch.base_text, batch.file, batch.defaults + v.overrides
    )
    assert scene.spec.actors[1].position == (1.0, -1.5) and scene.spec.camera == "front"
    assert scene.spec.render.style == "wireframe" and camera is None
    _, camera = variant_scene(batch.base, batch.base_text, batch.file, batch.variants[7].overrides)
    assert camera == "top"


def test_shipped_variants_file_expands_to_eight():
    batch = load_variants(Path(__file__).parents[1] / "scenes" / "variants.yaml")
    assert len(batch.variants) == 8 and batch.base.name == "greetings.yaml"
    assert all(SAFE.match(v.name) for v in batch.variants)


def test_no_matrix_is_the_base_scene(tmp_path):
    batch = load_variants(_files(tmp_path, "base: tiny.yaml\nname: one\n"))
    assert [v.name for v in batch.variants] == ["v000_base"]
    assert batch.out == Path("out") / "one"


RANDOM = """\
base: tiny.yaml
seed: {seed}
matrix:
  render.style: [wireframe, shaded]
  camera: [front, top]
random:
  actors[name=bob].position: {{uniform: [[-1.5, -1], [1.5, 1]]}}
  actors[name=ann].facing: {{choice: [0, 90, 180]}}
"""


def test_seeded_random_is_reproducible_and_differs_across_variants(tmp_path):
    path = _files(tmp_path, RANDOM.format(seed=11))

    def drawn(batch):
        return [[o.value for o in v.overrides if o.source == "random"] for v in batch.variants]

    a, b = drawn(load_variants(path)), drawn(load_variants(path))
    assert a == b  # two expansions of the same file
    positions = [v[0] for v in a]
    assert len({tuple(p) for p in positions}) == len(positions)  # differs across variants
    assert all(-1.5 <= x <= 1.5 and -1 <= z <= 1 for x, z in positions)
    assert all(v[1] in (0, 90, 180) for v in a)
    # documented: variant i draws from default_rng([seed, i]), entries in file order
    rng = np.random.default_rng([11, 2])
    expected = np.round(rng.uniform([-1.5, -1], [1.5, 1]), 6).tolist()
    assert positions[2] == expected
    path.write_text(RANDOM.format(seed=12))
    assert drawn(load_variants(path)) != a
    # random values do not name a variant
    assert load_variants(path).variants[0].name == "v000_style-wireframe_camera-front"


# -- invalid variants files --------------------------------------------------------------------


@pytest.mark.parametrize(
    "key, message",
    [
        ("actors[name=zed].position", "no item with name 'zed'"),
        ("actors[5].position", "index out of range"),
        ("actors[0].positon", "did you mean position"),
        ("render.colour", "render has no field 'colour'"),
        ("props[0].size", "props is not in the base scene"),
        ("actors..x", "invalid key path"),
        ("actors[name=a.b].facing", "no item with name 'a.b'"),
    ],
)
def test_bad_key_path_is_located_in_the_variants_file(tmp_path, capsys, key, message):
    text = f"base: tiny.yaml\nout: out\nmatrix:\n  render.style: [shaded]\n  {key}: [1]\n"
    path = _files(tmp_path, text)
    assert batch_main([str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:5:3: " in err and message in err
    assert not (tmp_path / "out").exists()  # nothing rendered


@pytest.mark.parametrize(
    "text, where, message",
    [
        ("matrix:\n  fps: 25\n", ":3:8:", "takes a list of values"),
        ("matrix:\n  fps: [25]\nexclude:\n  - {fps: 30}\n", ":5:5:", "matches no combination"),
        ("matrix:\n  fps: [25]\nexclude:\n  - {length: 3}\n", ":5:6:", "not a matrix key"),
        ("random:\n  fps: {uniform: [1]}\n", ":3:18:", "uniform takes [low, high]"),
        ("render: {style: flat}\n", ":2:17:", "'wireframe' or 'shaded'"),
        ("matrixx: {}\n", ":2:1:", "did you mean matrix"),
        ("base: nosuch.yaml\n", ":1:7:", "cannot read the base scene"),
    ],
)
def test_bad_variants_file_exits_2(tmp_path, capsys, text, where, message):
    path = _files(tmp_path, text if text.startswith("base:") else "base: tiny.yaml\n" + text)
    assert batch_main([str(path), "--list"]) == 2
    err = capsys.readouterr().err
    assert f"{path}{where}" in err and message in err


def test_list_prints_names_and_overrides(tmp_path, capsys):
    path = _files(tmp_path, MATRIX)
    assert batch_main(["--list", str(path)]) == 0
    out = capsys.readouterr().out.splitlines()
    assert out[0].startswith("variants: 8 variants of ")
    assert out[1] == "defaults: render.style=wireframe"
    assert out[2].split() == [
        "v000_style-wireframe_bob.position-0x0_camera-front",
        "render.style=wireframe",
        "actors[name=bob].position=[0,0]",
        "camera=front",
    ]


# -- rendering, resume, failures ---------------------------------------------------------------

SMALL = """\
base: tiny.yaml
out: out
matrix:
  render.style: [wireframe, shaded]
  actors[name=bob].position: [[0.5, 0], [0, 1]]
"""


def test_resume_renders_only_incomplete_or_changed_variants(tmp_path):
    path = _files(tmp_path, SMALL + "include:\n  - {render.format: mp4}\n")
    batch = load_variants(path)
    first = run_batch(batch, workers=1)
    assert first.ok and set(_statuses(first).values()) == {"done"}
    names = [v.name for v in batch.variants]
    folder = batch.out / names[1]
    assert len(list(folder.glob("frame_*.png"))) == 10 and (folder / "track.npz").is_file()
    assert (batch.out / names[4] / f"{names[4]}.mp4").is_file()
    marker = json.loads((folder / ".complete.json").read_text())
    assert marker["frames"] == 10 and marker["overrides"]["render.style"] == "wireframe"
    # an interrupted re-render: no marker, a truncated track, a frame missing
    (folder / ".complete.json").unlink()
    (folder / "track.npz").write_bytes(b"PK\x03\x04 partial")
    (folder / "frame_00007.png").unlink()
    # and a marker that lies about an output (its size changed) does not count either
    (batch.out / names[2] / "track.npz").write_bytes(b"truncated")
    again = run_batch(load_variants(path), workers=1)
    assert _statuses(again) == {n: ("done" if n in names[1:3] else "skipped") for n in names}
    assert read_track(folder / "track.npz")["frames"].tolist() == list(range(10))
    assert len(list(folder.glob("frame_*.png"))) == 10
    # an edited variant (same name, other overrides) renders again
    path.write_text(SMALL.replace("[0, 1]]", "[0, 1]]\nrandom:\n  fps: {integers: [8, 9]}"))
    changed = run_batch(load_variants(path), workers=1)
    assert set(_statuses(changed).values()) == {"done"} and len(changed.results) == 4


def test_killed_batch_resumes_and_skips_completed(tmp_path, capsys):
    text = (
        "base: tiny.yaml\nout: out\nmatrix:\n  render.style: [wireframe, shaded]\n"
        "  actors[name=bob].position: [[0, 0], [0, 1], [1, 0], [1, 1]]\n"
    )
    path = _files(tmp_path, text, length=40)
    out = tmp_path / "out"
    proc = subprocess.Popen(
        [sys.executable, "-m", "bas.cli.batch", str(path), "--workers", "2"],
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 90
        while not list(out.glob("*/.complete.json")):
            assert proc.poll() is None, proc.stderr.read().decode()
            assert time.monotonic() < deadline, "no variant completed in 90 s"
            time.sleep(0.02)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)  # the batch and its workers: its own session
        proc.wait(timeout=30)
    complete = {p.parent.name for p in out.glob("*/.complete.json")}
    assert 0 < len(complete) < 8
    assert batch_main([str(path), "--workers", "1"]) == 0
    table = capsys.readouterr().out
    rows = {line.split()[0]: line.split()[1] for line in table.splitlines()[1:9]}
    assert len(rows) == 8 and all(rows[n] == "skipped" for n in complete)
    assert all(s == "done" for n, s in rows.items() if n not in complete)
    assert len(list(out.glob("*/.complete.json"))) == 8
    assert "8 variants: " in table and " 0 failed" in table
    assert not list(out.glob(".*.partial"))  # the killed workers' half-written frames: gone


def _render_or_die(job):
    """A job function for a pool: the variant with bob at (-1, 0) kills its worker."""
    import os

    from bas.batch.run import run_variant

    if "position--1x" in job.name:
        os._exit(3)  # as a segfault or the OOM killer would: no result, the pool breaks
    return run_variant(job)


def test_a_worker_that_dies_loses_only_its_own_variant(tmp_path):
    # one variant kills its worker: the jobs lost with that pool are run again (together, then
    # the ones lost again each alone), so the others are rendered and only the killer is
    # reported failed
    from bas.batch._pool import run_pool
    from bas.batch.run import jobs_for

    path = _files(
        tmp_path,
        "base: tiny.yaml\nout: out\nmatrix:\n"
        "  actors[name=bob].position: [[0, 0], [-1, 0], [1, 0], [0, 1]]\n",
    )
    batch = load_variants(path)
    jobs = jobs_for(batch)
    got = []
    run_pool(jobs, 2, None, got.append, run=_render_or_die)
    status = {r.name: r.status for r in got}
    assert sorted(status) == sorted(j.name for j in jobs)
    killer = [n for n in status if "position--1x" in n]
    assert len(killer) == 1 and status[killer[0]] == "failed"
    assert all(st == "done" for n, st in status.items() if n not in killer)
    assert "worker process died" in next(r.error for r in got if r.name == killer[0])
    # the variants rendered again say so (in report.json and the table): a crash stays in view
    from bas.batch.run import RERUN_NOTE, BatchReport

    by_name = {r.name: r for r in got}
    rerun = [n for n in status if n not in killer and by_name[n].note == RERUN_NOTE]
    assert rerun  # the pool of two lost at least the killer's neighbour's variant or its queue
    assert all(by_name[n].note in ("", RERUN_NOTE) for n in status)
    table = format_table(BatchReport("b", tmp_path, got, 1.0))
    assert f"({RERUN_NOTE})" in next(line for line in table.splitlines() if rerun[0] in line)


def test_an_error_of_the_result_callback_is_not_the_variants(tmp_path):
    # a variant that rendered is not reported failed because the caller's callback raised:
    # the callback's error propagates
    from bas.batch._pool import run_pool
    from bas.batch.run import jobs_for

    path = _files(
        tmp_path, "base: tiny.yaml\nout: out\nmatrix:\n  actors[name=bob].position: [[0, 0]]\n"
    )
    got = []

    def on_result(result):
        got.append(result)
        if len(got) == 1:
            raise KeyError("the caller's own bug")

    with pytest.raises(KeyError, match="the caller's own bug"):
        run_pool(jobs_for(load_variants(path)), 1, None, on_result)
    assert [r.status for r in got] == ["done"]


def test_invalid_variant_fails_alone(tmp_path, capsys):
    text = (
        "base: tiny.yaml\nout: out\nmatrix:\n  render.size:\n    - [64, 48]\n"
        "    - [-64, 48]\n  render.style: [wireframe]\ninclude:\n"
        "  - {render.camera: nosuch}\n"
    )
    path = _files(tmp_path, text)
    assert batch_main([str(path), "--workers", "1"]) == 1
    out = capsys.readouterr().out
    lines = out.splitlines()
    assert lines[0].split() == ["variant", "status", "frames", "seconds", "error"]
    good, neg, cam = lines[1:4]
    assert good.split()[1:3] == ["done", "10"]
    assert neg.split()[1:3] == ["failed", "-"]
    assert f"{path}:6:7: " in neg and "greater than 0" in neg
    assert cam.split()[1] == "failed" and f"{path}:9:21: unknown camera 'nosuch'" in cam
    assert "1 done, 0 skipped, 2 failed" in out
    report = json.loads((tmp_path / "out" / "report.json").read_text())
    assert [r["status"] for r in report["results"]] == ["done", "failed", "failed"]
    assert not (tmp_path / "out" / report["results"][1]["name"] / ".complete.json").exists()


def test_unexpected_error_keeps_its_traceback(tmp_path, monkeypatch):
    import bas.pipeline

    def boom(*a, **k):
        raise RuntimeError("renderer exploded")

    monkeypatch.setattr(bas.pipeline, "render_scene", boom)
    batch = load_variants(_files(tmp_path, "base: tiny.yaml\nout: out\n"))
    report = run_batch(batch, workers=1)
    (r,) = report.results
    assert r.status == "failed" and r.error == "RuntimeError: renderer exploded"
    assert "Traceback" in r.traceback and "boom" in r.traceback
    assert "renderer exploded" in format_table(report).split("\n\n", 1)[1]


# -- Dask against the local pool ---------------------------------------------------------------


def _zip_members(path: Path) -> list[tuple]:
    with zipfile.ZipFile(path) as z:
        return [(i.filename, i.CRC, i.file_size, z.read(i.filename)) for i in z.infolist()]


def test_dask_cluster_gives_the_same_outputs_as_the_local_pool(tmp_path):
    distributed = pytest.importorskip("dask.distributed")
    path = _files(tmp_path, SMALL)
    pool = run_batch(load_variants(path, out=tmp_path / "pool"), workers=2)
    assert pool.ok and pool.workers == "2 workers"
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        dask = run_batch(
            load_variants(path, out=tmp_path / "dask"), scheduler=cluster.scheduler_address
        )
    assert dask.ok and [r.status for r in dask.results] == ["done"] * 4
    for v in load_variants(path).variants:
        a, b = tmp_path / "pool" / v.name, tmp_path / "dask" / v.name
        ta, tb = read_track(a / "track.npz"), read_track(b / "track.npz")
        assert ta.keys() == tb.keys()
        for k in ta:
            nan = ta[k].dtype.kind == "f"
            assert ta[k].dtype == tb[k].dtype and np.array_equal(ta[k], tb[k], equal_nan=nan), k
        assert _zip_members(a / "track.npz") == _zip_members(b / "track.npz")
        assert (a / "track.npz").read_bytes() == (b / "track.npz").read_bytes()  # byte for byte
        frames = sorted(p.name for p in a.glob("frame_*.png"))
        assert len(frames) == 10
        assert all((a / f).read_bytes() == (b / f).read_bytes() for f in frames)


def test_dask_worker_with_two_threads_shares_its_gl_context(tmp_path):
    # An EGL context is current to one thread at a time: jobs on a worker's other threads must
    # still render (run_variant hands the context back after each job off the main thread).
    distributed = pytest.importorskip("dask.distributed")
    path = _files(tmp_path, SMALL)
    with distributed.LocalCluster(
        n_workers=1, threads_per_worker=2, processes=True, host="127.0.0.1", dashboard_address=None
    ) as cluster:
        report = run_batch(load_variants(path), scheduler=cluster.scheduler_address)
    assert [r.status for r in report.results] == ["done"] * 4, format_table(report)


# -- simulate once, render many ----------------------------------------------------------------

DRAWN = """\
base: tiny.yaml
render: {format: png}
matrix:
  render.style: [wireframe, shaded]
  render.camera: [front, top]
  actors[name=bob].colour: [[0.9, 0.3, 0.2], [0.123456789, 0.5, 0.5]]
  render.antialias: [0, 4]
include:
  - {"actors[name=bob].position": [1, -1.5]}
"""


def _outputs(folder: Path) -> dict[str, bytes]:
    return {
        str(p.relative_to(folder)): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and p.name not in (".complete.json", "report.json")
    }


def test_grouped_batch_simulates_once_and_gives_the_same_bytes_as_each_alone(tmp_path):
    path = _files(tmp_path, DRAWN)
    grouped = run_batch(load_variants(path, out=tmp_path / "grouped"), workers=1)
    alone = run_batch(load_variants(path, out=tmp_path / "alone"), workers=1, group=False)
    assert grouped.ok and alone.ok and grouped.count("done") == 17
    # 16 variants differ only in how they are drawn: one simulation; the moved bob: another
    assert grouped.simulations == 2 and alone.simulations == 17
    a, b = _outputs(tmp_path / "grouped"), _outputs(tmp_path / "alone")
    assert a.keys() == b.keys() and len(a) == 17 * 11  # 10 frames and the track each
    assert [k for k in a if a[k] != b[k]] == []  # byte for byte
    # the colours did reach the pictures: bob's two colours give different frames
    v = sorted({k.split("/")[0] for k in a})
    assert a[f"{v[0]}/frame_00005.png"] != a[f"{v[2]}/frame_00005.png"]
    assert not (tmp_path / "grouped" / ".simulations").exists()  # removed when done


def test_simulation_key_ignores_how_a_scene_is_drawn_only(tmp_path):
    from bas.batch import simulation_key

    path = _files(tmp_path, DRAWN)
    batch = load_variants(path)
    keys = {}
    for v in batch.variants:
        scene, _ = variant_scene(
            batch.base, batch.base_text, batch.file, batch.defaults + v.overrides
        )
        keys[v.name] = simulation_key(scene)
    assert len(set(keys.values())) == 2
    moved = [n for n in keys if "position" in n]
    assert len(moved) == 1 and list(keys.values()).count(keys[moved[0]]) == 1
