"""``walk_to``: the finite-state machine that plans a path and walks it, one decision per
swing (docs/walking.md, "walk_to: the finite-state machine"). Which swing to make is chosen
in :mod:`bas.skills.walking._choice`."""

from __future__ import annotations

import math
from itertools import pairwise

import numpy as np

from bas.errors import SkillError
from bas.planning import PlanResult, path_length, plan_path, segment_is_free
from bas.procedural import SkillContext
from bas.skills.registry import procedure
from bas.skills.walking._choice import _SAFE_M, PERSONAL_M, _SwingChoice
from bas.skills.walking._gait import MAX_TURN_DEG, _turn_to_deg, leg_length_m, step_length_m
from bas.skills.walking._obstacles import _actor_circle, _inside_any, prop_obstacles
from bas.skills.walking._targets import _Target
from bas.skills.walking._walker import _INTENTS, _STANDING, _SWEEP_SWINGS, PATH_MARGIN_M

#: A goal is reached when the body would stand this close (m) to it.
ARRIVE_M = 0.06
#: At a prop or actor the walker turns until it faces it within this, degrees.
FACE_TOL_DEG = 4.0
#: When the walk must end facing something, the last stretch of the path runs straight at it
#: over this length (m), so that the walker arrives facing it instead of turning in place.
LEAD_IN_M = 0.6
#: ... unless the planned path already arrives within this of the facing direction, degrees.
_LEAD_IN_TOL_DEG = 10.0
#: A waypoint where the path bends sharply counts as reached this close (m), if the way on from
#: there is free: a landing 7 cm off it is not worth turning round for a short step.
_CORNER_M = 0.15
_LOOKAHEAD_M = 3.0  # how much of the path ahead is checked for other actors
_MAX_REPLANS = 60  # bounds on the work of one walk_to (with its max_swings)
#: A way round walking actors longer than the way round the props alone by more than this
#: (m) makes the walker stand and let them pass first, at most ``_MAX_YIELDS`` times a walk.
YIELD_DETOUR_M = 1.0
_MAX_YIELDS = 4
_LEAD_COS = math.cos(math.radians(45.0))  # a leader goes this way within 45 degrees
_PURSUIT_M = 1.5  # the walker steers at the planned line this far ahead
_PROGRESS_M = 0.05  # progress along the path that counts (m) ...
_IDLE_SWINGS = 8  # ... within this many swings (re-plan), or twice as many (fail)
_EXACT_M = 0.015  # a waypoint this close is reached whatever lies beyond


def _pursuit_point(a: np.ndarray, b: np.ndarray, p: np.ndarray, ahead: float) -> np.ndarray:
    """The point ``ahead`` metres along the segment a-b beyond the foot of ``p`` on it (b at
    most): steering at it brings a walker that drifted off the planned line back onto it."""
    d = b - a
    n = float(np.hypot(*d))
    if n < 1e-9:
        return b
    t = float(np.clip((p - a) @ d / n, 0.0, n))
    return a + d * min(n, t + ahead) / n


# ---------------------------------------------------------------------------------------------
# walk_to: the finite-state machine.


