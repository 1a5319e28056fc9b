import numpy as np
import pytest

from bas.figure import Figure, FigureError
from bas.figures import builtin_figure, load_figure
from bas.skeleton import SkeletonPool


def test_human_structure(human):
    assert human.names[0] == "body"
    assert human.limbs[human.index["pelvis"]].parent == human.index["body"]
    assert human.limbs[human.index["torso"]].parent == human.index["body"]
    assert human.dof_axes("r_arm") == "XYZ"
    assert human.dof_axes("r_biceps") == "Z"
    assert human.dof_axes("r_hand") == "XZ"
    # knees and elbows bend one way only
    assert tuple(human.limits[human.index["l_tibia"], 2]) == (-150, 0)
    assert tuple(human.limits[human.index["r_biceps"], 2]) == (0, 150)
    # parents come before children
    assert all(p < i for i, p in enumerate(human.parents) if p >= 0)


def test_rest_pose_by_hand(human):
    """Figure 4-10: all angles zero, limbs vertical or horizontal (but the foot, ankle to
    ball), facing +x, 1.75 m tall; the ankle 8 cm up, the heel, ball and toe on the floor."""
    pool = SkeletonPool(human)
    pool.add(np.eye(4))
    tip = lambda n: pool.tip[0, human.index[n]]  # noqa: E731
    org = lambda n: pool.limb2world[0, human.index[n], :3, 3]  # noqa: E731
    np.testing.assert_allclose(tip("head"), [0, 1.75, 0], atol=1e-12)
    np.testing.assert_allclose(org("r_femur"), [0, 0.94, 0.055], atol=1e-12)
    np.testing.assert_allclose(tip("r_tibia"), [0, 0.08, 0.055], atol=1e-12)  # the ankle
    np.testing.assert_allclose(tip("l_foot"), [0.14, 0.0, -0.055], atol=1e-12)  # the ball
    np.testing.assert_allclose(org("l_heel"), [-0.05, 0.0, -0.055], atol=1e-12)
    np.testing.assert_allclose(org("r_toe"), [0.14, 0.0, 0.055], atol=1e-12)
    np.testing.assert_allclose(tip("r_toe"), [0.21, 0.0, 0.055], atol=1e-12)
    np.testing.assert_allclose(tip("r_hand"), [0, 1.5 - 0.75, 0.18], atol=1e-12)
    np.testing.assert_allclose(
        pool.limb2world[0, :, :3, :3], np.broadcast_to(np.eye(3), (25, 3, 3))
    )


def test_fk_hand_computed_pose(human):
    """Right arm forward (arm Z 90) and elbow bent up (biceps Z 90): the upper arm points
    +x from the shoulder, the forearm then points +y."""
    pool = SkeletonPool(human)
    pool.add(np.eye(4))
    i = human.index
    pool.angles[0, i["r_arm"], 2] = 90
    pool.angles[0, i["r_biceps"], 2] = 90
    pool.solve()
    shoulder = np.array([0, 1.5, 0.18])
    np.testing.assert_allclose(pool.tip[0, i["r_arm"]], shoulder + [0.30, 0, 0], atol=1e-12)
    np.testing.assert_allclose(pool.tip[0, i["r_biceps"]], shoulder + [0.30, 0.27, 0], atol=1e-12)
    np.testing.assert_allclose(pool.tip[0, i["r_hand"]], shoulder + [0.30, 0.45, 0], atol=1e-12)


def test_fk_body_heading_and_composition_order(human):
    """body order YZX: turn 90 (to face -z), then lean forward 30 about the new lateral axis."""
    pool = SkeletonPool(human)
    pool.add(np.eye(4))
    i = human.index
    pool.angles[0, i["body"]] = [0, 90, -30]
    pool.solve()
    head = pool.tip[0, i["head"]]
    up = 0.75  # torso + neck + head above the body joint
    # leaning forward (towards -z) by 30 degrees
    np.testing.assert_allclose(
        head, [0, 1.0 + up * np.cos(np.radians(30)), -up * np.sin(np.radians(30))], atol=1e-12
    )


def test_vectorised_equals_one_by_one(human):
    rng = np.random.default_rng(5)
    pool = SkeletonPool(human)
    for _ in range(6):
        pool.add(np.eye(4) @ np.diag([1, 1, 1, 1.0]))
    lo, hi = human.limits[..., 0], human.limits[..., 1]
    ang = rng.uniform(np.maximum(lo, -90), np.minimum(hi, 90), size=(6,) + lo.shape)
    pool.angles[:] = ang
    pool.solve()
    for k in range(6):
        single = SkeletonPool(human)
        single.add(np.eye(4))
        single.angles[0] = ang[k]
        single.solve()
        np.testing.assert_allclose(pool.limb2world[k], single.limb2world[0], atol=1e-12)


def test_stick_figure_loader_is_not_human_specific():
    stick = builtin_figure("stick")
    pool = SkeletonPool(stick)
    pool.add(np.eye(4))
    pool.angles[0, stick.index["upper"], 2] = 90
    pool.solve()
    np.testing.assert_allclose(pool.tip[0, stick.index["lower"]], [0, 1.3, 0], atol=1e-12)


@pytest.mark.parametrize(
    "mutate,match",
    [
        (lambda d: d["limbs"].append({"name": "x", "parent": "nope"}), "unknown parent"),
        (lambda d: d["limbs"].append(dict(d["limbs"][1])), "duplicate"),
        (lambda d: d["limbs"][1].update(dofs={"Q": [0, 1]}), "unknown axis"),
        (lambda d: d["limbs"][1].update(dofs={"Z": [10, 5]}), "min"),
        (lambda d: d["limbs"][1].update(colour=1), "unknown field"),
    ],
)
def test_bad_figure_definitions(mutate, match):
    data = {
        "name": "t",
        "limbs": [
            {"name": "a", "parent": None, "tip": [0, 1, 0]},
            {"name": "b", "parent": "a", "tip": [0, 1, 0]},
        ],
    }
    mutate(data)
    with pytest.raises(FigureError, match=match):
        Figure.from_mapping(data)


def test_load_figure_names_the_file(tmp_path):
    p = tmp_path / "bad.yaml"
    p.write_text("name: t\nlimbs: []\n")
    with pytest.raises(FigureError, match="bad.yaml"):
        load_figure(p)


def test_local_poses_of_chosen_limbs_are_the_traversals(human):
    # the poses of a few limbs, in any order and repeated, are exactly those the whole-figure
    # batch gives them, and each is T(offset) @ R in the limb's rotation order, by hand
    from bas.geometry import rotations3_x, rotations3_y, rotations3_z
    from bas.skeleton import local_poses

    rng = np.random.default_rng(11)
    ang = rng.uniform(-60.0, 60.0, size=(len(human.names), 3))
    whole = local_poses(human, ang)
    limbs = [
        human.index["r_arm"],
        human.index["body"],
        human.index["l_tibia"],
        human.index["r_arm"],
    ]
    np.testing.assert_array_equal(local_poses(human, ang[limbs], limbs), whole[limbs])
    rot = (rotations3_x, rotations3_y, rotations3_z)
    for li in limbs:
        a, b, c = (rot[ax](ang[li, ax]) for ax in human.orders[li])
        by_hand = np.eye(4)
        by_hand[:3, :3] = a @ b @ c
        by_hand[:3, 3] = human.offsets[li]
        np.testing.assert_allclose(whole[li], by_hand, atol=1e-15)
