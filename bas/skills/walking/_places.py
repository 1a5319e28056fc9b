"""Walkers among walkers: the walks under way (on the world's traffic table) and taking turns
for places (a walker waits rather than stand where it would shut another out of its goal).
Seed 4.3.2 (the cast: who is where), docs/walking.md, "Crowds"."""

from __future__ import annotations

import numpy as np

from bas.planning import Circle, plan_path, segments_are_free
from bas.skills.walking._choice import PERSONAL_M
from bas.skills.walking._finish import swing_nearest
from bas.skills.walking._gait import MAX_TURN_DEG, _turn_to_deg
from bas.skills.walking._obstacles import prop_obstacles
from bas.skills.walking._planner import path_left

_SHUT_M = 1.5  # a walker takes its place after those whose places are this close (m) ...
# ... if its standing there would shut them out (shuts_out)
_ASIDE_M = 0.1  # a walker stepping off another's goal stands this far (m) beyond it


def _circle_at(p, radius, name):
    return Circle((float(p[0]), float(p[1])), float(radius), name=name)


def walks_of(world) -> dict:
    """The world's ``walk_to`` walks under way (either ``avoid``), by actor name: who among
    the actors in a walker's way will move on (a walker) and who stands for good. Kept on the
    world's traffic table, not in the module."""
    traffic = world.traffic
    got = getattr(traffic, "walks", None)
    if got is None:
        got = traffic.walks = {}
    return got


def is_walking(world, name: str) -> bool:
    """Whether actor ``name`` has a ``walk_to`` under way (it will move on)."""
    w = walks_of(world).get(name)
    return w is not None and not w.process.done and w.actor is world.cast.actors.get(name)


def stays_clear(walk, rest: np.ndarray, least: float) -> bool:
    """Whether the body of ``walk`` standing at ``rest`` for the rest of a wait (stages 2-4)
    keeps at least ``least`` of room from the swings the others have published and are making
    (a walker that decided before this one, seeing it feet apart, may be swinging towards
    where it will stand). Only the published tracks: a walker deciding later sees this one's
    wait."""
    body, now = walk.body, walk.world.time
    f = now + np.array([2.0, 3.0, 4.0]) * body.stage
    for n, o in walk.world.cast.actors.items():
        if n == walk.name:
            continue
        intent = body.traffic.intent(o)
        if intent is None or intent[0][-1] <= now:
            continue
        fr, pts = intent
        at = np.stack([np.interp(f, fr, pts[:, 0]), np.interp(f, fr, pts[:, 1])], axis=1)
        gap = np.hypot(*(at - rest).T) - (o.radius + body.radius + PERSONAL_M)
        if float(gap.min()) < least:
            return False
    return True


def closing_fits(walk) -> bool:
    """Whether closing the feet of ``walk`` (a ``_WalkTo``; ``walk_stop``: the body carried
    over the support foot in a stage, up to ~0.2 m after a full stride) keeps the body out of
    the others' room and the props', or at least no deeper in than it stands now."""
    body = walk.body
    if body.feet_down():
        return True
    here, rest = body.actor.position(), body.rest()[0]
    u = np.linspace(0.0, 1.0, 6)
    room = walk.chooser.room(here + u[:, None] * (rest - here), u * body.stage)
    least = min(float(room[0]), 0.0) - 1e-9
    return bool(room[1:].min() >= least) and stays_clear(walk, rest, least)


