"""walk_to's parts through the values they exchange: the planner's typed outcomes and the
walkers' shared table on the world (docs/architecture.md, "Walking's parts")."""

from types import SimpleNamespace

import numpy as np
import pytest

from bas.planning import PlanResult
from bas.skills.walking import PATH_MARGIN_M, NoPath, Planned, Swing
from bas.skills.walking._planner import _Planner
from bas.skills.walking._targets import _Target
from bas.skills.walking._walker import _Walker


def _planner(world, actor, target: str) -> _Planner:
    ctx = SimpleNamespace(world=world, actor=actor, fps=world.fps)
    return _Planner(_Walker(ctx, 0, 1.0, 300), _Target(world, actor.name, target), None, ())


def test_a_free_way_is_a_planned_route_from_the_start_to_the_goal(world):
    world.cast.create_prop("t", "table", (1.0, 0.75, 1.0), position=(2.0, 0.0))
    a = world.create_actor("a")
    got = _planner(world, a, "4,0").plan(np.zeros(2))
    assert isinstance(got, Planned)
    np.testing.assert_array_equal(got.goal, (4.0, 0.0))
    np.testing.assert_array_equal(got.path[-1], (4.0, 0.0))
    assert got.planned_path[0] == (0.0, 0.0)
    assert got.planned_path[1:] == tuple(tuple(map(float, w)) for w in got.path)
    # round the table (radius 0.5 + the walker's 0.3 + the margin): off the straight line
    assert max(abs(w[1]) for w in got.path) > 0.5 + 0.3 + PATH_MARGIN_M - 1e-9
    assert got.face is None and got.known == frozenset() and got.occupants == frozenset()


def test_no_path_carries_the_path_planners_own_result(world):
    for k, (x, z, ang) in enumerate([(6, -1, 0), (6, 1, 0), (5, 0, 90), (7, 0, 90)]):
        world.cast.create_prop(f"w{k}", "box", (2.6, 1.0, 0.2), position=(x, z), facing_deg=ang)
    a = world.create_actor("a")
    got = _planner(world, a, "6,0").plan(np.zeros(2))
    assert isinstance(got, NoPath)
    assert isinstance(got.result, PlanResult) and not got.result.ok
    assert got.reason.startswith(got.result.reason) and "no path" in got.reason


def test_a_goal_inside_a_prop_is_no_path_without_a_planner_result(world):
    world.cast.create_prop("t", "table", (1.0, 0.75, 1.0), position=(3.0, 0.0))
    a = world.create_actor("a")
    got = _planner(world, a, "3.1,0").plan(np.zeros(2))
    assert isinstance(got, NoPath) and got.result is None
    assert "inside obstacle 't'" in got.reason


def test_the_walkers_table_belongs_to_each_world(human):
    from bas.defaults import default_world

    one, two = (default_world(25, {"human": human}) for _ in range(2))
    ann1, ann2 = one.create_actor("ann"), two.create_actor("ann")
    one.run_skill("ann", "walk_to", "3,0")
    frames, points = one.traffic.intent(ann1)
    assert frames[0] == one.time and frames[-1] > frames[0]
    np.testing.assert_array_equal(points[0], ann1.position())
    assert points[-1][0] > 0.2  # the first swing moves the body on towards +x
    assert two.traffic.intent(ann2) is None and two.traffic.standing_until(ann2) == -1


def test_a_swing_that_only_changes_feet_goes_nowhere():
    assert Swing("r", 0.0, 0.5).goes_nowhere
    assert not Swing("r", 0.0, 5.0).goes_nowhere
    assert not Swing("l", 0.3, 0.0).goes_nowhere
    with pytest.raises(AttributeError):
        Swing("r", 0.0, 0.0).turn = 3.0  # a value, not a state
