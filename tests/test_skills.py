"""The skill language, the shipped skill table and the procedural table."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from bas.skills import SKILL_DIR, SkillLibrary, SkillSyntaxError, parse_skills
from bas.skills.language import KEYWORDS

GOOD = """\
# a comment
INSTRUCTION lift   # trailing comment
  MOVE 0
    BEND r_arm Z 90 10
    FIX l_foot
  move 10
    bend r_arm z 0 5
    UNFIX
END
"""


def test_parse_good_file():
    (s,) = parse_skills(GOOD, "x.skill")
    assert s.name == "lift" and s.duration == 15 and s.line == 2
    k0, k1 = s.keyframes
    assert (k0.start, [o.kind for o in k0.operations]) == (0, ["bend", "fix"])
    assert k1.operations[0].axis == "Z" and k1.operations[0].degrees == 0.0


@pytest.mark.parametrize(
    "text,line,col,match",
    [
        (
            "INSTRUCTION a\n  MOVE 0\n    BEDN r_arm Z 1 1\nEND\n",
            3,
            5,
            "unknown keyword 'BEDN'.*did you mean BEND",
        ),
        ("INSTRUCTION a\n  MOVE 0\n    BEND r_arm Q 1 1\nEND\n", 3, 16, "unknown axis 'Q'"),
        ("INSTRUCTION a\n  MOVE 0\n    BEND r_arm Z x 1\nEND\n", 3, 18, "target angle"),
        ("INSTRUCTION a\n  MOVE -1\nEND\n", 2, 8, "whole number"),
        ("INSTRUCTION a\n  MOVE 0\n    FIX l_foot\n    FIX r_foot\nEND\n", 4, 5, "at most one FIX"),
        ("INSTRUCTION a\n  MOVE 0\n    BEND r_arm Z 1\nEND\n", 3, 19, "missing operand"),
        ("INSTRUCTION a\n  MOVE 0\n", 3, 1, "has no END"),
        ("  MOVE 0\n", 1, 3, "outside a skill"),
        ("INSTRUCTION a\nEND\n", 2, 1, "has no MOVE"),
    ],
)
def test_syntax_errors_are_located(text, line, col, match):
    with pytest.raises(SkillSyntaxError, match=match) as e:
        parse_skills(text, "bad.skill")
    assert (e.value.file, e.value.line, e.value.col) == ("bad.skill", line, col)
    assert str(e.value).startswith(f"bad.skill:{line}:{col}: ")


def test_unknown_limb_and_dof_are_located(human):
    lib = SkillLibrary(human, procedures={})
    with pytest.raises(SkillSyntaxError, match=r"no limb 'r_elbow'") as e:
        lib.load_text("INSTRUCTION a\n  MOVE 0\n    BEND r_elbow Z 1 1\nEND\n", "f.skill")
    assert str(e.value).startswith("f.skill:3:10: ")
    with pytest.raises(SkillSyntaxError, match=r"did you mean r_hand") as e:
        lib.load_text("INSTRUCTION a\n  MOVE 0\n    FIX r_hnd\nEND\n", "f.skill")
    with pytest.raises(SkillSyntaxError, match=r"'r_biceps' has no X DOF \(it has: Z\)") as e:
        lib.load_text("INSTRUCTION a\n  MOVE 0\n    BEND r_biceps X 1 1\nEND\n", "f.skill")
    assert (e.value.line, e.value.col) == (3, 19)


def test_duplicate_skill_names_across_files(human, tmp_path):
    lib = SkillLibrary(human, procedures={})
    lib.load_text(GOOD, "a.skill")
    with pytest.raises(SkillSyntaxError, match="already defined at a.skill:2"):
        lib.load_text(GOOD, "b.skill")


def test_shipped_skill_table(human):
    lib = SkillLibrary.default(human)
    interpreted = set(lib.table)
    assert len(interpreted) >= 8
    for name in (
        "wave",
        "nod",
        "bow",
        "raise_right_arm",
        "lower_right_arm",
        "sit_down",
        "stand_up",
        "look_around",
    ):
        assert name in interpreted
    assert {p.name for p in SKILL_DIR.glob("*.skill")} >= {"gestures.skill", "posture.skill"}


def test_every_shipped_skill_runs_within_limits_without_clamping(world):
    for name in sorted(world.library.table):
        w = type(world)(fps=25, figures=world.figures, library=world.library)
        w.create_actor("a")
        inv = w.run_skill("a", name)
        assert inv.warnings == (), (name, inv.warnings)
        st = list(w.run(inv.duration + 1))
        a = st[-1].actors["a"]
        assert np.isfinite(a.limb2world).all()
        # feet never go through the floor
        for foot in ("l_foot", "r_foot"):
            assert a.tip[a.limbs.index(foot), 1] > -0.01, name


def test_a_skill_file_may_not_shadow_a_procedure(human):
    lib = SkillLibrary(human, procedures={"nod": lambda ctx: None, "only_proc": lambda ctx: None})
    with pytest.raises(SkillSyntaxError) as e:
        lib.load_text("\nINSTRUCTION nod\n  MOVE 0\n    BEND head Z -10 3\nEND\n", "x.skill")
    assert (e.value.line, e.value.col) == (2, 1) and "procedural skill" in str(e.value)
    assert "nod" not in lib.table and callable(lib.lookup("nod"))
    lib.load_text("INSTRUCTION nod2\n  MOVE 0\n    BEND head Z -10 3\nEND\n")
    assert lib.lookup("nod2") is lib.table["nod2"]


def test_procedural_skill_with_parameters(world):
    from bas.skills import convert_args

    world.create_actor("a")
    fn = world.library.lookup("wave_hand")
    args, kwargs = convert_args(fn, ["2"], {"arm": "left"})
    assert args == [2] and kwargs == {"arm": "left"}
    inv = world.run_skill("a", "wave_hand", *args, **kwargs)
    assert inv.end == 10 + 2 * 10 + 10
    st = list(world.run(20))
    a = st[-1].actors["a"]
    hand = a.tip[a.limbs.index("l_hand")]
    assert hand[1] > 1.5  # the left hand is up beside the head while waving


_text = st.lists(
    st.one_of(
        st.sampled_from(
            list(KEYWORDS)
            + [
                "r_arm",
                "l_foot",
                "X",
                "Z",
                "Q",
                "0",
                "10",
                "-5",
                "1e3",
                "nan",
                "#",
                "\n",
                "  ",
                "move",
                "wave",
            ]
        ),
        st.text(max_size=8),
    ),
    max_size=40,
).map(" ".join)


@settings(max_examples=300, deadline=None)
@given(_text)
def test_random_text_gives_skill_or_clean_error(text):
    try:
        skills = parse_skills(text, "fuzz.skill")
    except SkillSyntaxError as e:
        assert str(e).startswith("fuzz.skill:")
    else:
        assert all(s.keyframes for s in skills)