def shuts_out(walk, goal, here=None) -> str | None:
    """The walker (a walk under way, its goal within ``_GROUP_M`` of ``goal``) that ``walk``
    standing at ``goal`` from now on would shut out of its own goal, or None if nobody.

    Counted as standing where they are: the actors standing for good and the walkers already
    on their goals; as standing on their goals: those that took their places at their last
    decision (``taking``: on their way in) with no longer a way left than ``walk``'s, so two
    places taken at once are judged together.
    The others of the group, still walking to their places, will stand there too, in some
    order: one is shut in when no order lets it in (:meth:`_Group.shut_in`). ``walk`` shuts
    out those shut in with it standing at ``goal`` and not without it: a place in a block of
    places whose taking closes the last way into another's, with the places the others are
    walking to. With ``here`` (where it would wait), only one that it does not shut in
    standing there too: waiting in its way would help nobody. Of two walkers that would shut
    each other out, only the later in the cast's order waits."""
    group = _Group(walk, goal)
    if not any(e.near for e in group.pending):
        return None
    shut = group.shut_in(group.pending, [_circle_at(goal, walk.body.radius, walk.name)])
    if not shut:
        return None
    shut -= group.shut_in(group.pending, [])
    if shut and here is not None:
        shut -= group.shut_in(group.pending, [_circle_at(here, walk.body.radius, walk.name)])
    order = list(walk.world.cast.actors)
    mine = order.index(walk.name)
    for n in sorted(shut, key=order.index):
        if order.index(n) > mine and walk.route is not None:
            # would it, standing at its goal, shut this one out? then the later one waits
            e = next(e for e in group.pending if e.name == n)
            me = _Entry(walk, goal, walk.body.actor.position(), True)
            others = [o for o in group.pending if o is not e] + [me]
            if walk.name in group.shut_in(others, [_circle_at(e.goal, e.radius, n)]):
                continue
        return n
    return None


#: The walkers whose places are judged together: goals within this (m) of the place taken
#: (those within ``_SHUT_M`` of it are the ones it may shut out; beyond, those whose places
#: close the same pockets)
_GROUP_M = 2.0 * _SHUT_M
#: Directions of the straight ways out of a place tried before a plan (:meth:`_Group.reaches`)
_RAYS = np.linspace(0.0, 2.0 * np.pi, 24, endpoint=False)


def _way_left(walk, pos) -> float:
    """The length (m) of the way ``walk`` has left from ``pos`` along its plan."""
    if walk.path:
        return path_left(walk.path, walk.i, pos)
    return float(np.hypot(*(walk.route.goal - pos)))


class _Entry:
    """A walker of a group still walking to its place: its walk, goal and position (m)."""

    def __init__(self, walk, goal, there, near: bool):
        self.walk, self.name = walk, walk.name
        self.goal = np.asarray(goal, float)
        self.there = np.asarray(there, float)
        self.radius = float(walk.body.radius)
        self.near = near  # its goal within _SHUT_M of the place taken


