"""The shipped scenarios, run whole, checked from their pose tracks against the seed's promises:
a fixed foot does not slide, no foot goes through the floor, a held glass moves with its hand,
a glass put down rests on the table top, actors keep out of the props."""

from pathlib import Path

import numpy as np
import pytest

from bas.export.track import PoseTrack
from bas.geometry import rigid_inverses
from bas.scene import Session, load_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"


def _run(name):
    scene = load_scene(SCENES / name)
    session = Session(scene)
    track = PoseTrack(scene.spec.fps)
    for state in session.frames():
        track.add(state)
    return scene, session, track.arrays()


@pytest.fixture(scope="module")
def bar():
    return _run("bar.yaml")


@pytest.fixture(scope="module")
def crossing():
    return _run("crossing.yaml")


def _actors(track):
    return sorted({k.split("/")[1] for k in track if k.startswith("actor/")})


def _check_feet(track):
    for name in _actors(track):
        limbs = list(track[f"actor/{name}/limbs"])
        world, fixed = track[f"actor/{name}/world"], track[f"actor/{name}/fixed"]
        tip = track[f"actor/{name}/tip"]
        present = np.isfinite(world[:, 0, 0, 0])
        for foot in ("l_foot", "r_foot"):
            i = limbs.index(foot)
            # no foot more than 1 cm below the floor, joint or toe
            assert np.nanmin(world[present, i, 1, 3]) > -0.01, (name, foot)
            assert np.nanmin(tip[present, i, 1]) > -0.01, (name, foot)
            # while a foot stays fixed from one frame to the next, it does not move
            still = fixed[:-1, i] & fixed[1:, i]
            step = np.linalg.norm(world[1:, i, :3, 3] - world[:-1, i, :3, 3], axis=1)
            assert np.all(step[still] <= 1e-3), (name, foot, step[still].max())


def test_bar_every_skill_ends_well(bar):
    scene, session, track = bar
    assert session.skipped == []
    failed = [c for c in session.callbacks if not c.ok]
    assert failed == []
    done = {(c.actor, c.skill) for c in session.callbacks}
    for actor, skill in [
        ("ann", "pick_up"),
        ("ann", "put_down"),
        ("ann", "wave"),
        ("bob", "pick_up"),
        ("bob", "put_down"),
        ("bob", "nod_times"),
        ("cid", "walk_to"),
        ("cid", "look_around"),
        ("cid", "pick_up"),
        ("cid", "put_down"),
        ("cid", "wave_hand"),
        ("ann", "walk_to"),
        ("bob", "walk_to"),
    ]:
        assert (actor, skill) in done, (actor, skill)
    # and they leave: every actor is removed at the exit before the end
    assert session.world.cast.actors == {}
    for name in ("ann", "bob", "cid"):
        present = np.isfinite(track[f"actor/{name}/world"][:, 0, 0, 0])
        assert present.any() and not present[-1], name


def test_bar_feet_do_not_slide_or_sink(bar):
    _check_feet(bar[2])


def test_bar_held_glasses_move_with_the_hand_and_rest_on_tables(bar):
    scene, session, track = bar
    props = {p.name: p for p in scene.spec.props}
    tops = {n: p.resolved_size[1] for n, p in props.items() if p.kind == "table"}
    served = {"glass1": "table1", "glass3": "table3", "glass2": "table4"}
    for glass, table in served.items():
        held = track[f"prop/{glass}/held_by"]
        frames = np.flatnonzero(held != "")
        assert frames.size, f"{glass} was never held"
        actor, hand = held[frames[0]].split("/")
        assert set(held[frames]) == {f"{actor}/{hand}"}
        limbs = list(track[f"actor/{actor}/limbs"])
        hand2world = track[f"actor/{actor}/world"][frames, limbs.index(hand)]
        glass2world = track[f"prop/{glass}/world"][frames]
        glass2hand = rigid_inverses(hand2world) @ glass2world
        np.testing.assert_allclose(
            glass2hand, np.broadcast_to(glass2hand[0], glass2hand.shape), atol=1e-9
        )  # equations 4 and 5
        # at the grasp the hand tip is at the glass
        tip = track[f"actor/{actor}/tip"][frames[0], limbs.index(hand)]
        assert np.linalg.norm(tip - track[f"prop/{glass}/world"][frames[0], :3, 3]) < 0.1
        after = np.arange(frames[-1] + 1, len(held))
        assert after.size, f"{glass} was not put down"
        rest = track[f"prop/{glass}/world"][after]
        np.testing.assert_array_equal(rest, np.broadcast_to(rest[0], rest.shape))  # stays put
        assert rest[0, 1, 3] == pytest.approx(tops[table], abs=1e-6)  # on the table top
        centre = np.array(props[table].position)
        assert np.linalg.norm(rest[0, [0, 2], 3] - centre) < 0.5 * props[table].resolved_size[0]


def test_crossing_actors_arrive_and_keep_their_feet(crossing):
    scene, session, track = crossing
    assert [c for c in session.callbacks if not c.ok] == []
    walks = {c.actor for c in session.callbacks if c.skill == "walk_to"}
    assert walks == {"ann", "bob", "cid", "dee"}
    _check_feet(track)
    # the far corner goal of cid is reached within 0.15 m
    body = track["actor/cid/world"][-1, 0, :3, 3]
    assert np.hypot(body[0] - 9.0, body[2] - 7.6) < 0.15


def test_crossing_bodies_keep_out_of_the_props(crossing):
    scene, session, track = crossing
    radius = 0.3
    for name in _actors(track):
        body = track[f"actor/{name}/world"][:, 0, :3, 3][:, [0, 2]]
        for p in scene.spec.props:
            if p.kind in ("table", "chair"):
                r = 0.5 * np.hypot(p.resolved_size[0], p.resolved_size[2])
                d = np.linalg.norm(body - np.array(p.position), axis=1)
                assert d.min() > r + radius - 0.02, (name, p.name, d.min())


@pytest.mark.slow
def test_crowd_everyone_arrives_apart_with_their_feet_held():
    scene, session, track = _run("crowd.yaml")
    walks = [c for c in session.callbacks if c.skill == "walk_to"]
    assert len(walks) == 12 and all(c.ok for c in walks), [c.reason for c in walks if not c.ok]
    _check_feet(track)
    names = _actors(track)
    body = {n: track[f"actor/{n}/world"][:, 0, :3, 3][:, [0, 2]] for n in names}
    for i, a in enumerate(names):
        for b in names[i + 1 :]:  # the bounding circles never overlap
            assert np.hypot(*(body[a] - body[b]).T).min() >= 0.6, (a, b)
    for n in names:  # each ends at the spot opposite its start
        start = body[n][0]
        assert np.hypot(*(body[n][-1] - [-start[0], start[1]])) < 0.1, n
