"""Goal-directed arm reach: Korein's analytic method as the seed applies it (4.3.5, 4.3.6).

The chain is *arm* (X, Y, Z at the shoulder, ``R = Rx @ Ry @ Rz``), *biceps* (Z only: the
elbow) and *hand* (X and Z), for either side. Given the world pose of the arm's parent (the
shoulder limb) and a goal point, :func:`solve_reach` finds the six angles that put the *tool
point* (by default the hand's tip) on the goal, one DOF at a time from proximal to distal
(seed Figure 4-13):

i.   reachability: a goal farther from the shoulder joint than the fully stretched arm, or
     nearer than the most folded one, is refused (``ok=False`` with the reason);
ii.  arm X, the "open wing": kept where it is, closed to ``wing_max_deg`` when wider; if the
     rest of the chain cannot reach the goal within its limits from there, X moves only as
     much as necessary (Korein: adjust q_i just enough that W_{i+1} contains the goal);
iii. the goal is expressed in the frame of the arm after its X rotation (the seed's alignment
     with the world axes, equation 3's idea: the whole arm and the goal rotated together);
iv.  the *segment* from the elbow to the tool point, hand X/Z included, is a fixed vector
     ``w`` of the biceps frame (current hand angles first, then straight, then other angles);
vii. the elbow (biceps Z) from the triangle shoulder-elbow-goal: ``|o_b + Rz(e) w| = |g|``;
vi.  arm Z from the two circles (arm about the shoulder, segment about the goal): the tool
     point's height in the arm's Y axis must equal the goal's; of the two intersections the
     lower elbow is preferred;
v.   arm Y, the turn about the arm's long axis that brings the tool point into the plane of
     the arm and the goal.

(vii is solved before vi because the segment's length fixes the elbow angle alone; the
composition is the seed's.) Every candidate is checked against the joint limits at every DOF;
when the analytic answer breaks a limit, the alternatives the geometry gives (the other circle
intersection, the other elbow branch, other wing angles, other hand angles) are tried, and
otherwise the goal is reported unreachable with the DOF that stands in the way.

Conventions: world right-handed, Y up, metres; angles in degrees at the API, radians inside.
The rotation at a joint composes as the figure says (arm: ``Rx @ Ry @ Rz``, hand: X before
Z). A limb's frame has its origin at its proximal joint. This module needs numpy only.
"""

from bas.reach._align import hand_angles_aligning, solve_reach
from bas.reach._batch import solve_reach_batch
from bas.reach._chain import (
    ArmChain,
    ReachBatch,
    ReachSolution,
    UnreachableGoal,
    arm_dofs,
    arm_forward,
)

__all__ = [
    "UnreachableGoal",
    "ArmChain",
    "ReachSolution",
    "ReachBatch",
    "solve_reach",
    "solve_reach_batch",
    "arm_forward",
    "hand_angles_aligning",
    "arm_dofs",
]
