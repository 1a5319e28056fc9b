"""Planning round walkers by *when* this walker would meet them (docs/walking.md, "Crowds",
"Planning by the time of meeting").

The default planner plans round the area each other walker sweeps over its next two swings
(:meth:`bas.skills.walking._walker._Walker.actor_obstacle`), as if that area were a fixed
obstacle, whatever the time this walker would take to get there: a walker 3 m off sweeps an
area it has left long before this one comes near it, and a knot of 7-15 such sweeps made the
way jump from side to side at every re-plan. Here each moving walker is planned round where
it will be when this walker could first reach it:

* ``t*`` (frames): the first time this walker, walking straight at its free pace ``s`` (m a
  frame), could touch the other walker's circle moving at its velocity ``v`` (m a frame):
  the least ``t >= 0`` with ``|rel + v t| <= r + s t`` (``rel`` from this walker to the
  other, ``r`` the radii and the planning clearance);
* the obstacle is the rectangle the other's body sweeps over ``[t* - w, t* + w]``
  (``w = WINDOW_SWINGS`` swings, clipped to ``t >= 0`` and to the goal it planned): near, the
  sweep it had (``t* = 0``: its next ``w`` swings), further the place it will be in;
* one this walker cannot reach within ``HORIZON_S`` (or ever, at their speeds) is not
  planned round: the next re-plan (nearly every decision in a crowd) and the swing checks
  (every swing against where each walker will be) see it when it comes near.
"""

from __future__ import annotations

import math

import numpy as np

from bas.planning import Circle, Rect

#: a moving walker is planned round over this many swings either side of the meeting time
WINDOW_SWINGS = 1.0
#: one this walker could reach only later than this (s) is not planned round
HORIZON_S = 2.0
_MIN_REACH_M = 0.1  # a sweep shorter than this is the body's circle (actor_obstacle's rule)


def meeting_frames(rel, v, s: float, r: float) -> float:
    """The first time (frames, >= 0) a walker at the origin walking straight at speed ``s``
    (m a frame) could touch a disc of radius ``r`` (m) at ``rel`` (2,) moving at ``v`` (2,)
    (m a frame): the least ``t >= 0`` with ``|rel + v t| <= r + s t``; ``inf`` when it never
    can (the disc moves away faster than ``s``)."""
    rel, v = np.asarray(rel, float), np.asarray(v, float)
    d0 = float(np.hypot(*rel)) - r
    if d0 <= 0.0:
        return 0.0
    # |rel + v t|^2 = (r + s t)^2: a t^2 + b t + c = 0, c > 0
    a = float(v @ v) - s * s
    b = 2.0 * float(rel @ v) - 2.0 * r * s
    c = float(rel @ rel) - r * r
    if abs(a) < 1e-12:
        return c / -b if b < 0.0 else math.inf
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return math.inf  # a > 0 here (else c > 0 forces a real root): never within reach
    sq = math.sqrt(disc)
    roots = sorted(((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)))
    if a < 0.0:  # the one root > 0 (c > 0, a < 0: one of each sign)
        return max(roots)
    pos = [t for t in roots if t >= 0.0]  # a > 0: both roots one sign
    return min(pos) if pos else math.inf


