"""The approach: getting within reach of a goal (seed 4.3.6 step i), and the reach plans it is
made for. Shared by ``reach`` (:mod:`bas.skills.reach`) and the holding skills
(:mod:`bas.skills.holding`).

:class:`Approach` tries, in order, and again after each move it makes:

1. a goal that no lean could bring within the arm from here makes the actor walk
   (``walk_to``) at once, whichever way it faces, to a free place in front of it (clear of the
   other props and actors), arriving facing it (the walk's ``face``: no turn in place there);
2. a nearer goal outside the front half-space (behind the plane through the shoulder joint
   facing the body's heading) makes the actor turn towards it (``turn_to``);
3. a goal just beyond the arm is reached by leaning forward (torso Z, at most
   :data:`MAX_LEAN_DEG`), the lean bent together with the arm; one still beyond a shallow lean
   is walked to as in 1; a goal too close to the shoulder makes it step back (``step``);
4. when nothing works the skill fails with the reason (``ctx.fail``).

Also here: :func:`plan_reach` (a :class:`ReachPlan` from the actor's pose, leaning if it must),
:func:`schedule_reach`, where to stand in front of a surface (:func:`stand_point`,
:func:`walk_target_for`), and the arguments the hand skills share (:func:`arm_side`,
:func:`reach_frames`, :func:`prop_named`, :func:`parse_point`, :func:`grasp_point`).

Angles in degrees, lengths in metres, times in frames; world Y up, heading 0 faces +x.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bas.errors import CastError, SkillError
from bas.geometry import rigid_inverse
from bas.procedural import SkillContext
from bas.reach import ArmChain, arm_dofs, arm_forward, solve_reach, solve_reach_batch
from bas.skeleton import local_poses
from bas.skills.claims import lean_claim
from bas.skills.walking import PATH_MARGIN_M, prop_obstacles

__all__ = [
    "Approach",
    "ReachPlan",
    "plan_reach",
    "schedule_reach",
    "parent_pose_leaning",
    "stand_point",
    "walk_target_for",
    "footprint_local",
    "arm_side",
    "reach_frames",
    "prop_named",
    "parse_point",
    "grasp_point",
    "MAX_LEAN_DEG",
    "LEAN_BEFORE_WALK_DEG",
    "ALIGN_OK_DEG",
    "REACH_SECONDS",
    "TOO_CLOSE_M",
    "GLASS_SLIDE_M",
    "APPROACH_NEAR_M",
    "APPROACH_FACE_DEG",
]

#: The deepest forward lean (torso Z) used to reach a goal just beyond the arm, degrees.
MAX_LEAN_DEG = 50.0
#: The deepest lean tried before walking closer instead, degrees.
LEAN_BEFORE_WALK_DEG = 20.0
#: A held prop tilted less than this from upright counts as upright, degrees.
ALIGN_OK_DEG = 5.0
_LEAN_STEP_DEG = 5.0
#: Seconds a reach takes when ``frames`` is 0.
REACH_SECONDS = 0.8
#: A goal nearer the shoulder joint than this is too close: the actor steps back first.
TOO_CLOSE_M = 0.3
#: Gap between a surface's edge and the place the actor walks to, beyond its radius, metres.
_STAND_GAP_M = 0.1
#: A place in front of the surface a prop stands on is at most this far along its edge from
#: the prop, metres (further, a glass on a counter would be out of reach).
GLASS_SLIDE_M = 0.3
#: The approach's walk ends this close to the place in front of the goal, metres ...
APPROACH_NEAR_M = 0.15
#: ... facing the goal within this, degrees: the reach (and a lean) makes up the rest.
APPROACH_FACE_DEG = 20.0

_XYZ = re.compile(r"^\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*,\s*([-+0-9.eE]+)\s*$")


def arm_side(arm: str) -> str:
    a = str(arm).lower()
    if a in ("r", "right"):
        return "r"
    if a in ("l", "left"):
        return "l"
    raise SkillError(f"arm must be 'left' or 'right', got {arm!r}")


def reach_frames(ctx: SkillContext, frames: int) -> int:
    f = int(frames)
    if f < 0:
        raise SkillError(f"frames must be >= 0 (0: {REACH_SECONDS} s), got {frames}")
    return f if f > 0 else max(1, round(REACH_SECONDS * ctx.fps))


def prop_named(ctx: SkillContext, name: str):
    try:
        return ctx.world.cast.prop(name)
    except CastError as e:
        raise SkillError(str(e)) from None


def grasp_point(prop) -> np.ndarray:
    """The point a hand aims at to take a prop: the centre of its volume, world (3,)."""
    return (prop.prop2world @ np.array([0.0, prop.size[1] / 2.0, 0.0, 1.0]))[:3]


# -- planning a reach from the actor's pose -------------------------------------------------
def _local(fig, limb: int, angles_row: np.ndarray) -> np.ndarray:
    """A limb's transform in its parent's frame for given angles (L, 3) degrees."""
    return local_poses(fig, angles_row[limb][None], [limb])[0]


def parent_pose_leaning(actor, chain: ArmChain, lean_limb: str, leans_deg) -> np.ndarray:
    """World poses (K, 4, 4) of the arm's parent if ``lean_limb``'s Z were each of
    ``leans_deg`` (everything else as now; the fix is unaffected since the lean is above it)."""
    fig = actor.figure
    top = fig.limb_index(lean_limb)
    path = fig.chain(fig.names[chain.parent], proximal=lean_limb)  # top ... parent
    above = (
        actor.limb2world(fig.names[int(fig.parents[top])])
        if fig.parents[top] >= 0
        else actor.pool.base[actor.row]
    )
    ang = actor.angles.copy()
    below = np.eye(4)
    for i in path[1:]:
        below = below @ _local(fig, i, ang)
    out = []
    for lean in leans_deg:
        a = ang.copy()
        a[top, 2] = lean
        out.append(above @ _local(fig, top, a) @ below)
    return np.array(out)


@dataclass(frozen=True)
class ReachPlan:
    """A reach ready to be scheduled.

    Attributes
    ----------
    side : "r" or "l"
    angles : (6,) float64
        Arm, biceps and hand targets in :func:`bas.reach.arm_dofs` order, degrees.
    lean_deg : float or None
        The torso Z target when the actor has to lean, else None.
    torso_deg : float
        The torso Z now (to return to).
    parent2world : (4, 4) float64
        The arm's parent pose the plan was solved for (leaning included).
    hand2world : (4, 4) float64
        The hand's predicted world pose when it arrives.
    tip : (3,) float64
        The predicted tool point, world metres.
    align_error_deg : float
        How far the aligned axis stays from its goal direction (0 without alignment).
    """

    side: str
    angles: np.ndarray
    lean_deg: float | None
    torso_deg: float
    parent2world: np.ndarray
    hand2world: np.ndarray
    tip: np.ndarray
    align_error_deg: float = 0.0


def plan_reach(
    actor,
    goal,
    side: str,
    tool=None,
    align=None,
    max_lean_deg: float = MAX_LEAN_DEG,
    lean_limb: str = "torso",
) -> tuple[ReachPlan | None, str, str]:
    """Solve a reach for ``actor`` from its current pose, leaning forward if it must.

    The leans tried are the current one, then deeper by 5 degrees down to ``max_lean_deg``
    more; the shallowest that reaches wins. With ``align`` (see :func:`bas.reach.solve_reach`)
    the shallowest lean whose hand is aligned within :data:`ALIGN_OK_DEG` wins, else the best
    aligned one (a nearly stretched arm has no freedom left for the hand).

    Returns
    -------
    (plan, kind, reason)
        ``plan`` is None on failure; ``kind`` is "" (ok), "beyond" (farther than the arm, even
        leaning), "close" (too near the shoulder) or "limits" (no configuration within the
        joint limits); ``reason`` says it in words.
    """
    fig = actor.figure
    chain = ArmChain.from_figure(fig, side)
    goal = np.asarray(goal, dtype=float)
    torso, target = _lean_range(actor, lean_limb, max_lean_deg)
    leans = [torso]
    if max_lean_deg > 0:
        leans += list(np.arange(torso - _LEAN_STEP_DEG, target - 1e-9, -_LEAN_STEP_DEG))
    p2w = parent_pose_leaning(actor, chain, lean_limb, leans)
    batch = solve_reach_batch(
        fig, p2w, np.broadcast_to(goal, (len(leans), 3)), side, actor.angles, tool=tool
    )
    if not batch.ok.any():
        joint = (p2w[0] @ np.append(chain.joint_offset, 1.0))[:3]
        d = float(np.linalg.norm(goal - joint))
        reason = batch.reason[0]
        if "beyond" in reason:
            kind = "beyond"
            if max_lean_deg > 0:
                reason += f", even leaning {max_lean_deg:g} deg forward"
        elif d < TOO_CLOSE_M or "too close" in reason:
            kind = "close"
        else:
            kind = "limits"
        return None, kind, reason
    best = None
    for k in np.flatnonzero(batch.ok):
        sol = solve_reach(fig, p2w[k], goal, side, actor.angles, tool=tool, align=align)
        if sol.ok and (best is None or sol.align_error_deg < best[1].align_error_deg):
            best = (k, sol)
        if align is None or (best is not None and best[1].align_error_deg <= ALIGN_OK_DEG):
            break
    if best is None:  # cannot happen when the batch found one; kept for safety
        return None, "limits", batch.reason[0] or "no configuration found"
    k, sol = best
    vec = sol.vector(side)
    fk = arm_forward(chain, p2w[k], vec, tool)
    lean_deg = None if k == 0 else float(leans[k])
    return (
        ReachPlan(
            chain.side, vec, lean_deg, torso, p2w[k], fk["hand"], fk["tip"], sol.align_error_deg
        ),
        "",
        "",
    )


def schedule_reach(
    ctx: SkillContext, plan: ReachPlan, frames: int, lean_limb: str = "torso"
) -> None:
    """Bend the arm (and the lean) to the plan over ``frames`` from the keyframe start."""
    for (limb, axis), a in zip(arm_dofs(plan.side), plan.angles):
        ctx.bend(limb, axis, float(a), frames)
    if plan.lean_deg is not None:
        ctx.bend(lean_limb, "Z", plan.lean_deg, frames)


# -- the approach: turn, lean, walk (4.3.6 step i) -------------------------------------------
class Approach:
    """Get within reach of a goal, then hand over to ``on_plan(ctx, plan)``.

    ``goal(ctx) -> (3,)`` is evaluated afresh at each attempt (after a walk the place to put a
    glass down depends on where the actor stands); ``tool``/``align`` as for
    :func:`plan_reach`; ``walk`` is the walk target (a prop, an actor or "x,z") or a callable
    giving one, ``face`` what to turn to."""

    def __init__(
        self,
        what: str,
        side: str,
        goal: Callable,
        on_plan: Callable,
        walk=None,
        face=None,
        tool: Callable | None = None,
        align: Callable | None = None,
        too_far: Callable | None = None,
    ):
        self.what, self.side, self.goal, self.on_plan = what, side, goal, on_plan
        self.walk, self.face, self.tool, self.align = walk, face, tool, align
        self.too_far = too_far
        self.walked = self.turned = self.stepped = False

    def _can(self, ctx, skill: str) -> bool:
        return skill in ctx.world.library

    def attempt(self, ctx: SkillContext) -> None:
        actor = ctx.actor
        can_walk = not self.walked and self.walk is not None and self._can(ctx, "walk_to")
        if can_walk and self.too_far is not None and self.too_far(ctx):
            self._walk(ctx)
            return
        goal = np.asarray(self.goal(ctx), dtype=float)
        chain = ArmChain.from_figure(actor.figure, self.side)
        joint = (
            actor.limb2world(actor.figure.names[chain.parent]) @ np.append(chain.joint_offset, 1.0)
        )[:3]
        tool = None if self.tool is None else self.tool(ctx)
        # A goal that no lean before walking can bring within the stretched arm: walk at
        # once, whichever way the actor faces (the walk turns on the way, and arrives facing).
        if can_walk and _beyond_lean(actor, chain, joint, goal, tool):
            self._walk(ctx)
            return
        h = math.radians(actor.heading_deg())
        forward = np.array([math.cos(h), 0.0, -math.sin(h)])
        # i. the front half-space: a goal behind the shoulder's frontal plane needs a turn.
        if float((goal - joint) @ forward) <= 0.0:
            if self.turned or not self._can(ctx, "turn_to") or self.face is None:
                ctx.fail(f"{self.what}: the goal is behind the actor and it cannot turn to it")
                return
            self.turned = True
            ctx.call("turn_to", self._text(ctx, self.face), then=self.attempt)
            return
        align = None if self.align is None else self.align(ctx)
        # Lean a little before walking; once there (or when walking is not possible) lean as
        # far as it takes.
        plan, kind, why = plan_reach(
            actor,
            goal,
            self.side,
            tool=tool,
            align=align,
            max_lean_deg=LEAN_BEFORE_WALK_DEG if can_walk else MAX_LEAN_DEG,
        )
        if (
            plan is not None
            and align is not None
            and can_walk
            and plan.align_error_deg > ALIGN_OK_DEG
        ):
            plan, kind, why = None, "beyond", "cannot keep it upright from here"
        if plan is not None:
            if plan.align_error_deg > ALIGN_OK_DEG:
                ctx.warn(
                    f"{self.what}: the held prop ends {plan.align_error_deg:.0f} deg from upright"
                )
            # a lean bends the torso too: claim it (under queue this may wait, then re-plan)
            if plan.lean_deg is not None and not ctx.widen(
                lean_claim(actor.figure), then=self.attempt
            ):
                return
            self.on_plan(ctx, plan)
            return
        if kind == "close" and not self.stepped and self._can(ctx, "step"):
            self.stepped = True
            ctx.call("step", "back", 0.4, then=self.attempt)
            return
        if kind == "beyond" and can_walk:
            self._walk(ctx)
            return
        ctx.fail(f"{self.what}: {why}" + (" (after walking there)" if self.walked else ""))

    def _walk(self, ctx: SkillContext) -> None:
        """Walk to the place in front of the goal, arriving facing it (``walk_to``'s ``face``:
        the last steps head at it, so no turn in place is needed there), and try again."""
        self.walked, self.turned = True, False
        face = "" if self.face is None else self._text(ctx, self.face)
        ctx.call(
            "walk_to",
            self._text(ctx, self.walk),
            face=face,
            near=APPROACH_NEAR_M,
            face_tol=APPROACH_FACE_DEG,
            then=self.attempt,
        )

    @staticmethod
    def _text(ctx, target) -> str:
        t = target(ctx) if callable(target) else target
        if isinstance(t, str):
            return t
        return f"{float(t[0]):.4f},{float(t[1]):.4f}"


def _lean_range(actor, lean_limb: str, max_lean_deg: float) -> tuple[float, float]:
    """(the lean limb's bend now, the deepest lean tried: ``max_lean_deg`` further forward
    but not past the joint's limit), degrees about its z axis (forward is negative)."""
    fig = actor.figure
    ti = fig.limb_index(lean_limb)
    now = float(actor.angles[ti, 2])
    return now, max(float(fig.limits[ti, 2, 0]), now - max(max_lean_deg, 0.0))


def _beyond_lean(actor, chain: ArmChain, joint: np.ndarray, goal: np.ndarray, tool) -> bool:
    """Whether ``goal`` is farther from the shoulder ``joint`` than the stretched arm (with
    ``tool``) plus the distance that the deepest lean tried before walking
    (:data:`LEAN_BEFORE_WALK_DEG`, within the joint's limit) moves the joint: then no plan
    from here can reach it."""
    deepest = _lean_range(actor, "torso", LEAN_BEFORE_WALK_DEG)[1]
    leaned = parent_pose_leaning(actor, chain, "torso", [deepest])[0]
    gain = float(np.linalg.norm((leaned @ np.append(chain.joint_offset, 1.0))[:3] - joint))
    return float(np.linalg.norm(goal - joint)) > chain.stretched_length(tool) + gain + 1e-6


def stand_point(
    ctx: SkillContext, surface, focus_xz: np.ndarray, slide_m: float = math.inf
) -> np.ndarray:
    """A floor point (x, z) in front of ``surface`` (as the walk planner sees it: a circle of
    its bounding radius or its rectangle), outside by the walker's radius plus a gap, nearest
    to ``focus_xz`` among the places that are free.

    The candidates lie on that outline, the one nearest the focus first, then further along
    it on either side in 0.1 m steps (at most ``slide_m`` along a rectangle's edge, a quarter
    turn round a circle). A place is free when the walker standing there keeps the planning
    margin from every other prop (a chair at a table) and from every other actor, both where
    it stands and where it is walking to (its planned goal): two actors
    fetching from the same counter stand side by side, not on one spot. When no place is
    free the nearest one is returned (the walk then says what is in the way)."""
    actor = ctx.actor
    gap = actor.radius + _STAND_GAP_M
    cands = []
    if surface.shape == "rect":
        inv = rigid_inverse(surface.prop2world)
        f = inv @ np.array([focus_xz[0], 0.0, focus_xz[1], 1.0])
        hx, hz = surface.size[0] / 2.0, surface.size[2] / 2.0
        u, w = float(np.clip(f[0], -hx, hx)), float(np.clip(f[2], -hz, hz))
        # out through the edge nearest the focus, then along it
        dists = {"+x": hx - u, "-x": u + hx, "+z": hz - w, "-z": w + hz}
        edge = min(dists, key=dists.get)
        along, half = (w, hz) if edge in ("+x", "-x") else (u, hx)
        for k in range(41):
            for d in (0.0,) if k == 0 else (0.1 * k, -0.1 * k):
                a = along + d
                if abs(d) > slide_m + 1e-9 or abs(a) > half + 1e-9:
                    continue
                lu, lw = {
                    "+x": (hx + gap, a),
                    "-x": (-hx - gap, a),
                    "+z": (a, hz + gap),
                    "-z": (a, -hz - gap),
                }[edge]
                q = surface.prop2world @ np.array([lu, 0.0, lw, 1.0])
                cands.append(np.array([q[0], q[2]]))
    else:
        c = surface.position
        d = np.asarray(focus_xz, dtype=float) - c
        if float(np.hypot(*d)) < 1e-6:
            d = actor.position() - c
            if float(np.hypot(*d)) < 1e-6:
                d = np.array([1.0, 0.0])
        th0 = math.atan2(d[1], d[0])
        r = surface.radius + gap
        for k in range(10):
            for dth in (0.0,) if k == 0 else (10.0 * k, -10.0 * k):
                th = th0 + math.radians(dth)
                cands.append(c + r * np.array([math.cos(th), math.sin(th)]))
    free = _free_to_stand(ctx, surface)
    return next((p for p in cands if free(p)), cands[0])


def _free_to_stand(ctx: SkillContext, surface):
    """A test ``free(p) -> bool``: whether the actor could stand at floor point ``p`` in front
    of ``surface``: out of the other props grown by its radius + the planning margin, and out
    of the other actors (where they are and where they walk to) grown by the same
    (``walk_to`` would wait for one standing there). The obstacles are gathered once, for
    every candidate point."""
    actor = ctx.actor
    room = actor.radius + PATH_MARGIN_M
    props = [ob.grown(room) for ob in prop_obstacles(ctx.world, (surface.name,))]
    spots = []  # (point, how near is too near)
    for other in ctx.world.cast.actors.values():
        if other is actor:
            continue
        keep = other.radius + room  # walk_to waits for an actor this close to its goal
        spots.append((other.position(), keep))
        if other.planned_path:
            spots.append((np.asarray(other.planned_path[-1], float), keep))

    def free(p: np.ndarray) -> bool:
        return not any(ob.contains(tuple(p)) for ob in props) and all(
            float(np.hypot(*(p - q))) >= keep for q, keep in spots
        )

    return free


def _support_of(ctx: SkillContext, prop):
    """The surface (table, counter, stool) a prop stands on, or None."""
    base = prop.prop2world[:3, 3]
    for s in ctx.world.cast.props.values():
        if s is prop or not s.surface or s.held_by is not None:
            continue
        if abs(s.top_height - base[1]) > 0.02:
            continue
        if _inside_footprint(s, base[[0, 2]], 0.0):
            return s
    return None


def footprint_local(surface, xz):
    p = rigid_inverse(surface.prop2world) @ np.array([xz[0], 0.0, xz[1], 1.0])
    return p[0], p[2]


def _inside_footprint(surface, xz, margin: float) -> bool:
    u, w = footprint_local(surface, xz)
    hx, hz = surface.size[0] / 2.0 - margin, surface.size[2] / 2.0 - margin
    if surface.shape == "rect":
        return abs(u) <= hx + 1e-9 and abs(w) <= hz + 1e-9
    return math.hypot(u, w) <= min(hx, hz) + 1e-9


def parse_point(text: str):
    m = _XYZ.match(str(text))
    if not m:
        return None
    try:
        return np.array([float(m[1]), float(m[2]), float(m[3])])
    except ValueError:
        return None


def walk_target_for(ctx: SkillContext, prop):
    """Where to walk to reach a prop: in front of the surface it stands on, near it (a glass
    on a long counter), or in front of the prop itself."""
    support = _support_of(ctx, prop)
    if support is None:
        return prop.name
    return lambda c: tuple(stand_point(c, support, prop.position, slide_m=GLASS_SLIDE_M))
