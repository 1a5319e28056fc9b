"""The simulation on a thread of its own, ahead of the drawing (bas.pipeline.simulated_on_thread):
every state in order, errors raised where the synchronous runs raise them, the thread gone when
the consumer stops, and the same bytes written as with the simulation in the render loop."""

from __future__ import annotations

import itertools
import threading
from pathlib import Path

import pytest

from bas.pipeline import RenderOptions, render_scene, simulated_ahead, simulated_on_thread
from bas.scene import load_scene

SCENES = Path(__file__).resolve().parents[1] / "scenes"


def _steps(n, made, fail_at=None):
    for i in range(n):
        if i == fail_at:
            raise RuntimeError(f"step {i} failed")
        made.append(i)
        yield i


def _simulation_threads():
    return [t for t in threading.enumerate() if t.name == "bas-simulation"]


@pytest.mark.parametrize("n, runs_ahead", [(1, 1), (3, 2), (4, 1), (50, 3)])
def test_every_state_in_order(n, runs_ahead):
    made = []
    assert list(simulated_on_thread(_steps(23, made), n, runs_ahead)) == list(range(23))
    assert made == list(range(23))
    assert not _simulation_threads()


def test_an_error_is_raised_after_the_runs_before_it_as_in_the_loop():
    for source in (simulated_ahead, simulated_on_thread):
        given = []
        with pytest.raises(RuntimeError, match="step 4 failed") as info:
            for i in source(_steps(9, [], fail_at=4), 3):
                given.append(i)
        assert given == [0, 1, 2], source.__name__  # frame 3 was made, its run did not finish
        assert info.traceback[-1].name == "_steps"  # the simulation's own traceback
    assert not _simulation_threads()


def test_stopping_early_stops_the_thread_within_its_runs_ahead():
    made = []
    frames = simulated_on_thread(_steps(10**9, made), 5, runs_ahead=2)
    assert list(itertools.islice(frames, 7)) == list(range(7))
    frames.close()
    assert not _simulation_threads()
    # the run being given, the runs queued and the one being put when it stopped
    assert len(made) <= 5 * (1 + 2 + 1)


def test_an_error_in_the_drawing_stops_the_simulation(tmp_path, monkeypatch):
    import bas.render._pyrender as rp

    def broken(self, *args, **kwargs):
        raise RuntimeError("drawing failed")

    monkeypatch.setattr(rp.Renderer, "render", broken)
    scene = load_scene(SCENES / "greetings.yaml")
    with pytest.raises(RuntimeError, match="drawing failed"):
        render_scene(scene, RenderOptions(out=tmp_path / "o", size=(64, 48)))
    assert not _simulation_threads()
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("fmt", ["png", pytest.param("mp4", marks=pytest.mark.slow)])  # ffmpeg
def test_the_same_bytes_as_simulating_in_the_render_loop(tmp_path, fmt):
    scene = load_scene(SCENES / "greetings.yaml")
    outs = {}
    for on_thread in (False, True):
        out = tmp_path / f"{on_thread}"
        render_scene(
            scene,
            RenderOptions(
                out=out,
                format=fmt,
                size=(160, 120),
                frames=slice(0, 70),  # past two runs of 32
                track=tmp_path / f"{on_thread}.npz",
                simulate_on_thread=on_thread,
            ),
        )
        files = sorted(p for p in out.rglob("*") if p.is_file())
        outs[on_thread] = [(p.relative_to(out), p.read_bytes()) for p in files]
        outs[on_thread].append(("track", (tmp_path / f"{on_thread}.npz").read_bytes()))
    assert len(outs[True]) == (71 if fmt == "png" else 2)
    assert outs[True] == outs[False]