class _WalkTo(_SwingChoice):
    """Plan, then per swing: look for actors in the way (re-plan), aim at the next waypoint,
    choose the leg, the turn and the stride so that the swing lands on the waypoint; at the
    goal turn to face a prop or actor target and close the feet."""

    def __init__(
        self,
        ctx,
        target: _Target,
        stage,
        stride,
        max_swings,
        face: _Target | None = None,
        near: float = ARRIVE_M,
        face_tol: float = FACE_TOL_DEG,
    ):
        super().__init__(ctx, stage, stride, max_swings)
        self.target = target
        self.near = max(float(near), ARRIVE_M)  # the goal is reached this close (m)
        self.face_tol = max(float(face_tol), FACE_TOL_DEG)  # and faced within this (deg)
        self.face_target = face  # what to face at the goal, instead of the target itself
        self.face_square = False  # face square to a rectangle's side (else at the point)
        self.yields = 0  # times it stood to let a walking actor pass rather than go round
        self.path: list[np.ndarray] = []
        self.i = 0
        self.goal = None
        self.face = None
        self.known: set[str] = set()  # actors that the current plan goes round
        self.occupants: set[str] = set()  # actors standing on the goal
        self.target_seen = None  # where an actor target was when the goal was chosen
        self.best_left = math.inf  # the least path length still to go so far, metres
        self.idle_swings = 0  # swings since that last improved
        self._props_at = None  # (frame, grown props, their clearance): see props_in_the_way
        # a target that is not in the way (a glass on a counter) is not an obstacle either
        self.exclude_props: tuple[str, ...] = (
            (target.prop.name,) if target.kind == "prop" and not target.prop.obstacle else ()
        )

    def fail_now(self, ctx, reason: str) -> None:
        msg = f"walk_to {self.target.text!r}: {reason}"
        if self.swings == 0 and self.feet_down():
            ctx.fail(msg)
        else:
            self.stop(ctx, fail=msg)

    # -- planning ------------------------------------------------------------------------
    def plan(self, pos: np.ndarray) -> str | None:
        """Choose the goal and plan a path to it; returns a failure reason or None."""
        self.replans += 1
        world, cast = self.world, self.world.cast
        props = prop_obstacles(world, self.exclude_props)
        nearby = set(
            cast.actors_near_segment(pos, self.target.centre(), margin=2.0, exclude=(self.name,))
        )
        if self.target.kind == "actor":
            nearby.add(self.target.other.name)
        goals = self.goals(pos, props + [_actor_circle(cast.actors[n]) for n in nearby])
        last = None
        for goal, face in goals:
            if self.face_target is not None:
                face = self.face_target.facing_point(goal, self.face_target.centre())
                if float(np.hypot(*(np.asarray(face) - goal))) < self.radius:
                    return (
                        f"face {self.face_target.text!r} is at the goal (within the body's "
                        f"radius, {self.radius:.2f} m): there is no way to face it there"
                    )
            known, occupants = set(), set()
            if self.target.kind == "actor":
                known.add(self.target.other.name)
            for ob in props:  # the body must fit at the goal; the margin is for the way there
                if ob.grown(self.radius).contains(goal):
                    return (
                        f"goal ({goal[0]:.3f}, {goal[1]:.3f}) is inside obstacle "
                        f"{ob.name!r} (grown by the walker's radius of {self.radius:.2f} m)"
                    )
            plain = None  # the length of the way round the props alone
            for _ in range(5):  # plan, ask who is on the way, plan round them too
                known &= set(cast.actors)  # an actor may have left the scene
                obs = props + [self.actor_obstacle(n) for n in sorted(known)]
                res = self.plan_to(pos, goal, face, [self.grow(o, goal) for o in obs])
                if not res.ok:
                    break
                if plain is None and not known:
                    plain = path_length(tuple(pos), res.waypoints)
                pts = [tuple(pos)] + list(res.waypoints)
                near = set()
                for a, b in pairwise(pts):
                    near |= set(
                        cast.actors_near_segment(a, b, margin=self.clearance, exclude=(self.name,))
                    )
                near = {n for n in near if not self.leading(n, pos, goal)}
                for n in list(near):  # standing on the goal: wait for them later
                    o = cast.actors[n]
                    if np.hypot(*(o.position() - goal)) < o.radius + self.clearance:
                        occupants.add(n)
                        near.discard(n)
                if near <= known:
                    break
                known |= near
            last = res
            if res.ok and plain is not None and self.yields < _MAX_YIELDS:
                # a long way round someone walking across: let them pass (bounded) instead
                walking = sorted(n for n in known if n in cast.actors and self.walking_on(n))
                if walking and path_length(tuple(pos), res.waypoints) > plain + YIELD_DETOUR_M:
                    self.yields += 1
                    return f"actor:{walking[0]}:letting {walking[0]!r} pass"
            if res.ok:
                self.goal, self.face = np.asarray(goal, float), face
                t = self.face_target or self.target
                self.face_square = t.kind == "prop" and t.prop.shape == "rect"
                self.path = [np.asarray(w, float) for w in res.waypoints]
                self.i = 0
                self.known, self.occupants = known, occupants
                if self.target.kind == "actor":
                    self.target_seen = self.target.other.position().copy()
                self.actor.planned_path = [tuple(map(float, pos))] + [
                    tuple(map(float, w)) for w in res.waypoints
                ]
                return None
            if res.blocking in cast.actors:
                return f"actor:{res.blocking}:{res.reason}"
        if last is None:
            return f"no free place to stand near {self.target.text!r}"
        why = last.reason
        if last.blocking and repr(last.blocking) not in why:
            why += f"; the way is blocked by {last.blocking!r}"
        return why

    def plan_to(self, pos, goal, face, grown) -> PlanResult:
        """Plan from ``pos`` to ``goal`` round the ``grown`` obstacles. When the walk ends
        facing ``face`` and the plan's last segment does not already head that way (within
        ``_LEAD_IN_TOL_DEG``), the path is planned to a lead-in point ``LEAD_IN_M`` short of
        the goal on the line from ``face`` instead, and then straight on to the goal: the last
        steps head at what is to be faced, so the walker arrives facing it rather than turning
        in place there. The plain plan is kept when the lead-in is blocked, or longer than the
        plain path by more than ``LEAD_IN_M`` (about what the turn in place it saves costs)."""
        res = plan_path(tuple(pos), tuple(goal), grown)
        if not res.ok or face is None:
            return res
        goal = np.asarray(goal, float)
        u = np.asarray(face, float) - goal
        n = float(np.hypot(*u))
        if n < 1e-6 or float(np.hypot(*(goal - pos))) < LEAD_IN_M:
            return res
        u /= n
        pts = [tuple(pos)] + list(res.waypoints)
        seg = goal - np.asarray(pts[-2], float)
        if float(np.hypot(*seg)) < 1e-6:
            return res
        off = math.degrees(math.atan2(abs(seg[0] * u[1] - seg[1] * u[0]), float(seg @ u)))
        if off <= _LEAD_IN_TOL_DEG:
            return res
        lead = goal - u * LEAD_IN_M
        if not segment_is_free(tuple(lead), tuple(goal), grown):
            return res
        via = plan_path(tuple(pos), tuple(lead), grown)
        if not via.ok:
            return res
        waypoints = via.waypoints + (tuple(map(float, goal)),)
        start = tuple(pos)
        if path_length(start, waypoints) > path_length(start, res.waypoints) + LEAD_IN_M:
            return res
        return PlanResult(True, waypoints, expansions=res.expansions + via.expansions)

    def grow(self, ob, goal):
        """An obstacle grown for planning: by the walker's radius and the margin, or by the
        radius alone when the goal lies in its margin (a place near a table is reachable)."""
        grown = ob.grown(self.clearance)
        if grown.contains(goal):
            return ob.grown(self.radius + _SAFE_M)
        return grown

    def goals(self, pos, obstacles):
        if self.target.is_point:
            yield self.target.point, None
            return
        tried = 0
        for p, f in self.target.stand_points(pos, self.radius):
            if _inside_any(p, obstacles, self.clearance):
                continue
            yield p, f
            tried += 1
            if tried >= 6:
                return

    # -- the state machine ---------------------------------------------------------------
    def start(self, ctx: SkillContext) -> None:
        pos, _ = self.rest()
        self.look()
        if self.replan(ctx, pos):
            self.decide(ctx)

    def need_replan(self, pos) -> bool:
        """Whether another actor (or the area it is about to sweep) is on the path ahead: the
        cast's broadcast query finds who is near each segment, then each one's obstacle is
        tested against the segment."""
        cast = self.world.cast
        if self.known - set(cast.actors):
            return True  # an actor the path goes round has left the scene: take the short way
        if self.known and self.goal is not None and self.detour_is_needless(pos):
            return True  # the actors the path goes round have passed: take the short way
        if (
            self.target.kind == "actor"
            and self.target_seen is not None
            and np.hypot(*(self.target.other.position() - self.target_seen)) > 0.25
        ):
            return True  # the actor walked to has moved: choose where to stand afresh
        sweep = max([float(np.hypot(*v)) for v in self.velocity.values()] + [0.0])
        sweep *= _SWEEP_SWINGS * 3 * self.stage
        pts = [pos] + self.path[self.i :]
        run = 0.0
        for a, b in pairwise(pts):
            near = (
                set(
                    cast.actors_near_segment(a, b, margin=self.radius + sweep, exclude=(self.name,))
                )
                - self.occupants
            )
            if self.target.kind == "actor":
                near.discard(self.target.other.name)
            for n in near:
                if self.leading(n, pos):
                    continue
                if not segment_is_free(
                    tuple(a), tuple(b), (self.actor_obstacle(n).grown(self.radius),)
                ):
                    return True
            run += float(np.hypot(*(b - a)))
            if run > _LOOKAHEAD_M:
                break
        return False

    def detour_is_needless(self, pos) -> bool:
        """Whether the way left goes round actors (``known``) although the straight way to the
        goal is now free of them and keeps the planning clearance from the props, and is more
        than 0.3 m shorter: someone who crossed in front has passed."""
        goal = self.goal
        left = self.path_left(pos)
        lead_in = LEAD_IN_M if self.face is not None else 0.0  # plan_to's lead-in: by design
        if left < float(np.hypot(*(goal - pos))) + 0.3 + lead_in:
            return False
        cast = self.world.cast
        grown = [
            self.actor_obstacle(n).grown(self.clearance)
            for n in sorted(self.known)
            if n in cast.actors
        ]
        grown += [self.grow(o, goal) for o in prop_obstacles(self.world, self.exclude_props)]
        return segment_is_free(tuple(pos), tuple(goal), grown)

    def path_left(self, pos) -> float:
        """The length of the way left, metres: from ``pos`` to waypoint ``i`` and on."""
        return float(np.hypot(*(self.path[self.i] - pos))) + sum(
            float(np.hypot(*(b - a))) for a, b in pairwise(self.path[self.i :])
        )

    def leading(self, name: str, pos, goal=None) -> bool:
        """Whether actor ``name`` leads this walker: it is ahead, walks the same way (within
        45 degrees) at least 0.8 times as fast, and at the walker's own pace their distance
        shrinks by at most a fifth of that pace. The path is not planned round a leader, and
        it does not make the walker re-plan: following someone in from the door needs no
        detour. The swing checks
        still keep clear of where it will be (:meth:`room`), and once it stops or turns back
        it no longer leads and is planned round like anyone else. One bound for (near) this
        walker's ``goal`` — the goal being planned, by default the planned one — is a rival,
        never a leader."""
        if self.target.kind == "actor" and self.target.other.name == name:
            return False
        o = self.world.cast.actors[name]
        goal = self.goal if goal is None else goal  # the one being planned, or the planned one
        if (
            goal is not None
            and o.planned_path
            and float(np.hypot(*(np.asarray(o.planned_path[-1]) - goal)))
            < (o.radius + self.radius + PERSONAL_M)
        ):
            return False  # both make for one spot: not a leader but a rival (the later waits)
        v = self.velocity.get(name)
        if v is None or float(np.hypot(*v)) < 1e-3:
            return False  # standing still: an obstacle
        h = math.radians(self.rest()[1])
        fwd = np.array([math.cos(h), -math.sin(h)])
        own = step_length_m(self.stride, leg_length_m(self.actor.figure)) / (3 * self.stage)
        rel = self.world.cast.actors[name].position() - np.asarray(pos, float)
        along, dist = float(v @ fwd), float(np.hypot(*rel))
        closing = -float(rel @ (v - own * fwd)) / max(dist, 1e-9)  # m a frame, + when closing
        return (
            float(rel @ fwd) > 0.0
            and along >= float(np.hypot(*v)) * _LEAD_COS
            and along >= 0.8 * own
            and closing <= 0.2 * own
        )

    def walking_on(self, name: str) -> bool:
        """Whether actor ``name`` is walking on: the swing it published moves it by more than
        5 cm. One that stands waiting (``_STANDING``: it is only closing its feet) does not
        count, so that two walkers do not both stand and wait for each other."""
        o = self.world.cast.actors[name]
        if _STANDING.get(o, -1) > self.world.time:
            return False
        intent = _INTENTS.get(o)
        if intent is None or intent[0][-1] <= self.world.time:
            return False
        pts = intent[1]
        return float(np.hypot(*(pts[-1] - pts[0]))) > 0.05

    def replan(self, ctx, pos) -> bool:
        """Plan afresh from ``pos``; False when the walk must wait (an actor in the way) or
        fail (no path), which this has then arranged."""
        why = self.plan(pos)
        if why is None:
            return True
        if why.startswith("actor:"):
            self.wait(ctx, why.split(":", 2)[2])
        else:
            self.fail_now(ctx, why)
        return False

    def decide(self, ctx: SkillContext) -> None:
        self._props_at = None  # look at the props afresh for this decision
        if self.swings >= self.max_swings:
            self.fail_now(ctx, f"gave up after {self.max_swings} swings")
            return
        pos, heading = self.rest()
        self.look()
        if not self.path:  # the first plan waited for an actor: there is no path yet
            if not self.replan(ctx, pos):
                return
        elif self.replans < _MAX_REPLANS and self.need_replan(pos):
            if not self.replan(ctx, pos):
                return
        # someone standing on the goal: wait near it rather than walk into them
        for n in sorted(self.occupants):
            o = self.world.cast.actors.get(n)
            if o is None:
                continue
            if np.hypot(*(o.position() - self.goal)) < o.radius + self.clearance:
                if np.hypot(*(pos - self.goal)) < o.radius + self.radius + 1.0:
                    self.wait(ctx, f"the goal is occupied by {n!r}")
                    return
            else:
                self.occupants.discard(n)
        step_m = step_length_m(self.stride, leg_length_m(self.actor.figure))
        while True:
            w = self.path[self.i]
            last = self.i == len(self.path) - 1
            d = w - pos
            dist = float(np.hypot(*d))
            if dist < self.near and last:
                self.arrive(ctx)
                return
            if not last:
                # reached (a sharp corner within _CORNER_M), or a gentle bend within a step: aim
                # past it, if the way on from here keeps the clearance (else land on it first)
                reached = dist < _CORNER_M or (dist < step_m and self.corner_deg(self.i) < 20.0)
                if reached and (dist < _EXACT_M or self.free_to(pos, self.path[self.i + 1])):
                    self.i += 1
                    continue
            break
        left = self.path_left(pos)
        if left < self.best_left - _PROGRESS_M:
            self.best_left, self.idle_swings = left, 0
        else:
            self.idle_swings += 1
            if self.idle_swings > 2 * _IDLE_SWINGS:
                self.fail_now(
                    ctx,
                    f"no progress from ({pos[0]:.2f}, {pos[1]:.2f}) in {self.idle_swings} swings",
                )
                return
            if self.idle_swings % _IDLE_SWINGS == 0:
                self.best_left = math.inf  # a fresh plan is measured afresh
                if not self.replan(ctx, pos):  # no path (fail), or an actor in the way (wait)
                    return
                self.decide_on(ctx, pos, heading)
                return
        self.decide_on(ctx, pos, heading)

    def decide_on(self, ctx: SkillContext, pos, heading) -> None:
        """Choose and schedule the next swing towards waypoint ``self.i``."""
        w = self.path[self.i]
        prev = self.path[self.i - 1] if self.i > 0 else np.asarray(self.actor.planned_path[0])
        aim = _pursuit_point(prev, w, pos, _PURSUIT_M)
        e = aim - pos
        err = _turn_to_deg(e, heading)
        t_want = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, err))
        pick = self.choose(t_want, w, prev, pos)
        if pick is None or (pick[1] < 1e-6 and abs(pick[2]) < 1.0):
            pick = self.escape(pos) or pick
        if pick is None or (pick[1] < 1e-6 and abs(pick[2]) < 1.0):
            # no safe move, or one that goes nowhere (changing the support foot in place)
            self.stalls += 1
            if self.stalls > 6:
                self.fail_now(
                    ctx,
                    f"cannot move on from ({pos[0]:.2f}, {pos[1]:.2f}) without "
                    "entering an obstacle",
                )
                return
            if pick is None or self.stalls % 3 == 0:
                if not self.replan(ctx, pos):  # plan afresh from here
                    return
            if pick is None:
                self.wait(ctx, "no safe step")
                return
        else:
            self.stalls = 0
        self.swing(ctx, *pick)

    def free_to(self, a, b) -> bool:
        """Whether the straight way a-b keeps half the planning margin from the props (or,
        for a walker already closer at ``a``, the room it has there). That is enough to aim
        past a waypoint: the swing checks keep the body out of the props, and an arc of
        waypoints round a chair (16 degrees apart) is then walked with full strides along its
        chords instead of a short step onto each waypoint."""
        props = prop_obstacles(self.world, self.exclude_props)
        room = float(self.props_in_the_way()[1](np.asarray(a, float)[None])[0])
        grow = self.radius + max(0.0, min(PATH_MARGIN_M / 2.0, room - _SAFE_M))
        return segment_is_free(tuple(a), tuple(b), [o.grown(grow) for o in props])

    def corner_deg(self, i: int) -> float:
        """How sharply the path bends at waypoint ``i``, degrees (180 at the goal)."""
        if i + 1 >= len(self.path):
            return 180.0
        prev = self.path[i - 1] if i > 0 else np.asarray(self.actor.planned_path[0])
        a, b = self.path[i] - prev, self.path[i + 1] - self.path[i]
        return abs(math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], float(a @ b))))

    def arrive(self, ctx: SkillContext) -> None:
        if self.face is not None and self.face_swings < 8:
            pos, heading = self.rest()
            if self.face_square:
                d = self.face - self.goal  # square to the side it stands at
            else:
                d = self.face - pos  # at the centre
            err = _turn_to_deg(d, heading)
            if abs(err) > self.face_tol:
                self.face_swings += 1
                self.turn_swing(ctx, err, 45.0, then=lambda c: self.arrive(c))
                return
        self.stop(ctx)


