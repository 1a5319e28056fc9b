"""Where the slow walkers of a crowd scenario lose their time (issue 17): every swing and wait
of every walk is logged as it is scheduled, and each walker's time over its walk alone is
split among what it did.

    .venv/bin/python tools/crowd_trace.py [--slow Q] [--who NAME,...] NAME [NAME ...]

Per decision interval (a swing or a wait, from the frame it starts to the next one) the time
lost is the interval's frames less the frames its progress straight towards the goal takes
at the walker's alone speed (its straight distance over its alone frames): the lost frames
of a walk sum to its frames over the straight way's at that speed, which is its frames over
alone for a straight walk alone. Intervals are put in kinds:

* ``wait: <why>`` (names and numbers blanked), with whom it waited for and whether that one
  was walking away from it at the time;
* ``turn in place`` (no stride, a turn), ``side step`` (sideways), ``back``;
* ``stride``: forward strides, split into the distance strided but not towards the goal
  (``detour``: going round) and the rest (``short/slow``: by the turn's cap on the stride,
  the crowd's pace ahead, or the room the swing checks leave and landing on a waypoint);
* the approach (``finish``: turning to face, closing the feet).

Turns in place are also split by the distance to the waypoint aimed at and by the aim's
angle off the heading (under 55 degrees: a stride was allowed but found no room; 55-90: a
stride capped to nothing; beyond 90: onto a way behind). Also counted per walk: re-plans and
the body's track length over the straight way. Prints per
scenario the totals over the walkers at or above the ``--slow`` quantile of the time ratio
(default 0.8) and the whole scenario's, and a line per slow walker. ``--who`` prints those
walkers' decisions one by one.
"""

from __future__ import annotations

import collections
import math
import os
import re
import sys

sys.path.insert(0, os.path.dirname(__file__))

import crowd_suite as cs  # noqa: E402 (tools/, beside this file; sets sys.path for bas)
import numpy as np  # noqa: E402

from bas.skills.walking import _fsm, _walker, turn_stride_cap  # noqa: E402

WHO: set = set()
_ANGLE_BANDS = (55.0, 90.0, 135.0, 181.0)  # the upper ends of the aim angle's bands (degrees)
LOG: list = []  # (frame, name, kind, detail, extra)
AIMS: dict = {}  # (name, frame) -> (turn to the aim, distance to the waypoint, i)


def _blank(why: str) -> str:
    why = re.sub(r"'[^']*'", "X", why)
    why = re.sub(r"-?\d+(\.\d+)?", "N", why)
    return why


def _install() -> None:
    W = _walker._Walker
    swing0, wait0, stop0 = W.swing, W.wait, W.stop

    def swing(self, ctx, s, then):
        LOG.append(
            (self.world.time, self.name, "swing", (s.forward, s.turn, s.sideways, self.stride), "")
        )
        return swing0(self, ctx, s, then)

    def wait(self, ctx, why, then, count=True, close=True):
        LOG.append((self.world.time, self.name, "wait", why, ""))
        return wait0(self, ctx, why, then, count, close)

    def stop(self, ctx, fail=None, then=None, close=True):
        LOG.append((self.world.time, self.name, "stop", fail or "", ""))
        return stop0(self, ctx, fail, then, close)

    W.swing, W.wait, W.stop = swing, wait, stop
    replan0 = _fsm._WalkTo.replan

    def replan(self, ctx, pos):
        LOG.append((self.world.time, self.name, "replan", "", ""))
        return replan0(self, ctx, pos)

    _fsm._WalkTo.replan = replan
    decide_on0 = _fsm._WalkTo.decide_on

    def decide_on(self, ctx, pos, heading):
        w, prev, aim = self.aim(pos)
        e = aim - pos
        err = _fsm._turn_to_deg(e, heading)
        AIMS[(self.name, self.world.time)] = (err, float(np.hypot(*(w - pos))), self.i)
        if self.name in WHO:
            print(
                f"    {self.name} t={self.world.time} pos ({pos[0]:.3f},{pos[1]:.3f}) "
                f"head {heading:.0f} err {err:+.0f} i={self.i}/{len(self.path)} "
                f"w ({w[0]:.2f},{w[1]:.2f}) known {len(self.route.known)} "
                f"path {[(round(float(p[0]), 3), round(float(p[1]), 3)) for p in self.path[:4]]} "
                f"stride {self.body.stride:.2f} side_steps {self.side_steps}"
            )
        return decide_on0(self, ctx, pos, heading)

    _fsm._WalkTo.decide_on = decide_on


