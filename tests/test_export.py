"""Exports: BVH (checked with the independent ``bvh`` parser and our own FK), glTF (Khronos
validator, loaded back with pygltflib), the plan map and the DOF curves."""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pygltflib
import pytest
from bvh import Bvh
from PIL import Image

from bas.defaults import default_world
from bas.export.bvh import write_bvh, write_bvh_dir
from bas.export.curves import write_curves
from bas.export.gltf import write_glb
from bas.export.planmap import write_plan_map
from bas.export.track import track_from_states
from bas.figures import builtin_figure

REPO = Path(__file__).resolve().parents[1]
VALIDATOR = REPO / "tools" / "gltf-validate"

# A walk made of fixes: the feet take turns at being fixed while the thighs swing (and the
# ankles keep the fixed foot flat), so the body travels; the fixed thigh's Y turns it a little.
WALK = """
INSTRUCTION stride
  MOVE 0
    FIX l_foot
    BEND r_femur Z 22 10
    BEND l_femur Z -22 10
    BEND r_foot Z -22 10
    BEND l_foot Z 22 10
    BEND r_tibia Z -20 5
    BEND l_femur Y 4 10
  MOVE 5
    BEND r_tibia Z 0 5
  MOVE 10
    FIX r_foot
    BEND r_femur Z -22 10
    BEND l_femur Z 22 10
    BEND r_foot Z 22 10
    BEND l_foot Z -22 10
    BEND l_femur Y 0 10
    BEND l_tibia Z -20 5
  MOVE 15
    BEND l_tibia Z 0 5
END

INSTRUCTION halt
  MOVE 0
    FIX l_foot
    BEND r_femur Z 0 8
    BEND l_femur Z 0 8
    BEND r_foot Z 0 8
    BEND l_foot Z 0 8
END
"""

ANN_SKILLS = ("sit_down", "wave", "look_around", "bow")


class Scene:
    """The frame states of a small scene, built once for the module."""

    def __init__(self):
        self.figure = builtin_figure("human")
        w = default_world(25, {"human": self.figure})
        w.library.load_text(WALK, "<test_export>")
        w.decor.add_area("bar", (2.0, -3.0, 5.0, -1.0), (0.9, 0.6, 0.3))
        w.decor.add_area("exit", (-3.0, 1.5, -1.0, 3.0), (0.3, 0.6, 0.9))
        w.cast.create_prop(
            "counter", "counter", (3.0, 1.1, 0.6), (0.5, 0.3, 0.2), position=(3.5, -1.2)
        )
        w.cast.create_prop(
            "table", "table", (0.8, 0.75, 0.8), (0.6, 0.45, 0.3), position=(-1.5, -1.0)
        )
        w.create_actor("ann", colour=(0.85, 0.25, 0.2))
        # bob starts away from the origin, facing 135 degrees, and walks carrying a glass
        w.create_actor("bob", position=(1.5, 1.0), facing_deg=135.0, colour=(0.2, 0.4, 0.85))
        hand = w.cast.actor("bob").tip("r_hand")
        w.cast.create_prop(
            "glass",
            "glass",
            (0.07, 0.12, 0.07),
            (0.4, 0.7, 0.95),
            position=(hand[0], hand[2]),
            height=hand[1] - 0.06,
        )
        w.cast.grasp("bob", "r_hand", "glass")
        self.states, self.spans = [], []
        for skill in ANN_SKILLS:
            inv = w.run_skill("ann", skill)
            if skill == "sit_down":
                for k in range(5):
                    w.run_skill("bob", "stride", at=inv.start + 20 * k)
                w.run_skill("bob", "halt", at=inv.start + 100)
            self.spans.append((skill, inv.start, inv.end))
            self.states += list(w.run(inv.duration + 2))
        self.track = track_from_states(self.states, w.fps).arrays()
        self.planned = {"bob": [(1.5, 1.0), (0.0, -1.0), (-1.9, -3.7)]}


@pytest.fixture(scope="module")
def scene():
    return Scene()


