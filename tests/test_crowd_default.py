"""Walking among walkers on the default path (``walk_to(avoid="plan")``, issue 17): a walker
boxed in by other walkers makes way for them instead of failing early, every failure names a
blocker that is really in the way, and no walker ends farther from its goal than it started
unless its walk failed. The suite itself: tools/crowd_suite.py; ORCA: tests/test_crowds.py."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

from bas.defaults import default_world
from bas.skills.walking import walk_crowd
from bas.skills.walking._fsm import _BLOCK_M, _CROWD_IDLE_SWINGS, _WalkTo
from bas.skills.walking._places import walks_of

_SUITE = Path(__file__).resolve().parents[1] / "tools" / "crowd_suite.py"
_spec = importlib.util.spec_from_file_location("crowd_suite", _SUITE)
cs = importlib.util.module_from_spec(_spec)
sys.modules.setdefault("crowd_suite", cs)  # its dataclasses look their module up
_spec.loader.exec_module(cs)


def _no_farther_unless_failed(sc, r):
    """The walkers (names) that end farther from their goals than they started although their
    walks did not fail (one still walking when the clock ran out counts too)."""
    start = np.array([w[1] for w in sc.walkers])
    end = np.hypot(*(r.body[-1] - r.goals).T)
    began = np.hypot(*(start - r.goals).T)
    return [n for k, n in enumerate(r.names) if end[k] > began[k] and not _failed(r, n)]


def _failed(r, name) -> bool:
    return name in r.done and not r.done[name].ok


def _named_blockers_are_in_the_way(r):
    """For every failed walk whose reason names a walker that blocks it ("blocked by 'x'",
    "making way for 'x'", "occupied by 'x'"), whether that actor's body stood within reach of
    the failed walker's when it failed: its circle within ``_BLOCK_M`` of the walker's, or of
    the goal for "occupied". Returns the failures where it did not."""
    wrong = []
    for n, c in r.done.items():
        if c.ok:
            continue
        for key in ("blocked by '", "making way for '", "occupied by '"):
            if key not in c.reason:
                continue
            who = c.reason.split(key, 1)[1].split("'", 1)[0]
            k, j = r.names.index(n), r.names.index(who)
            f = min(c.frame, len(r.body) - 1)
            ref = r.goals[k] if key == "occupied by '" else r.body[f, k]
            gap = np.hypot(*(r.body[f, j] - ref)) - r.radii[j] - r.radii[k]
            if gap > _BLOCK_M + 1e-9:
                wrong.append((n, c.reason, float(gap)))
    return wrong


# -- the suite's scenes on the default path ---------------------------------------------------


_RUNS: dict = {}


def _run(name):
    """The suite's scene ``name`` and its run, once per test session."""
    if name not in _RUNS:
        sc = cs.scenario(name)
        _RUNS[name] = (sc, cs.run(sc))
    return _RUNS[name]


@pytest.mark.slow
@pytest.mark.parametrize("name", ["circle_8", "circle_16", "lane_10"])
def test_crowd_scenes_end_no_farther_from_the_goals_and_failures_name_real_blockers(name):
    sc, r = _run(name)
    assert _no_farther_unless_failed(sc, r) == []
    assert _named_blockers_are_in_the_way(r) == []
    assert cs.min_body_gap(r.body, r.radii) >= 0.0
    assert cs.foot_skate_frames(r.ankle, r.toe) == 0


def test_the_check_of_named_blockers_catches_a_blocker_far_away():
    # the helper the suite's test relies on: a reason naming an actor 3 m away is caught
    class C:
        ok, frame, reason = False, 0, "walk_to 'x': no progress, blocked by 'b'"

    r = cs.Run(
        names=["a", "b"],
        goals=np.array([[5.0, 0.0], [0.0, 5.0]]),
        radii=np.array([0.3, 0.3]),
        done={"a": C()},
        body=np.array([[[0.0, 0.0], [3.6, 0.0]]]),
        ankle=np.zeros((1, 2, 2, 3)),
        toe=np.zeros((1, 2, 2, 3)),
        frames=1,
        step_s=0.0,
    )
    assert [w[0] for w in _named_blockers_are_in_the_way(r)] == ["a"]
    r.body[0, 1] = (1.0, 0.0)  # 0.4 m between the circles: in the way
    assert _named_blockers_are_in_the_way(r) == []


# -- waiting for a walker on the goal -----------------------------------------------------------


