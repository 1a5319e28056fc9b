"""Walking among walkers: the velocity each ``walk_to`` takes from ORCA, batched per frame
(docs/walking.md, "Crowds"), for ``walk_to(avoid="orca")`` only. The default
(``avoid="plan"``) plans round the other walkers instead: its walks do not join the crowd, and
this step is never solved for them.

Every such walker with a walk under way is in its world's crowd. When the first of the walkers
that decide in a frame asks, one ORCA step (:func:`bas.avoidance.orca_velocities`) chooses the
velocities of all of them at once: each from its preferred velocity (towards the pursuit point
of its static plan, at its pace), the others' positions and velocities (a walker in the middle
of a swing, and any actor not walking, has the velocity it has and is an obstacle), and the
props. The walkers deciding later in the frame read their velocity from that step; one whose
preferred velocity has changed meanwhile (a re-plan) is decided alone against the step's
choices. The swing choice then turns the velocity into the next swing.
"""

from __future__ import annotations

import math

import numpy as np

from bas.avoidance import Obstacles, OrcaParams, orca_velocities
from bas.skills.walking._obstacles import prop_obstacles

#: ORCA keeps the bodies' circles this much larger (m each) than the swing checks do, so that
#: the velocity it chooses leaves the checks' personal gap.
ORCA_PAD_M = 0.05
#: An ORCA velocity slower than this fraction of the preferred speed is standing still.
STAND_FRACTION = 0.1
_MAX_PRIORITY = 8  # standing longer than this many decisions gains no more right of way
#: Two walkers pass each other on the right unless their relative velocity is more than this
#: (radians, about 17 degrees) the other way: walkers meeting nearly head-on pass the same way
#: every time.
PASS_RIGHT_RAD = 0.3
_PARAMS = OrcaParams(pass_right=PASS_RIGHT_RAD)


class Decision:
    """One walker's share of a frame's ORCA step: its velocity (m/s), whether nobody is in its
    way (``unhindered``: it walks on as it would alone), and who constrains it most."""

    __slots__ = ("velocity", "unhindered", "blocker", "preferred")

    def __init__(self, velocity, unhindered, blocker, preferred):
        self.velocity = velocity
        self.unhindered = unhindered
        self.blocker = blocker
        self.preferred = preferred


class Crowd:
    """The walkers of one world and the frame's batched ORCA step."""

    def __init__(self, world):
        self.world = world
        self.walkers: dict[str, object] = {}  # actor name -> its walk_to walker, in join order
        self._frame = None
        self._step: dict[str, Decision] = {}
        self._expected: tuple[int, frozenset[str]] = (-1, frozenset())

    def expect(self, names) -> None:
        """Actors ``names`` start walks in this frame (:func:`walk_crowd`): the first of them
        to plan treats the others as walkers already, not as actors standing in its way."""
        self._expected = (self.world.time, frozenset(names))

    def join(self, walker) -> None:
        self.walkers[walker.name] = walker

    def leave(self, walker) -> None:
        if self.walkers.get(walker.name) is walker:
            del self.walkers[walker.name]
            self._step.pop(walker.name, None)

    def is_walking(self, name: str) -> bool:
        """Whether actor ``name`` has a walk under way (ORCA avoids it; the plan does not)."""
        w = self.walkers.get(name)
        if w is None:
            frame, names = self._expected
            return frame == self.world.time and name in names
        return not w.process.done and w.actor is self.world.cast.actors.get(name)

    def velocity_of(self, name: str) -> np.ndarray:
        """An actor's floor velocity, m/s: the one the frame's step chose for it, or that of
        the swing it published, 0 standing."""
        got = self._step.get(name) if self._frame == self.world.time else None
        if got is not None:
            return got.velocity
        actor = self.world.cast.actors[name]
        if self.world.traffic.standing_until(actor) > self.world.time:
            return np.zeros(2)  # waiting: closing its feet
        intent = self.world.traffic.intent(actor)  # any walker's published swing
        if intent is None:
            return np.zeros(2)
        fr, pts = intent
        if fr[-1] < self.world.time - 1 or fr[-1] <= fr[0]:
            return np.zeros(2)
        return (pts[-1] - pts[0]) / (fr[-1] - fr[0]) * self.world.fps

    def chosen(self, name: str) -> np.ndarray | None:
        """The velocity (m/s) the frame's step chose for walker ``name``, if it has one."""
        if self._frame != self.world.time:
            return None
        got = self._step.get(name)
        return None if got is None or got.unhindered else got.velocity

    def decision(self, walker, preferred: np.ndarray) -> Decision:
        """The ORCA velocity of ``walker`` this frame, preferring ``preferred`` (m/s)."""
        now = self.world.time
        if self._frame != now:
            self._frame, self._step = now, {}
        got = self._step.get(walker.name)
        if got is not None and np.array_equal(got.preferred, preferred):
            return got
        if not self._step:
            due = [
                w
                for n, w in self.walkers.items()
                if self.is_walking(n) and w.due == now and w is not walker
            ]
            self._solve([walker] + due, {walker.name: preferred})
        else:  # late (a re-plan changed its preference): alone, against the step's choices
            self._solve([walker], {walker.name: preferred})
        return self._step[walker.name]

    def _solve(self, deciding, preferred) -> None:
        cast = self.world.cast
        names = list(cast.actors)
        index = {n: i for i, n in enumerate(names)}
        n = len(names)
        pos = np.array([cast.actors[k].position() for k in names]).reshape(n, 2)
        vel = np.array([self.velocity_of(k) for k in names]).reshape(n, 2)
        radii = np.array([cast.actors[k].radius for k in names]) + ORCA_PAD_M
        dec = np.zeros(n, bool)
        pref = np.zeros((n, 2))
        vmax = np.zeros(n)
        for w in deciding:
            i = index[w.name]
            pos[i] = w.rest()[0]
            pref[i] = preferred[w.name] if w.name in preferred else w.preferred_velocity()
            vmax[i] = max(w.pace_mps(), float(np.hypot(*pref[i])))
            dec[i] = True
        obstacles = Obstacles.from_planning(prop_obstacles(self.world))
        # Taking turns: of two walkers deciding together the one of higher priority has the
        # right of way (the other avoids it alone, it ignores the other). A walker that has
        # stood making way for two decisions or more in a row comes before those that stood
        # less, the longer standing first; otherwise the first to join comes first. So no
        # meeting is symmetric (a circle swap, two walkers blocking each other in a doorway):
        # one goes, the other makes way, the same way every time.
        join = {k: r for r, k in enumerate(self.walkers)}
        priority = np.zeros(n)
        for w in deciding:
            tie = (len(join) - join.get(w.name, 0)) / (len(join) + 1)
            if w.crowd_stands >= 2:
                priority[index[w.name]] = min(w.crowd_stands, _MAX_PRIORITY) + tie
            else:
                priority[index[w.name]] = tie
        res = orca_velocities(
            pos, vel, pref, radii, vmax, dec, obstacles, _PARAMS, priority=priority
        )
        velocity, stand = _gait_velocities(res, pref, dec)
        unhindered = res.unhindered.copy()
        for w in deciding:
            if w.landing() or w.jammed():  # chosen as alone (its checks keep clear of all)
                unhindered[index[w.name]] = True
        # the most binding neighbour: the line the preferred velocity is furthest outside
        k0 = res.n_obstacle_lines
        P, D, V = res.points[:, k0:], res.directions[:, k0:], res.valid[:, k0:]
        out = D[..., 0] * (P[..., 1] - pref[:, None, 1]) - D[..., 1] * (
            P[..., 0] - pref[:, None, 0]
        )
        out = np.where(V, out, -np.inf)
        for w in deciding:
            i = index[w.name]
            blocker = None
            if res.neighbours.shape[1] and np.isfinite(out[i]).any():
                j = int(res.neighbours[i, int(np.argmax(out[i]))])
                blocker = names[j] if j >= 0 else None
            self._step[w.name] = Decision(
                velocity[i].copy(), bool(unhindered[i]), blocker, pref[i].copy()
            )


