"""Arm reach: the analytic solver of bas.reach against ikpy's numerical one on the same chain.

Goals are made by forward kinematics of random right-arm configurations within the joint
limits (seeded), so every goal is reachable; both solvers get the same 100 goals.
``reach_us_per_solve`` is one ``solve_reach`` call per goal (the speed ratio uses it);
``reach_batch_us_per_solve`` one ``solve_reach_batch`` call for all of them. Both solvers
start from the hanging arm (all six angles 0). ikpy gets the same chain: the arm's X, Y, Z
at the shoulder joint, the elbow (Z) at the arm's end, the hand's X and Z at the forearm's
end and the hand's tip as the end effector, with the figure's limits; its default
least-squares optimiser.

``python -m bench.reach_bench`` prints ``NAME VALUE UNIT`` lines.
"""

from __future__ import annotations

import time
import warnings

import numpy as np

from bas.figures import builtin_figure
from bas.reach import ArmChain, arm_forward, solve_reach, solve_reach_batch

SEED = 4242
SYMBOLIC = True  # ikpy's faster link matrices here (False measured ~2x slower)


def _goals(n: int, seed: int = SEED):
    fig = builtin_figure("human")
    ch = ArmChain.from_figure(fig, "r")
    rng = np.random.default_rng(seed)
    q = rng.uniform(ch.limits[:, 0], ch.limits[:, 1], size=(n, 6))
    shoulder = np.eye(4)
    shoulder[:3, 3] = (0.0, 1.5, 0.18)
    return fig, ch, shoulder, arm_forward(ch, shoulder, q)["tip"]


def ikpy_chain(ch: ArmChain):
    """An ikpy Chain of the figure's arm, in the arm joint's frame (rest orientation)."""
    from ikpy.chain import Chain
    from ikpy.link import OriginLink, URDFLink

    lim = np.radians(ch.limits)

    def joint(name, origin, axis, k):
        return URDFLink(
            name,
            origin_translation=np.asarray(origin, dtype=float),
            origin_orientation=np.zeros(3),
            rotation=np.asarray(axis, dtype=float),
            bounds=tuple(lim[k]),
            use_symbolic_matrix=SYMBOLIC,
        )

    x, y, z = (1, 0, 0), (0, 1, 0), (0, 0, 1)
    links = [
        OriginLink(),
        joint("arm_x", (0, 0, 0), x, 0),
        joint("arm_y", (0, 0, 0), y, 1),
        joint("arm_z", (0, 0, 0), z, 2),
        joint("biceps_z", ch.elbow, z, 3),
        joint("hand_x", ch.wrist, x, 4),
        joint("hand_z", (0, 0, 0), z, 5),
        URDFLink(
            "hand_tip",
            origin_translation=np.asarray(ch.hand_tip, dtype=float),
            origin_orientation=np.zeros(3),
            joint_type="fixed",
            use_symbolic_matrix=SYMBOLIC,
        ),
    ]
    mask = [False, True, True, True, True, True, True, False]
    return Chain(links, active_links_mask=mask)


def ours(goals, repeats: int = 3):
    """Best of ``repeats``: microseconds per goal of one solve_reach call per goal, and of one
    solve_reach_batch call for all; the largest tip error."""
    fig, ch, shoulder, _ = _goals(1)
    n = len(goals)
    best = batch = np.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        sols = [solve_reach(fig, shoulder, g, "r") for g in goals]
        best = min(best, time.perf_counter() - t0)
        t0 = time.perf_counter()
        b = solve_reach_batch(fig, shoulder, goals, "r")
        batch = min(batch, time.perf_counter() - t0)
    assert all(s.ok for s in sols) and b.ok.all(), [s.reason for s in sols if not s.ok][:3]
    err = max(max(s.tip_error_m for s in sols), float(b.tip_error_m.max()))
    return best / n * 1e6, batch / n * 1e6, err


def ikpy_run(goals):
    _, ch, shoulder, _ = _goals(1)
    chain = ikpy_chain(ch)
    joint = shoulder[:3, 3] + ch.joint_offset
    # the same chain: check the forward kinematics agree before timing
    q = np.array([10.0, -20.0, 40.0, 30.0, 5.0, -15.0])
    ref = arm_forward(ch, shoulder, q)["tip"] - joint
    got = chain.forward_kinematics(np.concatenate([[0.0], np.radians(q), [0.0]]))[:3, 3]
    assert np.allclose(ref, got, atol=1e-12), (ref, got)
    start = np.zeros(len(chain.links))
    errs = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        t0 = time.perf_counter()
        for g in goals:
            sol = chain.inverse_kinematics(g - joint, initial_position=start)
            errs.append(np.linalg.norm(chain.forward_kinematics(sol)[:3, 3] - (g - joint)))
        dt = time.perf_counter() - t0
    return dt / len(goals) * 1e6, np.asarray(errs)


def run(n: int = 100) -> list[tuple[str, float, str]]:
    goals = _goals(n)[3]
    us, batch_us, err = ours(goals)
    ik_us, ik_err = ikpy_run(goals)
    return [
        ("reach_us_per_solve", us, "us"),
        ("reach_batch_us_per_solve", batch_us, "us"),
        ("reach_vs_ikpy_speed_ratio", ik_us / us, "x"),
        ("reach_error_mm_max", err * 1e3, "mm"),
        ("ikpy_error_mm_max", float(ik_err.max()) * 1e3, "mm"),
        ("ikpy_error_mm_median", float(np.median(ik_err)) * 1e3, "mm"),
        ("ikpy_us_per_solve", ik_us, "us"),
    ]


if __name__ == "__main__":
    for name, value, unit in run():
        print(f"{name} {value:.4g} {unit}")
