"""Commands as data: the text parser and the scene timeline produce the same values, one
executor runs them, and errors a user can mend are the only ones that become replies."""

import io
import textwrap

import pytest

import bas.errors as errors
from bas import commands as cmd
from bas.cli.render import main as render_main
from bas.cli.session import main as session_main
from bas.defaults import default_world
from bas.interface import Interface
from bas.scene import SceneError, Session, load_scene


@pytest.fixture
def iface(human):
    i = Interface(lambda fps: default_world(fps, {"human": human}))
    assert i.run(cmd.Init(10)).line() == "ok 10"
    return i


@pytest.mark.parametrize(
    "line,value",
    [
        ("init fps=10", cmd.Init(10)),
        ("area bar 0 0 2 2.5", cmd.Area("bar", (0.0, 0.0, 2.0, 2.5))),
        (
            "create actor ann figure=stick x=1.5 z=-2 facing=90 colour=1,0,0",
            cmd.CreateActor("ann", "stick", (1.5, -2.0), 90.0, (1.0, 0.0, 0.0)),
        ),
        (
            "create prop t table size=1,0.75,1 x=2 height=0.5",
            cmd.CreateProp("t", "table", (1.0, 0.75, 1.0), None, (2.0, 0.0), 0.5),
        ),
        (
            "skill ann walk_to bar speed=1.2 process=7",
            cmd.Skill("ann", "walk_to", ("bar",), {"speed": "1.2"}, 7),
        ),
        ("bend ann r_arm X -30 10", cmd.Bend("ann", "r_arm", "X", -30.0, 10)),
        (
            "skill ann walk_to bar policy=replace",
            cmd.Skill("ann", "walk_to", ("bar",), {}, None, "replace"),
        ),
        (
            "bend ann r_arm X -30 10 process=4 policy=reject",
            cmd.Bend("ann", "r_arm", "X", -30.0, 10, 4, "reject"),
        ),
        ("cancel ann process=3", cmd.Cancel("ann", 3)),
        ("gesture ann r_arm_swing off", cmd.Gesture("ann", "r_arm_swing", False)),
        ("camera top", cmd.SwitchCamera("top")),
        ("advance 5", cmd.Advance(5)),
        ("advance", cmd.Advance(1)),
        ("near ann t 0.5", cmd.Near("ann", "t", 0.5)),
        ("who 0 1 2 3 margin=0.25", cmd.Who((0.0, 1.0), (2.0, 3.0), 0.25)),
        ("skills", cmd.Skills()),
        ("init fps=30 reset=yes", cmd.Init(30, True)),
        (
            "create prop g glass x=1 on=t",
            cmd.CreateProp("g", "glass", None, None, (1.0, 0.0), on="t"),
        ),
        (
            "create camera top eye=0,9,1 projection=parallel scale=3",
            cmd.CreateCamera("top", (0.0, 9.0, 1.0), projection="parallel", scale=3.0),
        ),
        ("version", cmd.Version()),
        ("frame", cmd.Frame()),
        ("load 'my skills/a.skill'", cmd.Load("my skills/a.skill")),
        ("prop glass", cmd.PropInfo("glass")),
        ("holding 'bob the 2nd'", cmd.Holding("bob the 2nd")),
        ("process ann 3", cmd.ProcessState("ann", 3)),
        ("actors", cmd.Actors()),
        ("props", cmd.Props()),
        ("areas", cmd.Areas()),
        ("cameras", cmd.Cameras()),
        ("params pick_up", cmd.Params("pick_up")),
        ("finish", cmd.Finish()),
    ],
)
def test_lines_read_into_values_and_back(line, value):
    assert cmd.parse_line(line) == value
    assert cmd.parse_line(cmd.format_command(value)) == value


def test_a_formatted_command_keeps_every_digit():
    c = cmd.CreateActor("ann", "human", (1.2345678901234567, -0.1), 12.3456789, (0.1, 0.2, 0.3))
    text = cmd.format_command(c)
    assert "x=1.2345678901234567" in text and "z=-0.1 " in text  # :g where exact
    assert cmd.parse_line(text) == c


def test_bad_words_are_command_errors_with_the_replies_message():
    with pytest.raises(errors.CommandError, match="N: expected an integer, got 'x'"):
        cmd.parse_line("advance x")
    with pytest.raises(errors.CommandError, match="colour: expected 3 numbers separated by"):
        cmd.parse_line("area a 0 0 1 1 colour=1,0")
    assert cmd.parse_line("   # a comment") is None


def test_a_value_and_its_line_run_alike(human):
    def run(step):
        i = Interface(lambda fps: default_world(fps, {"human": human}))
        for s in ("init fps=25", step[0], "skill ann wave", "advance 30"):
            r = i.execute(s) if isinstance(s, str) else i.run(s)
            assert r.ok, r.error
        return i.world.snapshot().actors["ann"].limb2world.copy()

    by_text = run(["create actor ann x=0.5 z=1 facing=30"])
    by_value = run([cmd.CreateActor("ann", None, (0.5, 1.0), 30.0)])
    assert (by_text == by_value).all()