class _Group:
    """The walks under way whose goals lie within ``_GROUP_M`` of ``goal`` (the place
    ``walk`` would take), sorted into those that stand (``fixed``: circles) and those still
    walking to their places (``pending``: :class:`_Entry`)."""

    def __init__(self, walk, goal):
        world = walk.world
        walks = walks_of(world)
        self.world = world
        self.fixed: list = []
        self.pending: list[_Entry] = []
        mine = _way_left(walk, walk.body.actor.position())
        for n, o in world.cast.actors.items():
            if n != walk.name and not is_walking(world, n):
                self.fixed.append(_circle_at(o.position(), o.radius, n))
        for n in sorted(walks):
            w = walks[n]
            if n == walk.name or not is_walking(world, n) or w.route is None:
                continue
            theirs = w.route.goal
            d = float(np.hypot(*(theirs - goal)))
            if d > _GROUP_M:
                continue
            there = w.body.actor.position()
            if float(np.hypot(*(there - theirs))) < w.near + 0.05:
                self.fixed.append(_circle_at(there, w.body.radius, n))  # there already
            elif getattr(w, "taking", False) and _way_left(w, there) <= mine:
                self.fixed.append(_circle_at(theirs, w.body.radius, n))  # on its way in
            else:
                self.pending.append(_Entry(w, theirs, there, d <= _SHUT_M))
        self._props: dict = {}

    def props(self, walk) -> list:
        key = walk.exclude_props
        if key not in self._props:
            self._props[key] = prop_obstacles(self.world, key)
        return self._props[key]

    def shut_in(self, pending: list[_Entry], extra: list) -> set[str]:
        """Those of ``pending`` that no order of their arrivals lets in, with ``extra``
        (circles) standing too: those that can come last (a way in with every other place
        taken) are taken off, round by round, until nobody is left or nobody can; the rest
        are shut in. (Any that can come last may: a place not yet taken only widens the
        ways of the others, so the order found is as good as any.)"""
        left = list(pending)
        while left:
            places = [_circle_at(e.goal, e.radius, e.name) for e in left]
            last = [
                e
                for k, e in enumerate(left)
                if self.reaches(e, extra + places[:k] + places[k + 1 :])
            ]
            if not last:
                break
            left = [e for e in left if e not in last]
        return {e.name for e in left}

    def reaches(self, e: _Entry, placed: list) -> bool:
        """Whether ``e`` has a way to its goal round the props, the standing and ``placed``
        (circles; one that ``e`` stands in now does not count: that place waits for it),
        each grown as its planner grows them (its clearance, or its radius and the safety
        margin where the goal lies in that): a straight way out of its goal past every
        circle (one of ``_RAYS``), else a plan."""
        walk, c = e.walk, e.walk.body.clearance
        placed = [o for o in placed if np.hypot(*(e.there - o.center)) >= o.radius + c]
        circles = self.fixed + placed
        grown = [walk.planner.grow(o, e.goal) for o in self.props(walk) + circles]
        far = c + e.radius + 0.05  # past every circle
        if circles:
            centres = np.array([o.center for o in circles])
            radii = np.array([o.radius for o in circles])
            far += float((np.hypot(*(centres - e.goal).T) + radii).max())
        ends = e.goal + far * np.stack([np.cos(_RAYS), np.sin(_RAYS)], axis=1)
        if segments_are_free(np.broadcast_to(e.goal, ends.shape), ends, grown).any():
            return True
        bounds = walk.planner.floor_bounds()
        return plan_path(tuple(e.there), tuple(e.goal), grown, bounds=bounds).ok


def occupies_within(walk, name: str) -> float:
    """How near (m) the goal of ``walk`` actor ``name`` stands when it occupies that goal
    (``walk`` waits for it rather than walk in): within the walker's clearance when it walks
    (it will move on: room to get past it), within the two bodies and ``PERSONAL_M`` when it
    stands for good (nobody to wait for: a neighbour on its own place 0.7 m away, as in a
    circle of 32, leaves room to stand beside it; circle_32@1's w22 walking back to its place
    waited for one such and gave up)."""
    o = walk.world.cast.actors[name]
    if walk.is_walking(name):
        return o.radius + walk.body.clearance
    return o.radius + walk.body.radius + PERSONAL_M


def goals_stood_on(walk, pos) -> list:
    """The walks under way (other than ``walk``'s) whose goals ``walk`` stands on from ``pos``:
    its body within their clearance of the goal (where they count it as occupied), nearest
    first."""
    out = []
    for n in sorted(walks_of(walk.world)):
        other = walks_of(walk.world)[n]
        if n == walk.name or other.route is None or not walk.is_walking(n):
            continue
        d = float(np.hypot(*(np.asarray(pos, float) - other.route.goal)))
        if d < walk.actor.radius + other.body.clearance:
            out.append((d, n, other))
    return [o for _, _, o in sorted(out, key=lambda x: (x[0], x[1]))]


