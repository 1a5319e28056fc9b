"""Claims: the claim table and its policies (bas.claims), and the claims of the shipped skills
(bas.skills.claims). Every expectation here is worked out by hand from the rules in
docs/skill-language.md ("Claims")."""

import pytest

from bas.claims import (
    FIX,
    Claim,
    ClaimError,
    ClaimTable,
    Gesture,
    check_policy,
    describe,
    limb_dofs,
    subtree_limbs,
    whole_figure,
)
from bas.skills import SkillLibrary, parse_skills
from bas.skills.claims import interpreted_claim, skill_claim, walking_claim

R_SWING = Gesture(
    "r_arm_swing",
    frozenset({("r_arm", "Z")}),
    frozenset({("r_arm", "X"), ("r_arm", "Y"), ("r_arm", "Z"), ("r_biceps", "Z")}),
)
L_SWING = Gesture(
    "l_arm_swing",
    frozenset({("l_arm", "Z")}),
    frozenset({("l_arm", "X"), ("l_arm", "Y"), ("l_arm", "Z"), ("l_biceps", "Z")}),
)
WALK = Claim.of([("body", "Y"), ("l_femur", "Z"), ("r_femur", "Z")], True, [R_SWING, L_SWING])
WAVE = Claim.of([("r_arm", "X"), ("r_arm", "Y"), ("r_biceps", "Z")])
PICK = Claim.of([("r_arm", "X"), ("r_arm", "Y"), ("r_arm", "Z"), ("r_biceps", "Z")], True)
NOD = Claim.of([("head", "Z"), ("neck", "Z")])


def walking_table() -> ClaimTable:
    t = ClaimTable()
    assert t.decide(1, "walk_to", WALK).action == "start"
    t.grant(1, "walk_to", WALK)
    return t


# -- claims -----------------------------------------------------------------------------------
def test_claim_tokens_overlap_union_and_text():
    assert WALK.tokens == {("body", "Y"), ("l_femur", "Z"), ("r_femur", "Z"), FIX}
    assert WAVE.tokens == WAVE.dofs  # no fix
    assert PICK.overlap(WALK) == {FIX}
    assert PICK.overlap(WAVE) == {("r_arm", "X"), ("r_arm", "Y"), ("r_biceps", "Z")}
    assert NOD.overlap(WALK) == frozenset()
    u = WAVE | NOD
    assert u.dofs == WAVE.dofs | NOD.dofs and not u.fix
    assert (WAVE | PICK).fix
    assert describe({("r_biceps", "Z"), FIX, ("r_arm", "X")}) == "r_arm X, r_biceps Z and the fix"
    assert describe({FIX}) == "the fix"
    assert str(WALK) == (
        "body Y, l_femur Z, r_femur Z and the fix (gestures: l_arm_swing, r_arm_swing)"
    )
    assert Claim.of([("head", "z")]).dofs == {("head", "Z")}


def test_policy_names():
    assert check_policy("replace") == "replace"
    with pytest.raises(ClaimError, match="unknown policy 'replcae'; did you mean replace"):
        check_policy("replcae")


def test_gesture_cover_must_hold_what_it_drives():
    with pytest.raises(ClaimError, match="cover must hold"):
        Gesture("g", frozenset({("a", "Z")}), frozenset({("b", "Z")}))


# -- gestures ---------------------------------------------------------------------------------
def test_a_skill_on_the_arm_takes_the_swing_over_and_gives_it_back():
    t = walking_table()
    assert t.may_drive(1, ("r_arm", "Z")) and t.may_drive(1, ("l_arm", "Z"))
    assert not t.may_drive(1, ("r_arm", "X"))  # in the cover, not driven by the swing
    d = t.decide(2, "wave", WAVE)
    assert (d.action, d.cancel, d.taken) == ("start", (), (("r_arm_swing", 1),))
    t.grant(2, "wave", WAVE)
    assert not t.gesture_active("r_arm_swing") and t.gesture_active("l_arm_swing")
    assert not t.may_drive(1, ("r_arm", "Z")) and t.may_drive(1, ("l_arm", "Z"))
    assert t.may_drive(2, ("r_biceps", "Z")) and not t.may_drive(2, ("r_arm", "Z"))
    # a second skill on the same arm takes nothing more over: the swing is already taken
    assert t.decide(3, "nod", NOD).taken == ()
    t.release(2)
    assert t.gesture_active("r_arm_swing") and t.may_drive(1, ("r_arm", "Z"))


