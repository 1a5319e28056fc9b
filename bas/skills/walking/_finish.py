"""Finishing a walk beside its goal: a side step onto it (issue 19, docs/walking.md "A side step
to finish").

A walk's last forward swing can leave the body a little beside its goal (the strides are
chosen on a grid, the path bends, the landing keeps clear of a prop): further than the arrival
distance but within a sideways step. Forward swings with turns cannot land there without
turning round for a short step; a person steps sideways onto the spot, heading kept. The
swing is one of the seed's (``walk_*_swing`` with ``fraction_sideways``: a compass step at the
femurs' X DOF, towards the swing leg's side), predicted exactly by the walker and checked as
every other swing is (the room from the props and the other actors along its body track).
When the leg that must swing next is the wrong one (the goal lies on the side of the support
foot), that leg first closes to the support foot (a swing in place), and the side step follows.
"""

from __future__ import annotations

import math

import numpy as np

from bas.skills.walking._choice import _SAFE_M, turn_stride_cap
from bas.skills.walking._gait import MAX_SIDE_DEG, MAX_STRIDE_DEG, leg_length_m
from bas.skills.walking._walker import Swing

#: A goal further ahead or behind than this (m, along the heading) is left to the forward swings.
SIDE_ALONG_M = 0.12
#: Side steps are tried as these fractions of a full sideways step (24 degrees: 0.36 m).
_SIDEWAYS = np.linspace(0.05, 1.0, 20)


def _frame(heading_deg: float) -> tuple[np.ndarray, np.ndarray]:
    """The heading's forward and right unit vectors on the floor (x, z)."""
    h = math.radians(heading_deg)
    fwd = np.array([math.cos(h), -math.sin(h)])
    return fwd, np.array([-fwd[1], fwd[0]])


def _fraction(distance_m: float, leg_m: float, full_deg: float, cap: float) -> float:
    """The fraction of a full step (``full_deg`` between the legs) that moves the body
    ``distance_m`` (``2 L sin(half angle)``), at most ``cap``."""
    s = min(1.0, abs(distance_m) / (2.0 * leg_m))
    return min(cap, math.degrees(math.asin(s)) / (full_deg / 2.0))


def side_step_onto(chooser, goal, pos, heading_deg: float, near: float) -> Swing | None:
    """The swing that finishes a walk standing at ``goal`` (2,) from the rest point ``pos``
    (2,) heading ``heading_deg``, when the goal lies beside the body: further than ``near``
    (m), no more than ``SIDE_ALONG_M`` ahead or behind, within one full sideways step. It is
    the side step (with a little forward or back) whose predicted landing is nearest the goal,
    if that lands within ``near`` and its track is safe; or, when the lifted leg is on the
    other side, the swing that closes it to the support foot, if the side step from there can
    reach. None otherwise (the walk goes on with its forward swings)."""
    body = chooser.body
    d = np.asarray(goal, float) - np.asarray(pos, float)
    if float(np.hypot(*d)) < near:
        return None
    fwd, right = _frame(heading_deg)
    along, across = float(d @ fwd), float(d @ right)
    leg = leg_length_m(body.actor.figure)
    reach = 2.0 * leg * math.sin(math.radians(MAX_SIDE_DEG / 2.0))
    if abs(along) > SIDE_ALONG_M or abs(across) > reach:
        return None
    toward = "r" if across > 0.0 else "l"  # a side step goes towards the swing leg's side
    forced = body.forced_side()
    if forced is not None and forced != toward:
        # the lifted leg first closes to the support foot (in place, heading kept)
        got = _safe_best(chooser, forced, [(0.0, 0.0, 0.0)], goal)
        if got is None:
            return None
        rest = got[1]
        e = np.asarray(goal, float) - rest
        if abs(float(e @ fwd)) > SIDE_ALONG_M or abs(float(e @ right)) > reach:
            return None
        return Swing(forced, 0.0, 0.0)
    fa = math.copysign(_fraction(along, leg, MAX_STRIDE_DEG, 0.5), along)
    cands = [(f, 0.0, float(sw)) for sw in _SIDEWAYS for f in dict.fromkeys((0.0, fa))]
    got = _safe_best(chooser, toward, cands, goal)
    if got is None or float(np.hypot(*(got[1] - goal))) >= near:
        return None
    f, _, sw = got[0]
    return Swing(toward, f, 0.0, sideways=sw)


def _safe_best(chooser, side: str, cands: list, goal):
    """Of candidate swings ``(forward, turn, sideways)`` of ``side``, the one whose predicted
    rest point is nearest ``goal`` among those whose body track keeps the room the chooser
    asks of every swing: ``(candidate, rest (2,))``, or None."""
    body = chooser.body
    pos = body.rest()[0]
    here = chooser.room(np.array([pos, body.actor.position()]), np.zeros(2))
    need = min(float(here.min()), _SAFE_M) - 1e-9
    times = chooser.sample_times()
    rest, track = body.simulate(side, cands)
    track = np.concatenate([track, rest[:, None]], axis=1)
    room = chooser.track_room(track, times).min(axis=1)
    err = np.hypot(*(rest - np.asarray(goal, float)).T)
    for k in np.argsort(np.where(room >= need, err, np.inf), kind="stable"):
        if room[k] < need:
            break
        if chooser.track_is_free(track[k], need):
            return cands[int(k)], rest[int(k)]
    return None


#: The turns (degrees) and the fractions of the stride the turn allows of the swings
#: :func:`swing_nearest` tries; with side steps of these fractions of a full one, and steps back
_NEAREST_TURNS = np.linspace(-70.0, 70.0, 15)
_NEAREST_FORWARD = (0.0, 0.25, 0.5, 0.75, 1.0)
_NEAREST_SIDEWAYS = (0.25, 0.5, 0.75, 1.0)
_NEAREST_BACK = (-0.25, -0.5)


def swing_nearest(chooser, spot) -> Swing | None:
    """The safe swing whose predicted rest point lands nearest ``spot`` (2,): of strides with
    turns (up to 70 degrees either way), steps back and side steps (towards the swing leg's
    side, with a little forward or back), of either leg with both feet down, their body tracks
    keeping the room the chooser asks of every swing (:func:`_safe_best`). For a walker to
    step to a spot a swing or two away in any direction, off another's goal; None when no
    candidate is safe or the best goes nowhere."""
    body = chooser.body
    forced = body.forced_side()
    best = None
    for side in [forced] if forced else ["r", "l"]:
        cands = [
            (body.stride * turn_stride_cap(float(t)) * f, float(t), 0.0)
            for t in _NEAREST_TURNS
            for f in _NEAREST_FORWARD
        ]
        cands += [(f, 0.0, 0.0) for f in _NEAREST_BACK]
        cands += [(f, 0.0, sw) for sw in _NEAREST_SIDEWAYS for f in (0.0, 0.25, -0.25)]
        got = _safe_best(chooser, side, list(dict.fromkeys(cands)), spot)
        if got is None:
            continue
        err = float(np.hypot(*(got[1] - np.asarray(spot, float))))
        if best is None or err < best[0]:
            best = (err, Swing(side, *got[0]))
    if best is None or best[1].goes_nowhere:
        return None
    return best[1]