def step_aside(walk, ctx, name: str | None, pos, heading, then=None) -> bool:
    """For ``walk`` (a ``_WalkTo``) standing on the goal of another walk under way while it
    waits (its own goal occupied by ``name``, or it is giving up): step off, straight away from
    that goal (or round it, off the other's way in: :func:`_step_off`) until the other no
    longer counts it as standing there (by ``_ASIDE_M``), then ``then`` (default: decide
    again). Two walkers each on the other's goal would wait for each
    other for ever: of those two only the later in the cast steps aside (the other then walks
    to its goal, which leaves this one's free); any other walker stood on (a chain: A waits
    for B on A's goal, and stands on C's) is stepped off at once. True when it took that
    swing; False when there is nothing to step off (or no safe swing). Where the later has
    no swing off (no spot round the goal free: boxed in), the earlier steps off the later's
    goal instead, and the later walks in first."""
    order = list(walk.world.cast.actors)
    for other in goals_stood_on(walk, pos):
        pair = other.name == name
        if pair:
            later = order.index(walk.name) > order.index(name)
            if not later and other.boxed_on != walk.name:
                continue  # the earlier stays: the other steps aside
            walk.yields_to = name  # it waits off the goal until the other is in
        if _step_off(walk, ctx, other, pos, heading, then):
            walk.boxed_on = None
            return True
        if pair:
            walk.boxed_on = name  # it cannot step off: the earlier steps off instead
    return False


def wait_for_path(walk, ctx, pos, outcome) -> None:
    """``walk`` (a ``_WalkTo``) has no path now, for an actor among those at fault
    (``outcome``, the planner's ``WaitFor``): wait a swing for it and plan again; but where no
    path exists (``outcome.enclosed``: an enclosure with walkers among its walls) first step off
    the goal of any walk under way it stands on (:func:`step_aside`), as a walker waiting
    for an occupied goal does: standing there it would keep that walker out for as long as
    it waits (door_20@4: d13, its own goal fenced in, waited on d19's goal until d19 gave up).
    Only once that walker has come near enough its goal to wait for the body on it (within
    the two radii and 1 m, as walk_to waits for an occupied goal): stepping off the goals of
    walkers still far off stirs the crowd for nothing (room_30@5's r25 then failed)."""
    if outcome.enclosed and any(
        float(np.hypot(*(walk.world.cast.actors[o.name].position() - o.route.goal)))
        < walk.actor.radius + o.actor.radius + 1.0
        for o in goals_stood_on(walk, pos)
    ):
        if step_aside(walk, ctx, None, pos, walk.body.rest()[1]):
            return
    walk.wait(ctx, outcome.reason, then=walk.decide, blocker=outcome.actor)


def yields(walk, name: str) -> bool:
    """Whether ``walk`` stepped off the goal of ``name`` (of two each on the other's goal,
    :func:`step_aside`) for it to walk in there first: then, while ``name`` stands on its
    goal, ``walk`` waits for it wherever it stands (not only near its goal), rather than walk
    back to its goal past the other's and stand on that again."""
    return walk.yields_to == name


def _step_off(walk, ctx, other, pos, heading, then) -> bool:
    """Step ``walk`` off the goal of ``other`` (a walk under way): towards the spot straight
    away from that goal, or, where that spot lies in the other's way in (two walkers each on
    the other's goal, face to face: straight away from one goal is into the other walker), the
    nearest spot of a ring round the goal off that way (:func:`aside_spots`) that a swing
    brings the body nearer (a swing at a time: it decides again after each). True when it
    took a swing."""
    pos = np.asarray(pos, float)
    theirs = other.route.goal
    need = walk.actor.radius + other.body.clearance + _ASIDE_M
    away = pos - theirs
    d = float(np.hypot(*away))
    if d < 1e-6:
        away = pos - walk.world.cast.actors[other.name].position()
        d = max(float(np.hypot(*away)), 1e-9)
    aside = theirs + away / d * need
    if not _in_way_in(walk, other, aside):
        err = _turn_to_deg(aside - pos, heading)
        pick = walk.chooser.choose(max(-MAX_TURN_DEG, min(MAX_TURN_DEG, err)), aside, pos, pos)
        if pick is None or pick.goes_nowhere:
            return False
        return _take(walk, ctx, pick, then)
    for spot in aside_spots(walk, other, pos)[:_SPOTS_TRIED]:
        pick = swing_nearest(walk.chooser, spot)
        if pick is None:
            continue
        rest = walk.body.simulate(pick.side, [(pick.forward, pick.turn, pick.sideways)])[0][0]
        if float(np.hypot(*(spot - rest))) < float(np.hypot(*(spot - pos))) - _GAIN_M:
            return _take(walk, ctx, pick, then)
    return False