def test_a_walk_started_under_a_busy_arm_does_not_swing_it():
    t = ClaimTable()
    t.grant(1, "wave", WAVE)
    d = t.decide(2, "walk_to", WALK)
    assert (d.action, d.taken) == ("start", ())  # gestures never wait
    t.grant(2, "walk_to", WALK)
    assert not t.gesture_active("r_arm_swing", 2) and t.gesture_active("l_arm_swing", 2)
    t.release(1)
    assert t.gesture_active("r_arm_swing", 2)


# -- queue ------------------------------------------------------------------------------------
def test_queue_waits_in_order_and_lets_the_rest_pass():
    t = walking_table()
    d = t.decide(2, "pick_up", PICK)
    assert (d.action, d.blockers) == ("wait", (1,))
    t.enqueue(_holder(2, "pick_up", PICK))
    # overlaps only the waiting pick_up (r_arm X): it waits behind it, not beside it
    bend = Claim.of([("r_arm", "X")])
    assert (t.decide(3, "bend_dof", bend).action, t.decide(3, "bend_dof", bend).blockers) == (
        "wait",
        (2,),
    )
    t.enqueue(_holder(3, "bend_dof", bend))
    assert t.decide(4, "nod", NOD).action == "start"  # overlaps nothing
    assert t.next_ready() is None  # the walk still holds the fix
    t.release(1)
    got, taken = t.next_ready()
    assert (got.number, taken) == (2, ())
    assert t.next_ready() is None  # the bend waits for the pick_up now held
    assert [w.number for w in t.waiting] == [3]
    t.release(2)
    got, _ = t.next_ready()
    assert got.number == 3 and t.owner(("r_arm", "X")) == 3 and not t.waiting


def _holder(n, skill, claim, parent=None, widening=False):
    from bas.claims import Holder

    return Holder(n, skill, claim, "queue", parent, widening=widening)


# -- replace and reject -----------------------------------------------------------------------
def test_replace_cancels_the_commands_that_hold_the_overlap():
    t = ClaimTable()
    t.grant(1, "reach", PICK)
    t.grant(2, "walk_to", WALK, parent=1)  # the reach's approach
    t.grant(3, "nod", NOD)
    d = t.decide(4, "walk_to", WALK, "replace")
    assert (d.action, d.cancel) == ("start", (1,))  # the command's top process, once
    assert t.owner(FIX) == 2 and t.owner(("r_arm", "X")) == 1 and t.owner(("head", "Z")) == 3


def test_replace_takes_over_no_gesture_of_what_it_cancels():
    t = walking_table()
    d = t.decide(2, "pick_up", PICK, "replace")
    assert (d.action, d.cancel, d.taken) == ("start", (1,), ())


def test_reject_names_the_owner():
    t = walking_table()
    d = t.decide(2, "pick_up", PICK, "reject")
    assert d.action == "reject" and d.blockers == (1,)
    assert d.reason == "the fix is claimed by process 1 (walk_to) (policy reject)"
    t.grant(5, "wave", WAVE)
    d = t.decide(6, "wave", WAVE, "reject")
    assert d.reason == (
        "r_arm X, r_arm Y and r_biceps Z are claimed by process 5 (wave) (policy reject)"
    )
    assert t.decide(7, "nod", NOD, "reject").action == "start"


# -- sub-skills -------------------------------------------------------------------------------
def test_sub_skills_never_clash_with_their_own_command():
    t = ClaimTable()
    t.grant(1, "pick_up", PICK)
    assert t.decide(2, "walk_to", WALK, parent=1).action == "start"
    t.grant(2, "walk_to", WALK, parent=1)
    assert t.lineage(2) == [2, 1] and t.root(2) == 1
    assert t.owner(FIX) == 2  # the innermost
    t.release(2)
    assert t.owner(FIX) == 1


def test_a_sub_skill_waits_for_other_commands_but_not_behind_the_queue():
    t = ClaimTable()
    t.grant(1, "pick_up", PICK)
    leg = Claim.of([("l_femur", "Z")])
    t.grant(2, "bend_dof", leg)
    t.enqueue(_holder(3, "walk_to", WALK))  # a top-level walk waiting (for the fix)
    d = t.decide(4, "walk_to", WALK, parent=1)
    assert (d.action, d.blockers) == ("wait", (2,))  # the bend only, not the waiting walk 3
    t.enqueue(_holder(4, "walk_to", WALK, parent=1))
    t.release(2)
    got, _ = t.next_ready()
    assert got.number == 4  # before 3, which still waits for the pick_up's fix
    assert [w.number for w in t.waiting] == [3]


