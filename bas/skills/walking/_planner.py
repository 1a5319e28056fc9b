"""Planning ``walk_to``'s way: where to stand at the target, the path there round the props and
the actors in the way, and whether a plan still holds (docs/walking.md, "walk_to: the
finite-state machine", 1.-3.).

:meth:`_Planner.plan` returns a typed outcome, never a string to parse back: a :class:`Planned`
route, :class:`WaitFor` (an actor is in the way: stand and let it move) or :class:`NoPath` (the
walk cannot go on). A :class:`NoPath` carries the path planner's own result
(:class:`bas.planning.PlanResult`) when there was one, so that whatever the planner says about
the failure reaches the caller unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from itertools import pairwise

import numpy as np

from bas.cast import segment_point_distance
from bas.planning import Failure, PlanResult, path_length, plan_path, segment_is_free
from bas.skills.walking._choice import _SAFE_M, PERSONAL_M
from bas.skills.walking._gait import leg_length_m, step_length_m
from bas.skills.walking._obstacles import _actor_circle, _inside_any, prop_obstacles
from bas.skills.walking._targets import _Target
from bas.skills.walking._walker import _SWEEP_SWINGS, _Walker, floor_positions

#: Arcs of a walker's path as polygons whose corners lie up to 2 cm out of the grown disc
#: (bas.planning.plan_path's arc_overshoot): sides the walker strides along.
WALK_ARC_M = 0.02

#: When the walk must end facing something, the last stretch of the path runs straight at it
#: over this length (m), so that the walker arrives facing it instead of turning in place.
LEAD_IN_M = 0.6
#: ... unless the planned path already arrives within this of the facing direction, degrees.
_LEAD_IN_TOL_DEG = 10.0
_LOOKAHEAD_M = 3.0  # how much of the path ahead is checked for other actors
#: A way round walking actors longer than the way round the props alone by more than this
#: (m) makes the walker stand and let them pass first, at most ``_MAX_YIELDS`` times a walk.
YIELD_DETOUR_M = 1.0
_MAX_YIELDS = 4
_LEAD_COS = math.cos(math.radians(45.0))  # a leader goes this way within 45 degrees


@dataclass(frozen=True)
class Planned:
    """A route to walk.

    Attributes
    ----------
    path : tuple of (2,) float arrays
        The waypoints (x, z) in metres, excluding the start, the goal last.
    goal : (2,) float
        Where the body is to stand.
    face : (2,) float or None
        The point to face there (None: no turn at the goal).
    face_square : bool
        Face square to a rectangular prop's side (else at the point).
    known : frozenset of str
        The actors the path goes round.
    occupants : frozenset of str
        The actors standing on the goal (waited for near it).
    target_seen : (2,) float or None
        Where an actor target stood when the goal was chosen.
    planned_path : tuple of (x, z)
        The start, then the waypoints: what ``actor.planned_path`` shows.
    """

    path: tuple[np.ndarray, ...]
    goal: np.ndarray
    face: np.ndarray | None
    face_square: bool
    known: frozenset[str]
    occupants: frozenset[str]
    target_seen: np.ndarray | None
    planned_path: tuple[tuple[float, float], ...]


@dataclass(frozen=True)
class WaitFor:
    """No route now: actor ``actor`` is in the way (or is let pass); stand a swing and plan
    again. ``reason`` says why, in words; ``enclosed``: the planner proved no path exists
    (an enclosure with ``actor`` among its walls), not only a way shut or let pass."""

    actor: str
    reason: str
    enclosed: bool = False


@dataclass(frozen=True)
class NoPath:
    """The walk cannot go on: ``reason`` in words; ``result`` is the path planner's own
    outcome for the last goal tried, when it got that far (None otherwise)."""

    reason: str
    result: PlanResult | None = None


PlanOutcome = Planned | WaitFor | NoPath


def path_left(path, i: int, pos) -> float:
    """The length of the way left, metres: from ``pos`` to waypoint ``i`` of ``path`` and on."""
    return float(np.hypot(*(path[i] - pos))) + sum(
        float(np.hypot(*(b - a))) for a, b in pairwise(path[i:])
    )


#: :meth:`_Others.near_segments` decides in one array computation every actor further than
#: this (m, per metre of the coordinates' size) from the distance at which it is near
_DECIDED_M = 1e-9


class _Others:
    """The other actors as they stand for one query (nothing moves while a walker decides):
    their names in the cast's order, floor positions (N, 2) and radii (N,), read once for the
    many "who is near this segment" questions of a plan (the cast's broadcast query,
    :meth:`bas.cast.Cast.actors_near_segment`, with the same arithmetic). ``seen``: ``(names,
    positions (N, 2))`` of a look in this frame (:meth:`_Walker.look`), taken as they are
    when its names are the cast's (the same numbers, gathered once)."""

    def __init__(self, cast, exclude: str, seen: tuple | None = None):
        self.names = [n for n in cast.actors if n != exclude]
        actors = [cast.actors[n] for n in self.names]
        if seen is not None and seen[0] == self.names:
            self.pts = seen[1]  # their positions as a look in this frame read them
        else:
            self.pts = floor_positions(actors)
        self.radii = np.array([a.radius for a in actors])

    def near_segment(self, a, b, margin: float) -> list[str]:
        """The names of those whose bounding circle grown by ``margin`` meets segment a-b."""
        if not self.names:
            return []
        d = segment_point_distance(a, b, self.pts)
        return [n for n, hit in zip(self.names, d <= self.radii + margin) if hit]

    def near_segments(self, pts, margin: float, settled=frozenset()) -> list[list[str]]:
        """:meth:`near_segment` of each segment of the polyline ``pts`` (P, 2), P - 1 lists.

        One array computation decides every (segment, actor) whose distance lies further
        than ``_DECIDED_M`` (scaled by the coordinates' size) from the circle's edge: two
        roundings of one distance differ by a few ulps of the coordinates (the foot of the
        point on the segment is as well-conditioned as the distance), far less than that.
        A segment with an actor nearer its edge than that is asked :meth:`near_segment`
        itself, so each list is the one :meth:`near_segment` gives, to the last actor;
        except for the actors named in ``settled``, whose answer the caller does not need
        (a plan's actors it already goes round, whose tangents touch the edge): on the edge,
        they are listed or not as the array computation finds."""
        pts = np.asarray(pts, dtype=float)
        if not self.names or len(pts) < 2:
            return [[] for _ in range(max(len(pts) - 1, 0))]
        a, b = pts[:-1], pts[1:]
        d = b - a  # (S, 2)
        dd = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        fx = self.pts[:, 0] - a[:, 0:1]  # (S, N)
        fz = self.pts[:, 1] - a[:, 1:2]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (fx * d[:, 0:1] + fz * d[:, 1:2]) / dd[:, None]
        t = np.where(dd[:, None] == 0.0, 0.0, np.minimum(np.maximum(t, 0.0), 1.0))
        gap = np.hypot(fx - t * d[:, 0:1], fz - t * d[:, 1:2]) - (self.radii + margin)
        size = 1.0 + float(np.abs(pts).max()) + float(np.abs(self.pts).max())
        edge = np.abs(gap) <= _DECIDED_M * size
        if settled:
            edge &= np.array([n not in settled for n in self.names])
        unsure = edge.any(axis=1)
        hits = gap <= 0.0
        out = []
        for k in range(len(a)):
            if unsure[k]:
                out.append(self.near_segment(a[k], b[k], margin))
            else:
                out.append([n for n, hit in zip(self.names, hits[k].tolist()) if hit])
        return out


