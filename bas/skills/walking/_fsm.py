"""``walk_to``: the finite-state machine that plans a path and walks it, one decision per
swing (docs/walking.md, "walk_to: the finite-state machine"). It composes three parts: the
planner (:mod:`bas.skills.walking._planner`, a typed outcome per plan), the swing chooser
(:mod:`bas.skills.walking._choice`, a :class:`Swing` per decision) and the walker that makes
the swings (:mod:`bas.skills.walking._walker`)."""

from __future__ import annotations

import math
import re

import numpy as np

from bas.errors import SkillError, did_you_mean
from bas.planning import segment_is_free
from bas.procedural import SkillContext
from bas.skills.registry import procedure
from bas.skills.walking import _passing
from bas.skills.walking._choice import _SAFE_M, PERSONAL_M, _SwingChooser
from bas.skills.walking._crowd import crowd_of
from bas.skills.walking._density import pace_stride
from bas.skills.walking._finish import side_step_onto
from bas.skills.walking._gait import (
    MAX_TURN_DEG,
    _turn_to_deg,
    check_speed,
    leg_length_m,
    step_length_m,
    walk_pace,
)
from bas.skills.walking._giveway import ask_way, note_arrival
from bas.skills.walking._obstacles import prop_obstacles
from bas.skills.walking._passing import CrowdPlanner, deadline_of, side_step
from bas.skills.walking._places import (
    _SHUT_M,
    actor_in_the_way,
    closing_fits,
    is_walking,
    occupies_within,
    shuts_out,
    step_aside,
    wait_for_path,
    walker_beside,
    walks_of,
    yields,
)
from bas.skills.walking._planner import (
    LEAD_IN_M,
    YIELD_DETOUR_M,
    NoPath,
    Planned,
    WaitFor,
    _Planner,
    pursuit_point,
)
from bas.skills.walking._targets import _Target
from bas.skills.walking._walker import _MAX_WAITS, PATH_MARGIN_M, _Walker
from bas.skills.walking._watchdog import (
    _AHEAD_M,
    _CROWD_IDLE_SWINGS,
    _STUCK_DECISIONS,
    blocked_by,
    over_bound,
    stuck,
    watch_progress,
)

__all__ = ["walk_to", "ARRIVE_M", "FACE_TOL_DEG", "LEAD_IN_M", "YIELD_DETOUR_M"]

#: How ``walk_to`` avoids other walkers: planning round them (the default), or ORCA.
AVOID_MODES = ("plan", "orca")
#: A goal is reached when the body would stand this close (m) to it.
ARRIVE_M = 0.06
#: At a prop or actor the walker turns until it faces it within this, degrees.
FACE_TOL_DEG = 4.0
#: A waypoint where the path bends sharply counts as reached this close (m), if the way on from
#: there is free: a landing 7 cm off it is not worth turning round for a short step.
_CORNER_M = 0.15
_MAX_REPLANS = 60  # bounds on the work of one walk_to (with its max_swings)
_PURSUIT_M = 1.5  # the walker steers at the planned line this far ahead
_EXACT_M = 0.015  # a waypoint this close is reached whatever lies beyond
_JAM_STANDS = 4  # standing this many decisions in a row for walkers is a jam ...
_JAM_SWINGS = 8  # ... which it walks out of as among standing actors for this many swings
_BLOCK_M = 0.5  # an actor this close (m, between the circles) to the way is in it
_FROM = re.compile(r"from \(-?[\d.]+, -?[\d.]+\)")  # the place a failure's reason names