# -- BVH: our own forward kinematics from the parsed file, not bas code ----------------------
def _rot(axis: str, deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(deg)), np.sin(np.radians(deg))
    if axis == "X":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "Y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _bvh_fk(mocap: Bvh, metres_per_unit: float):
    """Joint and end-site world positions (metres) on every frame of a parsed BVH."""
    names = mocap.get_joints_names()
    info = {}
    for n in names:
        parent = mocap.joint_parent(n)
        node = mocap.get_joint(n)
        ends = [np.array([float(v) for v in e["OFFSET"]]) for e in node.filter("End")]
        info[n] = (
            None if parent is None else parent.name,
            np.array(mocap.joint_offset(n)),
            mocap.joint_channels(n),
            np.array(mocap.frames_joint_channels(n, mocap.joint_channels(n))),
            ends,
        )
    F = mocap.nframes
    joints = {n: np.zeros((F, 3)) for n in names}
    ends = {}
    for f in range(F):
        world = {}
        for n in names:  # the parser lists parents before children
            parent, offset, channels, values, end = info[n]
            t = offset.copy()
            r = np.eye(3)
            for ch, v in zip(channels, values[f]):
                if ch.endswith("position"):
                    t["XYZ".index(ch[0])] += v
                else:
                    r = r @ _rot(ch[0], v)
            m = np.eye(4)
            m[:3, :3], m[:3, 3] = r, t
            world[n] = m if parent is None else world[parent] @ m
            joints[n][f] = world[n][:3, 3] * metres_per_unit
            for _k, e in enumerate(end):
                ends.setdefault(n, np.zeros((F, 3)))
                ends[n][f] = (world[n] @ np.r_[e, 1.0])[:3] * metres_per_unit
    return joints, ends


@pytest.mark.parametrize("actor", ["ann", "bob"])
def test_bvh_forward_kinematics_reproduces_the_pose_track(scene, tmp_path, actor):
    paths = write_bvh_dir(tmp_path / "bvh", scene.states, {"human": scene.figure})
    assert sorted(p.name for p in paths) == ["ann.bvh", "bob.bvh"]
    text = (tmp_path / "bvh" / f"{actor}.bvh").read_text()
    mocap = Bvh(text)
    F = len(scene.states)
    assert mocap.nframes == F
    assert mocap.frame_time == pytest.approx(1 / 25)
    limbs = list(scene.track[f"actor/{actor}/limbs"])
    assert sorted(mocap.get_joints_names()) == sorted(limbs)
    joints, ends = _bvh_fk(mocap, 0.01)  # centimetres
    world = scene.track[f"actor/{actor}/world"]
    tips = scene.track[f"actor/{actor}/tip"]
    for i, limb in enumerate(limbs):
        np.testing.assert_allclose(
            joints[limb], world[:, i, :3, 3], atol=1e-4, rtol=0, err_msg=f"{actor}/{limb} joint"
        )
    fig = scene.figure
    leaves = [l.name for i, l in enumerate(fig.limbs) if i not in set(fig.parents.tolist())]
    assert sorted(ends) == sorted(leaves)
    for limb in leaves:
        np.testing.assert_allclose(
            ends[limb],
            tips[:, limbs.index(limb)],
            atol=1e-4,
            rtol=0,
            err_msg=f"{actor}/{limb} end site",
        )
    # the scene moved the root: a walk for bob, sitting down for ann
    travel = np.linalg.norm(world[-1, 0, [0, 2], 3] - world[0, 0, [0, 2], 3])
    assert travel > (3.0 if actor == "bob" else 0.3)


def test_bvh_layout_and_channel_order(scene, tmp_path):
    path = write_bvh(tmp_path / "ann.bvh", scene.states, "ann", scene.figure)
    text = path.read_text()
    lines = text.splitlines()
    # Blender's parser wants every brace on its own line
    assert all(l.strip() in ("{", "}") for l in lines if "{" in l or "}" in l)
    mocap = Bvh(text)
    assert mocap.joint_channels("body") == [
        "Xposition",
        "Yposition",
        "Zposition",
        "Yrotation",
        "Zrotation",
        "Xrotation",
    ]
    assert mocap.joint_offset("body") == (0.0, 0.0, 0.0)
    assert mocap.joint_channels("l_hip") == ["Xrotation", "Yrotation", "Zrotation"]
    assert mocap.joint_offset("l_tibia") == pytest.approx((0.0, -45.0, 0.0))  # cm
    # below the root the channels are the DOF angles the skills drove
    k = scene.figure.names.index("r_arm")
    got = np.array(mocap.frames_joint_channels("r_arm", ["Xrotation", "Yrotation", "Zrotation"]))
    np.testing.assert_allclose(got, scene.track["actor/ann/angles"][:, k], atol=1e-5)
    assert not list(tmp_path.glob(".*partial"))


