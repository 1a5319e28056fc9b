"""Hostile input and a hostile machine (issue 23): the minimised crashers of the fuzzing as
regression cases, each with the located error it must give; the limits; the machine's
failures as one line with exit status 3 and nothing left behind."""

import io
import os
import stat
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from bas import limits
from bas.cli.render import main as render_main
from bas.cli.session import _lines
from bas.cli.session import main as session_main
from bas.defaults import default_world
from bas.errors import LocatedError
from bas.figures import builtin_figure
from bas.interface import Interface
from bas.scene import SceneError, Session, load_scene
from bas.skills import SkillLibrary, SkillSyntaxError
from bas.textfile import read_text

ROOT = Path(__file__).resolve().parents[1]
BASE = "name: t\nlength: 20\nactors: [{name: ann}]\n"
ALIAS_BOMB = "length: 1\na: &a [1,1,1,1,1,1,1,1,1]\n" + "".join(
    f"{c}: &{c} [{', '.join(['*' + p] * 9)}]\n" for p, c in zip("abcdefgh", "bcdefghi")
)

# (scene file text or bytes, line, col, a fragment of the message): each was a traceback, a
# hang or a memory blow-up before (issue 23's classes), or a run failure --check missed
SCENES = [
    ("length: 1\n\0", 2, 1, "control character NUL"),
    (b"length: 1\nname: caf\xe9\n", 2, 10, "byte 0xe9 is not UTF-8"),
    ("length: 1\n".encode("utf-16"), 1, 1, "the file is UTF-16"),
    ("fps: !!float abc\nlength: 1\n", 1, 6, "tags are not allowed (!!float)"),
    ("length: 1\nname: !!bool parallel\n", 2, 7, "tags are not allowed (!!bool)"),
    ("length: 1\nname: !!timestamp x\n", 2, 7, "tags are not allowed"),
    ("length: 1\nname: !x y\n", 2, 7, "tags are not allowed (!x)"),
    ("length: 1\nfps: " + "9" * 5000 + "\n", 2, 6, "more than 30 digits"),
    ("length: 1\nskills: &a [*a]\n", 2, 9, "contains it"),
    ("length: 1\nx: " + "[" * 200 + "\n", 2, 67, "nested more than 64 levels"),
    (ALIAS_BOMB, 7, 4, "expands to more than 200,000 values"),
    ("fps: 99999999999999999999\nlength: 1\n", 1, 6, "less than or equal to 1000"),
    ("length: 10000000000000000000000\n", 1, 9, "less than or equal to 1000000"),
    ("length: 1\nfloor: {size: [.inf, .inf]}\n", 2, 16, "finite number"),
    ("length: 1\nprops: [{name: b, kind: box, size: [1e308, 1, 1]}]\n", 2, 37, "less than"),
    (BASE.replace("ann}", "ann, position: [.nan, 0]}"), 3, 33, "finite number"),
    (BASE.replace("ann}", "ann, facing: .inf}"), 3, 30, "finite number"),
    (
        BASE
        + "timeline: [{at: 0, actor: ann, bend: {limb: head, axis: Y, angle: abc, frames: 5}}]",
        4,
        12,
        "bend angle must be a number",
    ),
    (BASE + "timeline: [{at: 0, command: frobnicate}]", 4, 29, "unknown command 'frobnicate'"),
    (BASE + "timeline: [{at: 0, command: finish}]", 4, 29, "'finish' cannot be a timeline"),
    (
        BASE + "timeline: [{at: 1, command: 'advance 1000000000'}]",
        4,
        29,
        "'advance' cannot be a timeline",
    ),
    (
        BASE + "timeline: [{at: 0, command: 'skill ann wave; skill ann nod_times times=abc'}]",
        4,
        29,
        "expects int, got 'abc' (command: skill ann nod_times times=abc)",
    ),
    (BASE + "timeline: [{at: 0, command: 'skill bob wave'}]", 4, 29, "no actor 'bob'"),
    (BASE + "timeline: [{at: 0, command: 'bnd ann head Y 5 5'}]", 4, 29, "did you mean bend?"),
    (  # a raw bend is checked against its actor's own figure, created in the same entry
        BASE + "timeline: [{at: 0, command: 'create actor s figure=stick; bend s head Y 5 5'}]",
        4,
        29,
        "figure 'stick' has no limb 'head' (command: bend s head Y 5 5)",
    ),
    (BASE + "timeline: [{at: 0, command: 'create actor b x=nan'}]", 4, 29, "x: expected a finite"),
    (
        BASE + "timeline: [{at: 0, actor: ann, skill: nod_times, params: {times: 1000000000}}]",
        4,
        58,
        "must be within ±10,000",
    ),
    (BASE + "skills: [missing]\n", 4, 10, "the skill folder"),
    (
        BASE + "timeline:\n  - {at: 0, create_prop: {name: b, kind: box}}\n"
        "  - {at: 1, create_prop: {name: g, kind: glass, on: b}}\n",
        6,
        53,
        "stands on a prop of 'props'",
    ),
    (BASE + "views: /dev/zero\n", 1, 1, "not a regular file"),
    # protocol's verbs in a raw timeline command: load reads a file mid-run, a session's
    # camera is not the scene's (the renderer draws through 'cameras:'); names are checked
    (BASE + "timeline: [{at: 0, command: 'load my.skill'}]", 4, 29, "come from its 'skills:'"),
    (
        BASE + "timeline: [{at: 0, command: 'create camera c eye=1,2,3'}]",
        4,
        29,
        "'create camera' cannot be a timeline command",
    ),
    (BASE + "timeline: [{at: 0, command: 'holding bob'}]", 4, 29, "no actor 'bob' exists"),
    (BASE + "timeline: [{at: 0, command: 'process bob 1'}]", 4, 29, "no actor 'bob' exists"),
    (BASE + "timeline: [{at: 0, command: 'prop cup'}]", 4, 29, "nothing named 'cup' exists"),
    (
        BASE + "timeline: [{at: 0, command: 'create prop g glass on=shelf'}]",
        4,
        29,
        "on=shelf: no prop 'shelf' exists at frame 0",
    ),
    (BASE + "timeline: [{at: 0, command: 'advance 1e5'}]", 4, 29, "'advance' cannot be"),
    ("length: 1\nrender: {size: [100000, 100000]}\n", 2, 16, "at most 67,108,864 pixels"),
]