def test_the_scene_places_actors_with_full_precision(tmp_path):
    p = tmp_path / "s.yaml"
    p.write_text(
        textwrap.dedent(
            """\
            fps: 25
            length: 2
            actors:
              - {name: ann, position: [1.23456789, -0.987654321], facing: 12.3456789}
            """
        )
    )
    session = Session(load_scene(p))
    x, z = session.world.cast.actor("ann").position()
    assert (x, z) == (1.23456789, -0.987654321)  # printing with :g kept 1.23457, -0.987654


def test_a_stick_actor_is_checked_against_the_stick(tmp_path):
    text = """\
        fps: 25
        length: 20
        actors:
          - {name: arm, figure: stick}
          - {name: ann}
        timeline:
          - {at: 0, actor: arm, bend: {limb: upper, axis: Z, angle: 40, frames: 10}}
          - {at: 0, actor: ann, bend: {limb: r_arm, axis: X, angle: -20, frames: 10}}
        """
    p = tmp_path / "s.yaml"
    p.write_text(textwrap.dedent(text))
    states = list(Session(load_scene(p)).frames())
    li = states[-1].actors["arm"].limbs.index("upper")
    assert states[-1].actors["arm"].angles[li, 2] == pytest.approx(40.0)
    p.write_text(textwrap.dedent(text).replace("limb: upper", "limb: r_arm"))
    with pytest.raises(SceneError, match="r_arm") as e:
        load_scene(p)
    assert e.value.line == 7 and "figure 'stick' has no limb 'r_arm'" in str(e.value)
    p.write_text(
        textwrap.dedent(text).replace(
            "bend: {limb: upper, axis: Z, angle: 40, frames: 10}", "skill: nod"
        )
    )
    with pytest.raises(SceneError, match="does not fit actor 'arm' of figure 'stick'"):
        load_scene(p)


def test_every_bas_error_has_one_root():
    for name in (
        "SceneError",
        "SkillSyntaxError",
        "FigureFileError",
        "CastError",
        "CommandError",
        "SkillError",
        "UnreachableGoal",
        "RenderBackendError",
        "FigureError",
    ):
        assert issubclass(getattr(errors, name), errors.BasError), name
    for name in ("SceneError", "SkillSyntaxError", "FigureFileError"):
        assert issubclass(getattr(errors, name), errors.LocatedError), name
    from bas.cast import CastError
    from bas.figure import FigureError
    from bas.render import RenderBackendError
    from bas.skills import SkillSyntaxError

    assert CastError is errors.CastError and FigureError is errors.FigureError
    assert RenderBackendError is errors.RenderBackendError
    assert SkillSyntaxError is errors.SkillSyntaxError


def test_a_figure_files_yaml_error_is_located(tmp_path):
    from bas.figures import load_figure

    p = tmp_path / "f.yaml"
    p.write_text("name: t\nlimbs: [\n  {name: a,\n")
    with pytest.raises(errors.FigureFileError) as e:
        load_figure(p)
    assert e.value.file == str(p) and e.value.line >= 3 and str(e.value).startswith(f"{p}:")


# -- a bug keeps its traceback -------------------------------------------------------------
def _bug(*args, **kwargs):
    raise ValueError("a bug, not the user's fault")


def test_an_internal_bug_is_not_an_error_reply(iface, monkeypatch):
    assert iface.execute("create actor ann").ok
    monkeypatch.setattr(type(iface.world.cast), "within", _bug)
    with pytest.raises(ValueError, match="a bug"):
        iface.execute("near ann ann 1")
    monkeypatch.setattr(type(iface.world), "step", lambda self: 1 / 0)
    with pytest.raises(ZeroDivisionError):
        iface.run(cmd.Advance(1))
    assert (
        iface.execute("where nobody").line().startswith("error no actor or prop 'nobody'")
    )  # user errors


def test_bas_session_lets_a_bug_through(monkeypatch):
    from bas.simulate import World

    monkeypatch.setattr(World, "create_actor", _bug)
    out = io.StringIO()
    with pytest.raises(ValueError, match="a bug"):
        session_main([], stdin=io.StringIO("init\ncreate actor ann\n"), stdout=out)
    assert out.getvalue() == "ok 25\n"


def test_bas_render_lets_a_bug_through(tmp_path, monkeypatch):
    from bas.simulate import World

    p = tmp_path / "s.yaml"
    p.write_text("fps: 10\nlength: 3\nactors:\n  - {name: ann}\n")
    monkeypatch.setattr(World, "step", _bug)
    with pytest.raises(ValueError, match="a bug"):
        render_main([str(p), "--no-render", "--track", str(tmp_path / "t.npz")])
    assert not (tmp_path / "t.npz").exists()
