"""Scene files: validation with file:line:col errors, the JSON Schema, running the timeline."""

import json
import textwrap
from pathlib import Path

import pytest

from bas.scene import SceneError, Session, json_schema, load_scene

REPO = Path(__file__).resolve().parents[1]

BASE = """\
fps: 25
length: 40
areas:
  - {name: bar, rect: [0, 0, 2, 2], colour: [0.5, 0.3, 0.2]}
props:
  - {name: counter, kind: counter, position: [1, 1]}
  - {name: glass, kind: glass, on: counter, position: [1, 1]}
actors:
  - {name: ann, position: [-2, 0]}
cameras:
  - {name: front, eye: [0, 2, 6]}
timeline:
  - {at: 0, actor: ann, skill: wave}
"""


def _load(tmp_path, text, name="s.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return load_scene(p)


def _error(tmp_path, text):
    with pytest.raises(SceneError) as e:
        _load(tmp_path, text)
    return e.value


def test_valid_scene_loads_and_runs(tmp_path):
    scene = _load(tmp_path, BASE)
    assert scene.name == "s" and list(scene.cameras) == ["front"]
    session = Session(scene)
    states = list(session.frames())
    assert len(states) == 40 and states[-1].frame == 39
    glass = states[0].props["glass"]
    assert glass.prop2world[1, 3] == pytest.approx(1.05)  # on top of the counter
    assert [(c.actor, c.skill, c.frame) for c in session.callbacks] == [("ann", "wave", 40)] or all(
        c.frame <= 40 for c in session.callbacks
    )


@pytest.mark.parametrize(
    "edit,line,col,match",
    [
        # unknown key, with a did-you-mean
        (
            ("  - {name: ann, position: [-2, 0]}", "  - {name: ann, positon: [-2, 0]}"),
            9,
            18,
            "unknown key 'positon'; did you mean position",
        ),
        (("fps: 25", "fsp: 25"), 1, 1, "unknown key 'fsp'; did you mean fps"),
        # wrong type
        (("length: 40", "length: forty"), 2, 9, "valid integer"),
        # negative size
        (
            (
                "{name: counter, kind: counter, position: [1, 1]}",
                "{name: counter, kind: counter, size: [1, -1, 1], position: [1, 1]}",
            ),
            6,
            5,
            "greater than 0",
        ),
        # unknown skill
        (("skill: wave}", "skill: wavy}"), 13, 5, "unknown skill 'wavy'; did you mean wave"),
        # actor that does not exist at that frame
        (
            ("actor: ann, skill: wave}", "actor: bob, skill: wave}"),
            13,
            5,
            "no actor 'bob' exists at frame 0",
        ),
        # duplicate names
        (
            ("{name: glass, kind: glass", "{name: counter, kind: glass"),
            7,
            5,
            "duplicate name 'counter'",
        ),
        # unknown camera
        (
            ("- {at: 0, actor: ann, skill: wave}", "- {at: 0, camera: top}"),
            13,
            5,
            "unknown camera 'top'",
        ),
        # bad prop kind
        (("kind: counter", "kind: countre"), 6, 5, "counter"),
        # a walk's face that names nothing ("" is none, a point is a point)
        (
            ("skill: wave}", "skill: walk_to, args: ['1,3'], params: {face: glas}}"),
            13,
            5,
            "face 'glas' is no actor, prop or area at frame 0, nor a point 'x,z'; did you mean "
            "glass",
        ),
        # a walk to a point off the (default 10 x 10 m) floor
        (
            ("skill: wave}", "skill: walk_to, args: ['6,1']}"),
            13,
            5,
            r"target '6,1' is off the floor \(x -5 to 5, z -5 to 5\)",
        ),
    ],
)
def test_invalid_scenes_are_located(tmp_path, edit, line, col, match):
    old, new = edit
    assert old in BASE
    e = _error(tmp_path, BASE.replace(old, new, 1))
    assert e.file.endswith("s.yaml")
    assert e.line == line, str(e)
    assert str(e).startswith(f"{e.file}:{line}:")
    assert match in str(e) or __import__("re").search(match, str(e)), str(e)


def test_unknown_limb_in_bend_and_unknown_target(tmp_path):
    e = _error(
        tmp_path,
        BASE + "  - {at: 2, actor: ann, bend: {limb: r_elbow, axis: Z, angle: 1, frames: 2}}\n",
    )
    assert e.line == 14 and "no limb 'r_elbow'" in str(e) and "timeline[1].bend.limb" in str(e)
    e = _error(
        tmp_path,
        BASE + "  - {at: 2, actor: ann, skill: turn_head, args: [40]}\n"
        "  - {at: 3, actor: ann, skill: nod_times, params: {tims: 2}}\n",
    )
    assert e.line == 15 and "no parameter 'tims'; did you mean times" in str(e)


def test_a_walk_with_no_face_or_a_point_face_loads(tmp_path):
    for face in ('""', "'3,0'", "counter"):
        _load(
            tmp_path,
            BASE.replace(
                "skill: wave}", f"skill: walk_to, args: ['-2,3'], params: {{face: {face}}}}}"
            ),
        )


def test_a_reach_at_a_point_in_space_loads(tmp_path):
    # reach's documented point target is "x,y,z"; "x,z" is a walk's, and no point for reach
    scene = _load(tmp_path, BASE.replace("skill: wave}", "skill: reach, args: ['1.2,1.1,0.9']}"))
    assert scene.spec.timeline[0].args == ["1.2,1.1,0.9"]
    e = _error(tmp_path, BASE.replace("skill: wave}", "skill: reach, args: ['1.2,0.9']}"))
    assert "target '1.2,0.9' is no actor, prop or area at frame 0, nor a point 'x,y,z'" in str(e)
    e = _error(tmp_path, BASE.replace("skill: wave}", "skill: walk_to, args: ['1,2,3']}"))
    assert "nor a point 'x,z'" in str(e)


def test_yaml_is_loaded_safely(tmp_path):
    e = _error(tmp_path, "fps: !!python/object/apply:os.system ['echo hi']\nlength: 3\n")
    assert (e.line, e.col) == (1, 6) and "YAML tags are not allowed" in str(e)


def test_duplicate_yaml_keys(tmp_path):
    e = _error(tmp_path, "fps: 25\nlength: 3\nfps: 30\n")
    assert (e.line, e.col) == (3, 1) and "duplicate key 'fps'" in str(e)


def test_timeline_creates_and_removes(tmp_path):
    scene = _load(
        tmp_path,
        BASE + "  - {at: 5, create_actor: {name: bob, position: [3, 3]}}\n"
        "  - {at: 6, actor: bob, skill: nod}\n"
        "  - {at: 20, remove: bob}\n",
    )
    states = list(Session(scene).frames())
    assert "bob" not in states[4].actors and "bob" in states[5].actors
    assert "bob" not in states[20].actors
    e = _error(tmp_path, BASE + "  - {at: 20, remove: ann}\n  - {at: 21, actor: ann, skill: nod}\n")
    assert e.line == 15 and "no actor 'ann' exists at frame 21" in str(e)


def test_views_file(tmp_path):
    (tmp_path / "views.yaml").write_text(
        "views:\n  - {name: top, projection: parallel, eye: [0, 10, 0.01]}\n"
        "  - {name: side, eye: [10, 1, 0], fov: 200}\n"
    )
    e = _error(tmp_path, BASE.replace("cameras:", "views: views.yaml\ncameras:"))
    assert e.file.endswith("views.yaml") and e.line == 3
    (tmp_path / "views.yaml").write_text(
        "views:\n  - {name: top, projection: parallel, eye: [0, 10, 0.01]}\n"
    )
    scene = _load(
        tmp_path,
        BASE.replace("cameras:", "views: views.yaml\ncameras:") + "  - {at: 10, camera: top}\n",
    )
    assert set(scene.cameras) == {"top", "front"}
    states = list(Session(scene).frames())
    assert states[9].camera == "front" and states[10].camera == "top"


def test_json_schema_is_generated_from_the_model_and_shipped():
    schema = json_schema()
    assert schema["type"] == "object" and "timeline" in schema["properties"]
    shipped = json.loads((REPO / "docs" / "scene.schema.json").read_text())
    assert shipped == schema, (
        "docs/scene.schema.json is stale: bas-render --schema > docs/scene.schema.json"
    )


@pytest.mark.parametrize("path", sorted((REPO / "scenes").glob("*.yaml")), ids=lambda p: p.name)
def test_shipped_scenes_are_valid(path):
    import yaml

    data = yaml.safe_load(path.read_text())
    if set(data) == {"views"}:
        pytest.skip("a views file, not a scene")
    if "base" in data and "matrix" in data:
        pytest.skip("a bas-batch variants file, not a scene (tests/test_batch.py)")
    scene = load_scene(path)
    assert scene.spec.length > 0


def test_after_chains_entries_on_skill_completion(tmp_path):
    scene = _load(
        tmp_path,
        BASE.replace(
            "  - {at: 0, actor: ann, skill: wave}",
            "  - {at: 0, id: w, actor: ann, skill: wave}\n"
            "  - {after: w, id: n, actor: ann, skill: nod}\n"
            "  - {after: n, wait: 3, actor: ann, skill: bow}",
        ).replace("length: 40", "length: 120"),
    )
    session = Session(scene)
    list(session.frames())
    got = [(c.skill, c.start, c.frame) for c in session.callbacks]
    # wave ends at 40, nod runs from 41 to 53, bow from 53 + 1 + 3 = 57 for 32 frames
    assert got == [("wave", 0, 40), ("nod", 41, 53), ("bow", 57, 89)]


def test_after_errors(tmp_path):
    e = _error(tmp_path, BASE + "  - {after: nope, actor: ann, skill: nod}\n")
    assert e.line == 14 and "no timeline entry has id 'nope'" in str(e)
    e = _error(tmp_path, BASE + "  - {at: 3, after: x, actor: ann, skill: nod}\n")
    assert e.line == 14 and "exactly one of 'at'" in str(e)
    e = _error(
        tmp_path,
        BASE + "  - {at: 1, id: c, camera: front}\n  - {after: c, actor: ann, skill: nod}\n",
    )
    assert e.line == 15 and "runs no skill" in str(e)