@procedure("walk_to")
def walk_to(
    ctx: SkillContext,
    target: str,
    stage: int = 0,
    stride: float = 1.0,
    max_swings: int = 300,
    face: str = "",
    near: float = 0.0,
    face_tol: float = 0.0,
):
    """Walk to ``target`` round the obstacles (seed 4.3.8, 4.4).

    ``target`` is a point ``"x,z"`` (metres), an area (its centre), a prop or another actor; for
    a prop or an actor the walker stops in front of it (its edge + the walker's radius +
    ``STAND_GAP_M``) and turns to face it. The path is planned round the props with
    ``obstacle=True`` and the actors on the way (circles, or the area a walking one sweeps; the
    cast's broadcast query), grown by the walker's radius + ``PATH_MARGIN_M``, and re-planned
    whenever another actor steps onto it. An actor walking ahead the same way is followed, not
    planned round; when the way round actors walking across is more than ``YIELD_DETOUR_M``
    longer than the way round the props alone, the walker stands for a swing and lets them
    pass (at most 4 times). Each swing chooses the leg,
    the turn (at most 70 degrees) and the stride (at most ``stride`` of a full one) so that the
    last step lands on the goal. ``face`` (a point "x,z", prop, area or actor; "" for none)
    is what to face at the goal instead: the path's last stretch then runs straight at it
    (``LEAD_IN_M``) when it can, so the walker arrives facing it, and any rest of the turn is
    made in place. ``near`` (m) and ``face_tol`` (degrees) loosen the arrival: the walk ends
    when the body would stand within ``near`` of the goal (at least ``ARRIVE_M``, the
    default), facing what it faces within ``face_tol`` (at least ``FACE_TOL_DEG``, the
    default), for a skill that only needs to be roughly there (the approach of a reach, a
    walk out through an exit). The planned waypoints are kept in ``actor.planned_path`` (the
    start first). Fails (``ctx.fail``) when the goal is inside an obstacle, no path exists, or
    after ``max_swings`` swings; the feet are closed first.
    """
    for pname, value, unit in (
        ("near", near, "a distance in metres"),
        ("face_tol", face_tol, "an angle in degrees"),
    ):
        if not math.isfinite(float(value)) or float(value) < 0.0:
            raise SkillError(f"walk_to: {pname} must be {unit} >= 0, got {value!r}")
    t = _Target(ctx.world, ctx.actor.name, str(target))
    f = None
    if str(face):
        try:
            f = _Target(ctx.world, ctx.actor.name, str(face))
        except SkillError as e:
            raise SkillError(f"walk_to face {str(face)!r}: {e}") from None
    w = _WalkTo(ctx, t, stage, stride, max_swings, face=f, near=near, face_tol=face_tol)
    w.start(ctx)
