"""Where the walkers' excess over the discs comes from (issue 17's p90): the discs of
``tools/crowd_reference.py`` with walker-like constraints switched on one at a time and together.

The reference's discs (holonomic, instant, ORCA) reach a pooled p90 of 1.951 over variants 0-3
where the walkers reach 4.750. This tool runs the same discs (the same ORCA, planning, seeds and
figures: its loop is the reference's, step for step, and with every constraint off it gives the
reference's tracks to the bit, tests/test_crowd_constrained.py) with any of five constraints,
each from the walker's own figures (read from ``bas.skills.walking``):

``swing``  decisions once a swing: a disc chooses its velocity only at the start of each swing
    (``3 * stage`` frames at 30 fps of the walk's pace, :func:`pace_for`: 0.6 s at 1.2 m/s;
    the discs' swings start together) and holds it for the swing (its preferred velocity the
    chord to the point a swing's walk along its plan, over the swing; ORCA's overlap branch
    and the props' horizon use the swing's length, so a held velocity keeps their promise).
``turn``   turning: a disc walks along its heading (the suite's start facing). Of ORCA's
    velocity it makes the walker's swing (``_SwingChooser.realise``): a turn ``t`` of at most
    ``MAX_TURN_DEG`` (70) with a stride along the new heading of at most ``turn_stride_cap(t)``
    of a full one (full to 20 degrees, none from 55: a sharper change is a turn in place),
    and, when ORCA hinders it, a side step or a step back (heading kept, ``SIDE_M`` across
    and ``SIDE_FORWARD_M`` forward, ``BACK_M`` back, a swing); the landing nearest where the
    velocity takes it, paying ``_TURN_COST_M`` a degree of turn and ``_HEADING_COST_M`` a
    degree the new heading lies more than 45 off the plan's way (realise's score) and
    ``_AIM_COST_M`` a degree off the velocity's way (so that a disc with no stride permitted
    turns in place towards where ORCA sends it); every stride is the one nearest the wanted
    move that ORCA's half-planes permit along its heading (:func:`turn_move`), none where they
    permit none. Within a step of the goal the disc walks onto it (the walker's last swing
    lands on it or side-steps onto it). Without ``swing`` it decides every step, a twelfth of
    the swing's choice (the turn pro rata: 5.8 degrees a step at most).
``face``   facing: no step backwards. With ``turn``: no step back (side steps only). Without:
    the heading is the way it last moved and ORCA's velocity is kept ahead of it (a hard
    half-plane, as the props': a turn of up to 90 degrees a decision).
``start``  start and stop: the first swing moves ``FIRST_STEP_M`` (0.48 m, docs/walking.md "Step
    length and speed") where a steady one moves 0.72 m (the speed capped so for the first
    swing's time), and closing the feet at the goal adds ``CLOSE_S``: the rest of the lone
    walker's 0.60 s over its disc on the open floor (5.60 s against 5.00 s for 6 m).
``room``   bigger room: ORCA keeps the discs' circles ``ORCA_PAD_M`` (0.05 m) larger each, as the
    walker's ORCA does (``bas.skills.walking._crowd``); the least gap is still measured between
    the bodies' circles.

Nothing checks a move once chosen (the walker's swing checks do): where the constraints leave
ORCA no velocity its 3-D program's least violation stands, and discs may overlap (the least
gap is printed).

The ratio is each disc's arrival over its own alone walk under the same constraints (a disc
walked alone with them, as the suite divides each walker by its own walk alone); with no
constraint that changes a lone walk (none, or ``room`` alone) it is the reference's (the planned
path over the speed).

    .venv/bin/python tools/crowd_constrained.py [--seeds N] [--configs none,swing,...] [NAME ...]

prints per scenario the mean over its variants of each configuration's p90, and the pooled p90s
(and per configuration the arrivals and least gap); a configuration is constraints joined by
``+`` (``all``: every one).
"""

from __future__ import annotations

import json
import math
import os
import sys
import time
from dataclasses import dataclass

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import crowd_reference as cr  # noqa: E402  (beside this file: the discs, their ORCA, the suite)

from bas.skills.walking._choice import _HEADING_COST_M, _TURN_COST_M  # noqa: E402
from bas.skills.walking._crowd import ORCA_PAD_M  # noqa: E402
from bas.skills.walking._gait import (  # noqa: E402
    MAX_SIDE_DEG,
    MAX_STRIDE_DEG,
    MAX_TURN_DEG,
    WALK_RATIO_LEG_M,
    pace_for,
)

