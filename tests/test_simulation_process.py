"""The simulation in a forked process of its own (``RenderOptions(simulate_in_process=True)``,
:func:`bas.pipeline.simulated_in_process`): the same frames, notes and exports as simulating
in the render loop, errors raised in the render loop, the child ended when the render stops."""

from __future__ import annotations

import multiprocessing
from pathlib import Path

import numpy as np
import pytest

from bas.pipeline import (
    RenderOptions,
    can_fork,
    render_scene,
    simulated_ahead,
    simulated_in_process,
)
from bas.scene import Session, load_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"

pytestmark = pytest.mark.skipif(not can_fork(), reason="the system cannot fork")


def _children():
    return [p for p in multiprocessing.active_children() if p.name == "bas-simulation"]


def test_every_state_to_the_bit_and_the_sessions_record():
    scene = load_scene(SCENES / "bar.yaml")
    stop = 75  # past two runs of 32
    here = Session(scene)
    want = list(simulated_ahead(here.frames(stop), 32))
    there = Session(scene)
    got = list(simulated_in_process(there, stop, 32))
    assert [s.frame for s in got] == list(range(stop))
    for a, b in zip(want, got):
        assert a.actors.keys() == b.actors.keys() and a.props.keys() == b.props.keys()
        for name in a.actors:
            for field in ("limb2world", "tip", "angles", "widths"):
                x, y = getattr(a.actors[name], field), getattr(b.actors[name], field)
                assert x.tobytes() == y.tobytes()
            assert a.actors[name].running == b.actors[name].running
        for name in a.props:
            assert np.asarray(a.props[name].prop2world).tobytes() == (
                np.asarray(b.props[name].prop2world).tobytes()
            )
            assert a.props[name].held_by == b.props[name].held_by
    assert there.callbacks == here.callbacks and there.skipped == here.skipped
    assert not _children()


def test_an_error_in_the_simulation_is_raised_here_after_the_runs_before_it(monkeypatch):
    import bas.scene.session as session_module

    frames = session_module.Session.frames

    def failing(self, stop=None):
        for state in frames(self, stop):
            if state.frame == 40:
                raise ValueError("step 40 failed")
            yield state

    monkeypatch.setattr(session_module.Session, "frames", failing)  # the child forks with it
    scene = load_scene(SCENES / "greetings.yaml")
    given = []
    with pytest.raises(ValueError, match="step 40 failed") as caught:
        for state in simulated_in_process(Session(scene), 60, 16):
            given.append(state.frame)
    assert given == list(range(32))  # frames 32-39 were made, but their run did not finish
    assert any("in the simulation process" in note for note in caught.value.__notes__)
    assert not _children()


def test_stopping_early_ends_the_child():
    scene = load_scene(SCENES / "bar.yaml")
    frames = simulated_in_process(Session(scene), scene.spec.length, 8)
    assert next(frames).frame == 0
    frames.close()
    assert not _children()


@pytest.mark.parametrize("fmt", ["png", pytest.param("mp4", marks=pytest.mark.slow)])  # ffmpeg
def test_the_same_files_as_simulating_in_the_render_loop(tmp_path, fmt):
    scene = load_scene(SCENES / "bar.yaml")
    outs, notes = {}, {}
    for in_process in (False, True):
        out = tmp_path / f"{in_process}"
        result = render_scene(
            scene,
            RenderOptions(
                out=out,
                format=fmt,
                size=(96, 72),
                frames=slice(0, 70),  # past two runs of 32
                track=tmp_path / f"{in_process}.npz",
                curves=tmp_path / f"{in_process}.svg",
                simulate_in_process=in_process,
            ),
        )
        notes[in_process] = result.notes
        files = sorted(p for p in out.rglob("*") if p.is_file())
        outs[in_process] = [(p.relative_to(out), p.read_bytes()) for p in files]
        outs[in_process].append(("track", (tmp_path / f"{in_process}.npz").read_bytes()))
        outs[in_process].append(("curves", (tmp_path / f"{in_process}.svg").read_bytes()))
    assert len(outs[True]) == (72 if fmt == "png" else 3)
    assert outs[True] == outs[False] and notes[True] == notes[False]
    assert not _children()
