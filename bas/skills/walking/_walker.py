"""The walker base class: the state, prediction and scheduling shared by ``walk_to``,
``turn_to`` and ``step``."""

from __future__ import annotations

import math
import weakref
from collections.abc import Callable

import numpy as np

from bas.geometry import yaw_deg_of
from bas.planning import Rect
from bas.procedural import SkillContext
from bas.skills.walking._gait import _other, _wrap, swing_targets
from bas.skills.walking._kinematics import _Kinematics
from bas.skills.walking._obstacles import _actor_circle
from bas.skills.walking._swing import _stage_of, _support_side

#: Paths keep this far (m) outside the obstacles grown by the walker's radius.
PATH_MARGIN_M = 0.1
_MAX_WAITS = 16
_FEET_DOWN_M = 0.005
_SAMPLES_PER_STAGE = 4  # poses checked per stage of a candidate swing
_SWEEP_SWINGS = 2  # how far ahead (in swings) a walking actor is kept out of the path

# What each walking actor will do during its current swing: (frames, (N, 2) floor points).
_INTENTS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
# Actors standing to wait (for a way to clear, or to let someone pass): the frame until which
# they stand. Their published track only closes the feet, which is no walking on.
_STANDING: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()


class _Walker:
    """The finite-state machine of ``walk_to``, ``turn_to`` and ``step``: one decision per swing.

    State between swings: the support foot (fixed), the path and the index of the waypoint
    aimed at, counters that bound the work (swings, re-plans, waits).
    """

    def __init__(self, ctx: SkillContext, stage: int, stride: float, max_swings: int):
        self.world = ctx.world
        self.actor = ctx.actor
        self.name = ctx.actor.name
        self.stage = _stage_of(ctx, stage)
        self.stride = min(max(float(stride), 0.05), 1.0)
        self.max_swings = int(max_swings)
        self.radius = ctx.actor.radius
        self.clearance = self.radius + PATH_MARGIN_M
        self.kin = _Kinematics(ctx.actor.figure)
        # the predictions for the pose now: ((side, heading), support2world, angles,
        # {candidate: (rest, track)})
        self._simulated = None
        self.swings = 0
        self.replans = 0
        self.waits = 0
        self.face_swings = 0
        self.stalls = 0
        self.seen: dict[str, tuple[int, np.ndarray]] = {}  # other actors at the last look
        self.velocity: dict[str, np.ndarray] = {}  # their floor velocity, metres per frame
        self.on_done: Callable[[SkillContext], None] | None = None

    # -- the walker's state --------------------------------------------------------------
    def feet_down(self) -> bool:
        a = self.actor
        return all(
            abs(a.limb2world(f"{s}_foot")[1, 3]) < _FEET_DOWN_M
            and abs(a.tip(f"{s}_foot")[1]) < _FEET_DOWN_M
            for s in "lr"
        )

    def rest(self) -> tuple[np.ndarray, float]:
        """Where the body stands once the feet close (over the support foot), and its heading."""
        s = _support_side(self.actor)
        if s is None or self.feet_down():
            return self.actor.position().copy(), self.actor.heading_deg()
        body = self.actor.limb2world(f"{s}_foot") @ self.kin.rest_of[s]
        return body[[0, 2], 3].copy(), yaw_deg_of(body)

    def forced_side(self) -> str | None:
        """The leg that must swing next: the lifted one (None when both feet are down)."""
        if self.feet_down():
            return None
        s = _support_side(self.actor)
        return None if s is None else _other(s)

    def simulate(self, side: str, candidates) -> tuple[np.ndarray, np.ndarray]:
        """Where a swing of ``side`` with each ``(forward, turn)`` candidate takes the body.

        Exact forward kinematics of the keyframe poses and of poses within each stage (the
        angles interpolate linearly), with the fix on the support foot for stages 1-2 and
        on the landing foot for stage 3 (:meth:`_Kinematics.swing_track`, one batch for all
        the candidates). The predictions are kept while the walker's pose holds, so a
        candidate predicted again in the same decision (the swing chosen, to publish it)
        costs nothing.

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
        memo = self._simulated
        if (
            memo is None
            or memo[0] != (side, heading)
            or not np.array_equal(memo[1], support2world)
            or not np.array_equal(memo[2], a.angles)
        ):
            # the pose has changed since the last prediction: forget its results
            memo = self._simulated = ((side, heading), support2world.copy(), a.angles.copy(), {})
        known = memo[3]
        # each candidate once (e.g. the swing chosen, predicted again to publish it)
        todo = [c for c in dict.fromkeys(candidates) if c not in known]
        if todo:
            twist = _wrap(yaw_deg_of(support2world) - heading)
            targets = [swing_targets(side, f, 0.0, t, twist) for f, t in todo]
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
        for n, o in self.world.cast.actors.items():
            if n == self.name:
                continue
            p = o.position().copy()
            v = None
            if n in self.seen:
                f0, p0 = self.seen[n]
                if 0 < now - f0 <= 12 * self.stage:
                    v = (p - p0) / (now - f0)
            if _STANDING.get(o, -1) > now:
                v = np.zeros(2)  # waiting: closing its feet, not walking
            if v is None:
                intent = _INTENTS.get(o)
                if intent is not None and intent[0][-1] > now and intent[0][-1] > intent[0][0]:
                    fr, pts = intent
                    v = (pts[-1] - pts[0]) / (fr[-1] - fr[0])
            self.velocity[n] = np.zeros(2) if v is None else v
            self.seen[n] = (now, p)

    def actor_obstacle(self, name: str):
        """Another actor as a planning obstacle: its bounding circle, or, while it walks, the
        rectangle it sweeps over the next two swings (``_SWEEP_SWINGS``), but not beyond the
        goal of its planned path (``planned_path``)."""
        o = self.world.cast.actors[name]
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
    def publish(self, frames_ahead: np.ndarray, points: np.ndarray) -> None:
        """Tell the other walkers where this body will be (the "smart table" of seed 4.3.2):
        ``points`` (N, 2) at ``frames_ahead`` (N,) from now."""
        now = self.world.time
        _INTENTS[self.actor] = (
            np.concatenate([[now], now + np.asarray(frames_ahead, float)]),
            np.vstack([self.actor.position()[None], points]),
        )

    def swing(
        self,
        ctx: SkillContext,
        side: str,
        forward: float,
        turn: float,
        sideways: float = 0.0,
        then: Callable | None = None,
    ) -> None:
        self.swings += 1
        _STANDING.pop(self.actor, None)
        if sideways == 0.0:
            _, track = self.simulate(side, [(forward, turn)])
            n = _SAMPLES_PER_STAGE
            self.publish(np.arange(1, 3 * n + 1) * self.stage / n, track[0])
        else:
            self.publish(np.zeros(1), self.actor.position()[None])
        ctx.run(
            f"walk_{'right' if side == 'r' else 'left'}_swing", forward, sideways, turn, self.stage
        )
        ctx.save_callback(3 * self.stage, then=then or self.decide)

    def stop(self, ctx: SkillContext, fail: str | None = None) -> None:
        """Close the feet, then end (ok) or fail with ``fail``."""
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
            ctx.save_callback(self.stage, then=self.on_done)

    def wait(self, ctx: SkillContext, why: str) -> None:
        """Stand still for one swing's time (bounded), then decide again."""
        self.waits += 1
        if self.waits > _MAX_WAITS:
            self.stop(ctx, fail=f"{why}; gave up after waiting {_MAX_WAITS} times")
            return
        self.publish(np.array([float(self.stage)]), self.rest()[0][None])
        _STANDING[self.actor] = self.world.time + 3 * self.stage
        if not self.feet_down():
            ctx.run("walk_stop", self.stage)
        ctx.save_callback(3 * self.stage, then=self.decide)

    def turn_swing(
        self, ctx: SkillContext, error_deg: float, max_turn: float, then: Callable
    ) -> None:
        t = max(-max_turn, min(max_turn, error_deg))
        side = self.forced_side() or ("r" if t >= 0 else "l")
        self.swing(ctx, side, 0.0, t, then=then)

    def decide(self, ctx: SkillContext) -> None:  # pragma: no cover - overridden
        raise NotImplementedError
