"""tools/swing_batches.py: its probe counts what the walkers predict and leaves the library as
it found it."""

import importlib.util
import sys
from pathlib import Path

import pytest

from bas.skills.walking import _crowd, _fsm, _kinematics, _walker

_TOOLS = Path(__file__).resolve().parents[1] / "tools"


def _tool():
    sys.path.insert(0, str(_TOOLS))
    try:
        spec = importlib.util.spec_from_file_location("swing_batches", _TOOLS / "swing_batches.py")
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
    finally:
        sys.path.remove(str(_TOOLS))
    return mod


def _patched():
    return (
        _walker._Walker.simulate,
        _kinematics._Kinematics.swing_track,
        _kinematics._Kinematics._compass_rel,
        _kinematics.plan_batch,
        _kinematics.plan_ball_turns,
        _fsm._WalkTo.decide,
        _crowd.Crowd._solve,
    )


@pytest.mark.parametrize("avoid", ["plan", "orca"])
def test_the_probe_counts_the_predictions_and_undoes_its_patches(avoid):
    sb = _tool()
    before = _patched()
    probe = sb.probe_run("circle_4", 40, avoid)
    assert _patched() == before
    asked = sum(c[3] for c in probe.calls)
    computed = sum(c[4] for c in probe.calls)
    # every decision predicts; the memo serves the swing made again (it was computed)
    assert probe.calls and 0 < computed < asked
    # each computed candidate goes through one pose-only batch at most (the shared memo may
    # hold it), and a batch computes at least one
    assert 0 < sum(k for *_, k in probe.pose_only) <= computed
    assert 0 < probe.batches <= sum(c[4] > 0 for c in probe.calls)
    assert probe.guess and 0 <= probe.covered <= computed
    lines = sb.report("circle_4", probe, {k: sb.np.ones(len(sb._SIZES)) for k in sb.KINDS})
    assert lines[0].startswith(f"circle_4 ({avoid}): decisions ")
