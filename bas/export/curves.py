"""DOF curves: chosen joint angles of one actor over the frames, with the running skills shaded.

The angles are the frame state's DOF angles (:attr:`ActorState.angles`, degrees, the values the
bends drive, before any fix correction), one line per ``"limb.axis"`` (``"r_biceps.Z"``). The
horizontal axis is the frame number (seconds along the top); each span ``(skill, start_frame,
end_frame)`` is a shaded band labelled with the skill's name, overlapping spans on separate
label rows. Frames where the actor does not exist are gaps.

PNG or SVG by the path's suffix, exactly ``size_px`` pixels, written atomically (matplotlib's
object API on an Agg canvas, no pyplot state; see :mod:`bas.export.planmap`).
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.transforms import blended_transform_factory

from bas.errors import did_you_mean
from bas.export.planmap import new_figure, save_figure
from bas.figure import AXES
from bas.state import FrameState

__all__ = ["write_curves", "spans_from_invocations"]

_INK = (0.2, 0.2, 0.22)
# Light, distinct fills for the skill bands (ColorBrewer Pastel1, a little lighter).
_SPAN_FILLS = (
    "#fbd5d0",
    "#cfe0ee",
    "#d6ecd2",
    "#e3d5ea",
    "#fde3c5",
    "#fdfdd0",
    "#e8dccf",
    "#fbe0ef",
)


def spans_from_invocations(invocations) -> list[tuple[str, int, int]]:
    """``(skill, start, end)`` spans from :class:`bas.simulate.Invocation` objects (those
    whose end frame is known)."""
    return [(i.skill, int(i.start), int(i.end)) for i in invocations if i.end is not None]


def _parse_dofs(dofs: Sequence[str], limbs: Sequence[str]) -> list[tuple[str, int, int]]:
    out = []
    for d in dofs:
        limb, sep, axis = str(d).rpartition(".")
        if not sep or axis.upper() not in AXES:
            raise ValueError(f"a DOF is written 'limb.axis' with axis X, Y or Z, got {d!r}")
        if limb not in limbs:
            hint = did_you_mean(limb, limbs)
            raise ValueError(f"{d!r}: the actor has no limb {limb!r}{hint}")
        out.append((f"{limb}.{axis.upper()}", list(limbs).index(limb), AXES.index(axis.upper())))
    return out


def write_curves(
    path: str | Path,
    states: Iterable[FrameState],
    actor: str,
    dofs: Sequence[str],
    spans: Sequence[tuple[str, int, int]] = (),
    size_px: tuple[int, int] = (900, 450),
    title: str | None = None,
) -> Path:
    """Plot DOF angles of ``actor`` over the frames to a PNG or SVG.

    Parameters
    ----------
    path : ``.png`` or ``.svg`` file to write (its folder is created)
    states : frame states in time order
    actor : str
    dofs : list of ``"limb.axis"`` (e.g. ``["r_arm.X", "r_biceps.Z"]``), at least one
    spans : list of ``(skill, start_frame, end_frame)``, shaded and labelled
    size_px : (width, height) in pixels, exactly
    title : str, optional (default: the actor's name)

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        No frame states, the actor in none, no DOF, a malformed DOF or unknown limb (with the
        nearest names), a span with end < start, a size below 64 x 64, an unknown suffix.
    """
    states = list(states)
    if not states:
        raise ValueError("write_curves needs at least one frame state")
    first = next((s.actors[actor] for s in states if actor in s.actors), None)
    if first is None:
        raise ValueError(f"actor {actor!r} is in none of the {len(states)} frame states")
    if not dofs:
        raise ValueError("write_curves needs at least one DOF ('limb.axis')")
    chosen = _parse_dofs(dofs, first.limbs)
    spans = [(str(n), int(a), int(b)) for n, a, b in spans]
    for n, a, b in spans:
        if b < a:
            raise ValueError(f"span {n!r} ends ({b}) before it starts ({a})")
    frames = np.array([s.frame for s in states], dtype=float)
    angles = np.full((len(states), len(chosen)), np.nan)
    for k, s in enumerate(states):
        a = s.actors.get(actor)
        if a is not None:
            angles[k] = [a.angles[li, ax] for _, li, ax in chosen]
    fps = states[0].fps

    fig = new_figure(size_px)
    ax = fig.add_subplot()
    # Skill bands: greedy rows so that overlapping spans get separate label lines.
    rows_end: list[int] = []
    band = blended_transform_factory(ax.transData, ax.transAxes)
    lo, hi = float(frames.min()), float(frames.max())
    if hi == lo:
        hi = lo + 1
    for k, (name, a, b) in enumerate(spans):
        row = next((r for r, e in enumerate(rows_end) if e <= a), len(rows_end))
        if row == len(rows_end):
            rows_end.append(b)
        else:
            rows_end[row] = b
        fill = _SPAN_FILLS[k % len(_SPAN_FILLS)]
        ax.axvspan(a, b, color=fill, alpha=0.75, lw=0, zorder=0)
        ax.axvline(a, color=(0.6, 0.6, 0.6), lw=0.6, zorder=0.5)
        # the label at the middle of the visible part of the span
        mid = (max(a, lo) + min(b, hi)) / 2 if b >= lo and a <= hi else (a + b) / 2
        ax.text(
            mid,
            0.985 - 0.06 * row,
            name,
            transform=band,
            ha="center",
            va="top",
            fontsize=8,
            color=_INK,
            clip_on=True,
            zorder=3,
            bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.6),
        )
    cmap = matplotlib.colormaps["tab10"]
    for j, (label, _, _) in enumerate(chosen):
        ax.plot(frames, angles[:, j], lw=1.8, color=cmap(j % 10), label=label, zorder=2)
    ax.axhline(0.0, color=(0.55, 0.55, 0.55), lw=0.8, zorder=1)
    ax.set_xlim(lo, hi)
    finite = angles[np.isfinite(angles)]
    amin, amax = (float(finite.min()), float(finite.max())) if finite.size else (-1.0, 1.0)
    pad = max(5.0, 0.08 * (amax - amin))
    # head room for the span labels
    top = amax + pad + (0.07 * len(rows_end)) * (amax - amin + 2 * pad)
    ax.set_ylim(amin - pad, top)
    ax.grid(True, axis="y", color=(0.88, 0.88, 0.88), lw=0.8, zorder=0)
    ax.set_xlabel("frame", fontsize=9, color=_INK)
    ax.set_ylabel("angle (degrees)", fontsize=9, color=_INK)
    ax.tick_params(labelsize=8, colors=_INK)
    for side in ("top", "right"):
        ax.spines[side].set_visible(False)
    sec = ax.secondary_xaxis("top", functions=(lambda f: f / fps, lambda t: t * fps))
    sec.set_xlabel("time (s)", fontsize=8, color=_INK)
    sec.tick_params(labelsize=7, colors=_INK)
    ax.set_title(
        title if title is not None else f"{actor}: DOF angles", fontsize=10, color=_INK, loc="left"
    )
    ax.legend(
        fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), frameon=False, borderaxespad=0.0
    )
    return save_figure(fig, path)
