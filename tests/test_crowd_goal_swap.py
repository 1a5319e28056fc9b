"""Walkers each standing on another's goal take turns (issue 17, "no deadlock"): of two each on
the other's goal the later in the cast steps off to a spot round the other's goal clear of its
way in (walking._places.aside_spots), waits there until the other has walked in, then walks to
its own goal. The crowd suite's room_30@2 deadlocked so: r4 and r27 face to face, each 0.57 m
from the other's goal, both failed "the goal is occupied" (straight away from the goal it stood
on was into the other walker)."""

import math

import numpy as np
import pytest

from bas.defaults import default_world
from bas.skills.walking import walk_crowd

ARRIVED_M = 0.1  # the crowd suite's arrival (tools/crowd_suite.py)


def _walk(w, goals: dict, frames: int = 1500) -> dict:
    """Start a walk_to of each walker to its goal and run until all have ended and every actor
    stands idle (one that made way is back on its place): the completions of the walks asked
    for, by actor."""
    got = []
    w.listeners.append(got.append)
    moves = walk_crowd(w, [(n, f"{g[0]:.4f},{g[1]:.4f}") for n, g in goals.items()])
    procs = {m.invocation.process for m in moves}
    for _ in range(frames):
        w.step()
        done = {c.process for c in got}
        if procs <= done and all(a.motion.is_idle() for a in w.cast.actors.values()):
            break
    return {c.actor: c for c in got if c.process in procs}


def _assert_arrived(w, goals, done):
    for n, g in goals.items():
        assert n in done, f"{n} did not end"
        assert done[n].ok, (n, done[n].reason)
        off = float(np.hypot(*(w.cast.actors[n].position() - np.asarray(g))))
        assert off < ARRIVED_M, (n, off)


# (gap between the two, how far each goal lies beyond the other, actors standing round)
PAIRS = {
    "face to face": (0.66, 0.57, ()),  # room_30@2's r4 and r27, alone
    "in a corridor": (0.66, 0.57, ((0.33, 0.75), (0.33, -0.75))),
    "boxed on one side": (0.66, 0.57, ((1.23, 0.75), (0.3, 0.75))),
    "three standing round": (0.7, 0.5, ((0.35, 0.8), (0.35, -0.8), (1.2, 0.8))),
}


@pytest.mark.parametrize("case", list(PAIRS))
def test_two_walkers_each_on_the_others_goal_both_arrive(case):
    gap, over, standing = PAIRS[case]
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(gap, 0.0), facing_deg=180.0)
    for k, p in enumerate(standing):
        w.create_actor(f"s{k}", position=p, facing_deg=90.0)
    goals = {"a": (gap + over, 0.0), "b": (-over, 0.0)}
    # each starts on the other's goal: its body within the other's clearance (0.7 m) of it
    assert over < 0.7
    done = _walk(w, goals)
    _assert_arrived(w, goals, done)  # before: both failed, "the goal is occupied by ..."
    # the earlier in the cast walked in first, the later stepped aside and followed
    assert done["a"].frame < done["b"].frame
    for k, p in enumerate(standing):  # nobody standing round was pushed off its spot
        assert np.hypot(*(w.cast.actors[f"s{k}"].position() - np.asarray(p))) < 1e-9


def test_the_earlier_steps_off_where_the_later_is_boxed_in():
    """Six actors standing round the earlier's goal leave the later no spot to step to off
    it (every spot round it within a body of one of them, or in the earlier's way in): the
    earlier steps off the later's goal instead, and the later walks in first."""
    standing = ((1.23, 0.85), (1.23, -0.85), (2.0, 0.45), (2.0, -0.45), (0.75, 0.75))
    standing += ((0.75, -0.75),)
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(0.66, 0.0), facing_deg=180.0)
    for k, p in enumerate(standing):
        w.create_actor(f"s{k}", position=p, facing_deg=90.0)
    from bas.skills.walking._places import aside_spots, walks_of

    goals = {"a": (1.23, 0.0), "b": (-0.57, 0.0)}
    walk_crowd(w, [(n, f"{g[0]:.4f},{g[1]:.4f}") for n, g in goals.items()])
    walks = walks_of(w)
    assert aside_spots(walks["b"], walks["a"], walks["b"].body.rest()[0]) == []
    assert aside_spots(walks["a"], walks["b"], walks["a"].body.rest()[0])
    got = []
    w.listeners.append(got.append)
    for _ in range(1500):
        w.step()
        if len(got) == 2:
            break
    done = {c.actor: c for c in got}
    _assert_arrived(w, goals, done)  # before: both failed
    assert done["b"].frame < done["a"].frame