cs = cr.cs
FPS = 30  # the suite's frame rate
LEG_M = WALK_RATIO_LEG_M  # the human figure's leg (hip to ankle), m
SIDE_M = 2 * LEG_M * math.sin(math.radians(MAX_SIDE_DEG / 2))  # a full side step (m)
SIDE_FORWARD_M = 2 * LEG_M * math.sin(math.radians(MAX_STRIDE_DEG / 4))  # half a stride (m)
BACK_M = 2 * LEG_M * math.sin(math.radians(0.6 * MAX_STRIDE_DEG / 2))  # realise's (m)
FIRST_STEP_M = 0.48  # the body's travel in a first step from standing (docs/walking.md), m
CLOSE_S = 0.60 - (0.72 - FIRST_STEP_M) / 1.2  # the closing of the feet (s): 0.40
CONSTRAINTS = ("swing", "turn", "face", "start", "room")
_TURNS = 141  # sampled turns of a decision (and the ORCA velocity's own)
#: landing error (m) worth a degree of the new heading off the wanted velocity's: so that a
#: disc that can take no stride turns in place towards where ORCA sends it (the walker's
#: choice has no such term: its jams end by re-planning round the walkers, not modelled)
_AIM_COST_M = 0.008


@dataclass(frozen=True)
class Config:
    """Which walker-like constraints are on (the module's docstring)."""

    swing: bool = False
    turn: bool = False
    face: bool = False
    start: bool = False
    room: bool = False

    @classmethod
    def parse(cls, text: str) -> Config:
        """``none``, ``all``, constraint names joined by ``+`` (``swing+turn``), or ``all-``
        and names (every constraint but those)."""
        if text == "none":
            return cls()
        if text.startswith("all-"):  # every one but those named
            drop = cls.parse(text[4:])
            return cls(**{n: not getattr(drop, n) for n in CONSTRAINTS})
        names = CONSTRAINTS if text == "all" else text.split("+")
        bad = [n for n in names if n not in CONSTRAINTS]
        if bad:
            raise ValueError(f"unknown constraint(s) {bad}: choose from {CONSTRAINTS}")
        return cls(**{n: True for n in names})

    @property
    def lone_changes(self) -> bool:
        """Whether a disc alone walks otherwise than the reference's (its alone time then is a
        lone walk's under the constraints)."""
        return self.swing or self.turn or self.face or self.start


def swing_s(speed: float) -> float:
    """The walk's swing (s) at ``speed`` m/s: ``3 * stage`` frames at ``FPS``."""
    return 3 * pace_for(speed, FPS).stage / FPS


def _dir(a) -> np.ndarray:
    return np.array([math.cos(a), math.sin(a)])


def _edges(points) -> list[tuple[float, float, float, float]]:
    """The half-planes (point, direction; the permitted side on the left, as ORCA's lines)
    of a convex polygon's edges, ``points`` (K, 2) counter-clockwise (the last edge back to
    the first point)."""
    out = []
    for p, q in zip(points, np.roll(points, -1, axis=0)):
        e = q - p
        n = math.hypot(*e)
        if n > 1e-12:
            out.append((float(p[0]), float(p[1]), float(e[0] / n), float(e[1] / n)))
    return out


def _interval(u, cap, lines, hold_s) -> tuple[np.ndarray, np.ndarray]:
    """(lo, hi) (K,) each the moves (m over ``hold_s`` s) along direction ``u`` (K, 2) within
    [0, ``cap``] (K,) whose velocity keeps to ORCA's half-planes ``lines`` (m/s); lo > hi
    where none does."""
    lo, hi = np.zeros(len(u)), np.array(cap, float)
    if lines:  # permitted: det(D, s u - P) >= 0, i.e. s det(D, u) >= det(D, P)
        L = np.array(lines)
        den = L[:, 2, None] * u[None, :, 1] - L[:, 3, None] * u[None, :, 0]  # (M, K)
        num = (L[:, 2] * L[:, 1] - L[:, 3] * L[:, 0])[:, None] * np.ones_like(den)
        with np.errstate(divide="ignore", invalid="ignore"):
            b = num / den * hold_s  # (M, K) m
        lo = np.maximum(lo, np.max(np.where(den > 1e-12, b, -np.inf), axis=0))
        hi = np.minimum(hi, np.min(np.where(den < -1e-12, b, np.inf), axis=0))
        never = np.any((np.abs(den) <= 1e-12) & (num > 0.0), axis=0)
        hi = np.where(never, -1.0, hi)
    return lo, hi


