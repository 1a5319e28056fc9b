"""Skill parameters that take one of a few words (``@procedure(name, choices=...)``,
bas.skills.registry.OneOf): the declarations checked against the signature, the shipped
skills' declarations against what the skills themselves accept when they run, and a word
outside the choices refused where a user gives it: the session's ``skill`` command, a scene
file (``file:line:col`` at the value, with the nearest word) and ``bas-render --check`` (exit
status 2, nothing written)."""

import textwrap

import pytest

from bas.cli.render import main as render_main
from bas.defaults import default_world
from bas.errors import SkillError
from bas.interface import Interface
from bas.scene import SceneError, load_scene
from bas.skills import ChoiceError, OneOf, convert_args
from bas.skills.registry import choices_of, declare_choices


def _fn(world, skill):
    return world.library.lookup(skill)


# -- the declarations -------------------------------------------------------------------------


def test_choices_must_name_a_parameter_whose_default_they_take():
    def skill(ctx, mode: str = "fast", size: int = 1):
        pass

    with pytest.raises(ValueError, match="no parameter 'mod'"):
        declare_choices(skill, {"mod": ("fast", "slow")})
    with pytest.raises(ValueError, match="default 'fast' of mode is no choice"):
        declare_choices(skill, {"mode": ("quick", "slow")})
    with pytest.raises(ValueError, match="one or more"):
        OneOf()
    declare_choices(skill, {"mode": ("fast", "slow")})
    assert choices_of(skill)["mode"] == OneOf("fast", "slow")
    with pytest.raises(ChoiceError, match="mode must be one of fast, slow, got 'fats'; did you"):
        convert_args(skill, ["fats"], {})
    assert convert_args(skill, ["slow", "2"], {}) == (["slow", 2], {})


def test_a_word_is_compared_in_the_declared_case_or_any_and_aliases_are_not_offered():
    exact = OneOf("plan", "orca")
    loose = OneOf("left", "right", aliases=("l", "r"), ignore_case=True)
    assert exact.allows("orca") and not exact.allows("Orca") and not exact.allows(3)
    assert all(loose.allows(w) for w in ("left", "LEFT", "Right", "l", "R"))
    assert not loose.allows("middle")
    assert exact.refusal("walk_to", "avoid", "Orca") == (
        "walk_to: avoid must be one of plan, orca, got 'Orca'; did you mean orca?"
    )
    assert loose.refusal("reach", "arm", "Lefft") == (
        "reach: arm must be one of left, right, got 'Lefft'; did you mean left?"
    )


# what each shipped skill with choices is run with here (its other arguments: positional, then
# named), and a word outside its choices
SHIPPED = {
    ("walk_to", "avoid"): (("1,0",), {}, "orcaa"),
    ("step", "direction"): ((), {}, "sideways"),
    ("wave_hand", "arm"): ((), {}, "both"),
    ("point_at_height", "arm"): ((), {}, "middle"),
    ("bend_dof", "axis"): (("neck",), {"angle_deg": 5.0}, "W"),
    ("reach", "arm"): (("0.5,1.2,0.2",), {}, "centre"),
    ("pick_up", "arm"): (("glass",), {}, "third"),
    ("receive", "arm"): (("glass", "bob", "0.5,1.1,0.3"), {}, "third"),
}


def test_every_enumerated_parameter_of_the_shipped_skills_is_declared():
    world = default_world(25)
    declared = {
        (name, p) for name in world.library.procedures for p in choices_of(_fn(world, name))
    }
    assert declared == set(SHIPPED)