def _occupied_goal_world(pocket: bool = False):
    """'me' walks to (3, 0), where 'sit' stands; 'sit' walks to (3, 3), out of the room
    through the one gap, which a standing 'door' closes: it waits on me's goal (its waits
    count: 'door' never moves) and then fails there. With ``pocket``, 'sit' stands in a
    pocket of walls open only to the west (me's way in) and in a 1 m gap to the north, where
    'door' stands instead: no spot to step off me's goal to."""
    w = default_world(25)
    w.create_actor("me", position=(0.0, 0.0))
    w.create_actor("sit", position=(3.0, 0.0), facing_deg=-90.0)
    # a room closed but for a 0.8 m gap in its north wall (z = 1.2), x 2.6-3.4
    w.cast.create_prop("wall_w", "box", (5.6, 1.0, 0.2), position=(-0.2, 1.2))
    w.cast.create_prop("wall_e", "box", (5.6, 1.0, 0.2), position=(6.2, 1.2))
    w.cast.create_prop("back", "box", (12.2, 1.0, 0.2), position=(3.0, -1.0))
    w.cast.create_prop("end_w", "box", (0.2, 1.0, 2.4), position=(-3.0, 0.1))
    w.cast.create_prop("end_e", "box", (0.2, 1.0, 2.4), position=(9.0, 0.1))
    if pocket:
        w.cast.create_prop("pocket_nw", "box", (0.3, 1.0, 0.2), position=(2.35, 0.65))
        w.cast.create_prop("pocket_s", "box", (1.4, 1.0, 0.2), position=(2.9, -0.65))
        w.cast.create_prop("pocket_e", "box", (0.2, 1.0, 1.5), position=(3.55, 0.0))
    w.create_actor("door", position=(3.0, 0.8 if pocket else 1.2))
    got = []
    w.listeners.append(got.append)
    return w, got


def test_a_walker_with_no_path_steps_off_the_goal_of_a_walker_come_for_it():
    """'sit' has no path ('door' shuts the gap for good) and waits on me's goal: once 'me'
    has come near to wait for it there, it steps off first (walking._places.wait_for_path),
    so 'me' arrives (before: 'sit' waited its 16 waits there, and 'me' waited for it beyond
    its own 16 and failed, "the goal is occupied by 'sit'": the deadlock of door_20@4's d13
    and d19)."""
    w, got = _occupied_goal_world()
    walk_crowd(w, [("sit", "3,3"), ("me", "3,0")])
    waits_of_me = []
    for _ in range(1500):
        w.step()
        me = walks_of(w).get("me")
        if me is not None:
            waits_of_me.append(me.body.waits + me.crowd_waits)
        if len({c.actor for c in got}) == 2:
            break
    done = {c.actor: c for c in got}
    assert set(done) == {"me", "sit"}
    assert not done["sit"].ok and "'door'" in done["sit"].reason
    assert "no path exists" in done["sit"].reason
    assert done["me"].ok, done["me"].reason
    assert np.hypot(*(w.cast.actors["me"].position() - (3.0, 0.0))) < 0.1
    # 'sit' stepped off while it waited, not once it gave up: 'me' was in first
    assert done["me"].frame < done["sit"].frame
    assert max(waits_of_me) < 16
    gap = np.hypot(*(w.cast.actors["sit"].position() - (3.0, 0.0)))
    assert gap > 0.3 + 0.3 + 0.1  # 'sit' stands off the goal, beyond me's clearance


def test_a_walker_waits_for_a_walker_on_its_goal_beyond_its_own_waits_and_names_it():
    """As above, but 'sit' stands in a pocket open only to me's way in (and north, where
    'door' stands): it cannot step off me's goal, so it waits there. While 'sit' walks, me's
    waits for it do not count against its own 16 (walk_to's crowd waits): 'me' gives up only
    after 'sit' has failed and stands for good, and 16 more waits."""
    w, got = _occupied_goal_world(pocket=True)
    walk_crowd(w, [("sit", "3,3"), ("me", "3,0")])
    waits_of_me, sit_walking = [], []
    for _ in range(1500):
        w.step()
        me = walks_of(w).get("me")
        if me is not None:
            waits_of_me.append(me.body.waits + me.crowd_waits)
            sit_walking.append(me.is_walking("sit"))
        if len({c.actor for c in got}) == 2:
            break
    done = {c.actor: c for c in got}
    assert set(done) == {"me", "sit"}
    assert not done["sit"].ok and "'door'" in done["sit"].reason
    assert not done["me"].ok and "occupied by 'sit'" in done["me"].reason
    assert done["me"].frame > done["sit"].frame
    assert max(waits_of_me) > 16 and max(waits_of_me) <= 16 + _CROWD_IDLE_SWINGS + 1
    assert any(sit_walking) and not sit_walking[-1]
    gap = np.hypot(*(w.cast.actors["sit"].position() - (3.0, 0.0)))
    assert gap < 0.3 + 0.3 + 0.1  # 'sit' really stands on the goal


