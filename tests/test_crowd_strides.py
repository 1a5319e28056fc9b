"""Swings among walkers (issue 17, docs/walking.md "Crowds": "Yielding on the move"): a walker
that lets another cross in front of it walks on short of the other's way instead of standing
a whole swing, and never comes nearer the other than the swing checks' gap."""

from __future__ import annotations

import numpy as np
from walking_checks import RADIUS, _body_xz, _world_after

from bas.skills.walking import PERSONAL_M, _fsm, _yielding


def _crossing(world, monkeypatch):
    """ann crosses right in front of bob (her line 1 m ahead of him, she starts 0.5 m off
    his): going round the area she sweeps is a long detour, so bob's first plan lets her
    pass. Returns the pose-track arrays, the completions and the yields (frame, reason,
    whether a way round the props came with it)."""
    yields = []
    real = _yielding.yield_to

    def logged(walk, ctx, pos, wait):
        yields.append((walk.world.time, wait.reason, bool(wait.way)))
        return real(walk, ctx, pos, wait)

    monkeypatch.setattr(_fsm, "yield_to", logged)
    world.create_actor("ann", position=(2.0, -0.5), facing_deg=-90)
    world.create_actor("bob", position=(1.0, 0.0))
    arrays, done = _world_after(world, [("ann", "walk_to", "2,4"), ("bob", "walk_to", "5,0")])
    return arrays, done, yields


def test_a_walker_letting_another_cross_walks_on_short_of_its_way(world, monkeypatch):
    arrays, done, yields = _crossing(world, monkeypatch)
    assert done["ann"].ok and done["bob"].ok
    assert yields and yields[0][:2] == (0, "letting 'ann' pass") and yields[0][2]
    bob, ann = _body_xz(arrays, "bob"), _body_xz(arrays, "ann")
    # during the yield (its first swing) bob steps on along his way, towards his goal ...
    assert bob[15, 0] - bob[0, 0] > 0.1
    assert np.abs(bob[:, 1]).max() < 0.05  # ... straight on, not round her
    # ... and never nearer her than the swing checks' gap (the bodies' circles apart)
    gap = np.hypot(*(ann - bob).T) - 2 * RADIUS
    assert gap.min() >= PERSONAL_M - 1e-3
    # he stays out of her way until she has passed his line (z = 0)
    crossing = int(np.argmax(ann[:, 1] > RADIUS + bob[:, 1].max() + PERSONAL_M))
    assert bob[:crossing, 0].max() < ann[0, 0] - 2 * RADIUS
    assert np.hypot(*(bob[-1] - (5.0, 0.0))) < 0.15

