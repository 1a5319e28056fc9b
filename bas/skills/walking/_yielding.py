"""Letting a walker pass without standing still (docs/walking.md, "Crowds": "Yielding on the
move"). When the way round a walker crossing in front is much longer than the way round the
props alone, ``walk_to``'s planner lets it pass (:class:`_planner.WaitFor` with ``way``, the
way round the props alone). People who let someone cross in front of them do not stop dead a
metre short of the crossing: they slow down and walk on to its edge. So does the walker here:
it takes a shortened stride (at most ``YIELD_STRIDE`` of its own) along that way, as far as
keeps its body out of every walking actor's sweep (the area that actor covers over its next
two swings, as the planner plans round it, grown by the body's radius and ``PERSONAL_M``),
and stands only when no such stride is safe.
"""

from __future__ import annotations

import math

import numpy as np

from bas.planning import Rect
from bas.skills.walking._choice import PERSONAL_M
from bas.skills.walking._gait import MAX_TURN_DEG, _turn_to_deg
from bas.skills.walking._obstacles import _Clearance
from bas.skills.walking._places import is_walking
from bas.skills.walking._planner import pursuit_point
from bas.skills.walking._walker import PATH_MARGIN_M, Swing

#: A yielding walker's stride, at most this fraction of its stride (its pace) at the time.
YIELD_STRIDE = 0.5
KEEP_PATH = True
TURN_MIN_DEG = 20.0
_AIM_M = 1.5  # it steers at the way this far ahead (as walk_to's pure pursuit)
_SKIP_M = 0.15  # a waypoint of the way nearer than this is passed over
_SWEEP_NEAR_M = 3.0  # walkers further than this (m) cannot sweep over the stride


def sweeps_clearance(walk, pos, only=None) -> _Clearance | None:
    """The clearance (m, negative inside) of floor points from the sweeps of the walking
    actors within ``_SWEEP_NEAR_M`` of ``pos`` (``_Walker.actor_obstacle``: the rectangle over
    their next two swings), grown by the walker's radius and ``PERSONAL_M``; None when no one
    walks near."""
    body, world = walk.body, walk.world
    grown = [
        body.actor_obstacle(n).grown(body.radius + PERSONAL_M)
        for n, o in world.cast.actors.items()
        if n != walk.name
        and (only is None or n == only)
        and is_walking(world, n)
        and float(np.hypot(*(o.position() - pos))) < _SWEEP_NEAR_M
    ]
    if only is not None and KEEP_PATH and only in world.cast.actors:
        o = world.cast.actors[only]
        pts = [o.position()] + [np.asarray(p, float) for p in (o.planned_path or ())[1:]]
        for a, b in zip(pts[:-1], pts[1:]):
            d = b - a
            n = float(np.hypot(*d))
            if n < 1e-6:
                continue
            grown.append(
                Rect(
                    tuple((a + b) / 2.0),
                    (n / 2.0 + o.radius, o.radius),
                    math.degrees(math.atan2(-d[1], d[0])),
                    name=only,
                ).grown(body.radius + PERSONAL_M + PATH_MARGIN_M)
            )
    return _Clearance(grown) if grown else None


def yielding_stride(walk, pos, heading, way, passer=None) -> Swing | None:
    """The swing of a walker at ``pos`` facing ``heading`` (degrees) that lets the walkers
    near it pass while it walks on along ``way`` (waypoints round the props alone): the
    chooser's swing towards the way with the stride capped at ``YIELD_STRIDE`` of the
    walker's and every point of its body's track out of the others' sweeps
    (:func:`sweeps_clearance`) as well as the chooser's own checks. None when there is no way,
    the body already stands in a sweep, or the only safe swing is no stride (it stands)."""
    if YIELD_STRIDE < 0.0:
        return None
    pts = [np.asarray(w, float) for w in way]
    pts = [w for w in pts if float(np.hypot(*(w - pos))) > _SKIP_M]
    if not pts:
        return None
    keep_out = sweeps_clearance(walk, pos, passer)
    if keep_out is not None and float(keep_out(walk.actor.position()[None])[0]) <= 0.0:
        return None  # inside one's sweep already: stand (as before) and let it pass
    w = pts[0]
    aim = pursuit_point(pos, w, pos, _AIM_M)
    t_want = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, _turn_to_deg(aim - pos, heading)))
    chooser, body = walk.chooser, walk.body
    stride = body.stride
    chooser.forget()
    chooser.keep_out, body.stride = keep_out, stride * YIELD_STRIDE
    try:
        pick = chooser.choose(t_want, w, pos, pos)
    finally:
        chooser.keep_out, body.stride = None, stride
        chooser.forget()
    if pick is None or pick.goes_nowhere:
        return None
    if YIELD_STRIDE == 0.0 and abs(pick.turn) < TURN_MIN_DEG:
        return None  # turning only: not for a small turn
    return pick


def yield_to(walk, ctx, pos, wait) -> None:
    """Let ``wait.actor`` pass (a :class:`_planner.WaitFor`): walk on short of its way
    (:func:`yielding_stride`) where that is safe, else stand a swing (``walk.wait``), and
    decide again after either."""
    heading = walk.body.rest()[1]
    pick = yielding_stride(walk, pos, heading, wait.way, wait.actor) if wait.way else None
    if pick is None:
        walk.wait(ctx, wait.reason, then=walk.decide, blocker=wait.actor)
        return
    walk.stalls = 0
    walk.body.swing(ctx, pick, then=walk.decide)
    # the others read it as standing aside (its swing published, its velocity none): they
    # plan round its body, not its sweep, and none lets it pass in turn
    walk.body.traffic.stand(walk.actor, walk.world.time + 3 * walk.body.stage)