def test_bvh_rejects_an_unknown_actor(scene, tmp_path):
    with pytest.raises(ValueError, match="zed"):
        write_bvh(tmp_path / "z.bvh", scene.states, "zed", scene.figure)
    assert not list(tmp_path.iterdir())


# -- glTF --------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def glb(scene, tmp_path_factory):
    return write_glb(
        tmp_path_factory.mktemp("glb") / "scene.glb", scene.states, {"human": scene.figure}
    )


def _validator() -> list[str]:
    node = shutil.which("node")
    if node is None:
        pytest.skip("node (Node.js) is not installed: the Khronos glTF validator runs on it")
    if not (VALIDATOR / "node_modules" / "gltf-validator").is_dir():
        # installed by `make venv` (npm ci in tools/gltf-validate), never by a test
        pytest.fail(f"the Khronos glTF validator is not installed in {VALIDATOR}: run `make venv`")
    return [node, str(VALIDATOR / "validate.mjs")]


@pytest.mark.parametrize("which", ["glb", "comings_glb"])
def test_gltf_passes_the_khronos_validator(which, request):
    glb = request.getfixturevalue(which)
    done = subprocess.run(_validator() + [str(glb)], capture_output=True, text=True, timeout=120)
    assert done.stdout, done.stderr
    report = json.loads(done.stdout)
    issues = report["issues"]
    errors = [m for m in issues["messages"] if m["severity"] == 0]
    assert issues["numErrors"] == 0 and done.returncode == 0, json.dumps(errors[:20], indent=1)
    assert issues["numWarnings"] == 0, json.dumps(issues["messages"][:20], indent=1)
    assert report["info"]["hasSkins"] and report["info"]["animationCount"] == 1


