"""Fuzzing (issue 23): mutated scene text, generated scene data, mutated skill text and session
lines, each a located error (or an ``error`` reply) or a success; never a traceback, never
past the time and memory budget of tests/fuzzing.py. Seeded by the conftest profile
(derandomize); a bounded number of examples each, so the file runs in well under a minute.
``make bench`` runs the larger fixed-seed stream (bench/fuzz_bench.py)."""

import copy

import fuzzing
import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

MUTATIONS = st.lists(
    st.tuples(
        st.sampled_from(fuzzing.OPERATIONS),
        st.floats(0, 1),
        st.floats(0, 1),
        st.integers(0, len(fuzzing.TOKENS) - 1),
    ),
    min_size=1,
    max_size=3,
)
SCENES = fuzzing.shipped_scene_texts()
SKILLS = fuzzing.shipped_skill_texts()
FAST = settings(max_examples=120, suppress_health_check=[HealthCheck.function_scoped_fixture])


@pytest.fixture(scope="module")
def folder():
    f = fuzzing.SceneFolder()
    yield f
    f.close()


def _ok(outcome: fuzzing.Outcome, case) -> None:
    assert outcome.kind in ("ok", "located"), f"{case!r}\n{outcome.kind}: {outcome.detail}"


@FAST
@given(which=st.integers(0, len(SCENES) - 1), mutations=MUTATIONS)
def test_mutated_scene_text_is_checked_or_located(folder, which, mutations):
    name, text = SCENES[which]
    _ok(fuzzing.check_scene(folder, fuzzing.mutate(text, mutations)), (name, mutations))


def _paths(data, prefix=()):
    yield prefix
    if isinstance(data, dict):
        for k, v in data.items():
            yield from _paths(v, prefix + (k,))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            yield from _paths(v, prefix + (i,))


VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(-(10**25), 10**25)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12),
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=3)
    ),
    max_leaves=8,
)
BAR = yaml.safe_load((fuzzing.SCENES / "bar.yaml").read_text(encoding="utf-8"))
BAR_PATHS = [p for p in _paths(BAR) if p]


@FAST
@given(where=st.integers(0, len(BAR_PATHS) - 1), value=VALUES)
def test_generated_scene_data_is_checked_or_located(folder, where, value):
    data = copy.deepcopy(BAR)
    *head, last = BAR_PATHS[where]
    node = data
    for p in head:
        node = node[p]
    node[last] = value
    text = yaml.safe_dump(data, allow_unicode=True, sort_keys=False)
    _ok(fuzzing.check_scene(folder, text.encode("utf-8")), (BAR_PATHS[where], value))


@settings(max_examples=8, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(which=st.integers(0, len(SCENES) - 1), mutations=MUTATIONS)
def test_a_scene_that_passes_the_check_runs(folder, which, mutations):
    name, text = SCENES[which]
    _ok(fuzzing.run_scene(folder, fuzzing.mutate(text, mutations), 30), (name, mutations))


@FAST
@given(which=st.integers(0, len(SKILLS) - 1), mutations=MUTATIONS)
def test_mutated_skill_text_is_loaded_or_located(folder, which, mutations):
    name, text = SKILLS[which]
    _ok(fuzzing.load_skill(folder, fuzzing.mutate(text, mutations)), (name, mutations))


@settings(max_examples=25)
@given(mutations=MUTATIONS)
def test_mutated_session_lines_are_answered(mutations):
    lines = fuzzing.mutate_session(mutations)
    _ok(fuzzing.session_lines(lines), lines)


@settings(max_examples=60)
@given(lines=st.lists(st.text(max_size=40), max_size=6))
def test_any_session_line_is_answered(lines):
    script = ["init", "create actor ann", "create prop t table x=2"] + lines
    _ok(fuzzing.session_lines(script), script)


def test_the_harness_tells_a_traceback_and_a_located_error_apart():
    def bug():
        raise KeyError("x")

    def located():
        from bas.errors import LocatedError

        raise LocatedError("f.yaml", 3, 4, "bad")

    assert fuzzing._classify(bug).kind == "traceback"
    assert fuzzing._classify(located).kind == "located"
    assert fuzzing._classify(lambda: None).kind == "ok"


def test_the_harness_stops_a_memory_blow_up():
    def grow():
        return bytearray(2 * fuzzing.MEMORY_BUDGET)

    assert fuzzing._classify(grow).kind == "over_budget"