# -- taking turns for places --------------------------------------------------------------------


def _alcove_world():
    """A dead-end alcove 1.5 m wide (walls at z = +-0.75, its end at x = 3): 'inner' walks to
    (2.4, 0) at its end, 'door' to (1.5, 0) in its mouth, from nearer. 'door' standing there
    leaves 0.45 m each side, less than a body (0.6 m): it would shut 'inner' out."""
    w = default_world(25)
    w.cast.create_prop("north", "box", (3.2, 1.0, 0.2), position=(1.4, 0.85))
    w.cast.create_prop("south", "box", (3.2, 1.0, 0.2), position=(1.4, -0.85))
    w.cast.create_prop("end", "box", (0.2, 1.0, 1.9), position=(3.1, 0.0))
    w.create_actor("inner", position=(-3.0, 0.8))
    w.create_actor("door", position=(-0.8, -0.6))
    got = []
    w.listeners.append(got.append)
    return w, got


def test_a_walker_lets_another_reach_the_place_its_own_would_shut_off_first():
    w, got = _alcove_world()
    walk_crowd(w, [("inner", "2.4,0"), ("door", "1.5,0")])
    waited = []
    for _ in range(1500):
        w.step()
        d = walks_of(w).get("door")
        if d is not None and d.shuts_out(np.array([1.5, 0.0]), d.body.rest()[0]) == "inner":
            waited.append(w.time)
        if len(got) == 2:
            break
    done = {c.actor: c for c in got}
    assert done["inner"].ok and done["door"].ok, {n: c.reason for n, c in done.items()}
    assert done["inner"].frame < done["door"].frame  # the inner place was taken first
    assert waited  # 'door' would have shut 'inner' out for a while
    assert np.hypot(*(w.cast.actors["inner"].position() - (2.4, 0.0))) < 0.1
    assert np.hypot(*(w.cast.actors["door"].position() - (1.5, 0.0))) < 0.1


# -- two walkers each on the other's goal -------------------------------------------------------


@pytest.mark.parametrize("gap", [1.0, 1.2])
def test_two_walkers_swapping_places_both_arrive_the_later_stepping_aside(gap):
    # each starts on the other's goal: each waited for the other to leave it until both gave
    # up ("the goal is occupied by 'a'"); now the later in the cast steps off the other's goal
    w = default_world(25)
    w.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    w.create_actor("b", position=(gap, 0.0), facing_deg=180.0)
    got = []
    w.listeners.append(got.append)
    walk_crowd(w, [("a", f"{gap},0"), ("b", "0,0")])
    least = np.inf
    for _ in range(1500):
        w.step()
        a, b = (w.cast.actors[n] for n in "ab")
        least = min(least, float(np.hypot(*(a.position() - b.position()))) - a.radius - b.radius)
        # both walks ended, and nobody still making way (a, arrived, may step aside for b and
        # walk back: walking._giveway)
        if len(got) >= 2 and all(x.motion.is_idle() for x in (a, b)):
            break
    # each one's own walk (the first to end; a make_way is another skill)
    done = {n: next(c for c in got if c.actor == n and c.skill == "walk_to") for n in "ab"}
    assert done["a"].ok and done["b"].ok, {n: c.reason for n, c in done.items()}
    assert done["a"].frame < done["b"].frame  # the earlier walked on, the later made way
    assert np.hypot(*(w.cast.actors["a"].position() - (gap, 0.0))) < 0.1
    assert np.hypot(*(w.cast.actors["b"].position() - (0.0, 0.0))) < 0.1
    assert least >= 0.0


def _pocket_world():
    """A pocket: a corridor 1.5 m wide and 2.4 m long (walls at z = +-0.75, x -1.2..1.2),
    'a' and 'b' walking to its two mouths, (-0.9, 0) and (0.9, 0), from just outside, 'c'
    to its middle, (0, 0), from farther (round the north wall). A body in a mouth leaves
    0.45 m each side, less than a body (0.6 m): either mouth taken leaves 'c' the other, both
    shut it in. 'a' and 'b' come to their places at the same time, each while the other is
    still walking."""
    w = default_world(25)
    w.cast.create_prop("north", "box", (2.4, 1.0, 0.2), position=(0.0, 0.85))
    w.cast.create_prop("south", "box", (2.4, 1.0, 0.2), position=(0.0, -0.85))
    w.create_actor("a", position=(-2.4, -1.2), facing_deg=0.0)
    w.create_actor("b", position=(2.4, -1.2), facing_deg=180.0)
    w.create_actor("c", position=(0.0, 2.6), facing_deg=-90.0)
    got = []
    w.listeners.append(got.append)
    return w, got