def aside_move(want, heading, toward, scale, hold_s, props, discs, top, back: bool):
    """The walker's other moves when ORCA hinders it, heading kept (``realise``'s): a side
    step (across up to ``SIDE_M``, forward up to ``SIDE_FORWARD_M`` a swing) and, with
    ``back``, a step back (up to ``BACK_M`` a swing); (move (2,) m, score) of the better
    (landing error and the heading's cost, as :func:`turn_move`'s), or None."""
    h = _dir(heading)
    off = abs(math.degrees(_wrap(math.atan2(toward[1], toward[0]) - heading)))
    cost = _HEADING_COST_M * max(off - 45.0, 0.0)
    box = _box(heading, SIDE_FORWARD_M / (scale * hold_s), SIDE_M / (scale * hold_s))
    hard = props + box
    v, bad = _solve(hard + discs, len(hard), top, want / hold_s, want / hold_s)
    best = None if bad else (np.array(v) * hold_s, math.dist(np.array(v) * hold_s, want) * scale)
    if back:
        lo, hi = _interval(-h[None], [BACK_M / scale], props + discs, hold_s)
        if lo[0] <= hi[0]:
            m = -h * float(np.clip(-h @ want, lo[0], hi[0]))
            e = math.dist(m, want) * scale
            if best is None or e < best[1]:
                best = (m, e)
    return None if best is None else (best[0], best[1] + cost)


def turn_move(want, heading, toward, step_m, scale, lines, hold_s):
    """A turning disc's move: (move (2,) m, turn rad, score m) for the wanted move ``want``
    (2,) (m over the decision: ORCA's velocity's) from ``heading`` (rad), its plan's way
    ``toward`` (2,), a full step ``step_m`` (m over the decision), ``scale`` swings per
    decision, within ORCA's half-planes ``lines`` (m/s) over the decision's ``hold_s`` (s).

    The walker's ``realise``: of turns ``t`` up to ``MAX_TURN_DEG / scale`` (``_TURNS`` of
    them, and the wanted one) with a stride along the new heading of at most
    ``step_m * turn_stride_cap(t * scale)``, the landing nearest ``want``, paying
    ``_TURN_COST_M`` a degree of turn and ``_HEADING_COST_M`` a degree the new heading lies
    more than 45 off ``toward`` (all in a swing's units); each stride the longest within the
    lines nearest its projection of ``want``, none (a turn in place) where the lines permit
    no stride."""
    th = math.degrees(math.atan2(want[1], want[0]) - heading) if math.hypot(*want) > 1e-12 else 0.0
    tg = math.degrees(_wrap(math.atan2(toward[1], toward[0]) - heading))
    lim = MAX_TURN_DEG  # the turns as a swing's: T now, T / scale made this decision
    turns = np.unique(np.r_[np.linspace(-lim, lim, _TURNS), min(lim, max(-lim, _wrap_deg(th)))])
    a = heading + np.radians(turns / scale)
    u = np.c_[np.cos(a), np.sin(a)]  # (K, 2) the directions made
    cap = step_m * np.minimum(
        1.0, np.maximum(0.0, (55.0 - np.abs(turns)) / 35.0)
    )  # turn_stride_cap
    lo, hi = _interval(u, cap, lines, hold_s)
    a_sw = heading + np.radians(turns)
    u_sw = np.c_[np.cos(a_sw), np.sin(a_sw)]  # as the swing would land
    s = np.where(lo <= hi, np.clip(u_sw @ want, lo, hi), 0.0)
    land = u * s[:, None]
    off = np.abs(_wrap_deg(tg - turns))
    pushed = np.abs(_wrap_deg(th - turns)) if np.hypot(*want) > 1e-9 else 0.0
    score = (
        np.hypot(*(u_sw * s[:, None] - want).T) * scale
        + _TURN_COST_M * np.abs(turns)
        + _HEADING_COST_M * np.maximum(off - 45.0, 0.0)
        + _AIM_COST_M * pushed
    )
    k = int(np.argmin(score))
    return land[k], math.radians(float(turns[k])) / scale, float(score[k])


