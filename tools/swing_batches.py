"""What batching the swing prediction could save (issue 17, item 3): how the walkers' predictions
come in a crowd scenario, what merging them per frame would cost, and how many of them a batch
made before the frame's decisions could know.

    .venv/bin/python tools/swing_batches.py [--frames N] [--avoid plan|orca] NAME [NAME ...]

Per scenario (its first ``--frames`` frames, default 200; ``--avoid`` as walk_to's, default
plan), from one run with the prediction instrumented in this process (nothing in bas/ changes):

* ``decisions``: the predictions (``_Walker.simulate`` calls) per decision, the candidates
  asked and those computed (the walker's memo misses), and the kinematics batches
  (``swing_track`` calls) per decision;
* ``pose-only``: the work that depends on the pose and the candidates only (the human swings'
  ``plan_batch``, the ball turns' ``plan_ball_turns``, the compass swings' ``_compass_rel``;
  what the shared memo did not have), as batches and candidates, and grouped by frame and
  swing leg: what one batch over the frame's walkers would hold;
* ``ceiling``: that work's cost alone and merged per frame and leg, from cost curves measured
  at one real pose (``alone``: each batch as it came; ``merged``: one batch of each group's
  candidates; a batch vectorised over the walkers' poses does at least that work): what a
  perfect cross-walker batch could save;
* ``guess``: the candidates a batch made at the frame's start could have predicted, and how
  many of them the walkers then asked (``covered``: the computed candidates the guess held;
  ``used``: the guessed ones computed). With ``avoid="plan"`` the guess is each walker's
  coarse stride grid for its pooled turns and its side step's realisation, from its plan and
  the density ahead before anyone decides; with ``"orca"`` it is the realisation of the
  velocity the frame's ORCA step chose for each walker deciding (``_SwingChooser.realise``'s
  candidates, read at the step).
"""

from __future__ import annotations

import argparse
import collections
import os
import sys
import time

sys.path.insert(0, os.path.dirname(__file__))

import crowd_suite as cs  # noqa: E402 (tools/, beside this file; sets sys.path for bas)
import numpy as np  # noqa: E402

from bas.skills.walking import _choice, _crowd, _fsm, _kinematics, _walker  # noqa: E402
from bas.skills.walking._density import pace_stride  # noqa: E402
from bas.skills.walking._gait import MAX_TURN_DEG, _turn_to_deg, swing_targets  # noqa: E402
from bas.skills.walking._places import walks_of  # noqa: E402

KINDS = ("human", "ball", "compass")
_SIZES = (1, 2, 4, 7, 9, 14, 18, 27, 40, 60, 90, 135, 200, 300, 420)


def _three(c) -> tuple:
    return c if len(c) == 3 else (c[0], c[1], 0.0)


def _realised(walk, velocity, pos, heading, toward) -> dict:
    """{side: the candidates ``realise`` would predict}, read without predicting them."""
    got: dict = {}

    def fake(side, cands):
        got[side] = {_three(c) for c in cands}
        return np.zeros((len(cands), 2)), np.zeros((len(cands), 3 * _walker._SAMPLES_PER_STAGE, 2))

    walk.body.simulate = fake
    try:
        walk.chooser.realise(velocity, pos, heading, toward)
    finally:
        del walk.body.simulate
    return got


def plan_guess(walk) -> dict:
    """{side: candidates} a walk (``_WalkTo``) deciding in this frame would predict first,
    guessed before anyone decides (see the module's docstring)."""
    body = walk.body
    if not walk.path:
        return {}
    pos, heading = body.rest()
    old = body.stride
    body.stride = pace_stride(walk, pos)
    try:
        _, _, aim = walk.aim(pos)
        e = aim - pos
        err = _turn_to_deg(e, heading)
        t_want = max(-MAX_TURN_DEG, min(MAX_TURN_DEG, err))
        forced = body.forced_side()
        pooled = [t_want, t_want / 2.0, 0.0] if 2.0 < abs(t_want) < 20.0 else [t_want]
        out: dict = {}
        for s in [forced] if forced else ["r", "l"]:
            out[s] = {
                (float(f), t, 0.0)
                for t in pooled
                for f in np.linspace(0.0, body.stride * _choice.turn_stride_cap(t), 9)
            }
        if abs(err) >= 55.0 and walk.side_steps < 2:  # a side step's realisation (_passing)
            v = e / max(float(np.hypot(*e)), 1e-9) * walk.pace_mps()
            for s, c in _realised(walk, v, pos, heading, e).items():
                out.setdefault(s, set()).update(c)
        return out
    finally:
        body.stride = old