#: A step off another's goal tries the swings towards this many spots (the nearest first)
_SPOTS_TRIED = 4
#: ... and takes one that brings the body this much (m) nearer the spot
_GAIN_M = 0.02
#: The directions round a goal of the spots a walker on it steps to (:func:`aside_spots`)
_ASIDE_RAYS = np.linspace(0.0, 2.0 * np.pi, 16, endpoint=False)


def _take(walk, ctx, pick, then) -> bool:
    walk.stalls = 0
    walk.body.swing(ctx, pick, then=then or walk.decide)
    return True


def _in_way_in(walk, other, spot) -> bool:
    """Whether the body of ``walk`` standing at ``spot`` would be in the way of ``other``
    (a walk under way) into its goal: within both radii and ``PERSONAL_M`` of the straight
    way from where the other stands to its goal."""
    a = walk.world.cast.actors[other.name]
    gap = segment_gap(a.position(), other.route.goal, np.asarray(spot, float))[0]
    return gap < walk.actor.radius + a.radius + PERSONAL_M


def aside_spots(walk, other, pos) -> list:
    """The spots (2,) that ``walk``, standing at ``pos`` on the goal of ``other`` (a walk
    under way), may step to: round that goal (``_ASIDE_RAYS``) at the other's clearance, the
    walker's radius and ``_ASIDE_M`` from it, out of the other's way in
    (:func:`_in_way_in`), with room from the props and the others where they stand now
    (the chooser's); the nearest ``pos`` first."""
    theirs = other.route.goal
    need = walk.actor.radius + other.body.clearance + _ASIDE_M
    ring = theirs + need * np.stack([np.cos(_ASIDE_RAYS), np.sin(_ASIDE_RAYS)], axis=1)
    room = walk.chooser.room(ring, np.zeros(len(ring)))
    dist = np.hypot(*(ring - np.asarray(pos, float)).T)
    return [
        ring[k]
        for k in np.argsort(dist, kind="stable")
        if room[k] >= 0.0 and not _in_way_in(walk, other, ring[k])
    ]


def walker_beside(walk, pos, within: float = 0.5) -> str | None:
    """The nearest actor with a walk under way whose bounding circle lies within ``within`` (m)
    of ``walk``'s body at ``pos``: the one a walker with no safe step makes way for (it will
    move on); None when no walker is that close."""
    best, who = within, None
    for n, o in walk.world.cast.actors.items():
        if n == walk.name or not walk.is_walking(n):
            continue
        gap = float(np.hypot(*(o.position() - pos))) - o.radius - walk.body.radius
        if gap < best:
            best, who = gap, n
    return who


def segment_gap(a, b, p) -> tuple[float, np.ndarray]:
    """Distance (m) on the floor from the point ``p`` (2,) to the segment a-b ((2,) each), and
    the nearest point of the segment (2,)."""
    d = b - a
    n2 = float(d @ d)
    t = 0.0 if n2 < 1e-12 else min(1.0, max(0.0, float((p - a) @ d) / n2))
    q = a + t * d
    return float(np.hypot(*(p - q))), q


def actor_in_the_way(walk, pos, w, within: float) -> str | None:
    """The actor nearest the way of ``walk`` from ``pos`` to the waypoint ``w`` (its bounding
    circle within ``within`` m of the segment), which the no-progress watchdog names; None
    when nobody is near it."""
    a, b = np.asarray(pos, float), np.asarray(w, float)
    best, who = within, None
    for name, o in walk.world.cast.actors.items():
        if name == walk.name:
            continue
        gap = segment_gap(a, b, o.position())[0] - o.radius - walk.body.radius
        if gap < best:
            best, who = gap, name
    return who
