"""The chooser predicts a turn in place only where it could be the best (issue 17): such a
turn ends over the rest point of the support foot, so a stride that scores under that point's
score is the best without it; the choice is the one with every candidate predicted."""

import numpy as np

from bas.skills.walking import _choice, _kinematics


def _walks(world):
    """Two walks that turn in place and stride, past each other and a box."""
    world.cast.create_prop("box", "box", (0.6, 1.0, 0.6), position=(1.6, 0.0))
    world.create_actor("a", position=(0.0, 0.0), facing_deg=180.0)  # its goal behind it
    world.create_actor("b", position=(3.2, 0.4), facing_deg=90.0)
    world.run_skill("a", "walk_to", "3.4,0.3")
    world.run_skill("b", "walk_to", "0.2,-0.4")


def test_the_best_strides_are_those_with_every_turn_in_place_predicted(world, monkeypatch):
    """At every decision of the walks, each grid's best stride and score are the same to the
    bit with the turns in place predicted only where they could win and with them always
    predicted; at each, a turn in place ends over the support foot's rest point. Some
    decisions leave turns in place out, some predict them (turning round at the start)."""
    best_swings = _choice._SwingChooser.best_swings
    tracks = _kinematics._Kinematics._ball_tracks
    seen = []
    compared = []

    def counted(self, support2world, angles, turns, samples):
        seen.extend(turns)
        return tracks(self, support2world, angles, turns, samples)

    def both(self, side, turns, *args):
        body = self.body
        kept = body._simulated
        body._simulated = {}
        seen.clear()
        got = best_swings(self, side, turns, *args)
        lazy = len(seen)
        body._simulated = {}
        floor = _choice._SwingChooser.in_place_floor
        _choice._SwingChooser.in_place_floor = lambda *a: None
        seen.clear()
        try:
            wanted = best_swings(self, side, turns, *args)
        finally:
            _choice._SwingChooser.in_place_floor = floor
        compared.append((got == wanted, lazy, len(seen)))
        support = "l" if side == "r" else "r"
        here = body.kin.rest_pose(body.actor, support)[[0, 2], 3]
        rest, _ = body.simulate(side, [(0.0, t) for t in (-70.0, -25.0, 5.0, 40.0, 90.0)])
        compared.append((bool(np.abs(rest - here).max() < 1e-9), 0, 0))
        body._simulated = kept
        return got

    monkeypatch.setattr(_kinematics._Kinematics, "_ball_tracks", counted)
    monkeypatch.setattr(_choice._SwingChooser, "best_swings", both)
    _walks(world)
    for _ in range(200):
        world.step()
    assert len(compared) > 20 and all(same for same, _, _ in compared)
    assert any(lazy < full for _, lazy, full in compared)  # left out where a stride wins
    assert any(0 < lazy == full for _, lazy, full in compared)  # predicted where it may win


def test_a_figure_that_turns_otherwise_predicts_every_candidate(world, monkeypatch):
    from types import SimpleNamespace

    from bas.skills.walking._walker import _Walker

    a = world.create_actor("a", position=(0.0, 0.0), facing_deg=20.0)
    body = _Walker(SimpleNamespace(world=world, actor=a, fps=world.fps), 0, 1.0, 300)
    ch = _choice._SwingChooser(body)
    assert ch.in_place_floor("r", np.array([1.0, 0.0]), np.zeros(2)) > 0.0
    monkeypatch.setattr(_choice, "has_ball", lambda figure, side: False)
    assert ch.in_place_floor("r", np.array([1.0, 0.0]), np.zeros(2)) is None


def test_a_turn_in_place_is_predicted_where_it_wins_and_left_out_where_a_stride_does(
    world, monkeypatch
):
    """Standing: aimed at its own feet, turning in place is the best of the grid (predicted,
    as with every candidate predicted); aimed 1 m ahead, a stride is, and the turn in place
    is not predicted."""
    from types import SimpleNamespace

    from bas.skills.walking._walker import _Walker

    a = world.create_actor("a", position=(0.0, 0.0), facing_deg=0.0)
    body = _Walker(SimpleNamespace(world=world, actor=a, fps=world.fps), 0, 1.0, 300)
    ch = _choice._SwingChooser(body)
    tracks = _kinematics._Kinematics._ball_tracks
    seen = []

    def counted(self, support2world, angles, turns, samples):
        seen.extend(turns)
        return tracks(self, support2world, angles, turns, samples)

    monkeypatch.setattr(_kinematics._Kinematics, "_ball_tracks", counted)
    pos, times = body.rest()[0], ch.sample_times()
    args = (np.array([0.0, 1.0]), _choice._SAFE_M - 1e-9, times, 0.1)
    for aim, wins in (((0.0, 0.0), True), ((1.0, 0.0), False)):
        w = pos + np.asarray(aim)
        body._simulated.clear()
        seen.clear()
        got = ch.best_swings("r", [40.0], w, *args)
        lazy = len(seen)
        body._simulated.clear()
        monkeypatch.setattr(_choice._SwingChooser, "in_place_floor", lambda *a: None)
        wanted = ch.best_swings("r", [40.0], w, *args)
        monkeypatch.undo()
        monkeypatch.setattr(_kinematics._Kinematics, "_ball_tracks", counted)
        assert got == wanted and (got[0][0] == 0.0) == wins
        assert lazy == (1 if wins else 0)