class _Planner:
    """Plans the way of a walker (``body``) to ``target``, to end facing ``face_target`` (None:
    the target itself), round the world's props less ``exclude_props`` and the actors in the
    way; counts the times it let a walking actor pass (``yields``)."""

    def __init__(
        self,
        body: _Walker,
        target: _Target,
        face_target: _Target | None,
        exclude_props: tuple[str, ...],
    ):
        self.body = body
        self.world = body.world
        self.target = target
        self.face_target = face_target
        self.exclude_props = exclude_props
        self.yields = 0  # times it stood to let a walking actor pass rather than go round
        # whether an actor (name, the goal planned) is left to local avoidance on the way
        # rather than planned round: set by walk_to (walkers, among other walkers), else none
        self.avoids: Callable[[str, object], bool] = lambda name, goal: False

    # -- a plan ------------------------------------------------------------------------
    def plan(self, pos: np.ndarray) -> PlanOutcome:
        """Choose the goal and plan a path to it from ``pos``."""
        body = self.body
        world, cast = self.world, self.world.cast
        props = prop_obstacles(world, self.exclude_props)
        others = self.others()
        nearby = {
            n
            for n in others.near_segment(pos, self.target.centre(), 2.0)
            if not self.avoids(n, self.target.centre())  # walkers: avoided by ORCA, not planned
        }
        if self.target.kind == "actor":
            nearby.add(self.target.other.name)
        goals = self.goals(pos, props + [_actor_circle(cast.actors[n]) for n in nearby])
        last = None
        for goal, face in goals:
            if self.face_target is not None:
                face = self.face_target.facing_point(goal, self.face_target.centre())
                if float(np.hypot(*(np.asarray(face) - goal))) < body.radius:
                    return NoPath(
                        f"face {self.face_target.text!r} is at the goal (within the body's "
                        f"radius, {body.radius:.2f} m): there is no way to face it there"
                    )
            known, occupants = set(), set()
            if self.target.kind == "actor":
                known.add(self.target.other.name)
            for ob in props:  # the body must fit at the goal; the margin is for the way there
                if ob.grown(body.radius).contains(goal):
                    return NoPath(
                        f"goal ({goal[0]:.3f}, {goal[1]:.3f}) is inside obstacle "
                        f"{ob.name!r} (grown by the walker's radius of {body.radius:.2f} m)"
                    )
            plain = None  # the length of the way round the props alone
            # the obstacles grown for this goal, each once (nothing moves while it plans):
            # every round plans round the same values as when each was grown afresh
            grown_props = [self.grow(o, goal) for o in props]
            grown_actors: dict = {}
            leads: dict = {}  # name -> planned round (neither left to ORCA nor a leader)
            on_goal: dict = {}  # name -> standing on the goal (as the occupants' test reads)
            for _ in range(5):  # plan, ask who is on the way, plan round them too
                known &= set(cast.actors)  # an actor may have left the scene
                for n in known - grown_actors.keys():
                    grown_actors[n] = self.grow(body.actor_obstacle(n), goal)
                grown = grown_props + [grown_actors[n] for n in sorted(known)]
                res = self.plan_to(pos, goal, face, grown)
                if not res.ok:
                    break
                if plain is None and not known:
                    plain = path_length(tuple(pos), res.waypoints)
                elif (let := self.lets_pass(pos, res, plain, known)) is not None:
                    return let  # rounds round more actors could only make the way longer
                pts = [tuple(pos)] + list(res.waypoints)
                # whether an actor already planned round is near changes nothing below
                # unless it stands on the goal: the others need no exact answer on the edge
                for n in known - on_goal.keys():
                    o = cast.actors[n]
                    on_goal[n] = bool(np.hypot(*(o.position() - goal)) < o.radius + body.clearance)
                settled = {n for n in known if not on_goal[n]}
                near = set()
                for names in others.near_segments(pts, body.clearance, settled):
                    near.update(names)
                for n in near - leads.keys():
                    leads[n] = not self.avoids(n, goal) and not self.leading(n, pos, goal)
                near = {n for n in near if leads[n]}
                for n in list(near):  # standing on the goal: wait for them later
                    o = cast.actors[n]
                    if np.hypot(*(o.position() - goal)) < o.radius + body.clearance:
                        occupants.add(n)
                        near.discard(n)
                if near <= known:
                    break
                known |= near
            last = res
            if res.ok and (let := self.lets_pass(pos, res, plain, known)) is not None:
                return let  # (known: also those the last round found, not planned round)
            if res.ok:
                t = self.face_target or self.target
                return Planned(
                    path=tuple(np.asarray(w, float) for w in res.waypoints),
                    goal=np.asarray(goal, float),
                    face=face,
                    face_square=t.kind == "prop" and t.prop.shape == "rect",
                    known=frozenset(known),
                    occupants=frozenset(occupants),
                    target_seen=(
                        self.target.other.position().copy() if self.target.kind == "actor" else None
                    ),
                    planned_path=(tuple(map(float, pos)),)
                    + tuple(tuple(map(float, w)) for w in res.waypoints),
                )
            # an actor among those at fault may move on (a way shut only by people, or an
            # enclosure one of whose walls is a person): wait for the first of them
            at_fault = res.blockers or ((res.blocking,) if res.blocking else ())
            people = [n for n in at_fault if n in cast.actors]
            if people:
                return WaitFor(people[0], res.reason, res.failure is Failure.NO_PATH)
        if last is None:
            return NoPath(f"no free place to stand near {self.target.text!r}")
        why = last.reason
        if last.blocking and repr(last.blocking) not in why:
            why += f"; the way is blocked by {last.blocking!r}"
        return NoPath(why, last)

    def lets_pass(self, pos, res: PlanResult, plain: float | None, known) -> WaitFor | None:
        """A long way round someone walking across: the way ``res`` (from ``pos``, round the
        props and the actors ``known``) is longer than the way round the props alone
        (``plain``, m; None: not known, no yield) by more than ``YIELD_DETOUR_M``, and one of
        ``known`` walks on (:meth:`walking_on`): stand and let them pass (at most
        ``_MAX_YIELDS`` times a walk, counted in ``yields``), the first of them by name.
        None: go on planning (or walk the way).

        :meth:`plan` asks after each round, not only after the last: a later round plans
        round the same obstacles and more, and the shortest way round more obstacles is never
        shorter, so the later rounds could only confirm the yield (the planner's ways are
        near enough the shortest: in 3,266 plans of the crowd suite, circle_32 aside, no way
        fell back under the bound in a later round). What the rounds skipped could change:
        which walker of them is named (the first of more), and a later round may find no path
        (the start shut in by those it found too), which waits for one of them
        (``WaitFor.enclosed``) instead."""
        if plain is None or self.yields >= _MAX_YIELDS:
            return None
        cast = self.world.cast
        walking = sorted(n for n in known if n in cast.actors and self.walking_on(n))
        if not walking or path_length(tuple(pos), res.waypoints) <= plain + YIELD_DETOUR_M:
            return None
        self.yields += 1
        return WaitFor(walking[0], f"letting {walking[0]!r} pass")

    def plan_to(self, pos, goal, face, grown) -> PlanResult:
        """Plan from ``pos`` to ``goal`` round the ``grown`` obstacles. When the walk ends
        facing ``face`` and the plan's last segment does not already head that way (within
        ``_LEAD_IN_TOL_DEG``), the path is planned to a lead-in point ``LEAD_IN_M`` short of
        the goal on the line from ``face`` instead, and then straight on to the goal: the last
        steps head at what is to be faced, so the walker arrives facing it rather than turning
        in place there. The plain plan is kept when the lead-in is blocked, or longer than the
        plain path by more than ``LEAD_IN_M`` (about what the turn in place it saves costs)."""
        bounds = self.floor_bounds()
        res = plan_path(tuple(pos), tuple(goal), grown, bounds=bounds, arc_overshoot=WALK_ARC_M)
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
        via = plan_path(tuple(pos), tuple(lead), grown, bounds=bounds, arc_overshoot=WALK_ARC_M)
        if not via.ok:
            return res
        waypoints = via.waypoints + (tuple(map(float, goal)),)
        start = tuple(pos)
        if path_length(start, waypoints) > path_length(start, res.waypoints) + LEAD_IN_M:
            return res
        return PlanResult(True, waypoints, expansions=res.expansions + via.expansions)

    def floor_bounds(self):
        """Where the walker's centre may go: the world's floor shrunk by its radius (the body
        stays on the floor), or ``None`` for an unbounded floor."""
        floor, r = self.world.floor, self.body.radius
        if floor is None or floor[2] - floor[0] < 2 * r or floor[3] - floor[1] < 2 * r:
            return None
        return (floor[0] + r, floor[1] + r, floor[2] - r, floor[3] - r)

    def grow(self, ob, goal):
        """An obstacle grown for planning: by the walker's radius and the margin, or by the
        radius alone when the goal lies in its margin (a place near a table is reachable)."""
        grown = ob.grown(self.body.clearance)
        if grown.contains(goal):
            return ob.grown(self.body.radius + _SAFE_M)
        return grown

    def goals(self, pos, obstacles):
        if self.target.is_point:
            yield self.target.point, None
            return
        tried = 0
        for p, f in self.target.stand_points(pos, self.body.radius):
            if _inside_any(p, obstacles, self.body.clearance):
                continue
            yield p, f
            tried += 1
            if tried >= 6:
                return

    # -- whether a plan still holds ----------------------------------------------------
    def needs_replan(self, route: Planned, path, i: int, occupants, pos) -> bool:
        """Whether another actor (or the area it is about to sweep) is on ``route``'s path
        ahead (``path`` from waypoint ``i``; the ``occupants`` of the goal aside): the cast's
        broadcast query finds who is near each segment, then each one's obstacle is tested
        against the segment."""
        body = self.body
        cast = self.world.cast
        if route.known - set(cast.actors):
            return True  # an actor the path goes round has left the scene: take the short way
        if route.known and self.detour_is_needless(route, path, i, pos):
            return True  # the actors the path goes round have passed: take the short way
        if (
            self.target.kind == "actor"
            and route.target_seen is not None
            and np.hypot(*(self.target.other.position() - route.target_seen)) > 0.25
        ):
            return True  # the actor walked to has moved: choose where to stand afresh
        # the fastest other's speed (one hypot call: its values are the scalar calls')
        v = list(body.velocity.values())
        sweep = float(np.hypot(*np.array(v).T).max()) if v else 0.0
        sweep *= _SWEEP_SWINGS * 3 * body.stage
        pts = [pos] + path[i:]
        # the segments looked at: up to the first that ends beyond the lookahead
        run, looked = 0.0, 0
        for a, b in pairwise(pts):
            looked += 1
            run += float(np.hypot(*(b - a)))
            if run > _LOOKAHEAD_M:
                break
        pts = pts[: looked + 1]
        if len(pts) < 2:
            return False
        near_of = self.others().near_segments(pts, body.radius + sweep)
        # per actor, once (nothing moves while it decides): whether it is passed over (left
        # to ORCA, or a leader), else its obstacle grown by the walker's radius
        seen: dict = {}
        for (a, b), names in zip(pairwise(pts), near_of):
            near = set(names) - occupants
            if self.target.kind == "actor":
                near.discard(self.target.other.name)
            for n in sorted(near):
                if n not in seen:
                    passed = self.avoids(n, route.goal) or self.leading(n, pos, route.goal)
                    seen[n] = None if passed else body.actor_obstacle(n).grown(body.radius)
                if seen[n] is None:
                    continue
                if not segment_is_free(tuple(a), tuple(b), (seen[n],)):
                    return True
        return False

    def detour_is_needless(self, route: Planned, path, i: int, pos) -> bool:
        """Whether the way left goes round actors (``route.known``) although the straight way
        to the goal is now free of them and keeps the planning clearance from the props, and
        is more than 0.3 m shorter: someone who crossed in front has passed."""
        goal = route.goal
        left = path_left(path, i, pos)
        lead_in = LEAD_IN_M if route.face is not None else 0.0  # plan_to's lead-in: by design
        if left < float(np.hypot(*(goal - pos))) + 0.3 + lead_in:
            return False
        cast = self.world.cast
        grown = [
            self.body.actor_obstacle(n).grown(self.body.clearance)
            for n in sorted(route.known)
            if n in cast.actors
        ]
        grown += [self.grow(o, goal) for o in prop_obstacles(self.world, self.exclude_props)]
        return segment_is_free(tuple(pos), tuple(goal), grown)

    # -- the other actors --------------------------------------------------------------
    def others(self) -> _Others:
        """The other actors as they stand in this decision (:class:`_Others`, made once for
        it, from the body's last look when it was taken in this frame)."""
        memo = self.body.decided()
        got = memo.get("others")
        if got is None:
            look = self.body.last_look
            seen = look[1:] if look is not None and look[0] == self.world.time else None
            got = memo["others"] = _Others(self.world.cast, self.body.name, seen)
        return got

    def _pace(self) -> tuple[np.ndarray, float]:
        """The body's forward direction (2,) at rest and its own pace (m a frame) at its
        stride, as :meth:`leading` reads them: once a decision (and stride: a decision sets
        the stride for a dense crowd after its first plan)."""
        memo, body = self.body.decided(), self.body
        got = memo.get("pace")
        if got is None or got[0] != body.stride:
            h = math.radians(body.rest()[1])
            fwd = np.array([math.cos(h), -math.sin(h)])
            own = step_length_m(body.stride, leg_length_m(body.actor.figure)) / (3 * body.stage)
            got = memo["pace"] = (body.stride, fwd, own)
        return got[1], got[2]

    def leading(self, name: str, pos, goal) -> bool:
        """Whether actor ``name`` leads this walker: it is ahead, walks the same way (within
        45 degrees) at least 0.8 times as fast, and at the walker's own pace their distance
        shrinks by at most a fifth of that pace. The path is not planned round a leader, and
        it does not make the walker re-plan: following someone in from the door needs no
        detour. The swing checks still keep clear of where it will be
        (:meth:`bas.skills.walking._choice._SwingChooser.room`), and once it stops or turns
        back it no longer leads and is planned round like anyone else. One bound for (near)
        this walker's ``goal`` (the goal being planned, or the planned one; None before the
        first plan) is a rival, never a leader."""
        body = self.body
        if self.target.kind == "actor" and self.target.other.name == name:
            return False
        o = self.world.cast.actors[name]
        if (
            goal is not None
            and o.planned_path
            and float(np.hypot(*(np.asarray(o.planned_path[-1]) - goal)))
            < (o.radius + body.radius + PERSONAL_M)
        ):
            return False  # both make for one spot: not a leader but a rival (the later waits)
        v = body.velocity.get(name)
        if v is None or float(np.hypot(*v)) < 1e-3:
            return False  # standing still: an obstacle
        fwd, own = self._pace()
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
        5 cm. One that stands waiting (``Traffic.standing_until``: it is only closing its
        feet) does not count, so that two walkers do not both stand and wait for each other."""
        o = self.world.cast.actors[name]
        traffic = self.body.traffic
        if traffic.standing_until(o) > self.world.time:
            return False
        intent = traffic.intent(o)
        if intent is None or intent[0][-1] <= self.world.time:
            return False
        pts = intent[1]
        return float(np.hypot(*(pts[-1] - pts[0]))) > 0.05


def pursuit_point(a: np.ndarray, b: np.ndarray, p: np.ndarray, ahead: float) -> np.ndarray:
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
