"""Choosing the next swing of ``walk_to``: the candidates (leg, stride, turn), the room their
body tracks keep from the props and from the other actors where those will be, and the score
that picks among the safe ones (docs/walking.md, "walk_to: the finite-state machine", 6.).

:class:`_SwingChooser` chooses for a :class:`bas.skills.walking._walker._Walker` and returns a
:class:`bas.skills.walking._walker.Swing`; :class:`bas.skills.walking._fsm._WalkTo` is the state
machine that asks it, once per swing.
"""

from __future__ import annotations

import math

import numpy as np

from bas.planning import segments_are_free
from bas.skills.walking._chains import tiled
from bas.skills.walking._crowd import crowd_of
from bas.skills.walking._gait import (
    MAX_SIDE_DEG,
    MAX_STRIDE_DEG,
    MAX_TURN_DEG,
    _turn_to_deg,
    _wrap,
    leg_length_m,
)
from bas.skills.walking._kinematics import _Kinematics
from bas.skills.walking._obstacles import _Clearance, prop_obstacles
from bas.skills.walking._swing import _support_side
from bas.skills.walking._walker import _SAMPLES_PER_STAGE, PATH_MARGIN_M, Swing, _Walker

#: Extra gap (m) the walker keeps from other actors' bounding circles.
PERSONAL_M = 0.05
_TURN_COST_M = 0.002  # landing error (m) worth one degree less turning
_HUG_WEIGHT = 5.0  # metres of landing error worth one metre less room inside the margin
_SAFE_M = 0.003  # the body keeps this far out of an obstacle grown by the walker's radius
_HEADING_COST_M = 0.004  # landing error (m) worth a degree less off the plan's way (past 45)
_NEAR_M = 2.7  # other actors further than this (m) cannot come near within a swing
#: :meth:`_SwingChooser.room` reads this many of the others' predictions first, the nearest
_ROOM_FIRST = 8


_ZERO2 = np.zeros(2)
_ZERO2.flags.writeable = False


def _shared_tracks(world) -> dict:
    """The frame's cache of points along the other actors' published tracks (name and frames
    -> (the intent they came from, points, frames beyond its end, whether its track has ended:
    it stands where it is)), shared by the walkers deciding in the frame: an entry holds while
    the actor's intent is the same object (a new swing or wait publishes a new one). Dropped
    when the frame changes. Kept on the world's traffic table (what the walkers of one world
    share), not in the module."""
    traffic = world.traffic
    memo = getattr(traffic, "walk_tracks", None)
    if memo is None or memo[0] != world.time:
        memo = traffic.walk_tracks = (world.time, {})
    return memo[1]


def turn_stride_cap(turn_deg: float) -> float:
    """Largest stride fraction with a turn: 1 up to 20 degrees, none from 55 (a sharp turn is
    made in place, so the body does not drift along the old heading: docs/walking.md)."""
    return min(1.0, max(0.0, (55.0 - abs(turn_deg)) / 35.0))


def _gaps(points, there, gap, inv) -> np.ndarray:
    """(N,) the least over the rows of ``there`` (R, U, 2) of each point's (N, 2) distance
    from the row's prediction at its time (``inv`` (N,), indices into U) less the row's
    ``gap`` (R,)."""
    d = np.hypot(points[:, 0] - there[:, inv, 0], points[:, 1] - there[:, inv, 1])
    return (d - gap[:, None]).min(axis=0)


def least_gaps(out, points, inv, there, gap, lo, hi) -> np.ndarray:
    """``np.minimum(out, _gaps(points, there, gap, inv))``, exactly, reading only the rows of
    ``there`` that can be the least somewhere (``lo``, ``hi`` (R, 2): each row's bounding box
    over its U predictions). The least is exact whichever rows it reads, so: the
    ``_ROOM_FIRST`` rows whose boxes lie nearest the points' box first, then any other whose
    box lies nearer than the largest least so far (a lower bound of its distance from every
    point, with a nanometre to spare for the roundings); the rest are further from every
    point than its least."""
    if len(gap) <= _ROOM_FIRST:
        return np.minimum(out, _gaps(points, there, gap, inv)) if len(gap) else out
    plo, phi = points.min(axis=0), points.max(axis=0)
    sep = np.maximum(np.maximum(lo - phi, plo - hi), 0.0)  # (R, 2)
    bound = np.hypot(sep[:, 0], sep[:, 1]) * (1.0 - 1e-9) - gap - 1e-9
    order = np.argsort(bound, kind="stable")
    first = order[:_ROOM_FIRST]
    out = np.minimum(out, _gaps(points, there[first], gap[first], inv))
    rest = order[_ROOM_FIRST:]
    rest = rest[bound[rest] <= out.max()]
    if rest.size:
        out = np.minimum(out, _gaps(points, there[rest], gap[rest], inv))
    return out