def test_a_wait_that_closes_a_circle_is_refused():
    t = ClaimTable()
    right, left = Claim.of([("r_arm", "X")]), Claim.of([("l_arm", "X")])
    t.grant(1, "a", right)
    t.grant(2, "b", left)
    d = t.decide(3, "a_sub", left, parent=1)
    assert (d.action, d.blockers) == ("wait", (2,))
    t.enqueue(_holder(3, "a_sub", left, parent=1))
    d = t.decide(4, "b_sub", right, parent=2)
    assert d.action == "reject"
    assert d.reason == (
        "waiting for process 1 (a) would deadlock: it waits for this command's process 2"
    )


def test_widening_a_held_claim():
    t = ClaimTable()
    t.grant(1, "reach", PICK)
    t.grant(2, "bow", Claim.of([("torso", "Z"), ("head", "Z")]))
    lean = Claim.of([("torso", "Z")])
    d = t.decide(1, "reach", lean)
    assert (d.action, d.blockers) == ("wait", (2,))
    t.enqueue(_holder(1, "reach", lean, widening=True))
    t.release(2)
    got, _ = t.next_ready()
    assert got.number == 1 and t.held[1].claim.dofs == PICK.dofs | {("torso", "Z")}
    assert t.may_fix(1) and not t.may_fix(2)


# -- the claims of skills ---------------------------------------------------------------------
def test_interpreted_claims_come_from_bend_fix_and_pivot_lines():
    (a, b, c) = parse_skills(
        "INSTRUCTION a\n MOVE 0\n  BEND r_arm z 10 5\n  BEND r_arm Z 0 5\nEND\n"
        "INSTRUCTION b\n MOVE 0\n  FIX l_foot\n  BEND torso Z 5 5\nEND\n"
        "INSTRUCTION c\n MOVE 0\n  PIVOT l_tibia Z -20 5\nEND\n"
    )
    assert interpreted_claim(a) == Claim.of([("r_arm", "Z")])
    assert interpreted_claim(b) == Claim.of([("torso", "Z")], fix=True)
    assert interpreted_claim(c) == Claim.of([("l_tibia", "Z")], fix=True)


def test_shipped_skill_claims(world, human):
    lib = SkillLibrary.default(human)
    ann = world.create_actor("ann")
    assert skill_claim(lib, ann, "look_around") == Claim.of([("neck", "Y"), ("head", "Y")])
    assert skill_claim(lib, ann, "sit_down").fix
    walk = skill_claim(lib, ann, "walk_to", ["1,0"])
    # body 3 + pelvis 3 + femurs 2 x 3 + tibias 2 x 1 + feet 2 x 2 + heels 2 x 1 + toes 2 x 2
    # (hips have none)
    assert len(walk.dofs) == 24 and walk.fix and walk == walking_claim(human)
    assert {g.name for g in walk.gestures} == {"l_arm_swing", "r_arm_swing"}
    (rs,) = [g for g in walk.gestures if g.name == "r_arm_swing"]
    assert rs.drives == {("r_arm", "Z")}
    assert rs.cover == limb_dofs(human, ["r_shoulder", "r_arm", "r_biceps", "r_hand"])
    left = skill_claim(lib, ann, "pick_up", ["glass"], {"arm": "left"})
    assert left == Claim.of(
        [("l_arm", a) for a in "XYZ"] + [("l_biceps", "Z"), ("l_hand", "X"), ("l_hand", "Z")],
        fix=True,
    )
    assert skill_claim(lib, ann, "bend_dof", ["head", "x", 5]) == Claim.of([("head", "X")])
    with pytest.raises(ClaimError, match="has no X DOF"):
        skill_claim(lib, ann, "bend_dof", ["r_biceps", "X", 5])
    # wave (the file's) takes the right swing over, never the left
    wave = skill_claim(lib, ann, "wave")
    covers = {g.name: g.cover & wave.dofs for g in walk.gestures}
    assert covers["r_arm_swing"] and not covers["l_arm_swing"]
    assert not wave.overlap(walk)


def test_an_undeclared_procedure_claims_the_whole_figure(world, human):
    lib = SkillLibrary.default(human)
    lib.register("mine", lambda ctx: None)
    ann = world.create_actor("ann")
    c = skill_claim(lib, ann, "mine")
    assert c == whole_figure(human) and c.fix
    assert len(c.dofs) == int(human.has_dof.sum())
    assert subtree_limbs(human, "pelvis")[:3] == ["pelvis", "l_hip", "r_hip"]