def _write(tmp_path, content, name="scene.yaml") -> Path:
    p = tmp_path / name
    p.write_bytes(content if isinstance(content, bytes) else content.encode("utf-8"))
    return p


@pytest.mark.parametrize("content, line, col, fragment", SCENES)
def test_each_crasher_is_a_located_error(tmp_path, content, line, col, fragment):
    path = _write(tmp_path, content)
    with pytest.raises(SceneError) as e:
        load_scene(path)
    where = str(path) if "views:" not in str(content) else "/dev/zero"
    assert (e.value.file, e.value.line, e.value.col) == (where, line, col), str(e.value)
    assert fragment in e.value.message, str(e.value)


def test_a_raw_command_may_change_the_world_and_query_it_with_protocols_verbs(tmp_path):
    text = BASE + (
        "timeline:\n"
        "  - {at: 0, command: 'create prop c counter x=2; create prop g glass x=1.8 on=c'}\n"
        "  - {at: 1, command: 'actors; props; version; frame; holding ann; prop g; where g'}\n"
    )
    scene = load_scene(_write(tmp_path, text))
    states = list(Session(scene).frames())
    assert set(states[0].props) == {"c", "g"}
    # on=c: the glass stands on the counter's top (DEFAULT_PROP_SIZE's counter, 1.05 m)
    assert states[-1].props["g"].prop2world[1, 3] == pytest.approx(1.05)


def test_a_bom_and_a_long_after_chain_load(tmp_path):
    text = "\ufeff" + BASE + "timeline:\n  - {at: 0, id: e0, actor: ann, skill: wave}\n"
    text += "".join(
        f"  - {{after: e{i - 1}, id: e{i}, actor: ann, skill: wave}}\n" for i in range(1, 999)
    )
    scene = load_scene(_write(tmp_path, text.replace("length: 20", "length: 100000")))
    assert len(scene.spec.timeline) == 999


def test_what_is_not_a_regular_file_is_refused_without_reading_it(tmp_path):
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)  # no writer: opening it normally would wait for ever
    big = _write(tmp_path, "length: 1\n" + "#" * limits.MAX_FILE_BYTES, "big.yaml")
    for path, fragment in (
        (Path("/dev/zero"), "not a regular file"),
        (tmp_path, "it is a folder"),
        (fifo, "not a regular file"),
        (tmp_path / "absent.yaml", "No such file"),
        (big, f"bas reads files of at most {limits.MAX_FILE_BYTES:,} bytes"),
    ):
        with pytest.raises(SceneError) as e:
            load_scene(path)
        assert (e.value.line, e.value.col) == (1, 1) and fragment in str(e.value)


