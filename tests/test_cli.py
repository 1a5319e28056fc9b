"""bas-render and bas-session as a user runs them: separate processes, real files."""

import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import imageio_ffmpeg
import numpy as np
import pytest
from PIL import Image

from bas.cli.render import main as render_main

SCENE = """\
name: tiny
fps: 10
length: {length}
render: {{size: [64, 48]}}
floor: {{size: [4, 4]}}
actors:
  - {{name: ann}}
cameras:
  - {{name: front, eye: [4, 1.5, 0], target: [0, 0.9, 0]}}
timeline:
  - {{at: 0, actor: ann, skill: wave}}
"""


def _scene(tmp_path, length=12, text=None):
    p = tmp_path / "tiny.yaml"
    p.write_text(text or SCENE.format(length=length))
    return p


def _cli(*args, **kw):
    return subprocess.run(
        [sys.executable, "-m", "bas.cli.render", *map(str, args)],
        capture_output=True,
        text=True,
        timeout=120,
        **kw,
    )


def test_png_sequence_and_frames_slice(tmp_path):
    scene = _scene(tmp_path)
    out = tmp_path / "frames"
    assert (
        render_main(
            [str(scene), "-o", str(out), "--frames", "2:7", "--track", str(tmp_path / "t.npz")]
        )
        == 0
    )
    files = sorted(p.name for p in out.iterdir())
    assert files == [f"frame_{i:05d}.png" for i in range(2, 7)]  # named by the scene frame
    assert Image.open(out / files[0]).size == (64, 48)
    z = np.load(tmp_path / "t.npz")
    assert list(z["frames"]) == [2, 3, 4, 5, 6]


def test_antialias_from_the_scene_and_the_command_line(tmp_path):
    """render.antialias in the file is the default; --antialias overrides it; the frames at 0
    samples are the same picture as the file's 0, and differ from 4."""
    text = SCENE.format(length=3).replace("size: [64, 48]", "size: [64, 48], antialias: 0")
    scene = _scene(tmp_path, text=text)
    for name, extra in (
        ("file0", []),
        ("cli4", ["--antialias", "4"]),
        ("cli0", ["--antialias", "0"]),
    ):
        assert render_main([str(scene), "-o", str(tmp_path / name), "--frames", "2:3", *extra]) == 0
    frame = {n: (tmp_path / n / "frame_00002.png").read_bytes() for n in ("file0", "cli4", "cli0")}
    assert frame["file0"] == frame["cli0"] != frame["cli4"]


def test_no_render_says_what_it_did(tmp_path, capsys):
    scene = _scene(tmp_path)
    out = tmp_path / "frames"
    track = tmp_path / "t.npz"
    assert render_main([str(scene), "-o", str(out), "--no-render", "--track", str(track)]) == 0
    said = capsys.readouterr().out
    assert said.startswith("simulated 12 frames in ") and "nothing drawn" in said, said
    assert "rendered" not in said and str(track) in said
    assert track.is_file() and not out.exists()
    assert render_main([str(scene), "-o", str(out), "--no-render"]) == 0
    said = capsys.readouterr().out
    assert "nothing drawn or written" in said and "rendered" not in said, said
    assert not out.exists()


def test_mp4_has_frame_count_and_fps(tmp_path):
    scene = _scene(tmp_path, length=15)
    r = _cli(scene, "--format", "mp4", "-o", tmp_path / "o", "--style", "shaded")
    assert r.returncode == 0, r.stderr
    assert "rendered 15 frames" in r.stdout and "tiny.mp4" in r.stdout
    nframes, secs = imageio_ffmpeg.count_frames_and_secs(str(tmp_path / "o" / "tiny.mp4"))
    assert nframes == 15 and secs == pytest.approx(1.5, abs=0.11)
    reader = imageio_ffmpeg.read_frames(str(tmp_path / "o" / "tiny.mp4"))
    meta = next(reader)
    assert meta["fps"] == 10 and tuple(meta["size"]) == (64, 48)
    reader.close()


def test_invalid_scene_exits_2_and_leaves_output_untouched(tmp_path):
    scene = _scene(tmp_path, text=SCENE.format(length=5).replace("skill: wave", "skill: wav"))
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("mine")
    before = sorted(tmp_path.rglob("*"))
    r = _cli(scene, "-o", out, "--track", tmp_path / "t.npz")
    assert r.returncode == 2
    assert f"{scene}:11:" in r.stderr and "unknown skill 'wav'" in r.stderr
    assert "Traceback" not in r.stderr
    assert sorted(tmp_path.rglob("*")) == before and (out / "keep.txt").read_text() == "mine"