def timed_obstacle(body, name: str, pos, speed: float):
    """Walker ``name`` as the walker ``body`` (a ``_Walker`` at ``pos``, walking ``speed`` m
    a frame) plans round it, not yet grown: its body's circle when it stands (the obstacle
    :meth:`_Walker.actor_obstacle` gives), else the rectangle it sweeps over the window of
    ``WINDOW_SWINGS`` swings either side of the meeting time (:func:`meeting_frames`, its
    radius and ``body.clearance`` apart), not beyond the goal it planned; None when that
    time is beyond ``HORIZON_S`` (not planned round)."""
    ob = body.actor_obstacle(name)
    if not isinstance(ob, Rect):
        return ob  # standing (or about to end its walk): its circle, as ever
    o = body.world.cast.actors[name]
    v = np.asarray(body.velocity.get(name, np.zeros(2)), float)
    vn = float(np.hypot(*v))
    p0 = o.position()
    t = meeting_frames(p0 - np.asarray(pos, float), v, speed, o.radius + body.clearance)
    if t > HORIZON_S * body.world.fps:
        return None
    w = WINDOW_SWINGS * 3 * body.stage
    u0, u1 = max(0.0, t - w) * vn, (t + w) * vn  # metres along its way
    if o.planned_path:
        end = float(np.hypot(*(np.asarray(o.planned_path[-1]) - p0)))
        u0, u1 = min(u0, end), min(u1, end)
    if u1 - u0 < _MIN_REACH_M:
        c = p0 + v / vn * u0
        return Circle(tuple(c), o.radius, name=name)
    d = v / vn
    centre = p0 + d * (u0 + u1) / 2.0
    return Rect(
        tuple(centre),
        ((u1 - u0) / 2.0 + o.radius, o.radius),
        math.degrees(math.atan2(-v[1], v[0])),
        name=name,
    )


def _window_obstacle(o, name: str, v, t: float, w: float):
    """The rectangle (or circle) actor ``o`` walking at ``v`` (2,) (m a frame) sweeps over
    ``[t - w, t + w]`` frames, from where it stands, clipped to ``t >= 0`` and its planned
    goal."""
    vn = float(np.hypot(*v))
    p0 = o.position()
    u0, u1 = max(0.0, t - w) * vn, (t + w) * vn
    if o.planned_path:
        end = float(np.hypot(*(np.asarray(o.planned_path[-1]) - p0)))
        u0, u1 = min(u0, end), min(u1, end)
    d = v / vn
    if u1 - u0 < _MIN_REACH_M:
        return Circle(tuple(p0 + d * u0), o.radius, name=name)
    return Rect(
        tuple(p0 + d * (u0 + u1) / 2.0),
        ((u1 - u0) / 2.0 + o.radius, o.radius),
        math.degrees(math.atan2(-v[1], v[0])),
        name=name,
    )


def path_conflicts(body, names, pts, speed: float) -> dict:
    """The walkers of ``names`` that the walker ``body`` walking the polyline ``pts`` (P, 2)
    from its start at ``speed`` (m a frame) would come within their radius and
    ``body.clearance`` of, at the same time, within ``HORIZON_S``: name -> the rectangle it
    sweeps over ``WINDOW_SWINGS`` swings either side of the first such frame (each walker at
    its velocity, stopping at the goal it planned)."""
    pts = np.asarray(pts, float)
    if not names or len(pts) < 2:
        return {}
    h = HORIZON_S * body.world.fps
    seg = np.hypot(*(pts[1:] - pts[:-1]).T)
    run = np.concatenate([[0.0], np.cumsum(seg)])
    t = np.arange(0.0, h + 1e-9, 1.0)  # frames
    along = np.minimum(t * speed, run[-1])
    me = np.stack([np.interp(along, run, pts[:, 0]), np.interp(along, run, pts[:, 1])], 1)
    cast = body.world.cast
    out = {}
    for n in names:
        o = cast.actors[n]
        v = np.asarray(body.velocity.get(n, np.zeros(2)), float)
        vn = float(np.hypot(*v))
        if vn < 1e-9:
            continue
        p0 = o.position()
        tmax = h
        if o.planned_path:
            tmax = float(np.hypot(*(np.asarray(o.planned_path[-1]) - p0))) / vn
        them = p0 + np.minimum(t, tmax)[:, None] * v
        hit = np.hypot(*(me - them).T) < o.radius + body.clearance
        if hit.any():
            tc = float(t[int(np.argmax(hit))])
            out[n] = _window_obstacle(o, n, v, tc, WINDOW_SWINGS * 3 * body.stage)
    return out
