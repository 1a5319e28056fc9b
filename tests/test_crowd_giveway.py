"""Walkers that arrived let a late one through (issue 17, walking._giveway): a late walker
whose goal they fence in asks the one in its way to make way; that one steps aside, waits
until the late one has arrived, and walks back to its place."""

import math

import numpy as np

from bas.defaults import default_world
from bas.skills.walking import walk_crowd

RING_M = 0.8  # five walkers round the late one's goal (0, 0): 1.0 m apart, bodies 0.6 across


def _ring():
    w = default_world(25)
    spots = []
    for k in range(5):
        a = math.pi + 2 * math.pi * k / 5  # the first on the late walker's way in, at (-0.8, 0)
        spot = (RING_M * math.cos(a), RING_M * math.sin(a))
        start = (1.5 * spot[0] / RING_M * 1.6, 1.5 * spot[1] / RING_M * 1.6)
        w.create_actor(f"r{k}", position=start, facing_deg=0.0)
        spots.append(spot)
    got = []
    w.listeners.append(got.append)
    walk_crowd(w, [(f"r{k}", f"{x:.4f},{z:.4f}") for k, (x, z) in enumerate(spots)])
    for _ in range(600):
        w.step()
        if len(got) == 5:
            break
    assert all(c.ok for c in got), [c.reason for c in got]
    return w, spots, got


def test_an_arrived_walker_fencing_in_a_late_ones_goal_makes_way_and_comes_back():
    w, spots, got = _ring()
    # the ring closes the goal: 0.4 m between neighbouring bodies, none wide enough for one
    pos = np.array([w.cast.actors[f"r{k}"].position() for k in range(5)])
    assert np.hypot(*(pos[1] - pos[0])) - 0.6 < 0.45
    w.create_actor("late", position=(-3.0, 0.0), facing_deg=0.0)
    late = walk_crowd(w, [("late", "0,0")])[0].invocation.process
    faced = {f"r{k}": w.cast.actors[f"r{k}"].heading_deg() for k in range(5)}
    least, moved = math.inf, set()
    for _ in range(1500):
        w.step()
        a = w.cast.actors
        for n in a:
            if n != "late" and np.hypot(*(a[n].position() - a["late"].position())) - 0.6 < least:
                least = float(np.hypot(*(a[n].position() - a["late"].position())) - 0.6)
        moved |= {f"r{k}" for k in range(5) if np.hypot(*(a[f"r{k}"].position() - spots[k])) > 0.2}
        done = [c for c in got if c.process == late]
        if done and all(x.motion.is_idle() for x in a.values()):
            break
    done = [c for c in got if c.process == late]
    assert done and done[0].ok, done and done[0].reason  # before: "the goal is enclosed by"
    assert np.hypot(*w.cast.actors["late"].position()) < 0.1
    assert "r0" in moved  # the one on its way in stepped aside ...
    for k in range(5):  # ... and every one stands on its place again, facing as it did
        a = w.cast.actors[f"r{k}"]
        assert np.hypot(*(a.position() - spots[k])) < 0.1, (k, a.position())
        err = (a.heading_deg() - faced[f"r{k}"] + 180.0) % 360.0 - 180.0
        assert abs(err) < 10.0, (k, err)
    assert least >= 0.0


BLOCK_M = 0.9  # a block of places 0.9 m apart (the crowd suite's door_20): bodies 0.6 across


def _block():
    """Eight walkers on the outer places of a 3x3 block round (0, 0), 0.9 m apart, taken
    first: the middle place is fenced in (0.3 m between neighbouring bodies)."""
    w = default_world(25)
    spots = [(BLOCK_M * i, BLOCK_M * j) for i in (-1, 0, 1) for j in (-1, 0, 1) if (i, j) != (0, 0)]
    for k, (x, z) in enumerate(spots):
        w.create_actor(f"b{k}", position=(2.2 * x, 2.2 * z), facing_deg=0.0)
    got = []
    w.listeners.append(got.append)
    walk_crowd(w, [(f"b{k}", f"{x:.4f},{z:.4f}") for k, (x, z) in enumerate(spots)])
    for _ in range(1500):
        w.step()
        if len(got) == len(spots):
            break
    assert all(c.ok for c in got), [c.reason for c in got]
    return w, spots, got


def test_a_late_walker_boxed_in_by_a_block_of_arrived_walkers_gets_through():
    # before: the one in its way in could step nowhere (straight aside is a neighbour's
    # place, away from the goal the late walker's own way), and the late one failed
    w, spots, got = _block()
    w.create_actor("late", position=(-3.5, 0.3), facing_deg=0.0)
    late = walk_crowd(w, [("late", "0,0")])[0].invocation.process
    least, moved = math.inf, set()
    for _ in range(2500):
        w.step()
        a = w.cast.actors
        for n in a:
            if n != "late":
                least = min(least, float(np.hypot(*(a[n].position() - a["late"].position()))) - 0.6)
        moved |= {
            f"b{k}" for k, s in enumerate(spots) if np.hypot(*(a[f"b{k}"].position() - s)) > 0.2
        }
        done = [c for c in got if c.process == late]
        if done and all(x.motion.is_idle() for x in a.values()):
            break
    done = [c for c in got if c.process == late]
    assert done and done[0].ok, done and done[0].reason
    assert np.hypot(*w.cast.actors["late"].position()) < 0.1
    assert moved  # one of the block stepped out of its way ...
    for k, s in enumerate(spots):  # ... and every one stands on its place again
        assert np.hypot(*(w.cast.actors[f"b{k}"].position() - s)) < 0.1, (k, s)
    assert least >= 0.0