def _box(heading, forward_mps, across_mps) -> list[tuple[float, float, float, float]]:
    """The half-planes of velocities with 0 <= along ``heading`` <= ``forward_mps`` and
    |across| <= ``across_mps`` (m/s): a side step's, heading kept."""
    h = _dir(heading)
    s = np.array([-h[1], h[0]])
    pts = np.array([-across_mps * s, forward_mps * h - across_mps * s,
                    forward_mps * h + across_mps * s, across_mps * s])  # fmt: skip
    return _edges(pts)


def ahead_line(heading) -> tuple[float, float, float, float]:
    """The half-plane of velocities not backwards of ``heading`` (rad): v . h >= 0."""
    h = _dir(heading)
    return (0.0, 0.0, float(h[1]), float(-h[0]))


def _wrap_deg(x):
    return (x + 180.0) % 360.0 - 180.0


def _wrap(x: float) -> float:
    return (x + math.pi) % (2 * math.pi) - math.pi


def _solve(lines, n_hard, top, opt, pref) -> tuple[list[float], bool]:
    """ORCA's velocity: nearest ``opt`` within the speed circle ``top`` and ``lines`` (the
    first ``n_hard`` hard), or the 3-D program's least violation; (velocity, infeasible)."""
    result = [float(pref[0]), float(pref[1])]
    fail = cr._lp2(lines, top, tuple(opt), False, result)
    if fail < len(lines):
        cr._lp3(lines, n_hard, fail, top, result)
        return result, True
    return result, False


