"""The proof of no path names what walls in a start that lay inside obstacles (issue 17,
room_30@4's r22): the rays of the proof go out from the free point the search set out from,
so the neighbours that wall the start in with the obstacles holding it are named too (and a
walker waits for the walkers among them instead of failing)."""

from __future__ import annotations

from bas.planning import Circle, Failure, Rect, plan_path

# room_30@4 at r22's failed plan: a table grown by the margin, a walker's circle and two
# walkers' swept areas (rounded rectangles); the start lies inside 't2' and 'r6'
_T2 = Circle(center=(-0.4, 2.8), radius=1.0363961030678928, name="t2")
_R19 = Circle(center=(-1.4700933389442874, 0.7818202463934655), radius=0.7, name="r19")


def _swept(cx, cz, half_length, angle_deg, name):
    """A walker's swept area as the planner grows it: a rounded rectangle 0.7 m half-wide."""
    return Rect(
        center=(cx, cz),
        half_size=(half_length, 0.7),
        angle_deg=angle_deg,
        name=name,
        corner_radius=0.4,
    )


_R28 = _swept(
    -0.04986173473443323, 1.1008144957085981, 1.0136499472804503, -138.9906342853111, "r28"
)
_R6 = _swept(-2.0086612271494495, 1.5232761275786064, 1.0333918271700027, -70.441042737532, "r6")

_START = (-1.1235696587459811, 2.058292061626419)
_GOAL = (2.2339, -5.2014)


def test_enclosed_start_inside_obstacles_names_its_walls():
    obstacles = [_T2, _R19, _R28, _R6]
    assert _T2.contains(_START) and _R6.contains(_START)
    res = plan_path(_START, _GOAL, obstacles, arc_overshoot=0.02)
    assert not res.ok and res.failure == Failure.NO_PATH
    # every obstacle is needed: without the walker r19 the start gets out
    assert plan_path(_START, _GOAL, [_T2, _R28, _R6], arc_overshoot=0.02).ok
    # so the proof names the walls of the pocket, the walkers' areas among them, not 't2' alone
    assert {"r6", "r28", "r19"} <= set(res.blockers), res.reason
    assert "'r28'" in res.reason and "'r19'" in res.reason