def _kind(ev, full) -> str:
    t, name, kind, d, _ = ev
    if kind == "wait":
        return "wait: " + _blank(d)
    if kind == "stop":
        return "finish"
    if kind == "replan":
        return "replan"
    fwd, turn, side, stride = d
    if side > 1e-6:
        return "side step"
    if fwd < -1e-6:
        return "back"
    if abs(fwd) < 1e-6:
        return "turn in place" if abs(turn) >= 1.0 else "in place"
    return "stride"


def trace(name: str, slow_q: float, who: set[str]) -> dict:
    LOG.clear()
    sc = cs.scenario(name)
    crowd = cs.run(sc)
    log = list(LOG)
    alone = cs.alone_frames(sc)
    frames = cs.arrival_frames(crowd)
    idx = {n: k for k, n in enumerate(crowd.names)}
    ratios = {n: frames[n] / alone[n] for n in frames if n in alone}
    cut = np.quantile(list(ratios.values()), slow_q) if ratios else math.inf
    goals = {n: crowd.goals[idx[n]] for n in crowd.names}
    starts = {w[0]: np.array(w[1]) for w in sc.walkers}
    by = collections.defaultdict(list)
    replans = collections.Counter()
    for ev in log:
        if ev[2] == "replan":
            replans[ev[1]] += 1
        elif ev[1] in idx:
            by[ev[1]].append(ev)
    body = crowd.body
    tot_slow, tot_all = collections.Counter(), collections.Counter()
    whom = collections.Counter()  # waits of the slow: (why, blocker walking away?)
    lines = []
    turns = collections.Counter()  # lost frames turning in place by the waypoint's distance
    angles = collections.Counter()  # ... and by the aim's angle off the heading (degrees)
    for n in crowd.names:
        if n not in ratios:
            continue
        k = idx[n]
        g = goals[n]
        d0 = float(np.hypot(*(starts[n] - g)))
        v0 = d0 / alone[n]  # m a frame alone
        end = frames[n]
        evs = [e for e in by[n] if e[0] < end]
        lost = collections.Counter()
        free = max((e[3][3] for e in evs if e[2] == "swing"), default=0.0)  # its free stride
        for j, ev in enumerate(evs):
            t0 = ev[0]
            t1 = evs[j + 1][0] if j + 1 < len(evs) else end
            if t1 <= t0:
                continue
            p0, p1 = body[min(t0, len(body) - 1), k], body[min(t1, len(body) - 1), k]
            prog = float(np.hypot(*(p0 - g)) - np.hypot(*(p1 - g)))
            kind = _kind(ev, None)
            loss = (t1 - t0) - prog / v0
            if kind == "stride":
                fwd, turn, side, stride = ev[3]
                moved = float(np.hypot(*(p1 - p0)))
                # the time of the distance moved but not towards the goal, the rest short
                detour = (moved - prog) / v0
                lost["stride: detour"] += detour
                cap = turn_stride_cap(turn)
                if fwd >= 0.97 * stride and stride < 0.97 * free:
                    why = "density pace"
                elif fwd >= 0.97 * stride:
                    why = "full"
                elif abs(fwd - stride * cap) < 0.02 * stride:
                    why = "turn cap"
                else:
                    why = "room or landing"
                lost[f"stride: short/slow ({why})"] += loss - detour
                if n in who:
                    print(
                        f"  {n} {t0:4d}-{t1:4d} stride f={fwd:.2f}/{stride:.2f} t={turn:+.0f} "
                        f"moved {moved:.2f} prog {prog:+.2f}"
                    )
            else:
                lost[kind] += loss
                if kind == "turn in place" and (n, t0) in AIMS:
                    err, dw, i = AIMS[(n, t0)]
                    band = "<0.3" if dw < 0.3 else ("<0.8" if dw < 0.8 else ">0.8")
                    turns[(band, "first" if i == 0 else "later")] += loss
                    angles[next(b for b in _ANGLE_BANDS if abs(err) < b)] += loss
                if kind.startswith("wait"):
                    m = re.findall(r"'([^']*)'", ev[3])
                    away = "?"
                    if m and m[0] in idx:
                        j2 = idx[m[0]]
                        q0 = body[min(t0, len(body) - 1), j2]
                        q1 = body[min(t1, len(body) - 1), j2]
                        r0 = float(np.hypot(*(q0 - p0)))
                        r1 = float(np.hypot(*(q1 - p0)))
                        away = (
                            "away" if r1 > r0 + 0.05 else ("closer" if r1 < r0 - 0.05 else "still")
                        )
                    if ratios[n] >= cut:
                        whom[(kind, away)] += t1 - t0
                if n in who:
                    print(f"  {n} {t0:4d}-{t1:4d} {ev[2]} {ev[3]} prog {prog:+.2f}")
        track = float(np.hypot(*np.diff(body[:end, k], axis=0).T).sum())
        for key, v in lost.items():
            tot_all[key] += v
            if ratios[n] >= cut:
                tot_slow[key] += v
        if ratios[n] >= cut:
            top = ", ".join(f"{a} {b:.0f}" for a, b in lost.most_common(4))
            lines.append(
                f"  {n}: ratio {ratios[n]:.2f}, {end} frames (alone {alone[n]}), "
                f"track/straight {track / d0:.2f}, replans {replans[n]}; lost: {top}"
            )
    vals = sorted(ratios.values())
    res = cs.measure(sc, crowd=crowd, alone=alone)
    print(
        f"{name}: p90 {np.percentile(vals, 90):.2f}, slow cut {cut:.2f} ({len(lines)} walkers), "
        f"arrived {res['arrived']}/{len(crowd.names)}, failed {len(res['failed'])}, out of clock "
        f"{len(res['out_of_clock'])}, min gap {res['min_body_gap_m']:.3f} m, skate "
        f"{res['foot_skate_frames']}, {crowd.frames} frames, mean ratio {np.mean(vals):.2f}"
    )
    for line in cs.problem_lines(res):
        print(line)
    for title, tot in (("slow", tot_slow), ("all", tot_all)):
        s = sum(tot.values())
        print(f" lost frames, {title}: {s:.0f}")
        for key, v in tot.most_common(14):
            print(f"   {v:7.0f} {100 * v / max(s, 1e-9):5.1f} %  {key}")
    print(" slow walkers' waits by whom they waited for (frames):")
    for (kind, away), v in whom.most_common(12):
        print(f"   {v:6d}  {away:6s} {kind}")
    print(" turns in place by the distance to the waypoint aimed at (m), lost frames:")
    for key, v in sorted(turns.items()):
        print(f"   {v:6.0f}  {key}")
    print(" turns in place by the aim's angle off the heading (degrees, under), lost frames:")
    for key, v in sorted(angles.items()):
        print(f"   {v:6.0f}  <{key:.0f}")
    for line in lines:
        print(line)
    return ratios


def main(argv) -> None:
    import argparse

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("names", nargs="+")
    ap.add_argument("--slow", type=float, default=0.8)
    ap.add_argument("--who", default="")
    a = ap.parse_args(argv)
    WHO.update(filter(None, a.who.split(",")))
    _install()
    every = []
    for n in a.names:
        every += list(trace(n, a.slow, set(filter(None, a.who.split(",")))).values())
    print(f"pooled p90 {np.percentile(every, 90):.3f} over {len(every)} walkers")


if __name__ == "__main__":
    main(sys.argv[1:])