def _node_world(gltf: pygltflib.GLTF2, values: dict, key: int) -> dict[int, np.ndarray]:
    """World matrices of every node at animation key ``key`` (column vectors)."""
    parent = {c: i for i, n in enumerate(gltf.nodes) for c in (n.children or [])}
    out: dict[int, np.ndarray] = {}

    def local(i):
        n = gltf.nodes[i]
        t = np.array(
            values.get((i, "translation"), [n.translation or [0, 0, 0]])[
                min(key, len(values.get((i, "translation"), [0])) - 1)
            ],
            dtype=float,
        )
        q = np.array(
            values.get((i, "rotation"), [n.rotation or [0, 0, 0, 1]])[
                min(key, len(values.get((i, "rotation"), [0])) - 1)
            ],
            dtype=float,
        )
        x, y, z, w = q / np.linalg.norm(q)
        m = np.eye(4)
        m[:3, :3] = [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
        m[:3, 3] = t
        return m

    def world(i):
        if i not in out:
            out[i] = local(i) if i not in parent else world(parent[i]) @ local(i)
        return out[i]

    for i in range(len(gltf.nodes)):
        world(i)
    return out


def _animation(gltf: pygltflib.GLTF2):
    """Sampler inputs and {(node, path): outputs (K, n)} of the only animation."""
    blob = gltf.binary_blob()

    def read(acc_index):
        acc = gltf.accessors[acc_index]
        view = gltf.bufferViews[acc.bufferView]
        n = {"SCALAR": 1, "VEC3": 3, "VEC4": 4}[acc.type]
        start = (view.byteOffset or 0) + (acc.byteOffset or 0)
        return np.frombuffer(blob, np.float32, acc.count * n, start).reshape(acc.count, n)

    (anim,) = gltf.animations
    inputs = {s.input for s in anim.samplers}
    values = {
        (c.target.node, c.target.path): read(anim.samplers[c.sampler].output) for c in anim.channels
    }
    return [read(i)[:, 0] for i in inputs], values, anim


def test_gltf_loads_back_with_joints_and_one_key_per_frame(scene, glb):
    gltf = pygltflib.GLTF2().load(str(glb))
    names = [n.name for n in gltf.nodes]
    limbs = list(scene.figure.names)
    for actor in ("ann", "bob"):
        joints = [f"{actor}-{l}" for l in limbs]
        assert set(joints) <= set(names)
        (skin,) = [s for s in gltf.skins if s.name == actor]
        assert [names[j] for j in skin.joints] == joints
        # the node hierarchy is the limb tree
        for limb in scene.figure.limbs:
            if limb.parent >= 0:
                p = names.index(f"{actor}-{limbs[limb.parent]}")
                assert names.index(f"{actor}-{limb.name}") in gltf.nodes[p].children
    inputs, values, anim = _animation(gltf)
    F = len(scene.states)
    assert len(inputs) == 1 and len(inputs[0]) == F
    assert all(gltf.accessors[s.input].count == F for s in anim.samplers)
    np.testing.assert_allclose(inputs[0], np.arange(F) / 25, atol=1e-6)
    first, last = scene.states[0].frame, scene.states[-1].frame
    assert gltf.asset.extras == {
        "fps": 25,
        "frame_start": first,
        "frame_end": last,
        "frame_count": F,
    }
    acc = gltf.accessors[anim.samplers[0].input]
    assert acc.min == [0.0] and acc.max[0] == pytest.approx((F - 1) / 25)
    for (_node, path), v in values.items():
        if path == "rotation":
            np.testing.assert_allclose(np.linalg.norm(v, axis=1), 1.0, atol=1e-6)
    # the joints' animation reproduces the pose track (float32: within 1e-4 m)
    world = scene.track["actor/bob/world"]
    for key in (0, F // 3, F - 1):
        nodes = _node_world(gltf, values, key)
        for i, limb in enumerate(limbs):
            m = nodes[names.index(f"bob-{limb}")]
            np.testing.assert_allclose(m[:3, 3], world[key, i, :3, 3], atol=1e-4)
            np.testing.assert_allclose(m[:3, :3], world[key, i, :3, :3], atol=1e-4)


def test_gltf_carried_glass_follows_the_hand(scene, glb):
    gltf = pygltflib.GLTF2().load(str(glb))
    names = [n.name for n in gltf.nodes]
    _, values, _ = _animation(gltf)
    glass = names.index("glass")
    assert (glass, "translation") in values and (glass, "rotation") in values
    hand = names.index("bob-r_hand")
    track = scene.track["prop/glass/world"]
    F = len(scene.states)
    rel = []
    for key in range(0, F, 7):
        nodes = _node_world(gltf, values, key)
        np.testing.assert_allclose(nodes[glass][:3, 3], track[key, :3, 3], atol=1e-4)
        rel.append(np.linalg.inv(nodes[hand]) @ nodes[glass])
    np.testing.assert_allclose(np.array(rel), np.broadcast_to(rel[0], (len(rel), 4, 4)), atol=1e-4)
    assert np.linalg.norm(track[-1, :3, 3] - track[0, :3, 3]) > 3.0  # it was carried away
    # the counter stands still: no channel, a fixed node transform
    counter = names.index("counter")
    assert (counter, "translation") not in values
    assert gltf.nodes[counter].translation == pytest.approx([3.5, 0.0, -1.2])


# -- things that come and go ------------------------------------------------------------------
# Who exists when: (name, kind, first frame, last frame). The frames are chosen where the
# nearest float32 of n / 25 s lies above n / 25 (5, 9, 10, 15, 23, 27, 33, 34 are), which is
# where a key stored to the nearest float32 is found one frame late.
COMINGS = [
    ("ann", "actor", 5, 14),
    ("bob the 2nd", "actor", 9, 33),
    ("glass.1", "prop", 10, 22),
    ("cy", "actor", 27, 39),
]
COMINGS_FRAMES = 40


@pytest.fixture(scope="module")
def comings(scene):
    w = default_world(25, {"human": scene.figure})
    w.decor.add_area("bar:left", (2.0, -3.0, 5.0, -1.0), (0.9, 0.6, 0.3))
    states = []
    for f in range(COMINGS_FRAMES):
        for name, kind, first, last in COMINGS:
            if f == first and kind == "actor":
                w.create_actor(name, position=(first / 10, 0.0))
            elif f == first:
                w.cast.create_prop(name, "glass", (0.07, 0.12, 0.07), (0.4, 0.7, 0.9), (1, 1))
            elif f == last + 1 and kind == "actor":
                w.destroy_actor(name)
            elif f == last + 1:
                w.cast.destroy_prop(name)
        states.append(w.step())
    return states


@pytest.fixture(scope="module")
def comings_glb(scene, comings, tmp_path_factory):
    path = tmp_path_factory.mktemp("comings") / "comings.glb"
    return write_glb(path, comings, {"human": scene.figure})


def _three_sanitized(name: str) -> str:
    """three.js's PropertyBinding.sanitizeNodeName: blanks to _, then [ ] . : / dropped."""
    return re.sub(r"[\[\].:/]", "", re.sub(r"\s", "_", name))


def _step_sample(times: np.ndarray, values: np.ndarray, t) -> np.ndarray:
    """A STEP sampler at time t (glTF 2.0: the key with the largest time not above t)."""
    k = np.searchsorted(times, t, side="right") - 1
    return values[max(int(k), 0)]


def test_gltf_visibility_flips_exactly_on_the_first_and_last_frame(comings, comings_glb):
    assert all(float(np.float32(n / 25)) > n / 25 for _, _, a, b in COMINGS for n in (a, b + 1))
    gltf = pygltflib.GLTF2().load(str(comings_glb))
    (times,), values, anim = _animation(gltf)
    by_name = {json.dumps(n.extras, sort_keys=True): i for i, n in enumerate(gltf.nodes)}
    frames = [s.frame for s in comings]
    assert frames == list(range(COMINGS_FRAMES))
    for name, kind, first, last in COMINGS:
        node = by_name[json.dumps({kind: name})]
        (sampler,) = [
            anim.samplers[c.sampler]
            for c in anim.channels
            if c.target.node == node and c.target.path == "scale"
        ]
        assert sampler.interpolation == "STEP"
        scale = values[(node, "scale")]
        for f in range(COMINGS_FRAMES):
            exists = first <= f <= last
            assert (name in comings[f].actors or name in comings[f].props) == exists
            # what a player computes: f / fps in float64 (three.js) or in float32
            for t in (f / 25, np.float32(f) / np.float32(25)):
                got = _step_sample(times, scale, t)
                assert got.tolist() == ([1.0] * 3 if exists else [0.0] * 3), (name, f, t)


def test_gltf_node_names_survive_three_js_and_keep_the_exact_names(comings, comings_glb):
    gltf = pygltflib.GLTF2().load(str(comings_glb))
    names = [n.name for n in gltf.nodes]
    assert len(set(names)) == len(names)
    assert all(_three_sanitized(n) == n for n in names)
    by_name = {n.name: n for n in gltf.nodes}
    assert by_name["bob_the_2nd"].extras == {"actor": "bob the 2nd"}
    assert by_name["bob_the_2nd-r_foot"].extras == {"actor": "bob the 2nd", "limb": "r_foot"}
    assert by_name["mesh-bob_the_2nd"].extras == {"actor": "bob the 2nd", "part": "mesh"}
    assert by_name["glass_1"].extras == {"prop": "glass.1"}
    assert by_name["area-bar_left"].extras == {"area": "bar:left"}
    assert gltf.asset.extras == {
        "fps": 25,
        "frame_start": 0,
        "frame_end": COMINGS_FRAMES - 1,
        "frame_count": COMINGS_FRAMES,
    }


def test_gltf_names_that_collide_once_sanitized_are_made_unique(scene, tmp_path):
    w = default_world(25, {"human": scene.figure})
    w.create_actor("a.b")
    w.cast.create_prop("a b", "box", (0.5, 0.5, 0.5), (0.5, 0.5, 0.5), (2, 0))
    w.cast.create_prop("a:b", "box", (0.5, 0.5, 0.5), (0.5, 0.5, 0.5), (3, 0))
    path = write_glb(tmp_path / "c.glb", list(w.run(2)), {"human": scene.figure})
    nodes = pygltflib.GLTF2().load(str(path)).nodes
    got = {n.name: n.extras for n in nodes if n.name.startswith("a_b") and "-" not in n.name[3:]}
    assert got == {"a_b": {"actor": "a.b"}}
    named = {n.name: n.extras for n in nodes}
    assert named["a_b-2"] == {"prop": "a b"} and named["a_b-3"] == {"prop": "a:b"}


def test_bvh_sidecar_says_at_which_scene_frame_each_actor_appears(scene, comings, tmp_path):
    paths = write_bvh_dir(tmp_path / "bvh", comings, {"human": scene.figure})
    assert sorted(p.name for p in tmp_path.joinpath("bvh").iterdir()) == sorted(
        [f"{n}.bvh" for n, kind, *_ in COMINGS if kind == "actor"]
        + [f"{n}.bvh.json" for n, kind, *_ in COMINGS if kind == "actor"]
    )
    assert len(paths) == 3
    for name, kind, first, last in COMINGS:
        if kind != "actor":
            continue
        take = json.loads((tmp_path / "bvh" / f"{name}.bvh.json").read_text())
        mocap = Bvh((tmp_path / "bvh" / f"{name}.bvh").read_text())
        assert take == {
            "actor": name,
            "figure": "human",
            "fps": 25,
            "first_frame": first,
            "last_frame": last,
            "frames": last - first + 1,
            "units": "cm",
        }
        assert mocap.nframes == take["frames"] == len(mocap.frames)
        # BVH frame 0 is the actor's first scene frame: the root where it was created
        root = np.array(mocap.frames_joint_channels("body", ["Xposition", "Zposition"])[0])
        np.testing.assert_allclose(root / 100, [first / 10, 0.0], atol=1e-6)


def test_gltf_loads_in_trimesh(glb):
    trimesh = pytest.importorskip("trimesh")
    loaded = trimesh.load(str(glb))
    assert len(loaded.geometry) >= 2 + 3 + 1  # two actors, three props, the floor


# -- pictures ----------------------------------------------------------------------------------
def _image(path: Path) -> np.ndarray:
    with Image.open(path) as im:
        return np.asarray(im.convert("RGB"))


def _colours(image: np.ndarray) -> int:
    """Distinct colours in coarse bins (antialiasing alone does not make many)."""
    return len(np.unique(image.reshape(-1, 3) // 16, axis=0))


@pytest.mark.parametrize("size", [(900, 700), (641, 357)])
def test_plan_map_png_has_the_size_asked_and_content(scene, tmp_path, size):
    path = write_plan_map(
        tmp_path / "map.png", scene.states, size_px=size, planned_paths=scene.planned
    )
    image = _image(path)
    assert image.shape[:2] == (size[1], size[0])
    assert _colours(image) >= 12
    assert not list(tmp_path.glob(".*partial"))


def test_plan_map_svg_states_its_pixel_size(scene, tmp_path):
    path = write_plan_map(tmp_path / "map.svg", scene.states, size_px=(800, 600))
    head = path.read_text()[:2000]
    assert re.search(r'<svg[^>]*width="800px" height="600px"', head)
    assert path.read_text().count("<path") > 50


def test_svg_figures_are_the_same_bytes_each_time(scene, tmp_path):
    # matplotlib salts its clip-path ids with a fresh uuid4 per save unless svg.hashsalt is set
    dofs = ["r_arm.X", "l_femur.Z"]
    a = write_curves(tmp_path / "a.svg", scene.states, "ann", dofs).read_bytes()
    b = write_curves(tmp_path / "b.svg", scene.states, "ann", dofs).read_bytes()
    assert b'clip-path="url(#' in a
    assert a == b
    m1 = write_plan_map(tmp_path / "m1.svg", scene.states).read_bytes()
    m2 = write_plan_map(tmp_path / "m2.svg", scene.states).read_bytes()
    assert m1 == m2


def test_plan_map_rejects_unknown_planned_actor_and_suffix(scene, tmp_path):
    with pytest.raises(ValueError, match="zed"):
        write_plan_map(tmp_path / "m.png", scene.states, planned_paths={"zed": [(0, 0)]})
    with pytest.raises(ValueError, match=".jpg"):
        write_plan_map(tmp_path / "m.jpg", scene.states)


def test_curves_png_has_the_size_asked_and_content(scene, tmp_path):
    path = write_curves(
        tmp_path / "c.png",
        scene.states,
        "ann",
        ["r_arm.X", "r_biceps.Z", "l_femur.Z", "head.Y", "torso.Z"],
        spans=scene.spans,
        size_px=(800, 400),
    )
    image = _image(path)
    assert image.shape[:2] == (400, 800)
    assert _colours(image) >= 12


def test_curves_name_a_bad_dof(scene, tmp_path):
    with pytest.raises(ValueError, match="did you mean r_arm"):
        write_curves(tmp_path / "c.png", scene.states, "ann", ["r_armm.X"])
    with pytest.raises(ValueError, match="limb.axis"):
        write_curves(tmp_path / "c.png", scene.states, "ann", ["r_arm.W"])