class _Probe:
    """The run's instrumentation: patches the prediction's functions in this process."""

    def __init__(self, avoid: str):
        self.avoid = avoid
        self.world = None
        self.calls: list = []  # (frame, walker, side, asked, computed)
        self.batches = 0  # swing_track calls
        self.pose_only: list = []  # (frame, kind, leg, K)
        self.guess: dict = {}  # (frame, walker) -> {side: candidates}
        self.covered = 0
        self.cpu = 0.0  # CPU time of the run (s), instrumented
        self._frame = None
        self._undo: list = []

    def patch(self, owner, name, make) -> None:
        orig = getattr(owner, name)
        self._undo.append((owner, name, orig))
        setattr(owner, name, make(orig))

    def install(self) -> None:
        probe = self

        def simulate(orig):
            def f(body, side, cands):
                memo = body._simulated.get(side)
                known = set(memo[3]) if memo is not None else set()
                out = orig(body, side, cands)
                if memo is None or body._simulated[side][3] is not memo[3]:
                    known = set()  # the pose had changed: a new memo
                todo = [c for c in dict.fromkeys(map(_three, cands)) if c not in known]
                g = probe.guess.get((body.world.time, body.name), {}).get(side, set())
                probe.covered += sum(c in g for c in todo)
                probe.calls.append((body.world.time, body.name, side, len(cands), len(todo)))
                return out

            return f

        def swing_track(orig):
            def f(kin, *a, **kw):
                probe.batches += 1
                return orig(kin, *a, **kw)

            return f

        def logged(kind, leg_of, k_of):
            def make(orig):
                def f(*a, **kw):
                    probe.pose_only.append((probe.world.time, kind, leg_of(a), k_of(a)))
                    return orig(*a, **kw)

                return f

            return make

        self.patch(_walker._Walker, "simulate", simulate)
        self.patch(_kinematics._Kinematics, "swing_track", swing_track)
        self.patch(
            _kinematics, "plan_batch", logged("human", lambda a: a[2][0].side, lambda a: len(a[2]))
        )
        self.patch(
            _kinematics,
            "plan_ball_turns",
            logged("ball", lambda a: a[2][0].side, lambda a: len(a[2])),
        )
        self.patch(
            _kinematics._Kinematics,
            "_compass_rel",
            logged("compass", lambda a: a[1], lambda a: len(a[3])),
        )
        if self.avoid == "orca":

            def solve(orig):
                def f(crowd, deciding, preferred):
                    orig(crowd, deciding, preferred)
                    for w in deciding:
                        d = crowd._step[w.name]
                        if d.unhindered or not d.velocity.any():
                            continue
                        pos, heading = w.body.rest()
                        _, _, aim = w.aim(pos)
                        got = _realised(w, d.velocity, pos, heading, aim - pos)
                        probe.guess.setdefault((crowd.world.time, w.name), {}).update(got)

                return f

            self.patch(_crowd.Crowd, "_solve", solve)
        else:

            def decide(orig):
                def f(walk, ctx):
                    now = walk.world.time
                    if probe._frame != now:
                        probe._frame = now
                        for n, w in list(walks_of(walk.world).items()):
                            if w.body.due == now and not w.process.done:
                                probe.guess[(now, n)] = plan_guess(w)
                    return orig(walk, ctx)

                return f

            self.patch(_fsm._WalkTo, "decide", decide)

    def uninstall(self) -> None:
        for owner, name, orig in reversed(self._undo):
            setattr(owner, name, orig)
        self._undo.clear()


def probe_run(name: str, frames: int, avoid: str) -> _Probe:
    """One run of scenario ``name`` (its first ``frames`` frames) with the probe installed."""
    probe = _Probe(avoid)
    build = cs.build

    def built(sc, only=None):
        probe.world = build(sc, only)
        return probe.world

    sc = cs.scenario(name)
    sc.clock = frames
    cs.build = built
    probe.install()
    try:
        t0 = time.process_time()
        cs.run(sc, record=False, avoid=avoid)
        probe.cpu = time.process_time() - t0
    finally:
        probe.uninstall()
        cs.build = build
    return probe