def simulate(sc, cfg: Config = Config(), seed: int | None = None, clock_s: float = cr.CLOCK_S):
    """Walk the scenario's discs as ``crowd_reference.simulate`` does (its defaults), under
    the constraints ``cfg``; returns its :class:`crowd_reference.Reference` (``alone_s`` the
    reference's planned path over the speed: :func:`alone_times` gives the constrained one;
    ``arrival_s`` includes ``CLOSE_S`` with ``start``)."""
    dt, horizon_s = cr.DT_S, cr.HORIZON_S
    t_cpu = time.process_time()
    names, pos, goals, speed, radius, obstacles, planners, alone, rng = cr.start(sc, seed)
    n = len(names)
    heading = np.array([-math.radians(w[2]) for w in sc.walkers], float)  # the suite's facing
    pair_r = 2 * radius + (2 * ORCA_PAD_M if cfg.room else 0.0)
    swing = np.array([swing_s(v) for v in speed])
    k_of = np.array([max(1, round(s / dt)) for s in swing]) if cfg.swing else np.ones(n, int)
    hold = k_of * dt  # (N,) the decision's length (s)
    scale = swing / hold  # swings a decision
    obst_h = np.maximum(cr.OBSTACLE_HORIZON_S, hold) if cfg.swing else None
    vel = np.zeros((n, 2))
    arrival = np.full(n, np.nan)
    track = [pos.copy()]
    min_gap, min_prop_gap, infeasible, failures, hindered = math.inf, math.inf, 0, 0, 0
    steps = 0
    iu, ju = np.triu_indices(n, 1)
    rest = np.zeros(n)  # the planned path's length left at the last decision (m)
    t_dec = np.zeros(n)  # when the last decision was made (s)
    while steps * dt < clock_s and not np.isfinite(arrival).all():
        steps += 1
        due = (steps - 1) % k_of == 0  # (N,) the discs deciding this step
        if due.any():
            pref = np.zeros((n, 2))
            for i in np.flatnonzero(due):
                path = planners[i].path(pos[i])
                if path is None:
                    failures += 1
                    path = [tuple(pos[i]), tuple(goals[i])]
                q, rest[i] = cr._along(path, speed[i] * hold[i])
                pref[i] = (np.array(q) - pos[i]) / hold[i]
                t_dec[i] = (steps - 1) * dt
            a = rng.uniform(0.0, 2 * math.pi, n)
            turned = pref + cr.PERTURB_MPS * rng.uniform(0.0, 1.0, n)[:, None] * np.c_[
                np.cos(a), np.sin(a)
            ]  # fmt: skip
            d = np.hypot(*(pos[:, None] - pos[None]).transpose(2, 0, 1))
            np.fill_diagonal(d, np.inf)
            order = np.argsort(d, axis=1, kind="stable")[:, : cr.MAX_NEIGHBOURS]
            new = vel.copy()
            for i in np.flatnonzero(due):
                p, v, h_i = tuple(pos[i]), tuple(vel[i]), float(hold[i])
                oh = cr.OBSTACLE_HORIZON_S if obst_h is None else float(obst_h[i])
                near = [cr._nearest(ob, p) for ob in obstacles]
                reach = radius + speed[i] * oh + 0.5  # props beyond cannot matter
                props = [
                    cr._prop_line(p, q, radius, oh, h_i) for q in near if math.dist(p, q) < reach
                ]
                discs = [
                    cr._disc_line(p, v, tuple(pos[j]), tuple(vel[j]), pair_r, horizon_s, h_i,
                                  cr.PASS_RIGHT_RAD)
                    for j in order[i]
                    if d[i, j] <= cr.NEIGHBOUR_M
                ]  # fmt: skip
                lines = props + discs
                top = speed[i]
                if cfg.start and t_dec[i] < swing[i] - 1e-9:  # the first step from standing
                    top = FIRST_STEP_M / swing[i]
                result = [float(pref[i, 0]), float(pref[i, 1])]
                free = orca_free = math.hypot(*result) <= top + 1e-12 and all(
                    cr._det(dx, dz, px - result[0], pz - result[1]) <= 0.0
                    for px, pz, dx, dz in lines
                )
                gait = [ahead_line(heading[i])] if cfg.face and not cfg.turn else []
                if gait:
                    free = free and all(
                        cr._det(dx, dz, px - result[0], pz - result[1]) <= 0.0
                        for px, pz, dx, dz in gait
                    )
                if not free:
                    hindered += 1
                    hard = props + gait
                    result, bad = _solve(hard + discs, len(hard), top, turned[i], pref[i])
                    infeasible += bad
                last = rest[i] <= speed[i] * swing[i]  # within a step: onto the goal (as the
                # walker's last swing lands on it or side-steps onto it), heading kept
                if cfg.turn and not last:  # the walker's choice of turn and stride, ORCA kept
                    want = np.array(result) * h_i
                    move, turn, score = turn_move(
                        want, heading[i], pref[i], top * h_i, scale[i], lines, h_i
                    )
                    if not orca_free:  # or a side step or (without face) a step back
                        got = aside_move(want, heading[i], pref[i], scale[i], h_i, props,
                                         discs, top, back=not cfg.face)  # fmt: skip
                        if got is not None and got[1] < score:
                            move, turn = got[0], 0.0
                    result = move / h_i
                    heading[i] += turn
                elif cfg.face and math.hypot(*result) > 1e-6:
                    heading[i] = math.atan2(result[1], result[0])
                new[i] = result
            vel = new
        pos = pos + vel * dt
        track.append(pos.copy())
        near = np.hypot(*(pos - goals).T) <= cr.ARRIVED_EPS_M
        first = near & ~np.isfinite(arrival)
        took = np.where(k_of[first] == 1, dt, steps * dt - t_dec[first])  # since its decision
        arrival[first] = t_dec[first] + np.minimum(took, rest[first] / speed[first])
        if n > 1:
            gaps = np.hypot(*(pos[iu] - pos[ju]).T) - 2 * radius
            min_gap = min(min_gap, float(gaps.min()))
        for ob in obstacles:
            for i in range(n):
                min_prop_gap = min(
                    min_prop_gap, math.dist(pos[i], cr._nearest(ob, pos[i])) - radius
                )
    if cfg.start:
        arrival = arrival + CLOSE_S
    cpu = time.process_time() - t_cpu
    return cr.Reference(sc.name, names, arrival, alone, min_gap, min_prop_gap, steps, cpu,
                        np.array(track), hindered, infeasible, failures)  # fmt: skip


def alone_times(sc, cfg: Config) -> np.ndarray:
    """(N,) each walker's walk alone (s) under ``cfg``: its disc walked alone with the
    constraints (the suite's rule), or the planned path over the speed when the constraints
    do not change a lone walk (the reference's)."""
    if not cfg.lone_changes:
        return simulate(sc, cfg, clock_s=0.0).alone_s
    out = []
    for w in sc.walkers:
        r = simulate(cs.Scenario(sc.name, [w], sc.props), cfg)
        out.append(r.arrival_s[0])
    return np.array(out)