class _WalkTo:
    """Plan (:class:`_Planner`), then per swing: re-plan when an actor steps into the way, aim
    at the next waypoint, let the :class:`_SwingChooser` choose the swing that lands on it and
    the :class:`_Walker` make it; at the goal turn to face a prop or actor target and close the
    feet. The state between swings is the route (the last :class:`Planned`), the waypoint
    aimed at and the counters that bound the work."""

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
        avoid: str = "plan",
    ):
        self.body = body = _Walker(ctx, stage, stride, max_swings)
        self.world, self.actor = ctx.world, ctx.actor
        self.target = target
        self.near = max(float(near), ARRIVE_M)  # the goal is reached this close (m)
        self.face_tol = max(float(face_tol), FACE_TOL_DEG)  # and faced within this (deg)
        # a target that is not in the way (a glass on a counter) is not an obstacle either
        exclude = (target.prop.name,) if target.kind == "prop" and not target.prop.obstacle else ()
        self.exclude_props: tuple[str, ...] = exclude
        # among walkers planned round (the default): one passing over a far goal is not
        planner = _Planner if avoid == "orca" else CrowdPlanner
        self.planner = planner(body, target, face, exclude)
        self.chooser = _SwingChooser(body, exclude)
        self.route: Planned | None = None
        self.path: list[np.ndarray] = []
        self.i = 0  # the waypoint aimed at
        self.occupants: set[str] = set()  # actors standing on the goal
        self.replans = 0
        self.face_swings = 0
        self.stalls = 0
        self.best_left = math.inf  # the least path length still to go so far, metres
        self.idle_swings = 0  # swings since that last improved
        # among other walkers (docs/walking.md, "Crowds")
        self.crowd = crowd_of(self.world)
        self.process = ctx.process
        self.name = ctx.actor.name
        self.orca = avoid == "orca"  # walkers avoided by ORCA (else planned round, as ever)
        if self.orca:
            self.planner.avoids = self.avoids
            self.chooser.crowd_mode = True
        self.crowd_stands = 0  # decisions in a row it stood making way for other walkers
        self.made_way = False  # whether it stood for walkers since it last made progress
        self.jam_until = 0  # walks as among standing actors until this many swings: jammed
        # waits for walkers in the way since the last progress: not counted in _MAX_WAITS,
        # more than _CROWD_IDLE_SWINGS of them fail the walk
        self.crowd_waits = 0
        self.best_dist = math.inf  # the body's least straight distance to the goal, metres
        self.far_decisions = 0  # decisions since that last improved
        self.stuck_limit = _STUCK_DECISIONS  # far_decisions that fail it (more once it asked)
        self.taking = False  # it took its place at its last decision (_places.shuts_out)
        self.yields_to: str | None = None  # it stepped off the goal of (_places.yields)
        self.boxed_on: str | None = None  # on the goal of, with no step off (step_aside)
        self.stepped_off = False  # whether it stepped off another's goal to give up
        self.started = ctx.world.time  # the frame the walk began
        self.deadline: float | None = None  # the frame it fails by (walk_time_bound_s)
        self.side_steps = 0  # side steps in a row (side_step)

    def fail_now(self, ctx, reason: str) -> None:
        if not self.stepped_off and self.body.swings and self.route is not None:
            # giving up on another walker's goal would keep it out for good: step off first
            self.stepped_off = True
            pos, heading = self.body.rest()
            if step_aside(self, ctx, None, pos, heading, then=lambda c: self.fail_now(c, reason)):
                return
        self.crowd.leave(self)  # closing the feet: no longer walking among the others
        self.leave()
        if self.body.swings == 0 and self.body.feet_down():
            ctx.fail(f"walk_to {self.target.text!r}: {reason}")
            return
        self.chooser.forget()
        close = self.closing_fits()
        # the place a reason names is where the body ends: after a step off another's goal,
        # over its support foot, or (feet left apart) where it stands
        end = self.body.rest()[0] if close else self.actor.position()
        reason = _FROM.sub(f"from ({end[0]:.2f}, {end[1]:.2f})", reason, count=1)
        self.body.stop(ctx, fail=f"walk_to {self.target.text!r}: {reason}", close=close)

    # -- what the crowd reads (bas.skills.walking._crowd) ---------------------------------
    @property
    def due(self) -> int | None:
        return self.body.due

    def intent(self):
        return self.body.intent()

    def rest(self):
        return self.body.rest()

    # -- waiting ------------------------------------------------------------------------
    def closing_fits(self) -> bool:
        """:func:`bas.skills.walking._places.closing_fits` for this walk."""
        return closing_fits(self)

    def wait(
        self, ctx: SkillContext, why: str, then, count: bool = True, blocker: str | None = None
    ) -> None:
        """:meth:`_Walker.wait`, closing the feet only where that carries the body into
        nobody (:meth:`closing_fits`). A wait for ``blocker``, an actor walking (it will move
        on), does not count against the walker's waits: it makes way, bounded by the walk's
        progress instead (more than ``_CROWD_IDLE_SWINGS`` such waits since the last
        progress fail the walk, naming it)."""
        if blocker is not None and self.is_walking(blocker):
            self.made_way, count = True, False
            self.crowd_waits += 1
            if self.crowd_waits > _CROWD_IDLE_SWINGS:
                self.fail_now(ctx, f"{why}; gave up after waiting {_CROWD_IDLE_SWINGS} times")
                return
        if count and self.body.waits >= _MAX_WAITS:  # the last wait: give up (fail_now)
            self.fail_now(ctx, f"{why}; gave up after waiting {_MAX_WAITS} times")
            return
        self.chooser.forget()
        self.body.wait(ctx, why, then=then, count=count, close=self.closing_fits())

    def wait_off_goals(self, ctx, pos, heading, why: str, blocker: str, keep=None) -> None:
        """Wait for ``blocker`` (:meth:`wait`, deciding after), first stepping off any other
        walk's goal the body stands on (:func:`step_aside`: of two on each other's goals,
        ``keep`` the other, the later steps off), then out of its way (``out_of_the_way``)."""
        if not step_aside(self, ctx, keep, pos, heading):
            if not _passing.out_of_the_way(self, ctx, blocker, pos, heading):
                self.wait(ctx, why, then=self.decide, blocker=blocker)

    # -- taking turns for places, the walks under way (bas.skills.walking._places) --------
    def shuts_out(self, goal, here=None) -> str | None:
        """:func:`bas.skills.walking._places.shuts_out` for this walk."""
        return shuts_out(self, goal, here)

    def leave(self) -> None:
        """No longer a walk under way (it ends or fails)."""
        walks = walks_of(self.world)
        if walks.get(self.name) is self:
            del walks[self.name]

    def is_walking(self, name: str) -> bool:
        """Whether actor ``name`` has a ``walk_to`` under way (it will move on)."""
        return is_walking(self.world, name)

    # -- the state machine ---------------------------------------------------------------
    def start(self, ctx: SkillContext) -> None:
        self.free_stride = self.body.stride  # its pace with nobody close ahead
        if self.orca:
            self.crowd.join(self)
        walks_of(self.world)[self.name] = self
        pos, _ = self.body.rest()
        self.body.look()
        planned = self.replan(ctx, pos)
        self.deadline = deadline_of(self, pos)
        if planned:
            self.decide(ctx)

    def replan(self, ctx, pos) -> bool:
        """Plan afresh from ``pos`` and follow the new route; False when the walk must wait
        (an actor in the way) or fail (no path), which this has then arranged."""
        self.replans += 1
        outcome = _passing.keep_heading(self, pos, self.planner.plan(pos))  # turns cost
        if isinstance(outcome, Planned):
            self.route = outcome
            self.path, self.i = list(outcome.path), 0
            self.occupants = set(outcome.occupants)
            self.actor.planned_path = list(outcome.planned_path)
            return True
        if isinstance(outcome, WaitFor):
            if not ask_way(self, ctx, pos, blocked=True):  # one that arrived may make way
                wait_for_path(self, ctx, pos, outcome)
        else:
            assert isinstance(outcome, NoPath)
            if not ask_way(self, ctx, pos, blocked=True):  # one that arrived may make way
                self.fail_now(ctx, outcome.reason)
        return False

    def decide(self, ctx: SkillContext) -> None:
        body = self.body
        self.taking = False
        self.chooser.forget()  # look at the props afresh for this decision
        if body.swings >= body.max_swings:
            self.fail_now(ctx, f"gave up after {body.max_swings} swings")
            return
        pos, heading = body.rest()
        body.look()
        why = over_bound(self, pos, _AHEAD_M if self.orca else None)
        if why is not None:
            self.fail_now(ctx, why)
            return
        if not self.orca and self.route is not None and stuck(self, ctx, pos):
            return  # it failed, or asks an arrived walker in its way to make way
        if not self.path:  # the first plan waited for an actor: there is no path yet
            if not self.replan(ctx, pos):
                return
        elif self.replans < _MAX_REPLANS and self.planner.needs_replan(
            self.route, self.path, self.i, self.occupants, pos
        ):
            if not self.replan(ctx, pos):
                return
        body.stride = pace_stride(self, pos)  # shorter steps in a dense crowd ahead
        goal = self.route.goal
        # someone standing on the goal: wait near it rather than walk into them
        for n in sorted(self.occupants):
            o = self.world.cast.actors.get(n)
            if o is None:
                continue
            if np.hypot(*(o.position() - goal)) < occupies_within(self, n):
                if np.hypot(*(pos - goal)) < o.radius + body.radius + 1.0 or yields(self, n):
                    self.wait_off_goals(ctx, pos, heading, f"the goal is occupied by {n!r}", n, n)
                    return
            else:
                self.occupants.discard(n)
        step_m = step_length_m(body.stride, leg_length_m(self.actor.figure))
        # about to take its place: not while that would shut another walker out of its own
        if float(np.hypot(*(goal - pos))) < _SHUT_M + step_m:
            shut = self.shuts_out(goal, pos)
            if shut is not None:
                why = f"letting {shut!r} reach its place first"
                self.wait_off_goals(ctx, pos, heading, why, shut)
                return
            self.taking = True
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
        if watch_progress(self, ctx, pos, heading):
            return
        self.decide_on(ctx, pos, heading)

    # -- among other walkers -------------------------------------------------------------
    def pace_mps(self) -> float:
        """The walker's speed at its stride, m/s (docs/walking.md, "Step length and speed")."""
        step_m = step_length_m(self.body.stride, leg_length_m(self.actor.figure))
        return step_m * self.world.fps / (3 * self.body.stage)

    def aim(self, pos) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The waypoint aimed at, the one before it, and the pursuit point on the way."""
        w = self.path[self.i]
        prev = self.path[self.i - 1] if self.i > 0 else np.asarray(self.actor.planned_path[0])
        return w, prev, pursuit_point(prev, w, pos, _PURSUIT_M)

    def preferred_velocity(self) -> np.ndarray:
        """The velocity (m/s) this walker would take alone: at its pace towards the pursuit
        point of its plan, slowing to land on the goal with its last swing."""
        if not self.path:
            return np.zeros(2)
        pos = self.body.rest()[0]
        _, _, aim = self.aim(pos)
        d = aim - pos
        n = float(np.hypot(*d))
        if n < 1e-9:
            return np.zeros(2)
        speed = self.pace_mps()
        if self.i == len(self.path) - 1:
            speed = min(speed, n * self.world.fps / (3 * self.body.stage))
        return d / n * speed

    def avoids(self, name: str, goal) -> bool:
        """Whether this walker leaves actor ``name`` to ORCA on the way rather than planning
        round it: a walker, unless this one is stuck among walkers (``jammed``) or the other
        makes for a spot within reach of this one's ``goal`` (a rival for the spot: planned
        round, and waited for when it stands there, as before)."""
        if not self.crowd.is_walking(name) or self.jammed():
            return False
        o = self.world.cast.actors[name]
        if goal is not None and o.planned_path:
            reach = o.radius + self.body.radius + PERSONAL_M
            if float(np.hypot(*(np.asarray(o.planned_path[-1]) - goal))) < reach:
                return False
        return True

    def jammed(self) -> bool:
        """Stuck among walkers: it stood making way ``_JAM_STANDS`` times in a row lately.
        For the next ``_JAM_SWINGS`` swings it walks as among standing actors (the seed's
        way: it plans round them, waits or yields), which gets it out of a gridlock that the
        gait cannot turn out of with ORCA's velocities alone."""
        return self.body.swings < self.jam_until

    def landing(self) -> bool:
        """Whether the next swing can land on the goal (within a full step of it): that
        swing is chosen as alone, its checks keeping clear of the other actors."""
        if not self.path or self.i != len(self.path) - 1:
            return False
        step_m = step_length_m(self.body.stride, leg_length_m(self.actor.figure))
        return float(np.hypot(*(self.path[-1] - self.body.rest()[0]))) < step_m

    def decide_on(self, ctx: SkillContext, pos, heading) -> None:
        """Choose and schedule the next swing towards waypoint ``self.i``; among other
        walkers, towards where the velocity the frame's ORCA step chose for it leads."""
        w, prev, aim = self.aim(pos)
        if not self.orca and self.i == len(self.path) - 1:
            # beside the goal: a side step onto it (docs/walking.md, "A side step to finish")
            pick = side_step_onto(self.chooser, w, pos, heading, self.near)
            if pick is not None:
                self.stalls = 0
                self.body.swing(ctx, pick, then=self.decide)
                return
        if self.orca:
            d = self.crowd.decision(self, self.preferred_velocity())
            standing = not d.unhindered and not d.velocity.any()
            self.crowd_stands = self.crowd_stands + 1 if standing else 0
            self.made_way |= standing
            if self.crowd_stands >= _JAM_STANDS:
                self.crowd_stands, self.jam_until = 0, self.body.swings + _JAM_SWINGS
                if not self.replan(ctx, pos):  # round the walkers now: no path (fail) or wait
                    return
                self.decide_on(ctx, pos, heading)
                return
            if not d.unhindered:
                if standing:
                    who = f" for {d.blocker!r}" if d.blocker else ""
                    self.wait(ctx, f"making way{who}", then=self.decide, count=False)
                    return
                # the swing that lands where the velocity takes the body in one swing's time:
                # a stride with a turn, a step back or a side step
                pick = self.chooser.realise(d.velocity, pos, heading, aim - pos)
                if pick is not None and not pick.goes_nowhere:
                    self.stalls = 0
                    self.body.swing(ctx, pick, then=self.decide)
                    return
                w = pos + d.velocity * (3 * self.body.stage) / self.world.fps
                prev, aim = pos, w
        e = aim - pos
        err = _turn_to_deg(e, heading)
        t_want = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, err))
        if not self.orca:
            pick = side_step(self, pos, heading, e, err)
            if pick is not None:
                self.stalls = 0
                self.body.swing(ctx, pick, then=self.decide)
                return
        pick = self.chooser.choose(t_want, w, prev, pos)
        if pick is None or pick.goes_nowhere:
            pick = self.chooser.escape(pos) or pick
        if pick is None or pick.goes_nowhere:
            # no safe move, or one that goes nowhere (changing the support foot in place)
            self.stalls += 1
            who = self.in_the_way(pos, w) if self.stalls > 6 else None
            if who is not None and self.is_walking(who):
                # boxed in by a walker who will move on: not stuck for good, make way for it
                # (bounded by the waits for walkers), and go on stalling and re-planning
                self.stalls = 3
                self.wait(ctx, f"making way for {who!r}", then=self.decide, blocker=who)
                return
            if self.stalls > 6:
                if ask_way(self, ctx, pos, blocked=True, boxed=True):
                    return  # a last try: one that arrived in its way makes way
                why = (
                    f"cannot move on from ({pos[0]:.2f}, {pos[1]:.2f}) without entering an obstacle"
                )
                self.fail_now(ctx, why + blocked_by(who, w))
                return
            if pick is None or self.stalls % 3 == 0:
                if not self.replan(ctx, pos):  # plan afresh from here
                    return
            if pick is None and ask_way(self, ctx, pos):
                return  # boxed in by one that arrived: it makes way (walking._giveway)
            if pick is None:  # boxed in: by a walker beside it (who will move on), make way
                who = walker_beside(self, self.actor.position())
                why = "no safe step" + (f", making way for {who!r}" if who else "")
                self.wait(ctx, why, then=self.decide, blocker=who)
                return
        else:
            self.stalls = 0
        self.body.swing(ctx, pick, then=self.decide)

    def in_the_way(self, pos, w) -> str | None:
        """:func:`bas.skills.walking._places.actor_in_the_way` (``_BLOCK_M``) for this walk."""
        return actor_in_the_way(self, pos, w, _BLOCK_M)

    def free_to(self, a, b) -> bool:
        """Whether the straight way a-b keeps half the planning margin from the props (or,
        for a walker already closer at ``a``, the room it has there). That is enough to aim
        past a waypoint: the swing checks keep the body out of the props, and an arc of
        waypoints round a chair (16 degrees apart) is then walked with full strides along its
        chords instead of a short step onto each waypoint."""
        props = prop_obstacles(self.world, self.exclude_props)
        room = float(self.chooser.props_in_the_way()[1](np.asarray(a, float)[None])[0])
        grow = self.body.radius + max(0.0, min(PATH_MARGIN_M / 2.0, room - _SAFE_M))
        return segment_is_free(tuple(a), tuple(b), [o.grown(grow) for o in props])

    def corner_deg(self, i: int) -> float:
        """How sharply the path bends at waypoint ``i``, degrees (180 at the goal)."""
        if i + 1 >= len(self.path):
            return 180.0
        prev = self.path[i - 1] if i > 0 else np.asarray(self.actor.planned_path[0])
        a, b = self.path[i] - prev, self.path[i + 1] - self.path[i]
        return abs(math.degrees(math.atan2(a[0] * b[1] - a[1] * b[0], float(a @ b))))

    def arrive(self, ctx: SkillContext) -> None:
        route = self.route
        if route.face is not None and self.face_swings < 8:
            pos, heading = self.body.rest()
            if route.face_square:
                d = route.face - route.goal  # square to the side it stands at
            else:
                d = route.face - pos  # at the centre
            err = _turn_to_deg(d, heading)
            if abs(err) > self.face_tol:
                self.face_swings += 1
                self.body.turn_swing(ctx, err, 45.0, then=lambda c: self.arrive(c))
                return
        self.crowd.leave(self)  # closing the feet: no longer walking among the others
        self.leave()
        note_arrival(self)  # it may make way for a late walker (walking._giveway)
        self.body.stop(ctx)