def test_check_and_bad_arguments(tmp_path):
    scene = _scene(tmp_path)
    r = _cli("--check", scene)
    assert r.returncode == 0 and "ok" in r.stdout
    r = _cli(scene, "--size", "big")
    assert r.returncode == 2 and "WIDTHxHEIGHT" in r.stderr
    r = _cli(scene, "--camera", "nope", "-o", tmp_path / "x")
    assert r.returncode == 2 and "no such camera" in r.stderr and not (tmp_path / "x").exists()
    r = _cli("--help")
    assert r.returncode == 0 and "A:B" in r.stdout and "examples:" in r.stdout


def _signal_midway(tmp_path, fmt: str, sig) -> tuple[subprocess.Popen, Path, bytes]:
    """Start bas-render on a very long scene, send ``sig`` once frames are being written;
    returns (the finished process, its output folder, its stderr)."""
    scene = _scene(tmp_path, length=100000)
    out = tmp_path / "o"
    proc = subprocess.Popen(
        [sys.executable, "-m", "bas.cli.render", str(scene), "-o", str(out), "--format", fmt],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.time() + 60
        while time.time() < deadline:  # wait until frames are being written
            partial = [p for p in tmp_path.rglob("*partial*")]
            if partial and (fmt == "mp4" or any(Path(partial[0]).glob("*.png"))):
                break
            time.sleep(0.2)
        else:
            pytest.fail("the render never started writing")
        time.sleep(0.5)
        proc.send_signal(sig)
        _, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
    return proc, out, err


@pytest.mark.parametrize("fmt", ["png", "mp4"])
def test_killed_render_leaves_no_complete_looking_output(tmp_path, fmt):
    _, out, _ = _signal_midway(tmp_path, fmt, signal.SIGKILL)
    # nothing under the final names: only hidden partial files remain
    assert not out.exists() or not any(p for p in out.iterdir() if not p.name.startswith("."))
    assert not (out / "tiny.mp4").exists()


@pytest.mark.parametrize("fmt", ["png", "mp4"])
def test_interrupted_render_says_so_and_leaves_nothing(tmp_path, fmt):
    # Ctrl-C: exit status 130, one line, no traceback, no partial output, no ffmpeg left
    proc, out, err = _signal_midway(tmp_path, fmt, signal.SIGINT)
    assert proc.returncode == 130, err
    assert "bas-render: interrupted; nothing written" in err.decode()
    assert "Traceback" not in err.decode()
    assert not out.exists() or list(out.iterdir()) == []
    # ffmpeg was killed with the render, not left writing
    left = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            if str(out).encode() in cmdline.read_bytes():
                left.append(cmdline.parent.name)
        except OSError:  # the process has gone meanwhile
            pass
    assert left == []


def test_session_over_a_pipe():
    commands = textwrap.dedent("""\
        init fps=25
        create actor ann x=1 z=2
        create prop t table x=3 z=2 size=1,0.75,1
        skill ann nod process=7
        skill ann nosuch
        advance 11
        advance 2
        where ann
        near ann t 2
        finish
        """)
    r = subprocess.run(
        [sys.executable, "-m", "bas.cli.session"],
        input=commands,
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[:4] == ["ok 25", "ok", "ok", "ok process 7 end 12"]
    assert lines[4].startswith("error unknown skill 'nosuch'")
    assert lines[5] == "ok 11"  # now: the frame the next advance computes
    assert lines[6:8] == ["callback 7 ann nod 12 ok", "ok 13"]  # events, then the final line
    assert lines[8] == "ok 1.0000 2.0000 0.00"
    assert lines[9] == "ok yes" and lines[10] == "ok 13"  # frames computed


def test_session_drives_frame_by_frame_interactively():
    proc = subprocess.Popen(
        [sys.executable, "-m", "bas.cli.session"],
        stdin=subprocess.PIPE,
        stdout=subprocess.PIPE,
        text=True,
        bufsize=1,
    )

    def ask(line):
        """Send a line; its reply's lines up to and with the final ok/error line."""
        proc.stdin.write(line + "\n")
        proc.stdin.flush()
        lines = [proc.stdout.readline().strip()]
        while lines[-1].split(" ", 1)[0] not in ("ok", "error"):
            lines.append(proc.stdout.readline().strip())
        return lines if len(lines) > 1 else lines[0]

    try:
        assert ask("init") == "ok 25"
        assert ask("create actor bob") == "ok"
        assert ask("skill bob bend_dof head Y 30 3").startswith("ok process")
        replies = [ask("advance") for _ in range(3)]
        assert replies == ["ok 1", "ok 2", "ok 3"]
        assert ask("advance") == ["callback 1 bob bend_dof 3 ok", "ok 4"]
        assert ask("frame") == "ok 4"
        assert ask("finish") == "ok 4"
    finally:
        proc.stdin.close()
        proc.wait(timeout=30)