@pytest.mark.parametrize("skill, param", sorted(SHIPPED))
def test_a_shipped_skill_takes_every_word_it_declares_and_refuses_another(skill, param):
    """Each declared word (and alias, and other case where the case is free) starts the skill;
    the word outside is refused with the words, by the world itself as by the interface."""
    before, named, bad = SHIPPED[(skill, param)]
    fn = _fn(default_world(25), skill)
    one = choices_of(fn)[param]
    words = one.words + one.aliases
    if one.ignore_case:
        words += tuple(w.swapcase() for w in words)
    for word in words:
        world = default_world(25)
        world.cast.create_prop("glass", "glass", (0.07, 0.12, 0.07), position=(0.5, 0.2))
        world.create_actor("ann")
        world.create_actor("bob", position=(1.0, 0.0))
        if skill == "receive":  # bob holds the glass that ann receives
            world.cast.grasp("bob", "r_hand", "glass")
        assert world.run_skill("ann", skill, *before, **named, **{param: word}).process > 0
    world = default_world(25)
    world.create_actor("ann")
    with pytest.raises(ChoiceError, match=f"{skill}: {param} must be one of") as e:
        world.run_skill("ann", skill, *before, **named, **{param: bad})
    assert e.value.parameter == param and isinstance(e.value, SkillError)
    with pytest.raises(ChoiceError, match=f"got '{bad}'"):
        convert_args(fn, list(before), {**named, param: bad})


def test_the_session_refuses_a_word_outside_the_choices_and_goes_on():
    interface = Interface(default_world)
    assert interface.execute("init").ok and interface.execute("create actor ann").ok
    reply = interface.execute("skill ann walk_to 1,0 avoid=orka")
    assert not reply.ok
    assert "walk_to: avoid must be one of plan, orca, got 'orka'; did you mean orca?" in (
        reply.error
    )
    assert interface.world.cast.actor("ann").motion.is_idle()  # nothing scheduled
    assert interface.execute("skill ann walk_to 1,0 avoid=orca").ok


# -- scene files and bas-render --check ------------------------------------------------------

SCENE = """\
fps: 25
length: 20
actors:
  - {name: ann, position: [-2, 0]}
timeline:
  - {at: 0, actor: ann, skill: walk_to, args: ['1,0'], params: {avoid: orka}}
"""


def _write(tmp_path, text):
    p = tmp_path / "s.yaml"
    p.write_text(textwrap.dedent(text))
    return p


def test_a_scene_with_a_word_outside_the_choices_is_located_at_the_word(tmp_path):
    with pytest.raises(SceneError) as e:
        load_scene(_write(tmp_path, SCENE))
    line = SCENE.splitlines()[5]
    assert (e.value.line, e.value.col) == (6, line.index("orka") + 1)
    assert "walk_to: avoid must be one of plan, orca, got 'orka'; did you mean orca?" in str(
        e.value
    )
    # given by position: at its place in args (avoid is walk_to's eighth parameter)
    positional = SCENE.replace(
        "args: ['1,0'], params: {avoid: orka}", "args: ['1,0', 0, 1.0, 300, '', 0.0, 0.0, orka]"
    )
    with pytest.raises(SceneError) as e:
        load_scene(_write(tmp_path, positional))
    line = positional.splitlines()[5]
    assert (e.value.line, e.value.col) == (6, line.index("orka") + 1)
    assert "args[7]" in str(e.value)
    # the step's direction, case free: 'Back' loads, 'backk' does not
    step = SCENE.replace("walk_to, args: ['1,0'], params: {avoid: orka}", "step, args: [Back]")
    load_scene(_write(tmp_path, step))
    with pytest.raises(SceneError, match="direction must be one of forward, back, left, right"):
        load_scene(_write(tmp_path, step.replace("Back", "backk")))


def test_render_check_refuses_it_with_status_2_and_writes_nothing(tmp_path, capsys):
    scene = _write(tmp_path, SCENE)
    out = tmp_path / "out"
    before = sorted(tmp_path.rglob("*"))
    assert render_main(["--check", str(scene)]) == 2
    err = capsys.readouterr().err
    col = SCENE.splitlines()[5].index("orka") + 1
    assert err.startswith(f"bas-render: {scene}:6:{col}: walk_to: avoid must be one of")
    assert "did you mean orca?" in err
    assert "Traceback" not in err
    assert render_main([str(scene), "-o", str(out)]) == 2
    assert sorted(tmp_path.rglob("*")) == before
    capsys.readouterr()
    assert render_main(["--check", str(_write(tmp_path, SCENE.replace("orka", "orca")))]) == 0
