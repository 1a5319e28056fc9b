"""The swings' batched work (issue 17): ``SkillContext.bends`` against that many ``bend``
calls, and the predictions' memo shared across walkers against the prediction made afresh."""

import numpy as np
import pytest

from bas.claims import Claim, whole_figure
from bas.errors import SkillError
from bas.motion import Process
from bas.procedural import SkillContext


def _context(world, name="a", claim=None):
    a = world.create_actor(name)
    proc = Process(1, "test", name, 0)
    a.motion.processes[1] = proc
    a.motion.claims.grant(1, "test", claim or whole_figure(a.figure))
    return a, proc, SkillContext(world, a, proc, 3)


def _moves(actor):
    return [
        (m.start, m.kind, m.process, m.limb, m.axis, np.float64(m.target).tobytes(), m.duration)
        for m in actor.motion.moves
    ]


DOFS = [("r_femur", "Z"), ("r_tibia", "z"), ("l_foot", "X"), ("body", "Y"), ("r_toe", "Z")]


def test_bends_are_that_many_bends_to_the_bit(world):
    """The same moves (start, DOF, clamped target to the bit, duration, in order), the same
    warnings for the clamped ones, the same end of the process; a signed zero stays as
    bend's scalar clamp leaves it."""
    a1, p1, c1 = _context(world, "a")
    a2, p2, c2 = _context(world, "b")
    fig = a1.figure
    lo_toe = fig.limits[fig.index["r_toe"], 2, 0]
    values = [-300.0, -0.0, 0.1 + 0.2, 12.5, float(lo_toe) - 1e-9]
    for c in (c1, c2):
        c.start(2)
    for (limb, axis), v in zip(DOFS, values):
        c1.bend(limb, axis, v, 4)
    c2.bends(DOFS, values, 4)
    assert _moves(a1) and _moves(a1) == _moves(a2)
    assert p1.warnings == p2.warnings and len(p1.warnings) == 2
    assert p1.last_move_end == p2.last_move_end == 3 + 2 + 4
    knee = [m for m in a2.motion.moves if m.limb == fig.index["r_tibia"]][0]
    assert knee.target == 0.0 and np.signbit(knee.target)  # at the knee's limit 0, as -0.0


@pytest.mark.parametrize(
    "dofs, message",
    [
        ([("r_femur", "Z"), ("nose", "X")], "nose"),
        ([("r_femur", "Z"), ("r_tibia", "X")], "has no X DOF"),
        ([("r_femur", "W")], "unknown axis"),
    ],
)
def test_bends_refuse_what_bend_refuses_and_schedule_nothing(world, dofs, message):
    a, _, ctx = _context(world)
    with pytest.raises(SkillError, match=message):
        ctx.bends(dofs, [1.0] * len(dofs), 1)
    assert a.motion.moves == []


def test_bends_refuse_a_dof_outside_the_claim_and_a_negative_duration(world):
    a, _, ctx = _context(world, claim=Claim.of([("r_femur", "Z")]))
    with pytest.raises(SkillError, match="outside its claim"):
        ctx.bends([("r_femur", "Z"), ("r_tibia", "Z")], [1.0, 2.0], 1)
    with pytest.raises(SkillError, match="duration must be >= 0"):
        ctx.bends([("r_femur", "Z")], [1.0], -1)
    assert a.motion.moves == []
    ctx.bends([], [], 1)  # nothing to bend
    assert a.motion.moves == []
