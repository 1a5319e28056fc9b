"""The last swing predictions' plans, kept so that the swing a walker chose is made from the
frames its prediction planned (:func:`bas.skills.walking._phases.plan_swings`): the chosen
swing is one of the candidates predicted from the pose the walker stands in, and a batch plans
each row as it plans that swing alone, so only the trailing leg is left to solve."""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # _phases imports this module
    from bas.skills.walking._phases import HumanSwing

#: The last predictions' plans (``plan_batch`` without the trailing leg's solve), at most
#: ``_PREDICTED_POSES`` poses: ``(id(figure), stage, the pose's bytes) -> (figure, {swing's bits:
#: (batch, row)}, ho, ic)``, newest last. The swing a walker chose is one of the candidates
#: it predicted from the pose it stands in, so making it (``plan_swings``) takes the
#: predicted frames and solves only the trailing leg. A memo of a pure function (the key is
#: every input by value; the batch is kept read-only), not state.
_PREDICTED: dict = {}
_PREDICTED_POSES = 8


def _pose_key(figure, angles: np.ndarray, stage: int) -> tuple:
    a = np.ascontiguousarray(angles, dtype=float)
    return (id(figure), int(stage), a.shape, a.tobytes())


def _swing_key(sw: HumanSwing) -> tuple:
    """A swing by the bits of its numbers (0.0 and -0.0 apart, which ``==`` takes as one)."""
    return (sw.side, float(sw.forward).hex(), float(sw.turn).hex())


def remember(figure, angles, swings, stage, a, ho, ic) -> None:
    """Keep the predicted plans ``a`` (K, N + 1, L, 3) of ``swings`` from pose ``angles``."""
    key = _pose_key(figure, angles, stage)
    got = _PREDICTED.pop(key, None)
    if got is None or got[0] is not figure:
        got = (figure, {}, ho, ic)
    a.flags.writeable = False  # the rows are handed out again: nobody may change them
    got[1].update((_swing_key(sw), (a, k)) for k, sw in enumerate(swings))
    _PREDICTED[key] = got  # newest last
    while len(_PREDICTED) > _PREDICTED_POSES:
        del _PREDICTED[next(iter(_PREDICTED))]


def predicted(figure, angles, swings, stage) -> tuple:
    """The predicted plans of ``swings`` from pose ``angles``, copied (K, N + 1, L, 3), with
    ``ho, ic``; ``(None, None, None)`` unless every one of them was predicted."""
    got = _PREDICTED.get(_pose_key(figure, angles, stage))
    keys = [_swing_key(sw) for sw in swings]
    if got is None or got[0] is not figure or any(k not in got[1] for k in keys):
        return None, None, None
    rows = [got[1][k] for k in keys]
    return np.stack([b[k] for b, k in rows]), got[2], got[3]
