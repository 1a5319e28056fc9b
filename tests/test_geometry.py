import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from bas import geometry as g


def test_quarter_turns_by_hand():
    # +90 about Y turns +Z towards +X and +X towards -Z.
    np.testing.assert_allclose(g.rotation_y(90)[:3, :3] @ [0, 0, 1], [1, 0, 0], atol=1e-12)
    np.testing.assert_allclose(g.rotation_y(90)[:3, :3] @ [1, 0, 0], [0, 0, -1], atol=1e-12)
    np.testing.assert_allclose(g.rotation_x(90)[:3, :3] @ [0, 1, 0], [0, 0, 1], atol=1e-12)
    np.testing.assert_allclose(g.rotation_z(90)[:3, :3] @ [1, 0, 0], [0, 1, 0], atol=1e-12)


@pytest.mark.parametrize("fn,axis", [(g.rotation_x, "x"), (g.rotation_y, "y"), (g.rotation_z, "z")])
def test_axis_rotations_match_scipy(fn, axis):
    for a in np.random.default_rng(1).uniform(-360, 360, 20):
        ref = Rotation.from_euler(axis, a, degrees=True).as_matrix()
        np.testing.assert_allclose(fn(a)[:3, :3], ref, atol=1e-12)


def test_batched_rotations_equal_scalar():
    angles = np.random.default_rng(2).uniform(-180, 180, (4, 5))
    batch = g.rotation_z(angles)
    assert batch.shape == (4, 5, 4, 4)
    for i in range(4):
        for j in range(5):
            np.testing.assert_allclose(batch[i, j], g.rotation_z(angles[i, j]), atol=1e-14)


def test_turned_vectors_by_hand_and_as_the_matrices_turn_them():
    # +Z turns +X towards +Y, +X turns +Y towards +Z, +Y turns +Z towards +X
    np.testing.assert_allclose(g.turn_vectors(2, 90.0, (1.0, 0.0, 0.0)), (0, 1, 0), atol=1e-15)
    np.testing.assert_allclose(g.turn_vectors(0, 90.0, (0.0, 1.0, 0.0)), (0, 0, 1), atol=1e-15)
    np.testing.assert_allclose(g.turn_vectors(1, 90.0, (0.0, 0.0, 1.0)), (1, 0, 0), atol=1e-15)
    rng = np.random.default_rng(3)
    ang, vec = rng.uniform(-400, 400, (5, 4)), rng.normal(size=(5, 4, 3))
    for axis, fn in enumerate((g.rotations3_x, g.rotations3_y, g.rotations3_z)):
        got = g.turn_vectors(axis, ang, vec)
        assert got.shape == (5, 4, 3)
        np.testing.assert_allclose(got, (fn(ang) @ vec[..., None])[..., 0], atol=1e-12)


def test_rotation_about_axis_matches_rodrigues():
    rng = np.random.default_rng(3)
    for _ in range(50):
        p, d = rng.normal(size=3), rng.normal(size=3)
        a = rng.uniform(-360, 360)
        k = d / np.linalg.norm(d)
        r = Rotation.from_rotvec(np.radians(a) * k).as_matrix()
        ref = np.eye(4)
        ref[:3, :3], ref[:3, 3] = r, p - r @ p
        np.testing.assert_allclose(g.rotation_about_axis(p, d, a), ref, atol=1e-12)


def test_rotation_about_axis_leaves_axis_points_fixed():
    m = g.rotation_about_axis([1, 2, 3], [0, 0, 1], 33)
    np.testing.assert_allclose(m @ [1, 2, 7, 1], [1, 2, 7, 1], atol=1e-12)
    with pytest.raises(ValueError, match="zero"):
        g.rotation_about_axis([0, 0, 0], [0, 0, 0], 10)


def test_rigid_inverse():
    rng = np.random.default_rng(4)
    m = g.rotation_about_axis(rng.normal(size=3), rng.normal(size=3), 71) @ g.translation(
        [1, -2, 3]
    )
    np.testing.assert_allclose(g.rigid_inverse(m) @ m, np.eye(4), atol=1e-12)
    np.testing.assert_allclose(g.rigid_inverse(m), np.linalg.inv(m), atol=1e-12)


def test_look_at():
    m = g.look_at([0, 0, 5], [0, 0, 0])
    np.testing.assert_allclose(m, g.translation([0, 0, 5]), atol=1e-12)
    m = g.look_at([3, 4, 0], [0, 4, 0])
    np.testing.assert_allclose(-m[:3, 2], [-1, 0, 0], atol=1e-12)  # looks down -Z
    np.testing.assert_allclose(m[:3, 1], [0, 1, 0], atol=1e-12)
    with pytest.raises(ValueError, match="coincide"):
        g.look_at([1, 1, 1], [1, 1, 1])
    with pytest.raises(ValueError, match="parallel"):
        g.look_at([0, 5, 0], [0, 0, 0])


def test_yaw():
    for a in (-170, -90, 0, 45, 135):
        assert g.yaw_deg_of(g.rotation_y(a)) == pytest.approx(a)