def test_read_text_drops_a_bom_and_allows_tabs_and_crlf(tmp_path):
    p = _write(tmp_path, b"\xef\xbb\xbfa:\tb\r\nc: d\n", "x.txt")
    assert read_text(p) == "a:\tb\r\nc: d\n"
    with pytest.raises(LocatedError, match=r"x.txt:2:3: control character ESC"):
        read_text(_write(tmp_path, b"ok\nab\x1b\n", "x.txt"))


# (skill file bytes, line, col, fragment)
SKILLS = [
    (b"# caf\xe9\n", 1, 6, "not UTF-8"),
    (b"INSTRUCTION x\n  MOVE 0\n    BEND head Y 1\x00 5\nEND\n", 3, 18, "NUL"),
    (b"INSTRUCTION walk_to\n  MOVE 0\n    BEND head Y 10 5\nEND\n", 1, 1, "procedural skill"),
    (b"INSTRUCTION x\n  MOVE 99999999999999999999999\nEND\n", 2, 8, "at most 1,000,000"),
    (b"INSTRUCTION x\n  MOVE 0\n    BEND head Y 1e300 5\nEND\n", 3, 17, "within"),
    (b"INSTRUCTION x\n  MOVE 0\n    BEND head Y 10 " + b"9" * 5000 + b"\nEND\n", 3, 20, "at most"),
]


@pytest.mark.parametrize("content, line, col, fragment", SKILLS)
def test_each_skill_crasher_is_a_located_error(tmp_path, content, line, col, fragment):
    path = _write(tmp_path, content, "x.skill")
    with pytest.raises(SkillSyntaxError) as e:
        SkillLibrary(builtin_figure("human")).load_file(path)
    assert (e.value.line, e.value.col) == (line, col), str(e.value)
    assert fragment in e.value.message


def test_a_skill_file_with_a_bom_loads_like_one_without(tmp_path):
    text = b"INSTRUCTION nodx\n  MOVE 0\n    BEND head Z -10 3\nEND\n"
    lib = SkillLibrary(builtin_figure("human"))
    assert lib.load_file(_write(tmp_path, b"\xef\xbb\xbf" + text, "a.skill")) == ["nodx"]


def test_a_scene_skill_folder_that_shadows_a_procedure_is_an_error(tmp_path):
    (tmp_path / "mine").mkdir()
    _write(
        tmp_path / "mine", "INSTRUCTION walk_to\n  MOVE 0\n    BEND head Y 5 2\nEND\n", "w.skill"
    )
    with pytest.raises(SceneError) as e:
        load_scene(_write(tmp_path, BASE + "skills: [mine]\n"))
    assert e.value.file.endswith("w.skill") and e.value.line == 1
    assert "procedural skill" in e.value.message


@pytest.mark.parametrize(
    "line, fragment",
    [
        ("advance " + "9" * 30, "N: at most 10,000"),
        ("advance 1000000000", "N: at most 10,000 (bas's limit), got 1,000,000,000"),
        ("advance -1", "N: expected an integer >= 0, got -1"),
        ("create actor a x=nan", "x: expected a finite number, got 'nan'"),
        ("create actor a facing=inf", "facing: expected a finite number"),
        ("create prop p box size=1,1,1e400", "size: expected a finite number"),
        ("skill ann nod_times times=1000000000", "must be within ±10,000"),
        ("bend ann head Y nan 5", "DEGREES: expected a finite number"),
        ("who 0 0 1e308 1", "within ±1e+06"),
        ("x" * (limits.MAX_LINE + 1), "at most 8,192"),
    ],
)
def test_session_numbers_are_finite_and_bounded(line, fragment):
    interface = Interface(default_world)
    assert interface.execute("init").ok and interface.execute("create actor ann").ok
    reply = interface.execute(line)
    assert not reply.ok and fragment in reply.error, reply.error
    assert interface.world.time == 0  # nothing ran


def test_session_init_fps_is_bounded():
    interface = Interface(default_world)
    for line in ("init fps=0", "init fps=99999999", "init fps=nan"):
        assert not interface.execute(line).ok


def test_a_long_session_line_is_read_through_in_pieces_and_answered():
    long = b"advance " + b"1" * 1_000_000
    stdin = io.BytesIO(b"init\n" + long + b"\nwhere\n\xff\nfinish\n")
    got = [(line, why) for line, why in _lines(stdin)]
    assert got[0] == ("init\n", "")
    assert got[1] == (None, "the line is over 8,192 characters")
    assert got[2] == ("where\n", "")
    assert got[3] == (None, "byte 0xff at column 1 is not UTF-8")
    out = io.StringIO()
    stdin.seek(0)
    assert session_main([], stdin=io.TextIOWrapper(stdin), stdout=out) == 0
    assert out.getvalue().splitlines()[:2] == ["ok 25", "error the line is over 8,192 characters"]