def _gait_velocities(res, pref, dec) -> tuple[np.ndarray, np.ndarray]:
    """The ORCA velocities as the gait can take them: one much slower than preferred, or back
    against the preferred way (the walker would turn round), is standing (0): it stands and
    makes way. Returns the velocities (N, 2) and which stand (N,)."""
    speed = np.hypot(*res.velocity.T)
    want = np.hypot(*pref.T)
    stand = dec & ~res.unhindered & (speed < STAND_FRACTION * want)
    return np.where(stand[:, None], 0.0, res.velocity), stand


def crowd_of(world) -> Crowd:
    """The world's crowd (made at the first walk, kept on its traffic table)."""
    if world.traffic.crowd is None:
        world.traffic.crowd = Crowd(world)
    return world.traffic.crowd


def heading_of(v: np.ndarray) -> float:
    """The heading (degrees: 0 = +x, positive towards -z) of a floor direction."""
    return math.degrees(math.atan2(-float(v[1]), float(v[0])))


class CrowdMove:
    """One move of :func:`walk_crowd`: ``actor`` walking to ``target``; ``invocation`` is the
    ``walk_to`` scheduled (None when the move was refused), ``reason`` why it was refused."""

    __slots__ = ("actor", "target", "invocation", "reason")

    def __init__(self, actor: str, target: str, invocation=None, reason: str = ""):
        self.actor, self.target = actor, target
        self.invocation, self.reason = invocation, reason

    def __repr__(self) -> str:
        state = (
            f"process {self.invocation.process}" if self.invocation else f"refused: {self.reason}"
        )
        return f"CrowdMove({self.actor!r} -> {self.target!r}, {state})"


def walk_crowd(world, moves, **walk_args) -> list[CrowdMove]:
    """Start many walks at once: ``walk_to(target, **walk_args)`` for each ``(actor, target)``
    of ``moves``, in order, from the world's current frame.

    A move that cannot be a walk fails on its own, with a reason, and the others go on: an
    actor named by more than one move walks none of them (which was meant is unknowable), an
    unknown actor or a target that does not parse is refused, and a goal inside a prop ends
    that walk at once (``walk_to``'s own failure, through the world's completions).

    Returns
    -------
    list of CrowdMove
        One per move, in order.
    """
    from bas.cast import CastError
    from bas.motion import SkillError

    count: dict[str, list[int]] = {}
    for k, (actor, _) in enumerate(moves):
        count.setdefault(str(actor), []).append(k + 1)
    crowd_of(world).expect(n for n, k in count.items() if len(k) == 1 and n in world.cast.actors)
    out = []
    for actor, target in moves:
        actor, target = str(actor), str(target)
        named = count[actor]
        if len(named) > 1:
            out.append(
                CrowdMove(
                    actor,
                    target,
                    reason=f"actor {actor!r} is named by moves {', '.join(map(str, named))} "
                    "of one crowd command: it walks none of them",
                )
            )
            continue
        try:
            inv = world.run_skill(actor, "walk_to", target, **walk_args)
        except (CastError, SkillError) as e:
            out.append(CrowdMove(actor, target, reason=str(e)))
            continue
        out.append(CrowdMove(actor, target, inv))
    return out