DEFAULT_CONFIGS = ("none", "swing", "turn", "face", "start", "room", "all")


def run(names, configs, seeds: int, out=print, clock_s: float = cr.CLOCK_S, save=None) -> dict:
    """Each configuration on each scenario's variants 0..``seeds``: ``{config: {name: [(ratios,
    arrived, walkers, least gap m, cpu s, the stuck's ratios at the clock) per variant]}}``,
    printing a line a run."""
    table = {c: {} for c in configs}
    for name in names:
        for k in range(seeds + 1):
            vname = f"{name}@{k}" if k else name
            sc = cs.scenario(vname)
            for c in configs:
                cfg = Config.parse(c)
                r = simulate(sc, cfg, clock_s=clock_s)
                alone = alone_times(sc, cfg)
                ok = r.arrived & (alone > 0)
                rat = list(map(float, r.arrival_s[ok] / alone[ok]))
                stuck = ~r.arrived & (alone > 0)  # counted as arriving at the clock (at least)
                late = list(map(float, clock_s / alone[stuck]))
                row = (rat, int(r.arrived.sum()), len(r.names), r.min_gap_m, r.cpu_s, late)
                table[c].setdefault(name, []).append(row)
                if save:  # as it goes: a long run stopped keeps what it did
                    with open(save, "w") as f:
                        json.dump(table, f)
                out(
                    f"{vname} {c}: arrived {row[1]}/{row[2]}, least gap {r.min_gap_m:.3f} m, "
                    f"p90 {cr._p90(rat):.2f}, with the stuck at the clock {cr._p90(rat + late):.2f}"
                    f" ({r.cpu_s:.1f} s cpu)"
                )
    return table


def report(table, out=print) -> None:
    """The table: per scenario the mean over its variants of each configuration's p90; then
    the pooled p90 (all variants' ratios), per variant pooled, arrivals and least gap. A disc
    that did not arrive counts as arriving at the clock (``run``'s: its ratio at least that)."""
    configs = list(table)
    names = list(next(iter(table.values())))
    out("| scenario | " + " | ".join(configs) + " |")
    out("|---|" + "---|" * len(configs))
    for name in names:
        cells = [np.mean([cr._p90(row[0] + row[5]) for row in table[c][name]]) for c in configs]
        out(f"| {name} | " + " | ".join(f"{x:.2f}" for x in cells) + " |")
    pooled, per, arrived, gap = [], [], [], []
    for c in configs:
        rows = [row for name in names for row in table[c][name]]
        pooled.append(cr._p90([x for row in rows for x in row[0] + row[5]]))
        nk = len(table[c][names[0]])
        per.append(
            [
                cr._p90([x for name in names for x in sum(table[c][name][k][0::5], [])])
                for k in range(nk)
            ]
        )
        arrived.append(f"{sum(r[1] for r in rows)}/{sum(r[2] for r in rows)}")
        gap.append(min(r[3] for r in rows))
    out("| **pooled p90** | " + " | ".join(f"**{x:.3f}**" for x in pooled) + " |")
    out("| per variant | " + " | ".join(" ".join(f"{x:.2f}" for x in p) for p in per) + " |")
    out("| arrived | " + " | ".join(arrived) + " |")
    out("| least gap (m) | " + " | ".join(f"{x:.3f}" for x in gap) + " |")


def main(argv) -> None:
    import argparse

    ap = argparse.ArgumentParser(description="The crowd's discs with walker-like constraints.")
    ap.add_argument("names", nargs="*", help=f"scenarios (default all): {', '.join(cs.SCENARIOS)}")
    ap.add_argument("--seeds", type=int, default=0, help="variants 0..N of each (crowd_variants)")
    ap.add_argument("--configs", default=",".join(DEFAULT_CONFIGS), help="comma-separated")
    ap.add_argument("--save", help="write the table's ratios as JSON here")
    ap.add_argument(
        "--clock", type=float, default=cr.CLOCK_S, help="a disc not there by then is stuck (s)"
    )
    args = ap.parse_args(argv)
    table = run(args.names or cs.SCENARIOS, args.configs.split(","), args.seeds,
                out=lambda s: print(s, flush=True), clock_s=args.clock, save=args.save)  # fmt: skip
    report(table)


if __name__ == "__main__":
    main(sys.argv[1:])
