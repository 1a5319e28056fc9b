"""Walkers on the exact planner's paths in seeded random furnished rooms: every walk to a
reachable goal arrives, within a bound of frames set by the shortest way's length.

The goal is reachable by the independent reference of the planner's bench
(bench/plan_reference.py: shapely and networkx, nothing of bas.planning), round the props
grown by the walker's planning clearance (its radius 0.3 m and the 0.1 m margin) on the floor
shrunk by its radius; the reference's length gives the frames a walker at its steady pace would
need. The bound allows 60 frames (four swings: a turn of up to 180 degrees at the start, closing
the feet at the end) and 1.6 times those frames. Before the walker's room to the props was
measured round their rounded corners (bas/skills/walking/_obstacles.py, _Clearance), it read
the corners as square, saw the planner's path round them enter the prop and stepped in place:
over these rooms it then took longer than the bound (the first, seed 6, still walking); now
the slowest takes 1.40 times (seed 21).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from bas.defaults import default_world
from bas.skills.walking import prop_obstacles, walking_speed_mps
from bench.plan_reference import Reference

FPS = 25
CLEARANCE_M = 0.4  # the walker's radius 0.3 and the planning margin 0.1
ROOMS = 40
FIXED_FRAMES = 60
PACE_FACTOR = 1.6


def furnished(rng, human):
    """A floor 6-9 m a side with 4-8 props: tables (circles 0.6-1.2 m), chairs, counters and
    boxes (rectangles 0.4-2.5 by 0.4-0.9 m, turned any way)."""
    w, h = (float(v) for v in rng.uniform(6.0, 9.0, 2))
    world = default_world(FPS, {"human": human})
    world.floor = (0.0, 0.0, w, h)
    for i in range(int(rng.integers(4, 9))):
        x, z = float(rng.uniform(0.8, w - 0.8)), float(rng.uniform(0.8, h - 0.8))
        kind = str(rng.choice(["table", "counter", "box", "chair"]))
        if kind == "table":
            d = float(rng.uniform(0.6, 1.2))
            world.cast.create_prop(f"p{i}", "table", (d, 0.75, d), position=(x, z))
        elif kind == "chair":
            world.cast.create_prop(f"p{i}", "chair", (0.45, 0.9, 0.45), position=(x, z))
        else:
            size = (float(rng.uniform(0.4, 2.5)), 1.0, float(rng.uniform(0.4, 0.9)))
            turn = float(rng.uniform(0.0, 180.0))
            world.cast.create_prop(f"p{i}", kind, size, position=(x, z), facing_deg=turn)
    return world


def a_walk(seed: int, human):
    """A room, a start and a goal at least 3 m apart that the reference can join, and the
    reference's length; None when 200 tries found none."""
    rng = np.random.default_rng(seed)
    world = furnished(rng, human)
    x0, z0, x1, z1 = world.floor
    ref = Reference(prop_obstacles(world), CLEARANCE_M, (x0 + 0.3, z0 + 0.3, x1 - 0.3, z1 - 0.3))
    for _ in range(200):
        s = (float(rng.uniform(x0 + 0.5, x1 - 0.5)), float(rng.uniform(z0 + 0.5, z1 - 0.5)))
        g = (float(rng.uniform(x0 + 0.5, x1 - 0.5)), float(rng.uniform(z0 + 0.5, z1 - 0.5)))
        if math.hypot(g[0] - s[0], g[1] - s[1]) < 3.0:
            continue
        length = ref.length(s, g)
        if length is not None:
            return world, s, g, length, float(rng.uniform(-180.0, 180.0))
    return None


@pytest.mark.slow
def test_walkers_in_random_furnished_rooms_arrive_within_a_bound(human):
    speed = walking_speed_mps(FPS)
    worst = (0.0, None)
    walks = 0
    for seed in range(ROOMS):
        got = a_walk(seed, human)
        if got is None:
            continue
        world, start, goal, length, facing = got
        world.create_actor("ann", position=start, facing_deg=facing)
        done = []
        world.listeners.append(done.append)
        proc = world.run_skill("ann", "walk_to", f"{goal[0]},{goal[1]}").process
        ideal = length / speed * FPS
        bound = FIXED_FRAMES + PACE_FACTOR * ideal
        frames = 0
        while not any(c.process == proc for c in done) and frames <= bound:
            world.step()
            frames += 1
        end = [c for c in done if c.process == proc]
        assert end and end[0].ok, f"seed {seed}: {end[0].reason if end else 'still walking'}"
        at = world.cast.actor("ann").position()
        assert math.hypot(at[0] - goal[0], at[1] - goal[1]) < 0.15, f"seed {seed}"
        worst = max(worst, ((frames - FIXED_FRAMES) / ideal, seed))
        walks += 1
    print(f"{walks} walks, the slowest {worst[0]:.3f} x pace (seed {worst[1]})")
    assert walks >= ROOMS * 3 // 4
    assert worst[0] <= PACE_FACTOR, f"the slowest walk, seed {worst[1]}: {worst[0]:.2f} x pace"


def test_the_walkers_room_is_measured_round_rounded_corners():
    # A 2 x 1 m counter grown by 0.3 m: corner discs of 0.3 m at (+-1, +-0.5). A point on the
    # corner's diagonal 0.35 m from the disc's centre has 5 cm of room (read as square, the
    # corner at (1.3, 0.8) put it 0.8 cm inside); the sides are as before.
    from bas.planning import Rect
    from bas.skills.walking._obstacles import _Clearance

    grown = Rect((0.0, 0.0), (1.0, 0.5), 30.0, "counter").grown(0.3)
    room = _Clearance([grown])
    a = math.radians(30.0)
    ex, ez = np.array([math.cos(a), -math.sin(a)]), np.array([math.sin(a), math.cos(a)])
    local = np.array([[1.0 + 0.35 / math.sqrt(2), 0.5 + 0.35 / math.sqrt(2)], [0.0, 0.9]])
    pts = local[:, :1] * ex + local[:, 1:] * ez
    assert room(pts) == pytest.approx([0.05, 0.1], abs=1e-12)
    assert room(np.zeros((1, 2)))[0] == pytest.approx(-0.8)  # inside: the distance to a side
