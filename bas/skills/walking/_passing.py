"""Walkers passing over a far goal (docs/walking.md, "Crowds"): the default planner plans
round the area another walker sweeps over its next two swings (the rectangle of
:meth:`bas.skills.walking._walker._Walker.actor_obstacle`). When that area covers this
walker's goal, the planner finds no way (the goal is inside an obstacle) and the walker stood
and waited, even with the goal metres away: in a circle swap everyone crosses everyone's goal
on the way, and such waits were a quarter of the stands of the slowest walkers of circle_16.

By the time a walker gets to a goal further than ``FAR_GOAL_M`` (two swings' walk and more),
one sweeping over it now has gone on: its swept area is not planned round there, only its
body where it stands (unless that too holds the goal: then nothing of it is). Near the goal
the sweep is planned round as before (a walker about to take its place waits for one
crossing it), and the swing checks keep the bodies apart on the way, whatever the plan.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from bas.planning import Rect, path_length, segment_is_free
from bas.skills.walking._choice import _SAFE_M, PERSONAL_M
from bas.skills.walking._crowd import crowd_of
from bas.skills.walking._gait import MAX_TURN_DEG, _turn_to_deg, leg_length_m, step_length_m
from bas.skills.walking._obstacles import _actor_circle, _Clearance, prop_obstacles
from bas.skills.walking._places import goals_stood_on, is_walking, segment_gap, walks_of
from bas.skills.walking._planner import (
    _LOOKAHEAD_M,
    Planned,
    WaitFor,
    _Others,
    _Planner,
    path_left,
)

#: In a crowd (``_SIDE_STEP_CROWD`` walkers or more within ``_SIDE_STEP_NEAR_M``, m between
#: the circles), a way more than ``_IN_PLACE_DEG`` off the heading (a turn in place: no
#: stride from 55 degrees) is taken with a side step, keeping the facing, up to
#: ``_MAX_SIDE_STEPS`` swings in a row
_SIDE_STEP_NEAR_M = 1.2
_SIDE_STEP_CROWD = 2
_IN_PLACE_DEG = 55.0
_MAX_SIDE_STEPS = 2
#: Every walk ends by a bound of its own: it fails when it has walked longer than
#: ``_BOUND_FACTOR`` times the time its first planned way takes at its free pace, plus
#: ``_BOUND_SLACK_S`` (the crowd suite's slowest arrival took 8.6 times that way's time)
_BOUND_FACTOR = 12.0
_BOUND_SLACK_S = 20.0
#: A goal further than this (m) from the walker is not waited for while another walker
#: sweeps over it (two swings of the default walk cover 1.4 m)
FAR_GOAL_M = 1.5
#: A way round walkers ahead going the same way (a queue at a door) longer than the way
#: through them by more than this (m, four swings of the default walk) is not taken: the
#: walker waits behind them for the short way, where one of them shuts a narrows such as a
#: door (``CrowdPlanner.plan_to``)
QUEUE_DETOUR_M = 3.0
_SAME_WAY_COS = math.cos(math.radians(45.0))  # their ways to their goals within 45 degrees
#: A re-plan round walkers whose way leaves more than this off the heading (degrees: from 20
#: a turn shortens the stride, from 55 it is made in place) is weighed against the way on
#: from a step ahead (``keep_heading``)
_KEEP_HEADING_DEG = _IN_PLACE_DEG
_FULL_TURN_DEG = 20.0  # a turn up to this keeps a full stride (_choice.turn_stride_cap)
_WAYPOINT_M = 0.15  # a waypoint this close to the body is passed, not headed for
#: A waiting walker whose body comes closer than this (m, between the circles) to the way of
#: the walker it waits for stands in its way (``out_of_the_way``; a way planned round it
#: passes it by the planning margin, ``PATH_MARGIN_M``) ...
_IN_ITS_WAY_M = 0.1
_ITS_WAY_M = 2.0  # ... along that way's first this many metres
_OFF_WAY_M = 0.15  # ... and steps off it until it passes the way by this much more


class CrowdPlanner(_Planner):
    """:class:`_Planner` that does not plan round the sweep of a walker passing over its far
    goal (the module's rule), and whose path never goes through an actor it would plan round.

    The planner plans round the actors on its way in rounds (plan, ask who is on the path,
    plan round them too), five at most: in a dense block each round's way round the actors
    found so far can hit the next one, and the fifth round's path went through an actor
    standing there (9 standing shoulder to shoulder: through the ninth). Such a path is
    planned again round the standing actors it goes through as well (:meth:`plan`), until it
    goes through none: each time at least one more actor is planned round, so this ends
    within the cast."""

    _through: frozenset = frozenset()  # actors planned round from the first round on
    queue_for: str | None = None  # the walker queued ahead the last way planned waits for

    def plan(self, pos):
        self._through = frozenset()
        try:
            for _ in range(len(self.world.cast.actors)):
                self.queue_for = None
                out = super().plan(pos)
                if self.queue_for is not None and not isinstance(out, WaitFor):
                    # the way round walkers queued ahead is much longer than through them,
                    # or there is none: wait in the queue (they will move on)
                    return WaitFor(self.queue_for, f"queueing behind {self.queue_for!r}")
                if not isinstance(out, Planned):
                    return out
                through = self.planned_through(pos, out) - self._through
                if not through:
                    return dataclasses.replace(out, known=out.known | self._through)
                self._through |= through
            name = min(through)  # not reached: each round plans round one actor more
            return WaitFor(name, f"the planned way goes through {name!r}")
        finally:
            self._through = frozenset()

    def planned_through(self, pos, out: Planned) -> frozenset:
        """The standing actors the path of ``out`` (from ``pos``) goes through, on its first
        ``_LOOKAHEAD_M`` (the path ahead ``needs_replan`` checks: further on the walk plans
        again on its way, from nearer): the body's circle along a segment overlaps theirs (an
        actor planned round is kept the clearance off, less the few millimetres a chord of an
        arc round it cuts in; ``out.known`` also names those the last round found on its way,
        not planned round), not standing on the goal (waited for there). Walkers under way
        are left out: they move on, and the walk re-plans when one comes onto its way within
        the look-ahead (``needs_replan``)."""
        cast, body, crowd = self.world.cast, self.body, crowd_of(self.world)
        pts = [tuple(map(float, pos))] + [tuple(map(float, w)) for w in out.path]
        run, looked = 0.0, 0  # the path ahead as far as needs_replan looks: what it walks next
        for a, b in zip(pts, pts[1:]):
            looked += 1
            run += math.dist(a, b)
            if run > _LOOKAHEAD_M:
                break
        pts = pts[: looked + 1]
        near = set()
        for names in _Others(cast, body.name).near_segments(pts, body.radius):
            near.update(names)
        return frozenset(
            n
            for n in near - out.occupants
            if not is_walking(self.world, n)
            and not crowd.is_walking(n)  # one starting its walk in this frame too
            and np.hypot(*(cast.actors[n].position() - out.goal))
            >= cast.actors[n].radius + body.clearance
        )

    def plan_to(self, pos, goal, face, grown):
        """:meth:`_Planner.plan_to` round ``grown``, with the standing actors planned round
        from the first round on, less the sweeps over a far goal (:meth:`passing_over`).
        Where one of the walkers queued ahead (:meth:`queued_ahead`) stands in a narrows
        (:meth:`in_narrows`) and that way is longer by more than ``QUEUE_DETOUR_M`` than the
        way through them, or there is none, ``self.queue_for`` names the nearest of them
        (else None): :meth:`plan` then waits for it (a walker does not take the way round
        the wall's ends for the moment someone stands in the door's mouth)."""
        have = {ob.name for ob in grown}
        grown = list(grown) + [
            self.grow(self.body.actor_obstacle(n), goal)
            for n in sorted(self._through)
            if n in self.world.cast.actors and n not in have
        ]
        grown = self.passing_over(pos, goal, grown)
        res = super().plan_to(pos, goal, face, grown)
        self.queue_for = None
        cast = self.world.cast
        queued = sorted(
            (float(np.hypot(*(cast.actors[ob.name].position() - pos))), ob.name)
            for ob in grown
            if ob.name in cast.actors and self.queued_ahead(ob.name, pos, goal)
        )
        if not queued or not self.in_narrows([n for _, n in queued]):
            return res
        names = {n for _, n in queued}
        through = super().plan_to(pos, goal, face, [ob for ob in grown if ob.name not in names])
        start = tuple(map(float, pos))
        if through.ok and (
            not res.ok
            or path_length(start, res.waypoints)
            > path_length(start, through.waypoints) + QUEUE_DETOUR_M
        ):
            self.queue_for = queued[0][1]
        return res

    def in_narrows(self, names) -> bool:
        """Whether one of the actors ``names`` stands in a narrows: nearer a prop than its
        radius and this walker's width (``2 * radius``), so that this walker cannot pass it
        on that side (one standing in a door's mouth shuts the door)."""
        props = prop_obstacles(self.world, self.exclude_props)
        if not props:
            return False
        cast = self.world.cast
        pts = np.array([cast.actors[n].position() for n in names], dtype=float)
        width = np.array([cast.actors[n].radius for n in names]) + 2.0 * self.body.radius
        return bool(np.any(_Clearance(props)(pts) < width))

    def queued_ahead(self, name: str, pos, goal) -> bool:
        """Whether actor ``name`` is a walker queued ahead of this one at ``pos`` on its way
        to ``goal``: a ``walk_to`` under way (it will move on, even while it stands waiting
        its turn), whose own goal lies the same way from it (within 45 degrees), ahead of
        this walker along both ways (so of two walkers neither queues behind the other), and
        not making for this walker's goal (a rival for the spot is planned round and waited
        for near it, as ever). Its goal is its walk's route's: one whose walk has no route yet
        (its first plan waits) is not queued ahead (``actor.planned_path`` still shows its
        last walk's, where it stands)."""
        o = self.world.cast.actors.get(name)
        walk = walks_of(self.world).get(name)
        if o is None or walk is None or walk.route is None or not is_walking(self.world, name):
            return False
        goal, their_goal = np.asarray(goal, float), np.asarray(walk.route.goal, float)
        mine, theirs = goal - np.asarray(pos, float), their_goal - o.position()
        n_mine, n_theirs = float(np.hypot(*mine)), float(np.hypot(*theirs))
        if n_mine < FAR_GOAL_M or n_theirs < 1e-6:
            return False  # near its goal a walker plans round everyone, as ever
        if float(np.hypot(*(their_goal - goal))) < o.radius + self.body.radius + PERSONAL_M:
            return False
        mine, theirs = mine / n_mine, theirs / n_theirs
        rel = o.position() - np.asarray(pos, float)
        return (
            float(mine @ theirs) >= _SAME_WAY_COS
            and float(rel @ mine) > 0.0
            and float(rel @ theirs) > 0.0
        )

    def passing_over(self, pos, goal, grown) -> list:
        """``grown`` (the obstacles grown for ``goal``) less the area a walker sweeps where
        it covers this walker's ``goal`` further than ``FAR_GOAL_M`` from ``pos``: that
        walker's body where it stands instead (grown as the planner grows it), or nothing of
        it where its body too holds the goal."""
        if float(np.hypot(*(np.asarray(goal, float) - np.asarray(pos, float)))) < FAR_GOAL_M:
            return grown
        cast, out = self.world.cast, []
        for ob in grown:
            o = cast.actors.get(ob.name) if ob.name else None
            if o is not None and isinstance(ob, Rect) and ob.contains(tuple(goal)):
                body = self.grow(_actor_circle(o), goal)
                if not body.contains(tuple(goal)):
                    out.append(body)
                continue
            out.append(ob)
        return out


def side_step(walk, pos, heading, e, err):
    """In a crowd, the swing of ``walk`` (a ``_WalkTo``) that takes its body towards
    ``e`` (the way to the pursuit point, ``err`` degrees off the ``heading``) without
    turning in place, when that way is ``_IN_PLACE_DEG`` or more off: a side step (or a
    stride with a turn), keeping the facing, as people shuffle sideways through a crowd
    instead of turning round to step and turning back (the chooser's realisation of a
    velocity, at the walker's pace, no step back). At most ``_MAX_SIDE_STEPS`` in a row,
    then it turns; None for none (the way is ahead, no crowd is near, or none is safe)."""
    if abs(err) < _IN_PLACE_DEG or walk.side_steps >= _MAX_SIDE_STEPS:
        walk.side_steps = 0
        return None
    route = walk.route
    if walkers_near(walk, pos, _SIDE_STEP_NEAR_M) < _SIDE_STEP_CROWD or not any(
        walk.is_walking(n) for n in route.known
    ):
        walk.side_steps = 0  # no crowd near, or the way does not go round walkers
        return None
    v = e / max(float(np.hypot(*e)), 1e-9) * walk.pace_mps()
    pick = walk.chooser.realise(v, pos, heading, e)
    if pick is None or pick.goes_nowhere or pick.forward < 0.0 or not _keeps_room(walk, pick):
        walk.side_steps = 0
        return None
    walk.side_steps += 1
    return pick


def walkers_near(walk, pos, within: float) -> int:
    """How many actors with a walk under way have their bounding circles within ``within``
    (m) of the body of ``walk`` (a ``_WalkTo``) at ``pos``."""
    count = 0
    for n, o in walk.world.cast.actors.items():
        if n == walk.name or not walk.is_walking(n):
            continue
        if float(np.hypot(*(o.position() - pos))) - o.radius - walk.body.radius < within:
            count += 1
    return count


def _keeps_room(walk, pick) -> bool:
    """Whether the body's track of ``pick`` (predicted exactly, then closing the feet) comes
    no deeper into the others' room than where the body stands now (the swing checks' rule
    for a stride, ``_SwingChooser.choose``; the realisation of a velocity also lets the body
    go as deep as its rest point over the support foot, which a walker waiting with its
    feet apart may have inside another's room)."""
    ch = walk.chooser
    rest, track = walk.body.simulate(pick.side, [(pick.forward, pick.turn, pick.sideways)])
    pts = np.concatenate([track, rest[:, None]], axis=1)[0]
    room = ch.room(pts, ch.sample_times())
    here = float(ch.room(walk.actor.position()[None], np.zeros(1))[0])
    return float(room.min()) >= min(here, _SAFE_M) - 1e-9


def walk_time_bound_s(length_m: float, pace_mps: float) -> float:
    """The longest a walk may take (s) whose first planned way is ``length_m`` (m) long, at a
    free pace of ``pace_mps`` (m/s): ``_BOUND_FACTOR`` times that way's time, plus
    ``_BOUND_SLACK_S``. A walk still under way then fails, naming who is in its way."""
    return _BOUND_FACTOR * float(length_m) / max(float(pace_mps), 1e-6) + _BOUND_SLACK_S


def deadline_of(walk, pos) -> float:
    """The frame by which ``walk`` (a ``_WalkTo`` starting at ``pos``) fails if it has not
    ended: :func:`walk_time_bound_s` of its first planned way (or, its first plan waiting,
    the straight way to its target) at its pace, from the frame it started."""
    if walk.path:
        length = path_left(walk.path, 0, pos)
    else:
        length = float(np.hypot(*(walk.target.centre() - pos)))
    return walk.started + walk_time_bound_s(length, walk.pace_mps()) * walk.world.fps


def turn_cost_m(err_deg: float, step_m: float) -> float:
    """The way (m) a walker loses turning ``err_deg`` onto a new way before it strides on
    it: the stride it does not take, a full step (``step_m``) for each ``MAX_TURN_DEG`` of
    the turn beyond ``_FULL_TURN_DEG`` (a turn up to that keeps a full stride, a sharper one
    shortens it and one of 55 degrees or more is made in place: ``turn_stride_cap``)."""
    return step_m * max(0.0, abs(err_deg) - _FULL_TURN_DEG) / MAX_TURN_DEG


def keep_heading(walk, pos, out):
    """The way ``walk`` (a ``_WalkTo`` at ``pos``, re-planning) takes of the planner's
    outcome ``out`` and the way on from a step ahead: among walkers (the way goes round one
    walking), a new way that leaves more than ``_KEEP_HEADING_DEG`` off the heading costs
    the turn onto it (:func:`turn_cost_m`) on top of its length, and the way from a full step
    ahead (the heading turned towards the goal as far as a full stride turns, the step free
    of the props and the others' sweeps grown by the body's radius alone: the step, not a
    way, so without the planning margin, which the plan from there keeps) costs that step,
    its length and the turn onto it there. The cheaper is walked (both counted, a walker
    put off a turn it must make anyway does not gain by walking on first). In a jam each
    re-plan round the others' sweeps could take another side: a walker that turned in place
    onto each new way spun where it stood (circle_16: four turns of 70 degrees in a row, a
    third of the time lost), where people keep walking the way they face while it leads on
    to the goal."""
    if not isinstance(out, Planned) or walk.orca or walk.route is None:
        return out
    if not any(walk.is_walking(n) for n in out.known):
        return out
    pos = np.asarray(pos, float)
    heading = walk.body.rest()[1]
    ahead = next((w for w in out.path if float(np.hypot(*(w - pos))) > _WAYPOINT_M), None)
    if ahead is None:
        return out
    err = _turn_to_deg(ahead - pos, heading)
    if abs(err) <= _KEEP_HEADING_DEG:
        return out
    body = walk.body
    step_m = step_length_m(body.stride, leg_length_m(walk.actor.figure))
    to_goal = _turn_to_deg(out.goal - pos, heading)
    h = math.radians(heading + max(-_FULL_TURN_DEG, min(_FULL_TURN_DEG, to_goal)))
    q = pos + step_m * np.array([math.cos(h), -math.sin(h)])
    props = [o.grown(body.radius) for o in prop_obstacles(walk.world, walk.exclude_props)]
    if not segment_is_free(tuple(pos), tuple(q), props):
        return out
    grown = [
        body.actor_obstacle(n).grown(body.radius)
        for n, o in walk.world.cast.actors.items()
        if n != walk.name and float(np.hypot(*(o.position() - pos))) < 2.0 * step_m + 1.0
    ]
    if not segment_is_free(tuple(pos), tuple(q), grown):
        return out
    planner = walk.planner
    yields = planner.yields  # a look from a step ahead lets nobody pass
    alt = planner.plan(q)
    planner.yields = yields
    if not isinstance(alt, Planned):
        return out
    turned = path_left(out.path, 0, pos) + turn_cost_m(err, step_m)
    then = next((w for w in alt.path if float(np.hypot(*(w - q))) > _WAYPOINT_M), None)
    if then is None:
        return out
    then_err = _turn_to_deg(then - q, math.degrees(h))
    if step_m + path_left(alt.path, 0, q) + turn_cost_m(then_err, step_m) >= turned:
        return out
    return dataclasses.replace(
        alt,
        path=(q,) + alt.path,
        planned_path=(tuple(map(float, pos)),) + alt.planned_path,
    )


def out_of_the_way(walk, ctx, name: str, pos, heading) -> bool:
    """For ``walk`` (a ``_WalkTo`` at ``pos``) about to wait for the walker ``name`` (on its
    goal, or let reach its place first) and held up (it found no safe swing at its last
    decision): where its body stands in that walker's way (the
    first ``_ITS_WAY_M`` of the segment from it to the waypoint it aims at, the bodies within
    ``_IN_ITS_WAY_M``: it does not go round this one), step off that way, square to it, until the
    bodies pass with ``_OFF_WAY_M`` to spare, and decide again. The one waited for can then
    move on: standing there, the two waited for each other until both gave up (circle_32:
    w16 waited for w18 on its goal, w18 had no safe step past w16). True when it took that
    swing; False when it stands out of that way (or has no safe swing off it), or on that
    walker's goal (two each on the other's goal: the later in the cast steps off it,
    ``_places.step_aside``, the earlier walks on)."""
    other = walks_of(walk.world).get(name)
    if other is None or not other.path or name not in walk.world.cast.actors:
        return False
    if other in goals_stood_on(walk, pos):
        return False
    if other.stalls == 0:
        return False  # it has a safe swing: it goes its way (round this one, once it re-plans)
    a = walk.world.cast.actors[name].position()
    to = np.asarray(other.path[min(other.i, len(other.path) - 1)], float) - a
    n = float(np.hypot(*to))
    if n < 1e-6:
        return False
    b = a + to * min(1.0, _ITS_WAY_M / n)
    pos = np.asarray(pos, float)
    gap, q = segment_gap(a, b, pos)
    r = walk.body.radius + walk.world.cast.actors[name].radius
    if gap - r >= _IN_ITS_WAY_M:
        return False
    side = (pos - q) / gap if gap > 1e-6 else np.array([to[1], -to[0]]) / n
    aside = pos + side * (r + _IN_ITS_WAY_M + _OFF_WAY_M - gap)
    # a side step (or a stride with a turn), keeping the facing, as side_step does
    v = (aside - pos) * walk.world.fps / (3 * walk.body.stage)
    h = math.radians(heading)
    pick = walk.chooser.realise(v, pos, heading, np.array([math.cos(h), -math.sin(h)]))
    if pick is None or pick.goes_nowhere or not _keeps_room(walk, pick):
        # no side step (nor a step back): the swing that lands nearest the spot off the way
        err = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, _turn_to_deg(aside - pos, heading)))
        pick = walk.chooser.choose(err, aside, pos, pos)
    if pick is None or pick.goes_nowhere:
        return False
    walk.stalls = 0
    walk.body.swing(ctx, pick, then=walk.decide)
    return True
