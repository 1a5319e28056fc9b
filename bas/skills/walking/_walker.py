"""The walker: the body's state, its swing prediction and the scheduling of its swings, which
``walk_to``, ``turn_to`` and ``step`` each drive (by composition: each holds a :class:`_Walker`
and tells it which :class:`Swing` to make and what to call when it is made)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from bas.geometry import yaw_deg_of
from bas.planning import Rect
from bas.procedural import SkillContext
from bas.skills.walking._gait import _other, _wrap, sole_flat, swing_targets
from bas.skills.walking._kinematics import _Kinematics
from bas.skills.walking._obstacles import _actor_circle
from bas.skills.walking._swing import _stage_of, _support_side

#: Paths keep this far (m) outside the obstacles grown by the walker's radius.
PATH_MARGIN_M = 0.1
_MAX_WAITS = 16
_FEET_DOWN_M = 0.005
_SAMPLES_PER_STAGE = 4  # poses checked per stage of a candidate swing
_SWEEP_SWINGS = 2  # how far ahead (in swings) a walking actor is kept out of the path


def floor_positions(actors: list) -> np.ndarray:
    """(N, 2) float: each actor's ``position()`` (its root's x and z), read in one gather per
    skeleton pool instead of one small array per actor (the same numbers: copies); anything
    else with a ``position()`` is asked."""
    out = np.empty((len(actors), 2))
    by_pool: dict = {}
    for k, a in enumerate(actors):
        pool = getattr(a, "pool", None)
        if pool is None:
            out[k] = a.position()
            continue
        got = by_pool.setdefault(id(pool), (pool, a.figure.root, [], []))
        got[2].append(k)
        got[3].append(a.row)
    for pool, root, ks, rows in by_pool.values():
        out[ks] = pool.limb2world[rows, root][:, [0, 2], 3]
    return out


@dataclass(frozen=True)
class Swing:
    """One swing to make: the leg (``"r"`` or ``"l"``), the stride forward and sideways as
    fractions of a full one (seed Figure 4-16's ``fraction_forward``/``fraction_sideways``) and
    the body's turn, degrees (positive turns left)."""

    side: str
    forward: float
    turn: float
    sideways: float = 0.0

    @property
    def goes_nowhere(self) -> bool:
        """Whether it only changes the support foot in place (no stride forward, back or
        sideways, no real turn)."""
        return abs(self.forward) < 1e-6 and self.sideways < 1e-6 and abs(self.turn) < 1.0


class _Walker:
    """A walking body: one decision per swing, taken by whoever drives it.

    State between swings: the support foot (fixed, in the pose), the counters that bound the
    work (swings, waits), the other actors as last seen (their velocities). The world's
    :class:`bas.traffic.Traffic` is where it publishes each swing and reads the others'.
    """

    def __init__(self, ctx: SkillContext, stage: int, stride: float, max_swings: int):
        self.world = ctx.world
        self.traffic = ctx.world.traffic
        self.actor = ctx.actor
        self.name = ctx.actor.name
        self.stage = _stage_of(ctx, stage)
        self.stride = min(max(float(stride), 0.05), 1.0)
        self.max_swings = int(max_swings)
        self.radius = ctx.actor.radius
        self.clearance = self.radius + PATH_MARGIN_M
        self.kin = _Kinematics(ctx.actor.figure, self.stage)
        # the predictions for the pose now, per swing leg: {side: (heading, support2world,
        # angles, {candidate: (rest, track)})}
        self._simulated: dict[str, tuple] = {}
        self.swings = 0
        self.waits = 0
        self.due: int | None = None  # the frame its next swing or wait ends (a decision)
        self.seen: dict[str, tuple[int, np.ndarray]] = {}  # other actors at the last look
        self.velocity: dict[str, np.ndarray] = {}  # their floor velocity, metres per frame
        self.looks = 0  # looks taken (one at the start of each decision)
        # the last look: (frame, the others' names in the cast's order, their floor
        # positions (N, 2)); read-only (nothing moves while the walker decides)
        self.last_look: tuple | None = None
        self._decision: tuple = (None, {})  # ((frame, looks), this decision's memo): decided()

    # -- the walker's state --------------------------------------------------------------
    def feet_down(self) -> bool:
        return all(sole_flat(self.actor, s, _FEET_DOWN_M) for s in "lr")

    def rest(self) -> tuple[np.ndarray, float]:
        """Where the body stands once the feet close (over the support foot: read from its heel
        limb, level on the floor while the foot still rolls flat about it), and its heading."""
        s = _support_side(self.actor)
        if s is None or self.feet_down():
            return self.actor.position().copy(), self.actor.heading_deg()
        body = self.kin.rest_pose(self.actor, s)
        return body[[0, 2], 3].copy(), yaw_deg_of(body)

    def forced_side(self) -> str | None:
        """The leg that must swing next: the lifted one (None when both feet are down)."""
        if self.feet_down():
            return None
        s = _support_side(self.actor)
        return None if s is None else _other(s)

    def simulate(self, side: str, candidates) -> tuple[np.ndarray, np.ndarray]:
        """Where a swing of ``side`` with each ``(forward, turn)`` or ``(forward, turn,
        sideways)`` candidate takes the body (a sideways step does not turn).

        Exact forward kinematics of the keyframe poses and of poses within each stage (the
        angles interpolate linearly), with the fix on the support foot for stages 1-2 and
        on the landing foot for stage 3 (:meth:`_Kinematics.swing_track`, one batch for all
        the candidates). The predictions are kept while the walker's pose holds, for each
        leg, so a candidate predicted again in the same decision (the swing chosen, to publish
        it, after the other leg's candidates were tried too) costs nothing.

        Returns
        -------
        rest : (K, 2) float
            The rest position (over the landing foot, feet together) after each candidate.
        track : (K, 3 * _SAMPLES_PER_STAGE, 2) float
            The body's floor positions at evenly spaced instants of each stage.
        """
        a = self.actor
        s = _other(side)
        support2world = a.limb2world(f"{s}_foot")
        heading = a.heading_deg()
        memo = self._simulated.get(side)
        if (
            memo is None
            or memo[0] != heading
            or not np.array_equal(memo[1], support2world)
            or not np.array_equal(memo[2], a.angles)
        ):
            # the pose has changed since this leg's last prediction: forget its results (the
            # other leg's are checked the same way when it is asked for)
            memo = self._simulated[side] = (heading, support2world.copy(), a.angles.copy(), {})
        known = memo[3]
        # each candidate once (e.g. the swing chosen, predicted again to publish it)
        candidates = [c if len(c) == 3 else (c[0], c[1], 0.0) for c in candidates]
        todo = [c for c in dict.fromkeys(candidates) if c not in known]
        if todo:
            twist = _wrap(yaw_deg_of(support2world) - heading)
            targets = [swing_targets(side, f, sw, t, twist) for f, t, sw in todo]
            rest, track = self.kin.swing_track(
                s, support2world, a.angles, targets, _SAMPLES_PER_STAGE
            )
            known.update(zip(todo, zip(rest, track)))
        got = [known[c] for c in candidates]
        return np.array([g[0] for g in got]), np.array([g[1] for g in got])

    def look(self) -> None:
        """Estimate the other actors' velocities from where they were at the last look, or,
        before that, from the track each published for the swing it is making now."""
        now = self.world.time
        others = [(n, o) for n, o in self.world.cast.actors.items() if n != self.name]
        where = floor_positions([o for _, o in others])
        self.looks += 1
        self.last_look = (now, [n for n, _ in others], where)
        for (n, o), p in zip(others, where):
            v = None
            if n in self.seen:
                f0, p0 = self.seen[n]
                if 0 < now - f0 <= 12 * self.stage:
                    v = (p - p0) / (now - f0)
            if self.traffic.standing_until(o) > now:
                v = np.zeros(2)  # waiting: closing its feet, not walking
            if v is None:
                intent = self.traffic.intent(o)
                if intent is not None and intent[0][-1] > now and intent[0][-1] > intent[0][0]:
                    fr, pts = intent
                    v = (pts[-1] - pts[0]) / (fr[-1] - fr[0])
            self.velocity[n] = np.zeros(2) if v is None else v
            self.seen[n] = (now, p)

    def decided(self) -> dict:
        """This decision's memo, for what one decision reads many times (nothing moves while
        the walker decides): a new one when the frame or the look changed."""
        key = (self.world.time, self.looks)
        if self._decision[0] != key:
            self._decision = (key, {})
        return self._decision[1]

    def actor_obstacle(self, name: str):
        """Another actor as a planning obstacle: its bounding circle, or, while it walks, the
        rectangle it sweeps over the next two swings (``_SWEEP_SWINGS``), but not beyond the
        goal of its planned path (``planned_path``). Made once a decision (the frame and the
        look, which sets the velocities) for each actor and planned path (a new plan sets a
        new list): nothing else it reads moves while the walker decides."""
        o = self.world.cast.actors[name]
        memo = self.decided().setdefault("obstacles", {})  # name -> (actor, path, obstacle)
        got = memo.get(name)
        if got is not None and got[0] is o and got[1] is o.planned_path:
            return got[2]
        ob = self._swept(o, name)
        memo[name] = (o, o.planned_path, ob)
        return ob

    def _swept(self, o, name: str):
        """:meth:`actor_obstacle` of actor ``o`` (named ``name``), made afresh."""
        v = self.velocity.get(name, np.zeros(2))
        horizon = _SWEEP_SWINGS * 3 * self.stage
        reach = float(np.hypot(*v)) * horizon
        if reach > 0.0 and o.planned_path:
            # it walks to the goal it planned (public, like its published swing), not beyond
            reach = min(reach, float(np.hypot(*(np.asarray(o.planned_path[-1]) - o.position()))))
        if reach < 0.1:
            return _actor_circle(o)
        centre = o.position() + v / float(np.hypot(*v)) * reach / 2.0  # from it, as capped
        return Rect(
            tuple(centre),
            (reach / 2.0 + o.radius, o.radius),
            math.degrees(math.atan2(-v[1], v[0])),
            name=name,
        )

    # -- scheduling ----------------------------------------------------------------------
    def intent(self):
        """What this walker last published: ``(frames (N,), floor points (N, 2))`` or None."""
        return self.traffic.intent(self.actor)

    def publish(self, frames_ahead: np.ndarray, points: np.ndarray) -> None:
        """Tell the other walkers where this body will be (the "smart table" of seed 4.3.2):
        ``points`` (N, 2) at ``frames_ahead`` (N,) from now."""
        now = self.world.time
        self.traffic.publish(
            self.actor,
            np.concatenate([[now], now + np.asarray(frames_ahead, float)]),
            np.vstack([self.actor.position()[None], points]),
        )

    def swing(self, ctx: SkillContext, swing: Swing, then: Callable[[SkillContext], None]) -> None:
        """Make ``swing`` (publishing where it takes the body), then call ``then`` once it is
        made (3 stages on)."""
        side, forward, turn, sideways = swing.side, swing.forward, swing.turn, swing.sideways
        self.swings += 1
        self.traffic.walk_on(self.actor)
        _, track = self.simulate(side, [(forward, turn, sideways)])
        n = _SAMPLES_PER_STAGE
        self.publish(np.arange(1, 3 * n + 1) * self.stage / n, track[0])
        ctx.run(
            f"walk_{'right' if side == 'r' else 'left'}_swing", forward, sideways, turn, self.stage
        )
        self.due = self.world.time + 3 * self.stage
        ctx.save_callback(3 * self.stage, then=then)

    def stop(
        self,
        ctx: SkillContext,
        fail: str | None = None,
        then: Callable[[SkillContext], None] | None = None,
        close: bool = True,
    ) -> None:
        """Close the feet, then end (ok; or call ``then``) or fail with ``fail``. With ``close``
        False (a failing walk whose closing would carry the body into someone) it fails as it
        stands, feet apart."""
        if not close and fail:
            self.publish(np.zeros(1), self.actor.position()[None])
            ctx.fail(fail)
            return
        if self.feet_down() and _support_side(self.actor) is not None:
            self.publish(np.zeros(1), self.actor.position()[None])
            if fail:
                ctx.fail(fail)
            return
        self.publish(np.array([float(self.stage)]), self.rest()[0][None])
        ctx.run("walk_stop", self.stage)
        if fail:
            ctx.save_callback(self.stage, then=lambda c: c.fail(fail))
        else:
            ctx.save_callback(self.stage, then=then)

    def wait(
        self,
        ctx: SkillContext,
        why: str,
        then: Callable[[SkillContext], None],
        count: bool = True,
        close: bool = True,
    ) -> None:
        """Stand still for one swing's time (bounded), then call ``then`` (to decide again);
        after ``_MAX_WAITS`` waits, close the feet and fail with ``why``. A wait that does not
        ``count`` (making way in a crowd) is bounded by the walk's progress watchdog instead.
        With ``close`` False the walker waits as it stands, feet apart (closing them would carry
        the body into someone: :meth:`bas.skills.walking._fsm._WalkTo.closing_fits`)."""
        self.waits += int(count)
        if self.waits > _MAX_WAITS:
            self.stop(ctx, fail=f"{why}; gave up after waiting {_MAX_WAITS} times", close=close)
            return
        close = close or self.feet_down()
        at = self.rest()[0] if close else self.actor.position().copy()
        self.publish(np.array([float(self.stage)]), at[None])
        self.traffic.stand(self.actor, self.world.time + 3 * self.stage)
        if close and not self.feet_down():
            ctx.run("walk_stop", self.stage)
        self.due = self.world.time + 3 * self.stage
        ctx.save_callback(3 * self.stage, then=then)

    def turn_swing(
        self, ctx: SkillContext, error_deg: float, max_turn: float, then: Callable
    ) -> None:
        t = max(-max_turn, min(max_turn, error_deg))
        side = self.forced_side() or ("r" if t >= 0 else "l")
        self.swing(ctx, Swing(side, 0.0, t), then=then)