def cost_curves(rounds: int = 2) -> dict:
    """{kind: (K,) ms}: the pose-only work of K candidates at ``_SIZES`` from one real pose
    (a walker of lane_10 at frame 40), the shared memo cleared each time; the least of
    ``rounds`` (CPU time)."""
    from bas.skills.walking._crowd import walk_crowd

    sc = cs.scenario("lane_10")
    world = cs.build(sc)
    walk_crowd(world, [(n, f"{g[0]:.4f},{g[1]:.4f}") for n, _, _, g in sc.walkers])
    for _ in range(40):
        world.step()
    a = next(iter(world.cast.actors.values()))
    kin = _kinematics._Kinematics(a.figure, 5)
    angles, s2w = a.angles.copy(), a.limb2world("l_foot")
    first = {"human": 0.3, "ball": 0.0, "compass": 0.01}
    span = {"human": 0.6, "ball": 0.0, "compass": 0.1}
    out = {}
    for kind in KINDS:
        ms = []
        for k in _SIZES:
            tg = [
                swing_targets("r", first[kind] + span[kind] * i / k, 0.0, 5.0 + i * 1e-3)
                for i in range(k)
            ]
            reps = max(2, 40 // k)
            best = np.inf
            for _ in range(rounds):
                t0 = time.process_time()
                for _ in range(reps):
                    _kinematics._SHARED.clear()
                    kin.swing_track("l", s2w, angles, tg, _walker._SAMPLES_PER_STAGE)
                best = min(best, (time.process_time() - t0) / reps * 1e3)
            ms.append(best)
        out[kind] = np.array(ms)
    _kinematics._SHARED.clear()
    return out


def report(name: str, probe: _Probe, curves: dict) -> list[str]:
    decisions = len({(f, w) for f, w, *_ in probe.calls})
    asked = sum(c[3] for c in probe.calls)
    computed = sum(c[4] for c in probe.calls)
    lines = [
        f"{name} ({probe.avoid}): decisions {decisions}; predictions {len(probe.calls)} "
        f"({len(probe.calls) / max(decisions, 1):.2f} a decision), kinematics batches "
        f"{probe.batches} ({probe.batches / max(decisions, 1):.2f}); candidates asked {asked}, "
        f"computed {computed}"
    ]

    def cost(kind, k):
        c = curves[kind]
        return float(np.interp(k, _SIZES, c)) if k <= _SIZES[-1] else c[-1] * k / _SIZES[-1]

    groups = collections.defaultdict(list)
    for f, kind, leg, k in probe.pose_only:
        groups[(f, kind, leg)].append(k)
    alone_all = merged_all = 0.0
    for kind in KINDS:
        g = [ks for (_, kd, _), ks in groups.items() if kd == kind]
        if not g:
            continue
        sizes = [sum(ks) for ks in g]
        alone = sum(cost(kind, k) for ks in g for k in ks) / 1e3
        merged = sum(cost(kind, s) for s in sizes) / 1e3
        alone_all, merged_all = alone_all + alone, merged_all + merged
        lines.append(
            f"  pose-only {kind}: {sum(map(len, g))} batches, {sum(sizes)} candidates; per frame "
            f"and leg {len(g)} batches (mean {np.mean(sizes):.0f}, max {max(sizes)}); ceiling: "
            f"alone {alone:.3f} s, merged {merged:.3f} s"
        )
    lines.append(
        f"  ceiling, all kinds: alone {alone_all:.3f} s, merged {merged_all:.3f} s, saves "
        f"{alone_all - merged_all:.3f} s "
        f"({100 * (alone_all - merged_all) / probe.cpu:.0f} % of the run's {probe.cpu:.2f} s "
        "of CPU)"
    )
    guessed = sum(len(v) for g in probe.guess.values() for v in g.values())
    lines.append(
        f"  guess: {guessed} candidates guessed for {len(probe.guess)} decisions; covered "
        f"{probe.covered}/{computed} of the computed ({probe.covered / max(computed, 1):.2f}), "
        f"used {probe.covered / max(guessed, 1):.2f} of the guessed"
    )
    return lines


def main(argv) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("names", nargs="+", help="crowd scenarios (tools/crowd_suite.py)")
    ap.add_argument("--frames", type=int, default=200)
    ap.add_argument("--avoid", default="plan", choices=("plan", "orca"))
    args = ap.parse_args(argv)
    probes = {n: probe_run(n, args.frames, args.avoid) for n in args.names}
    curves = cost_curves()
    print(
        "cost curves (ms, K = "
        + ", ".join(map(str, _SIZES))
        + "): "
        + "; ".join(f"{k} " + " ".join(f"{v:.2f}" for v in c) for k, c in curves.items())
    )
    for n, p in probes.items():
        print("\n".join(report(n, p, curves)), flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
