import numpy as np

from bas.export.track import PoseTrack, read_track


def test_pose_track_keys_shapes_and_values(world, tmp_path):
    world.create_actor("a")
    world.cast.create_prop("g", "glass", (0.07, 0.12, 0.07), position=(1, 0), height=1.0)
    world.run_skill("a", "nod")
    track = PoseTrack(world.fps)
    states = []
    for i, s in enumerate(world.run(10)):
        track.add(s)
        states.append(s)
        if i == 4:
            world.create_actor("late", position=(2, 2))
    path = track.write(tmp_path / "t.npz")
    z = read_track(path)
    L = len(states[0].actors["a"].limbs)
    assert set(z) == {
        "fps",
        "frames",
        "actor/a/limbs",
        "actor/a/world",
        "actor/a/tip",
        "actor/a/fixed",
        "actor/a/angles",
        "actor/late/limbs",
        "actor/late/world",
        "actor/late/tip",
        "actor/late/fixed",
        "actor/late/angles",
        "prop/g/world",
        "prop/g/held_by",
    }
    assert z["fps"] == 25 and list(z["frames"]) == list(range(10))
    assert z["actor/a/world"].shape == (10, L, 4, 4) and z["actor/a/world"].dtype == np.float64
    assert z["actor/a/tip"].shape == (10, L, 3) and z["actor/a/fixed"].dtype == bool
    assert z["actor/a/angles"].shape == (10, L, 3)
    assert list(z["actor/a/limbs"]) == list(states[0].actors["a"].limbs)
    np.testing.assert_array_equal(z["actor/a/world"][7], states[7].actors["a"].limb2world)
    np.testing.assert_array_equal(z["actor/a/angles"][7], states[7].actors["a"].angles)
    assert (
        np.isnan(z["actor/late/world"][:5]).all() and np.isfinite(z["actor/late/world"][5:]).all()
    )
    assert z["prop/g/world"].shape == (10, 4, 4) and list(z["prop/g/held_by"]) == [""] * 10
    assert not list(tmp_path.glob(".*partial"))


def test_track_files_are_byte_reproducible(world, tmp_path):
    import time

    world.create_actor("a")
    world.run_skill("a", "wave")
    track = PoseTrack(world.fps)
    for s in world.run(5):
        track.add(s)
    one = track.write(tmp_path / "one.npz").read_bytes()
    time.sleep(2.1)  # zip dates have a 2 s resolution
    two = track.write(tmp_path / "two.npz").read_bytes()
    assert one == two
    z = read_track(tmp_path / "two.npz")
    assert z["actor/a/world"].shape == (5, 25, 4, 4)  # the human figure's 25 limbs
    assert (tmp_path / "two.npz").stat().st_mode & 0o777 == 0o644