class _SwingChooser:
    """The swing choice of a walker (``body``) that has a goal: from the body's pose and its
    last look at the other actors (their velocities), and the world's props less
    ``exclude_props`` (names). The props in the way are kept for one decision: call
    :meth:`forget` before each."""

    def __init__(self, body: _Walker, exclude_props: tuple[str, ...] = ()):
        self.body = body
        self.world = body.world
        self.exclude_props = exclude_props
        self._props_at = None  # (frame, grown props, their clearance): see props_in_the_way
        self._others_memo = None  # (frame, {times: the others' predictions}): see others_at
        self._kins: dict = {}  # id(figure) -> _Kinematics, for the others' rest positions
        # among ORCA walkers (avoid="orca"): the others within _NEAR_M only, and the closing of
        # their feet predicted too; off, the checks are the default walking's to the bit
        self.crowd_mode = False

    def forget(self) -> None:
        """Look at the props and the other actors afresh (a new decision)."""
        self._props_at = None
        self._others_memo = None

    def sample_times(self) -> np.ndarray:
        """Frames ahead at which a candidate swing's body track is checked: ``_SAMPLES_PER_STAGE``
        a stage over its three stages, then closing the feet (4 stages)."""
        n = _SAMPLES_PER_STAGE
        return np.append(np.arange(1, 3 * n + 1) * self.body.stage / n, 4.0 * self.body.stage)

    def choose(self, t_want, w, prev, pos) -> Swing | None:
        """The swing whose landing is nearest ``w`` (and the line prev-w),
        among those whose body track keeps out of the obstacles grown by the walker's radius and
        of the other actors. The wanted turn is tried first, then turns steering 10, 20, 35
        degrees either way, half of it and none; with both feet down either leg may swing.
        ``None`` when no candidate is safe."""
        # the room where the walker stands, and at w (how far the landing may hug the margin)
        here = self.room(np.array([pos, self.body.actor.position(), w]), np.zeros(3))
        need = min(float(here[1]), _SAFE_M) - 1e-9  # no deeper in than the body stands now
        margin = min(PATH_MARGIN_M, float(here[2]))
        times = self.sample_times()
        seg = w - prev
        seg_len = float(np.hypot(*seg))
        normal = np.array([-seg[1], seg[0]]) / seg_len if seg_len > 1e-9 else np.zeros(2)
        forced = self.body.forced_side()
        sides = [forced] if forced else (["r", "l"] if t_want >= 0 else ["l", "r"])
        # the wanted turn first, then steering round it, then less turning
        turns = [t_want]
        for t in (
            t_want + 10,
            t_want - 10,
            t_want / 2.0,
            t_want + 20,
            t_want - 20,
            0.0,
            t_want + 35,
            t_want - 35,
        ):
            t = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, t))
            if all(abs(t - u) > 2.0 for u in turns):
                turns.append(t)
        # a small wanted turn competes with half of it and none, at a small cost a degree
        pooled = [t_want, t_want / 2.0, 0.0] if 2.0 < abs(t_want) < 20.0 else [t_want]
        pool = []
        for side in sides:
            for t, got in zip(
                pooled, self.best_swings(side, pooled, w, normal, need, times, margin)
            ):
                if got is not None:
                    pool.append((got[1] + _TURN_COST_M * abs(t), side, got[0], t))
        if pool:
            _, side, f, t = min(pool)
            return Swing(side, f, t)
        for t in turns[1:]:
            for side in sides:
                got = self.best_swings(side, [t], w, normal, need, times, margin)[0]
                if got is not None:
                    return Swing(side, got[0], t)
        return None

    def realise(self, velocity, pos, heading, toward) -> Swing | None:
        """The swing that realises an ORCA ``velocity`` (m/s): the one whose landing is
        nearest where the velocity takes the body in one swing's time, among forward strides
        with turns, back steps and side steps (towards the swing leg's side), whose tracks
        keep out of the props and of the other actors where they will be; a little is paid
        per degree of turn and per degree the new heading is off ``toward`` (the direction of
        the walker's plan), so that it keeps facing its way. One batch of candidates per leg.
        None when none is safe."""
        body = self.body
        here = self.room(np.array([pos, body.actor.position()]), np.zeros(2))
        need = min(float(here.min()), _SAFE_M) - 1e-9
        times = self.sample_times()
        leg = leg_length_m(body.actor.figure)
        d = np.asarray(velocity, float) * (3 * body.stage) / self.world.fps
        want = float(np.hypot(*d))
        target = pos + d
        h = math.radians(heading)
        fwd = np.array([math.cos(h), -math.sin(h)])
        right = np.array([-fwd[1], fwd[0]])
        along, across = float(d @ fwd), float(d @ right)
        full = math.degrees(math.asin(min(1.0, want / (2.0 * leg)))) / (MAX_STRIDE_DEG / 2.0)
        t_v = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, _turn_to_deg(d, heading)))
        t_goal = _turn_to_deg(toward, heading)
        forced = body.forced_side()
        best = None
        for side in [forced] if forced else ["r", "l"]:
            cands = []
            turns = {0.0}
            for t in (t_v, t_v + 15.0, t_v - 15.0, 0.5 * t_v):
                turns.add(round(max(-MAX_TURN_DEG, min(MAX_TURN_DEG, t)), 6))
            for t in sorted(turns):
                cap = min(body.stride * turn_stride_cap(t), full)
                for k in (1.0, 0.85, 0.7, 0.55, 0.4, 0.2):
                    if cap * k > 1e-3:
                        cands.append((cap * k, t, 0.0))
            if along < 0.0:  # a step back
                back = min(
                    0.6,
                    math.degrees(math.asin(min(1.0, -along / (2.0 * leg))))
                    / (MAX_STRIDE_DEG / 2.0),
                )
                for k in (1.0, 0.5):
                    if back * k > 1e-3:
                        cands.append((-back * k, 0.0, 0.0))
            sgn = 1.0 if side == "r" else -1.0  # a side step goes towards the swing leg
            if across * sgn > 0.0:
                sw = min(
                    1.0,
                    math.degrees(math.asin(min(1.0, abs(across) / (2.0 * leg))))
                    / (MAX_SIDE_DEG / 2.0),
                )
                fa = 0.0
                if abs(along) > 1e-3:
                    fa = math.copysign(
                        min(
                            0.5,
                            math.degrees(math.asin(min(1.0, abs(along) / (2.0 * leg))))
                            / (MAX_STRIDE_DEG / 2.0),
                        ),
                        along,
                    )
                for f, k in ((0.0, 1.0), (0.0, 0.5), (fa, 1.0), (fa, 0.5)):
                    if sw * k > 1e-3:
                        cands.append((f, 0.0, sw * k))
            cands = list(dict.fromkeys(cands))
            if not cands:
                continue
            rest, track = body.simulate(side, cands)
            track = np.concatenate([track, rest[:, None]], axis=1)
            room = self.track_room(track, times).min(axis=1)
            turn = np.array([c[1] for c in cands])
            off = np.abs([_wrap(t_goal - t) for t in turn])
            score = (
                np.hypot(*(rest - target).T)
                + _TURN_COST_M * np.abs(turn)
                + _HEADING_COST_M * np.maximum(off - 45.0, 0.0)
            )
            score = np.where(room >= need, score, np.inf)
            for k in np.argsort(score, kind="stable")[:4]:
                if not np.isfinite(score[k]) or (best is not None and score[k] >= best[0]):
                    break
                if self.track_is_free(track[k], need):
                    best = (float(score[k]), Swing(side, cands[k][0], cands[k][1], cands[k][2]))
                    break
        return None if best is None else best[1]

    def escape(self, pos) -> Swing | None:
        """A swing away from an obstacle the walker is pressed against (no other move was
        safe): any turn, a short stride, whose track never enters an obstacle and whose end has
        more room than now; the one with the most room. None when there is none."""
        # the room where the body stands now (the rest point ``pos`` may be deeper in: a
        # walker that waits with its feet apart has not closed them, see _WalkTo.closing_fits)
        now = float(self.room(self.body.actor.position()[None], np.zeros(1))[0])
        times = self.sample_times()
        forced = self.body.forced_side()
        best, best_room = None, now + 0.005
        for side in [forced] if forced else ["r", "l"]:
            cands = [
                (f * turn_stride_cap(t), float(t))
                for t in np.linspace(-70, 70, 15)
                for f in (0.0, 0.15, 0.3)
            ]
            rest, track = self.body.simulate(side, cands)
            track = np.concatenate([track, rest[:, None]], axis=1)
            room = self.track_room(track, times)
            for k in np.argsort(-room[:, -1]):
                if room[k, -1] <= best_room:
                    break
                if room[k].min() >= min(now, 0.0) and self.track_is_free(track[k], 0.0):
                    best = Swing(side, cands[k][0], cands[k][1])
                    best_room = float(room[k, -1])
                    break
        return best

    def best_swings(
        self, side, turns, w, normal, need, times, margin
    ) -> list[tuple[float, float] | None]:
        """For each turn ``t`` of ``turns``, the best stride (and its score) for a swing of
        ``side`` turning ``t``, among those whose track is safe; None when none is. A coarse
        grid of strides, then a finer one round its best; each round predicts the
        candidates of every turn in one batch. ``margin``: how far the landing may come into
        the planning margin unpenalised (as far as w itself is out of it)."""
        grid_n = 9
        state = []  # per turn: [t, cap, grid, best, still refining]
        for t in turns:
            cap = self.body.stride * turn_stride_cap(t)
            state.append([t, cap, np.linspace(0.0, cap, grid_n), None, True])
        for _ in range(2):  # a coarse grid, then a finer one round its best
            live = [s for s in state if s[4]]
            if not live:
                break
            cands = [(float(f), s[0]) for s in live for f in s[2]]
            rest, track = self.body.simulate(side, cands)
            track = np.concatenate([track, rest[:, None]], axis=1)  # closing the feet
            room = self.track_room(track, times).min(axis=1)
            for i, s in enumerate(live):
                at = slice(grid_n * i, grid_n * (i + 1))
                found = self.pick_stride(
                    cands[at], rest[at], track[at], room[at], w, normal, need, margin
                )
                if found is None:
                    s[4] = False
                    continue
                s[3] = found
                if s[1] == 0.0:
                    s[4] = False
                    continue
                h = s[1] / 8.0
                s[2] = np.linspace(max(0.0, found[0] - h), min(s[1], found[0] + h), grid_n)
        return [s[3] for s in state]

    def pick_stride(
        self, cands, rest, track, room, w, normal, need, margin
    ) -> tuple[float, float] | None:
        """Of a grid of candidate swings (their landings ``rest``, tracks and least room),
        the stride and score of the best whose track is safe; None when none is."""
        ok = room >= need
        if not ok.any():
            return None
        # land near w, on the line to it, and keep out of the planning margin (as far as
        # w itself is out of it)
        score = (
            np.hypot(*(rest - w).T)
            + np.abs((rest - w) @ normal)
            + _HUG_WEIGHT * np.maximum(margin - room, 0.0)
        )
        score = np.where(ok, score, np.inf)
        for k in np.argsort(score)[:4]:  # the best whose track passes exactly
            if np.isfinite(score[k]) and self.track_is_free(track[k], need):
                return (cands[int(k)][0], float(score[k]))
        return None

    def track_is_free(self, track: np.ndarray, need: float) -> bool:
        """The body's track (from where it is now) as a polyline against the props grown by
        the walker's radius, exactly (sampled points can miss a corner between them); skipped
        while the walker is already inside (``need`` < 0)."""
        if need < 0.0:
            return True
        props, clearance = self.props_in_the_way()
        if not props:
            return True
        pts = np.vstack([self.body.actor.position()[None], track])
        # The clearance is 1-Lipschitz: a segment whose ends both lie further from every prop
        # than half its length cannot enter one, so only the others need the exact test.
        room = clearance(pts)
        half = 0.5 * np.hypot(*np.diff(pts, axis=0).T)
        near = np.flatnonzero(np.minimum(room[:-1], room[1:]) <= half + 1e-9)
        return near.size == 0 or bool(segments_are_free(pts[near], pts[near + 1], props).all())

    def props_in_the_way(self) -> tuple[list, _Clearance]:
        """The props in the way grown by the walker's radius, and their clearance. Nothing
        moves while the walker decides, so they are kept for the rest of the decision (the
        frame); the state machine calls :meth:`forget` before each decision."""
        now = self.world.time
        if self._props_at is None or self._props_at[0] != now:
            grown = [
                o.grown(self.body.radius) for o in prop_obstacles(self.world, self.exclude_props)
            ]
            self._props_at = (now, grown, _Clearance(grown))
        return self._props_at[1], self._props_at[2]

    def room(self, points: np.ndarray, frames_ahead: np.ndarray) -> np.ndarray:
        """How far (N,) each floor point (N, 2) is, ``frames_ahead`` (N,) from now, from the
        props in the way (grown by the walker's radius) and from the other actors where they
        will be then (grown by both radii and ``PERSONAL_M``); negative inside."""
        out = self.props_in_the_way()[1](points)
        u, inv = np.unique(np.asarray(frames_ahead, float), return_inverse=True)
        there, gap, lo, hi = self.others_at(u, boxes=True)
        return least_gaps(out, points, inv, there, gap, lo, hi)

    def track_room(self, track: np.ndarray, frames_ahead: np.ndarray) -> np.ndarray:
        """:meth:`room` (C, T) at every point of the candidates' body tracks ``track``
        (C, T, 2), point t of each ``frames_ahead[t]`` (T,) from now."""
        c, t = track.shape[:2]
        return self.room(track.reshape(-1, 2), tiled(frames_ahead, c)).reshape(c, t)

    def others_at(self, frames_ahead: np.ndarray, boxes: bool = False) -> tuple:
        """Where the other actors near enough to matter may be (:meth:`predict_others`, every
        prediction of each) ``frames_ahead`` (U,) from now: (M, U, 2), and the gap (M,) to keep
        from each (both radii and ``PERSONAL_M``); with ``boxes``, also each row's bounding
        box over the U times, its corners (M, 2) and (M, 2). Kept for the rest of the decision
        (nobody else moves or publishes while this walker decides: :meth:`forget` drops
        them)."""
        key = frames_ahead.tobytes()
        memo = self._others_memo
        if memo is None or memo[0] != self.world.time:
            memo = self._others_memo = (self.world.time, {})
        got = memo[1].get(key)
        if got is None:
            here = self.body.actor.position()
            others = []
            for n, o in self.world.cast.actors.items():
                if n == self.body.name:
                    continue
                if self.crowd_mode and float(np.hypot(*(o.position() - here))) > _NEAR_M:
                    continue  # too far to meet within a swing (and the closing of the feet)
                others.append(o)
            there, owner = self.predict_others(others, frames_ahead, _shared_tracks(self.world))
            gap = np.array([o.radius + self.body.radius + PERSONAL_M for o in others])
            gap = gap[owner] if len(owner) else np.zeros(0)
            if len(gap):
                lo, hi = there.min(axis=1), there.max(axis=1)
            else:
                lo = hi = np.zeros((0, 2))
            got = memo[1][key] = (there, gap, lo, hi)
        return got if boxes else got[:2]

    def predict_others(
        self, others: list, frames_ahead: np.ndarray, shared: dict | None = None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Where each of the actors ``others`` may be ``frames_ahead`` (U,) from now, all at
        once: (R, U, 2), and whose prediction each row is (R,), indices into ``others``.

        An actor is along the track it published for its current swing, then either on at
        its present velocity (as this walker last saw it, :meth:`_Walker.look`) or standing
        where that track ends; one whose swing has ended with its feet apart, also where it
        stands once it closes them (all are returned, the walker keeps clear of each). A
        walker deciding in this frame that has not yet swung takes the velocity the frame's
        ORCA step chose for it, or, if its own checks find no safe swing that way, stands.
        ``shared`` (:func:`_shared_tracks`) keeps the points along a published track for the
        other walkers deciding in the frame (the same for all: only the velocity each saw
        differs). The moving on at a velocity is one array computation over the actors."""
        now = self.world.time
        f = now + np.asarray(frames_ahead, float)
        crowd = crowd_of(self.world)
        traffic = self.body.traffic
        rows, owner = [], []  # the predictions that do not move on, and whose
        moving = []  # (index, at, beyond, velocity, the goal it planned or None)
        fkey = f.tobytes()
        shared = {} if shared is None else shared
        for i, o in enumerate(others):
            name = o.name
            intent = traffic.intent(o)
            chosen = crowd.chosen(name)
            if chosen is not None and (intent is None or intent[0][0] != now):
                at = o.position()[None].repeat(len(f), 0)
                rows += [at, at + np.outer(f - now, chosen / self.world.fps)]
                owner += [i, i]
                continue
            hit = shared.get((name, fkey))
            if hit is None or hit[0] is not intent:
                if intent is not None and intent[0][-1] > now:
                    fr, pts = intent
                    at = np.array([np.interp(f, fr, pts[:, 0]), np.interp(f, fr, pts[:, 1])]).T
                    hit = (intent, at, np.maximum(f - fr[-1], 0.0)[:, None], False)
                else:  # standing where it is
                    at = o.position()[None].repeat(len(f), 0)
                    hit = (intent, at, (f - now)[:, None], True)
                shared[(name, fkey)] = hit
            _, at, beyond, standing = hit
            if standing and self.crowd_mode:
                rest = self.rest_of(o)
                if rest is not None and float(np.hypot(*(rest - at[0]))) > 1e-3:
                    # its swing has ended with the feet apart: it may close them (a wait, a
                    # stop), which carries the body over its support foot in a stage
                    u = np.clip((f - now) / self.body.stage, 0.0, 1.0)[:, None]
                    rows.append(at + u * (rest - at))
                    owner.append(i)
            rows.append(at)
            owner.append(i)
            v = self.body.velocity.get(name, _ZERO2)
            if v[0] != 0.0 or v[1] != 0.0:
                moving.append((i, at, beyond, v, o.planned_path[-1] if o.planned_path else None))
        if moving:
            at = np.array([m[1] for m in moving])  # (M, U, 2)
            beyond = np.array([m[2] for m in moving])  # (M, U, 1)
            v = np.array([m[3] for m in moving])  # (M, 2)
            ahead = beyond * v[:, None, :]
            # on at its velocity, but not past the goal it planned (public)
            g = [k for k, m in enumerate(moving) if m[4] is not None]
            if g:
                vg, bg = v[g], beyond[g, :, 0]
                speed = np.hypot(vg[:, 0], vg[:, 1])
                goal = np.array([moving[k][4] for k in g], dtype=float)
                along = ((goal[:, None, :] - at[g]) @ (vg / speed[:, None])[:, :, None])[..., 0]
                cap = np.minimum(
                    1.0, np.maximum(along, 0.0) / np.maximum(bg * speed[:, None], 1e-12)
                )
                ahead[g] = ahead[g] * cap[..., None]
            rows.append(at + ahead)
            owner += [m[0] for m in moving]
        if not owner:
            return np.zeros((0, len(f), 2)), np.zeros(0, dtype=np.intp)
        blocks = [r[None] if r.ndim == 2 else r for r in rows]
        return np.concatenate(blocks), np.array(owner, dtype=np.intp)

    def rest_of(self, actor) -> np.ndarray | None:
        """Where ``actor``'s body would stand once its feet close over its fixed foot (2,),
        None when no foot is fixed."""
        side = _support_side(actor)
        if side is None:
            return None
        kin = self._kins.get(id(actor.figure))
        if kin is None:
            if actor.figure is self.body.actor.figure:
                kin = self.body.kin
            else:
                kin = _Kinematics(actor.figure)
            self._kins[id(actor.figure)] = kin
        return kin.rest_pose(actor, side)[[0, 2], 3]