@procedure("walk_to", choices={"avoid": AVOID_MODES})
def walk_to(
    ctx: SkillContext,
    target: str,
    stage: int = 0,
    stride: float = 1.0,
    max_swings: int = 300,
    face: str = "",
    near: float = 0.0,
    face_tol: float = 0.0,
    avoid: str = "plan",
    speed: float = 0.0,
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
    after ``max_swings`` swings; the feet are closed first. ``avoid`` is how other walkers
    are avoided: ``"plan"`` (the default) plans round them as above; ``"orca"`` (experimental,
    docs/walking.md, "Crowds") leaves them to reciprocal collision avoidance among the walkers
    that walk the same way, each swing realising the velocity ORCA chooses. ``speed`` (m/s,
    0.6 to 1.8; 0 = ``DEFAULT_SPEED_MPS``, 1.2, unless a ``stage`` is given or ``avoid`` is
    ``"orca"``: full strides at the stage) sets the cadence and the stride together as
    people's (a constant walk ratio: :func:`bas.skills.walking._gait.pace_for`, docs/walking.md
    "Speed"); ``stride`` is then a fraction of that pace's stride. In a crowd denser than 1
    person/m^2 ahead the stride shortens (Weidmann's diagram, docs/walking.md "Crowds").
    """
    for pname, value, unit in (
        ("near", near, "a distance in metres"),
        ("face_tol", face_tol, "an angle in degrees"),
    ):
        if not math.isfinite(float(value)) or float(value) < 0.0:
            raise SkillError(f"walk_to: {pname} must be {unit} >= 0, got {value!r}")
    if str(avoid) not in AVOID_MODES:
        raise SkillError(
            f"walk_to: avoid must be one of {', '.join(AVOID_MODES)}, got {avoid!r}"
            + did_you_mean(str(avoid), AVOID_MODES)
        )
    t = _Target(ctx.world, ctx.actor.name, str(target))
    f = None
    if str(face):
        try:
            f = _Target(ctx.world, ctx.actor.name, str(face))
        except SkillError as e:
            raise SkillError(f"walk_to face {str(face)!r}: {e}") from None
    pace = None
    if str(avoid) != "orca" or check_speed(speed):
        # speed's, or with neither speed nor stage the default walk's; ORCA (experimental)
        # keeps the default stage's full strides it was tuned at unless a speed is given
        pace = walk_pace(speed, stage, ctx.fps, leg_length_m(ctx.actor.figure))
    if pace is not None:
        stage = pace.stage
    w = _WalkTo(
        ctx, t, stage, stride, max_swings, face=f, near=near, face_tol=face_tol, avoid=str(avoid)
    )
    if pace is not None:  # the walker caps a stride at a full one; a fast pace's is longer
        w.body.stride = min(max(float(stride), 0.05), 1.0) * pace.stride
    w.start(ctx)