def test_limits_documented_in_the_scene_format():
    doc = (ROOT / "docs" / "scene-format.md").read_text(encoding="utf-8")
    for name in limits.__all__:
        if name.startswith("MAX_"):
            assert f"`{name}`" in doc, name


# -- the machine -----------------------------------------------------------------------------

TINY = textwrap.dedent(
    """\
    name: tiny
    fps: 10
    length: 4
    render: {size: [64, 48]}
    floor: {size: [4, 4]}
    actors: [{name: ann}]
    cameras: [{name: front, eye: [4, 1.5, 0], target: [0, 0.9, 0]}]
    """
)


def _mount(where: Path, options: str) -> None:
    where.mkdir()
    proc = subprocess.run(
        ["mount", "-t", "tmpfs", "-o", options, "tmpfs", str(where)], capture_output=True
    )
    if proc.returncode != 0:
        pytest.skip(f"cannot mount a tmpfs here (needs root): {proc.stderr.decode().strip()}")


def _umount(where: Path) -> None:
    subprocess.run(["umount", str(where)], check=True)


@pytest.mark.parametrize(
    "options, why",
    [("size=8k", "No space left on device"), ("size=64k,ro", "Read-only file system")],
)
def test_a_render_on_a_full_or_read_only_disk_is_one_line_and_leaves_nothing(
    tmp_path, capsys, options, why
):
    scene = _write(tmp_path, TINY)
    disk = tmp_path / "disk"
    _mount(disk, options)
    try:
        out = disk / "out" / "tiny"
        status = render_main([str(scene), "-o", str(out), "--track", str(disk / "t.npz")])
        err = capsys.readouterr().err
        assert status == 3
        assert err == f"bas-render: cannot write {out}: {why}\n"
        assert list(disk.iterdir()) == []  # not even the out/ folder
    finally:
        _umount(disk)


def test_output_folders_get_the_users_umask(tmp_path):
    scene = _write(tmp_path, TINY)
    old = os.umask(0o022)
    try:
        assert render_main([str(scene), "-o", str(tmp_path / "a" / "png")]) == 0
    finally:
        os.umask(old)
    for p in (tmp_path / "a", tmp_path / "a" / "png"):
        assert stat.S_IMODE(p.stat().st_mode) == 0o755, p
    assert stat.S_IMODE((tmp_path / "a" / "png" / "frame_00001.png").stat().st_mode) == 0o644


def test_a_bad_platform_is_one_line_and_status_3(tmp_path):
    scene = _write(tmp_path, TINY)
    env = dict(os.environ, PYOPENGL_PLATFORM="nonsense")
    proc = subprocess.run(
        [sys.executable, "-m", "bas.cli.render", str(scene), "-o", str(tmp_path / "o")],
        capture_output=True,
        text=True,
        env=env,
    )
    assert proc.returncode == 3, proc.stderr
    assert proc.stderr.splitlines() == [
        "bas-render: $PYOPENGL_PLATFORM must be one of ('egl', 'osmesa') for headless "
        "rendering, got 'nonsense'"
    ]
    assert not (tmp_path / "o").exists()


def test_ctrl_c_during_the_imports_is_130_without_a_traceback(tmp_path):
    scene = _write(tmp_path, TINY)
    exe = Path(sys.executable).parent / "bas-render"
    if not exe.exists():
        pytest.skip("the bas-render console script is not installed beside this python")
    proc = subprocess.Popen(
        [str(exe), str(scene), "-o", str(tmp_path / "o")],
        stderr=subprocess.PIPE,
        stdout=subprocess.DEVNULL,
        text=True,
    )
    time.sleep(0.5)  # past the interpreter's start, inside bas's imports or the render
    proc.send_signal(2)
    err = proc.communicate(timeout=120)[1]
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert not (tmp_path / "o").exists()
    assert [p.name for p in tmp_path.iterdir()] == ["scene.yaml"]


def test_the_exit_statuses_are_in_each_programs_help(capsys):
    # in this process: the help is argparse's text of each main (test_cli.py and
    # test_protocol.py run the programs as processes)
    import importlib

    for prog in ("render", "session", "batch"):
        main = importlib.import_module(f"bas.cli.{prog}").main
        with pytest.raises(SystemExit) as exit_:
            main(["--help"])
        assert exit_.value.code == 0, prog
        out = capsys.readouterr().out
        assert "3 the machine failed" in " ".join(out.split()), prog