def test_two_walkers_taking_places_at_once_leave_a_third_the_way_into_its_pocket(monkeypatch):
    # before: each of 'a' and 'b' judged its mouth free to take because the other, still
    # walking, did not count; both took theirs and 'c' failed, its goal enclosed by them
    waited = set()
    wait = _WalkTo.wait

    def spy(self, ctx, why, *args, **kw):
        if why == "letting 'c' reach its place first":
            waited.add(self.name)
        return wait(self, ctx, why, *args, **kw)

    monkeypatch.setattr(_WalkTo, "wait", spy)
    w, got = _pocket_world()
    walk_crowd(w, [("a", "-0.9,0"), ("b", "0.9,0"), ("c", "0,0")])
    for _ in range(2000):
        w.step()
        if len(got) == 3:
            break
    done = {c.actor: c for c in got}
    assert all(c.ok for c in done.values()), {n: c.reason for n, c in done.items()}
    for n, goal in (("a", (-0.9, 0.0)), ("b", (0.9, 0.0)), ("c", (0.0, 0.0))):
        assert np.hypot(*(w.cast.actors[n].position() - goal)) < 0.1
    # 'a' (first in the cast, first to decide) took its place; 'b' let 'c' in first
    assert done["c"].frame < done["b"].frame
    assert waited == {"b"}


def test_the_one_a_walker_let_in_first_is_checked_at_its_place_not_near_the_walker():
    # tools/crowd_suite.py's reason check: "letting 'w1' reach its place first" is true when
    # w1's goal lies within PLACES_M of the walker's and w1 was not on it yet, however far
    # w1 itself is
    from bas.motion import Completion

    def run(body, goals):
        why = "walk_to '2,0': letting 'w1' reach its place first; gave up after waiting 48 times"
        done = {
            "w0": Completion(0, "w0", "walk_to", 4, ok=False, reason=why),
            "w1": Completion(1, "w1", "walk_to", 4, ok=True, reason=""),
        }
        z = np.zeros((4, 2, 2, 3))
        return cs.Run(["w0", "w1"], np.array(goals), np.full(2, 0.3), done, body, z, z, 4, 0)

    sc = cs.Scenario("t", [], [])
    body = np.zeros((4, 2, 2))
    body[:, 0] = [1.0, 0.0]
    body[:, 1] = [-3.0, 4.0]  # w1 5 m from w0, on its way to (2.9, 0), 0.9 m from w0's goal
    assert cs.reason_problems(sc, run(body, [(2.0, 0.0), (2.9, 0.0)])) == []
    assert cs.reason_problems(sc, run(body, [(2.0, 0.0), (2.0, 6.0)])) == [
        "w0: lets 'w1' in first, whose goal is not near its own"
    ]
    body[:, 1] = [2.9, 0.0]  # w1 stands on its goal already
    assert cs.reason_problems(sc, run(body, [(2.0, 0.0), (2.9, 0.0)])) == [
        "w0: lets 'w1' in first, which stood on its goal"
    ]


def test_a_re_plan_by_the_progress_watchdog_is_the_decision_no_second_swing(monkeypatch):
    """At the ``_IDLE_SWINGS``-th swing without progress the watchdog re-plans and decides
    (``decide_on``, which schedules a swing) itself: it says so (True), so that ``decide``
    does not choose a second swing in the same frame. Two swings at once make a motion no
    prediction published (circle_32 on the default path: w21 at frame 870 ran a stride and a
    70 deg turn on the ball together, its body 0.33 m off its track in a stage, into w8)."""
    from types import SimpleNamespace

    from bas.skills.walking import _watchdog

    monkeypatch.setattr(_watchdog, "ask_way", lambda *a, **k: False)
    made = []
    walk = SimpleNamespace(
        path=[np.array([3.0, 0.0])],
        i=0,
        best_left=1.0,  # 3 m left: no progress
        idle_swings=_watchdog._IDLE_SWINGS - 1,
        made_way=False,
        crowd_waits=0,
        orca=False,
        replan=lambda ctx, pos: True,
        decide_on=lambda ctx, pos, heading: made.append((ctx, heading)),
    )
    got = _watchdog.watch_progress(walk, "ctx", np.zeros(2), 0.0)
    assert made == [("ctx", 0.0)]
    assert got is True
    assert walk.best_left == np.inf and walk.idle_swings == _watchdog._IDLE_SWINGS