def test_an_arrived_walker_makes_way_off_the_goals_of_the_walks_under_way():
    """The spot an arrived walker steps aside to keeps off another walker's goal: standing
    there it kept that one out (door_20@6: d15 made way for d10 on d16's goal, 0.26 m from
    it, and d16 gave up after its 16 waits, 5 frames before d15 walked back)."""
    from bas.skills.walking._giveway import aside_point
    from bas.skills.walking._places import walks_of

    def world(third_goal=None):
        w = default_world(25)
        w.create_actor("x", position=(0.0, 0.0), facing_deg=90.0)  # arrived, on the way
        w.create_actor("late", position=(-2.0, 0.1), facing_deg=0.0)
        moves = [("late", "2,0.1")]
        if third_goal is not None:
            w.create_actor("c", position=(0.0, 4.0), facing_deg=-90.0)
            moves.append(("c", f"{third_goal[0]:.4f},{third_goal[1]:.4f}"))
        walk_crowd(w, moves)
        return w, walks_of(w)["late"]

    w, late = world()
    first = aside_point(late, "x", np.array([-2.0, 0.1]), np.array([2.0, 0.1]))
    assert first is not None
    w, late = world(third_goal=first)
    c = walks_of(w)["c"]
    got = aside_point(late, "x", np.array([-2.0, 0.1]), np.array([2.0, 0.1]))
    assert got is not None
    # off c's goal: outside where c counts it occupied (its clearance and x's radius)
    assert np.hypot(*(got - c.route.goal)) >= c.body.clearance + w.cast.actors["x"].radius


def test_an_arrived_walker_making_way_walks_back_to_its_goal_not_to_where_it_stood():
    """Where an arrived walker stood is within ``ARRIVE_M`` of its goal, and a walk back
    there ends within that of it again: walking back to where it stood drifted off the goal
    (circle_32@5's w15 made way and ended 0.103 m off its goal; the suite counts 0.1)."""
    w, spots, got = _ring()
    asked = []
    run0 = w.run_skill

    def run_skill(actor, skill, *args, **kw):
        if skill == "make_way":
            asked.append((actor, args))
        return run0(actor, skill, *args, **kw)

    w.run_skill = run_skill
    stood = {f"r{k}": w.cast.actors[f"r{k}"].position().copy() for k in range(5)}
    w.create_actor("late", position=(-3.0, 0.0), facing_deg=0.0)
    walk_crowd(w, [("late", "0,0")])
    for _ in range(600):
        w.step()
        if asked:
            break
    assert asked, "nobody was asked to make way"
    name, (_, _, home, _) = asked[0]
    goal = spots[int(name[1:])]
    assert home == f"{goal[0]:.4f},{goal[1]:.4f}", (home, goal)  # its goal ...
    assert np.hypot(*(stood[name] - goal)) > 1e-4  # ... not where it stood, off it


def test_an_arrived_walker_stands_aside_while_the_passer_walks_and_has_not_gone_by():
    """Walking back before the passer has gone by, it waits for the passer to take its place
    first, and gives up (door_20@4: d18 walked back after 16 swings' time while d13 walked
    away round the block, and gave up after waiting 48 times)."""
    w = default_world(25)
    w.create_actor("a", position=(0.0, 1.5), facing_deg=-90.0)
    got = []
    w.listeners.append(got.append)
    first = walk_crowd(w, [("a", "0.0000,0.0000")])[0].invocation.process
    for _ in range(300):
        w.step()
        if got:
            break
    assert got and got[0].process == first and got[0].ok, got
    w.create_actor("p", position=(-10.0, 8.0), facing_deg=-90.0)  # far off: never comes by
    passer = walk_crowd(w, [("p", "-10.0000,-12.0000")])[0].invocation.process
    w.run_skill("a", "make_way", "p", "0.8000,0.0000", "0.0000,0.0000", "1.0000,0.0000")
    aside_at_end = None
    for _ in range(2000):
        w.step()
        ended = {c.process for c in got}
        if passer in ended and aside_at_end is None:
            aside_at_end = float(np.hypot(*(w.cast.actors["a"].position() - (0.8, 0.0))))
        if any(c.skill == "make_way" for c in got) and all(
            x.motion.is_idle() for x in w.cast.actors.values()
        ):
            break
    walks = {c.process: c for c in got}
    assert walks[passer].ok and walks[passer].frame - walks[passer].start > 16 * 15
    # still aside when the passer's walk ended (before: home again after 16 swings' time) ...
    assert aside_at_end is not None and aside_at_end < 0.15, aside_at_end
    mw = [c for c in got if c.skill == "make_way"]
    assert mw and mw[0].ok and mw[0].frame > walks[passer].frame, mw
    assert np.hypot(*w.cast.actors["a"].position()) < 0.1  # ... and home after it
