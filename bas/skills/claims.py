"""The claims of skills: what each skill of the Motion Library drives (docs/skill-language.md,
"Claims").

* An interpreted skill claims the DOFs its BEND and PIVOT lines name, and the fix when it has
  a FIX, UNFIX or PIVOT line (a pivot fixes its limb while it runs): :func:`interpreted_claim`.
* A procedure declares its claim with :func:`claims`: a function of the actor and the
  procedure's parameters (bound with their defaults) that returns a :class:`bas.claims.Claim`.
  A procedure that declares none claims the whole figure and the fix (:func:`whole_figure`).
* The shipped procedures' claims are declared here: walking claims the legs, the body, the
  pelvis and the fix, with the arm swings as gestures; reach and the holding skills claim one
  arm and the fix (they need the body to stand still on its support while the hand moves to a
  goal planned from where it stands; the torso is claimed as well when they lean); the head
  gestures claim the neck and head DOFs they bend.

:func:`skill_claim` gives the claim of one invocation.
"""

from __future__ import annotations

import inspect
from collections.abc import Callable, Iterable, Mapping
from typing import Any

from bas.claims import Claim, ClaimError, Gesture, limb_dofs, subtree_limbs, whole_figure
from bas.skills.language import SkillDefinition

__all__ = [
    "CLAIMS",
    "claims",
    "interpreted_claim",
    "skill_claim",
    "arm_swing",
    "walking_claim",
    "arm_claim",
    "lean_claim",
]

#: Declared claims of procedures by skill name: ``fn(actor, **parameters) -> Claim``.
CLAIMS: dict[str, Callable[..., Claim]] = {}


def claims(*names: str) -> Callable[[Callable[..., Claim]], Callable[..., Claim]]:
    """Declare ``fn(actor, **parameters) -> Claim`` as the claim of the procedures ``names``.

    ``parameters`` are the procedure's own (after the context), bound to the invocation's
    arguments with their defaults, so a claim can depend on them (``arm="left"``).
    """

    def deco(fn: Callable[..., Claim]) -> Callable[..., Claim]:
        for n in names:
            CLAIMS[n] = fn
        return fn

    return deco


def interpreted_claim(skill: SkillDefinition) -> Claim:
    """The DOFs a skill file's BEND and PIVOT lines name, and the fix if it has a FIX, UNFIX
    or PIVOT line."""
    dofs, fix = [], False
    for kf in skill.keyframes:
        for op in kf.operations:
            if op.kind in ("bend", "pivot"):
                dofs.append((op.limb, op.axis))
            if op.kind in ("fix", "unfix", "pivot"):
                fix = True
    return Claim.of(dofs, fix)


def skill_claim(
    library, actor, name: str, args: Iterable[Any] = (), kwargs: Mapping[str, Any] | None = None
) -> Claim:
    """The claim of invoking skill ``name`` on ``actor`` with ``args`` and ``kwargs``.

    Raises
    ------
    SkillError
        An unknown skill, or arguments that do not fit the procedure (from the library).
    ClaimError
        A claim naming a limb or DOF the actor's figure lacks.
    """
    skill = library.lookup(name)
    if isinstance(skill, SkillDefinition):
        return interpreted_claim(skill)
    fn = CLAIMS.get(name) or getattr(skill, "claims", None)
    if fn is None:
        return whole_figure(actor.figure)
    try:
        bound = inspect.signature(skill).bind(None, *args, **dict(kwargs or {}))
    except TypeError:
        return whole_figure(actor.figure)  # the expansion reports the bad arguments
    bound.apply_defaults()
    params = dict(list(bound.arguments.items())[1:])
    return fn(actor, **params)


# -- the shipped procedures -------------------------------------------------------------------
def _side(arm: str) -> str:
    a = str(arm).lower()
    if a in ("r", "right"):
        return "r"
    if a in ("l", "left"):
        return "l"
    raise ClaimError(f"arm must be 'left' or 'right', got {arm!r}")


def arm_swing(figure, side: str) -> Gesture | None:
    """The arm swing of one side (seed 4.3.9): it drives the arm's Z; any claim on a DOF of
    that arm, from the shoulder down, takes it over. None if the figure has no such arm."""
    arm, shoulder = f"{side}_arm", f"{side}_shoulder"
    if arm not in figure.index or "Z" not in figure.dof_axes(arm):
        return None
    top = shoulder if shoulder in figure.index else arm
    return Gesture(
        f"{side}_arm_swing",
        frozenset({(arm, "Z")}),
        limb_dofs(figure, subtree_limbs(figure, top)),
    )


def walking_claim(figure) -> Claim:
    """The legs (every limb below the pelvis), the body, the pelvis and the fix, with both
    arm swings as gestures."""
    limbs = ["body"] + subtree_limbs(figure, "pelvis")
    gestures = [g for g in (arm_swing(figure, s) for s in "lr") if g is not None]
    return Claim.of(limb_dofs(figure, limbs), fix=True, gestures=gestures)


def arm_claim(figure, side: str, fix: bool = True) -> Claim:
    """One arm's reach DOFs (arm X Y Z, biceps Z, hand X Z) and, by default, the fix."""
    return Claim.of(limb_dofs(figure, [f"{side}_arm", f"{side}_biceps", f"{side}_hand"]), fix)


def lean_claim(figure) -> Claim:
    """What a reach adds when it leans: the torso's Z."""
    return Claim.of([("torso", "Z")]) if "torso" in figure.index else Claim()


@claims("walk_right_swing", "walk_left_swing", "walk_stop", "walk_to", "turn_to", "step")
def _walking(actor, **_: Any) -> Claim:
    return walking_claim(actor.figure)


@claims("reach", "pick_up", "receive")
def _reaching(actor, arm: str = "right", **_: Any) -> Claim:
    return arm_claim(actor.figure, _side(arm))


def _holding_side(actor, prop: str) -> list[str]:
    """The side whose hand holds ``prop`` now, or both sides when no hand of ``actor`` does
    (a put_down queued behind the pick_up that will grasp it)."""
    for hand, held in actor.holding.items():
        if held == prop and hand[:2] in ("l_", "r_"):
            return [hand[0]]
    return ["l", "r"]


@claims("put_down", "give")
def _releasing(actor, prop: str, **_: Any) -> Claim:
    out = Claim(fix=True)
    for s in _holding_side(actor, prop):
        out = out | arm_claim(actor.figure, s)
    return out


@claims("bend_dof")
def _bend_dof(actor, limb: str, axis: str, **_: Any) -> Claim:
    fig = actor.figure
    if limb not in fig.index:
        raise ClaimError(fig.unknown_limb_message(limb))
    a = str(axis).upper()
    if a not in fig.dof_axes(limb):
        raise ClaimError(f"limb {limb!r} has no {a} DOF (it has: {fig.dof_axes(limb) or 'none'})")
    return Claim.of([(limb, a)])


@claims("wave_hand")
def _wave_hand(actor, arm: str = "right", **_: Any) -> Claim:
    s = _side(arm)
    return Claim.of([(f"{s}_arm", "X"), (f"{s}_arm", "Y"), (f"{s}_biceps", "Z")])


@claims("point_at_height")
def _point(actor, arm: str = "right", **_: Any) -> Claim:
    s = _side(arm)
    return Claim.of([(f"{s}_arm", "Z"), (f"{s}_biceps", "Z")])


@claims("nod_times")
def _nod(actor, **_: Any) -> Claim:
    return Claim.of([("head", "Z"), ("neck", "Z")])


@claims("turn_head")
def _turn_head(actor, **_: Any) -> Claim:
    return Claim.of([("neck", "Y"), ("head", "Y")])