def test_four_walkers_swapping_across_a_square_of_goals_all_arrive():
    """Four walkers 0.7 m from the centre, each walking to the place opposite: two pairs
    each on the other's goal once they meet (before: w1 and w3 ran out their bounds)."""
    w = default_world(25)
    pts = [(0.7 * math.cos(k * math.pi / 2), 0.7 * math.sin(k * math.pi / 2)) for k in range(4)]
    for k, p in enumerate(pts):
        w.create_actor(f"w{k}", position=p, facing_deg=0.0)
    goals = {f"w{k}": pts[(k + 2) % 4] for k in range(4)}
    done = _walk(w, goals, frames=2000)
    _assert_arrived(w, goals, done)


def test_a_walker_stepping_off_anothers_goal_keeps_out_of_its_way_in():
    """The spots the later walker may step to lie off the straight way of the other into its
    goal, and off the goal by the other's clearance."""
    from bas.skills.walking._places import aside_spots, walks_of

    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(0.66, 0.0), facing_deg=180.0)
    walk_crowd(w, [("a", "1.23,0"), ("b", "-0.57,0")])
    walks = walks_of(w)
    a, b = walks["a"], walks["b"]
    spots = aside_spots(b, a, b.body.rest()[0])
    assert spots
    need = b.actor.radius + a.body.clearance
    for s in spots:
        assert np.hypot(*(s - a.route.goal)) > need  # off the goal
        # the way in runs along z = 0 from x = 0 to 1.23: a body there would be in it
        beyond = max(0.0, s[0] - 1.23) if s[0] > 0 else -s[0]
        assert math.hypot(beyond, s[1]) >= 0.6 + 0.05 - 1e-9
    # straight away from the goal (towards a) is not among them
    assert all(abs(s[1]) > 0.3 for s in spots if s[0] < 1.23)


@pytest.mark.parametrize("beside_m", [0.69, 0.66])
def test_a_walker_takes_its_place_beside_a_neighbour_standing_on_its_own(beside_m):
    """A neighbour standing for good ``beside_m`` from the goal (a circle of 32's places, 0.7 m
    apart at the least: bodies 0.6 m across) does not occupy it: the walker stands beside it,
    bodies 0.05 m apart and more. circle_32@1's w22, walking back to its place after making
    way, waited for w21 there (0.696 m away, inside the walker's clearance of 0.7 m) and gave
    up, its first walk_to ending ok 0.263 m off its goal."""
    w = default_world(25)
    w.create_actor("s", position=(beside_m, 0.0), facing_deg=90.0)
    w.create_actor("a", position=(-2.0, 0.0), facing_deg=0.0)
    goals = {"a": (0.0, 0.0)}
    done = _walk(w, goals, frames=600)
    _assert_arrived(w, goals, done)  # before: "the goal is occupied by 's'"
    gap = np.hypot(*(w.cast.actors["a"].position() - (beside_m, 0.0))) - 0.6
    assert gap >= 0.0
    assert np.hypot(*(w.cast.actors["s"].position() - (beside_m, 0.0))) < 1e-9


def test_a_walker_still_waits_for_a_neighbour_standing_on_its_goal():
    """... but one standing where the bodies would overlap occupies it: the walk fails after
    its waits, naming it, and ends where it waited, short of the goal."""
    w = default_world(25)
    w.create_actor("s", position=(0.3, 0.0), facing_deg=90.0)
    w.create_actor("a", position=(-2.0, 0.0), facing_deg=0.0)
    done = _walk(w, {"a": (0.0, 0.0)}, frames=900)
    assert not done["a"].ok and "occupied by 's'" in done["a"].reason
    assert np.hypot(*(w.cast.actors["a"].position() - (0.3, 0.0))) >= 0.6
