"""The plan map: a top-down drawing of the floor, its areas, the props and where actors went.

Orientation (docs/exports.md): the drawing looks straight down the world's -Y axis, so that x
runs to the right and **z runs downwards** on the page, like the floor seen from above in bas's
right-handed, Y-up world (a figure facing +x turns left, towards -z, upwards on the page). Equal
aspect: a metre is as long along x as along z. Lengths in metres.

What is drawn:

* areas: filled rectangles in their colour, named;
* props: their footprint (``size`` x and z, turned by ``prop2world``) in their colour, with the
  bounding shape path planning uses dashed around it (``shape`` "circle": radius
  ``hypot(size_x, size_z) / 2``; "rect": the footprint itself); a prop that moves (a carried
  glass) gets a dotted trail and its last footprint;
* each actor: the trajectory of the floor point (x, z) of its root (``limb2world[root]``) over
  the frames, a dot every second (``fps`` frames from the first), its bounding circle at the
  start (open) and the end (filled, with a tick in the facing direction), labelled with its
  name; the planned waypoints, when given, dashed with numbered crosses.

An actor's colour is its :attr:`ActorState.colour` darkened until it reads on a light floor;
actors with a grey colour (no hue) get a colour of matplotlib's ``tab10`` cycle instead.

The drawing uses matplotlib's object API with the Agg canvas (no pyplot state) and is written
atomically, PNG or SVG by the path's suffix, exactly ``size_px`` pixels (an SVG's ``width`` and
``height`` are set in pixels, its drawing scaled to them).
"""

from __future__ import annotations

import io
import re
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Circle, Polygon, Rectangle

from bas.outfile import write_bytes_atomic
from bas.state import FrameState

__all__ = ["write_plan_map", "new_figure", "save_figure", "actor_colours", "FORMATS"]

FORMATS = (".png", ".svg")
_DPI = 100
_FLOOR = (0.965, 0.962, 0.955)
_INK = (0.2, 0.2, 0.22)


# -- shared with bas.export.curves ---------------------------------------------------------
def new_figure(size_px: tuple[int, int]) -> Figure:
    """A matplotlib figure of exactly ``size_px`` (width, height) pixels on an Agg canvas.

    Raises
    ------
    ValueError
        A size below 64 x 64 pixels.
    """
    w, h = (int(v) for v in size_px)
    if w < 64 or h < 64:
        raise ValueError(f"size_px must be at least (64, 64) pixels, got {tuple(size_px)}")
    fig = Figure(figsize=(w / _DPI, h / _DPI), dpi=_DPI, layout="constrained", facecolor="white")
    FigureCanvasAgg(fig)
    return fig


def save_figure(fig: Figure, path: str | Path) -> Path:
    """Write ``fig`` as PNG or SVG (by suffix) atomically, at the figure's pixel size.

    Raises
    ------
    ValueError
        A suffix other than ``.png`` or ``.svg``.
    """
    path = Path(path)
    suffix = path.suffix.lower()
    if suffix not in FORMATS:
        raise ValueError(
            f"{path}: the suffix must be one of {', '.join(FORMATS)}, got {path.suffix or 'none'!r}"
        )
    buf = io.BytesIO()
    w, h = (int(round(v * _DPI)) for v in fig.get_size_inches())
    if suffix == ".png":
        fig.savefig(buf, format="png", dpi=_DPI)
        data = buf.getvalue()
    else:
        # matplotlib names clip paths and hatches with ids salted by a fresh uuid4 unless
        # ``svg.hashsalt`` is set: a fixed salt makes the same figure the same bytes.
        with matplotlib.rc_context({"svg.hashsalt": "bas"}):
            fig.savefig(buf, format="svg", dpi=_DPI, metadata={"Date": None})
        text = buf.getvalue().decode("utf-8")
        # matplotlib writes the size in points (72 per inch); state it in pixels instead, the
        # viewBox scales the drawing.
        text = re.sub(
            r'(<svg[^>]*?)width="[^"]+" height="[^"]+"',
            rf'\1width="{w}px" height="{h}px"',
            text,
            count=1,
        )
        data = text.encode("utf-8")
    write_bytes_atomic(path, data)
    return path


def _legible(colour, index: int) -> tuple[float, float, float]:
    c = np.clip(np.asarray(to_rgb(tuple(colour))), 0.0, 1.0)
    if c.max() - c.min() < 0.12:  # grey: no hue to tell actors apart
        c = np.asarray(matplotlib.colormaps["tab10"](index % 10)[:3])
    lum = float(c @ (0.299, 0.587, 0.114))
    if lum > 0.55:
        c = c * (0.55 / lum)
    return tuple(float(v) for v in c)


def actor_colours(states: Sequence[FrameState]) -> dict[str, tuple[float, float, float]]:
    """A legible line colour per actor, in order of first appearance (see the module doc)."""
    out: dict[str, tuple[float, float, float]] = {}
    for s in states:
        for name, a in s.actors.items():
            if name not in out:
                out[name] = _legible(a.colour, len(out))
    return out


def _darker(colour, f: float = 0.6):
    return tuple(float(v) * f for v in to_rgb(tuple(colour)))


# -- the plan map ----------------------------------------------------------------------------
def _footprint(size, prop2world) -> np.ndarray:
    sx, _, sz = size
    corners = np.array(
        [
            [-sx / 2, 0, -sz / 2, 1],
            [sx / 2, 0, -sz / 2, 1],
            [sx / 2, 0, sz / 2, 1],
            [-sx / 2, 0, sz / 2, 1],
        ]
    )
    w = corners @ np.asarray(prop2world).T
    return w[:, [0, 2]]


def write_plan_map(
    path: str | Path,
    states: Iterable[FrameState],
    size_px: tuple[int, int] = (900, 700),
    planned_paths: Mapping[str, Sequence[tuple[float, float]]] | None = None,
    title: str | None = None,
) -> Path:
    """Draw the plan map of ``states`` (see the module docstring) to a PNG or SVG.

    Parameters
    ----------
    path : ``.png`` or ``.svg`` file to write (its folder is created)
    states : frame states in time order
    size_px : (width, height) of the image in pixels, exactly
    planned_paths : mapping of actor name -> waypoints [(x, z), ...] in metres, optional
    title : str, optional (default: the frames and fps)

    Returns
    -------
    Path

    Raises
    ------
    ValueError
        No frame states, a size below 64 x 64, an unknown suffix, or a planned path for an actor
        that is in none of the states.
    """
    states = list(states)
    if not states:
        raise ValueError("write_plan_map needs at least one frame state")
    planned = {
        k: np.asarray(v, dtype=float).reshape(-1, 2) for k, v in (planned_paths or {}).items()
    }
    colours = actor_colours(states)
    unknown = sorted(set(planned) - set(colours))
    if unknown:
        raise ValueError(
            f"planned_paths names actors that are in no frame state: {unknown}; "
            f"actors: {', '.join(colours) or 'none'}"
        )
    fps = states[0].fps
    fig = new_figure(size_px)
    ax = fig.add_subplot()
    xs: list[float] = []
    zs: list[float] = []

    # areas (the last state's table: areas do not change during a run)
    areas = {}
    for s in states:
        for a in s.areas:
            areas.setdefault(a.name, a)
    for a in areas.values():
        x0, z0, x1, z1 = a.rect
        ax.add_patch(
            Rectangle(
                (x0, z0),
                x1 - x0,
                z1 - z0,
                facecolor=(*to_rgb(a.colour), 0.35),
                edgecolor=_darker(a.colour, 0.75),
                lw=1.2,
                zorder=1,
            )
        )
        ax.text(
            x0 + 0.08,
            z0 + 0.08,
            a.name,
            ha="left",
            va="top",
            fontsize=9,
            fontweight="bold",
            color=_darker(a.colour, 0.5),
            zorder=6,
        )
        xs += [x0, x1]
        zs += [z0, z1]

    # props
    trails: dict[str, list] = {}
    firsts: dict[str, object] = {}
    for s in states:
        for name, p in s.props.items():
            firsts.setdefault(name, p)
            trails.setdefault(name, []).append(p)
    for name, p in firsts.items():
        trail = trails[name]
        last = trail[-1]
        moved = np.abs(np.asarray(last.prop2world) - np.asarray(p.prop2world)).max() > 1e-6
        edge = _darker(p.colour, 0.55)
        foot = _footprint(p.size, p.prop2world)
        ax.add_patch(
            Polygon(foot, closed=True, facecolor=to_rgb(p.colour), edgecolor=edge, lw=1.0, zorder=3)
        )
        cx, cz = p.prop2world[0, 3], p.prop2world[2, 3]
        if p.shape == "circle":
            r = float(np.hypot(p.size[0], p.size[2])) / 2
            ax.add_patch(
                Circle((cx, cz), r, fill=False, ls=(0, (4, 3)), lw=0.9, edgecolor=edge, zorder=3)
            )
        else:
            r = float(np.hypot(p.size[0], p.size[2])) / 2
            ax.add_patch(
                Polygon(
                    foot, closed=True, fill=False, ls=(0, (4, 3)), lw=0.9, edgecolor=edge, zorder=3
                )
            )
        xs += [cx - r, cx + r]
        zs += [cz - r, cz + r]
        # the name below the footprint (inside it when the footprint is large)
        fz = float(foot[:, 1].max())
        inside = min(p.size[0], p.size[2]) > 0.5
        ax.text(
            cx,
            cz if inside else fz + 0.05,
            name,
            ha="center",
            va="center" if inside else "top",
            fontsize=7.5,
            color=(1, 1, 1) if inside and sum(to_rgb(p.colour)) < 1.5 else edge,
            zorder=6,
        )
        if moved:
            pts = np.array([[q.prop2world[0, 3], q.prop2world[2, 3]] for q in trail])
            ax.plot(pts[:, 0], pts[:, 1], ls=":", lw=1.2, color=edge, zorder=4)
            ax.add_patch(
                Polygon(
                    _footprint(last.size, last.prop2world),
                    closed=True,
                    facecolor=to_rgb(last.colour),
                    edgecolor=edge,
                    lw=1.0,
                    zorder=4,
                )
            )
            xs += list(pts[:, 0])
            zs += list(pts[:, 1])

    # actors
    for name, colour in colours.items():
        rows = [(s.frame, s.actors[name]) for s in states if name in s.actors]
        frames = np.array([f for f, _ in rows])
        root = int(np.flatnonzero(np.asarray(rows[0][1].parents) < 0)[0])
        world = np.stack([a.limb2world[root] for _, a in rows])
        pts = world[:, [0, 2], 3]
        radius = float(rows[0][1].radius)
        if name in planned and len(planned[name]):
            wp = planned[name]
            ax.plot(
                wp[:, 0],
                wp[:, 1],
                ls=(0, (5, 3)),
                lw=1.3,
                color=colour,
                alpha=0.8,
                marker="x",
                ms=6,
                mew=1.6,
                zorder=5,
            )
            for k, (x, z) in enumerate(wp):
                ax.annotate(
                    str(k + 1),
                    (x, z),
                    xytext=(4, -4),
                    textcoords="offset points",
                    fontsize=7,
                    color=colour,
                    zorder=7,
                )
            xs += list(wp[:, 0])
            zs += list(wp[:, 1])
        ax.plot(pts[:, 0], pts[:, 1], lw=2.2, color=colour, solid_capstyle="round", zorder=6)
        sec = (frames - frames[0]) % fps == 0
        ax.plot(
            pts[sec, 0],
            pts[sec, 1],
            ls="none",
            marker="o",
            ms=4.5,
            mfc="white",
            mec=colour,
            mew=1.3,
            zorder=7,
        )
        # start: open bounding circle; end: filled, with a facing tick (the root's +x axis)
        (sx, sz), (ex, ez) = pts[0], pts[-1]
        ax.add_patch(
            Circle((sx, sz), radius, facecolor=(*colour, 0.08), edgecolor=colour, lw=1.2, zorder=5)
        )
        ax.add_patch(
            Circle((ex, ez), radius, facecolor=(*colour, 0.30), edgecolor=colour, lw=1.6, zorder=5)
        )
        for m, alpha in ((world[0], 0.6), (world[-1], 1.0)):
            d = m[[0, 2], 0]
            n = np.linalg.norm(d)
            if n > 1e-9:
                d = d / n * radius
                c = m[[0, 2], 3]
                ax.plot(
                    [c[0], c[0] + d[0]],
                    [c[1], c[1] + d[1]],
                    lw=2.0,
                    color=colour,
                    alpha=alpha,
                    zorder=7,
                )
        label = dict(
            fontsize=9,
            fontweight="bold",
            color=colour,
            zorder=8,
            ha="center",
            bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="none", alpha=0.75),
        )
        # start above its circle, end below its own: legible even when they are close
        ax.text(sx, sz - radius - 0.06, f"{name} · start", va="bottom", **label)
        ax.text(ex, ez + radius + 0.06, f"{name} · end", va="top", **label)
        xs += list(pts[:, 0] - radius - 0.3) + list(pts[:, 0] + radius + 0.3)
        zs += list(pts[:, 1] - radius - 0.4) + list(pts[:, 1] + radius + 0.4)

    # the floor and the view
    if not xs:
        xs, zs = [-1.0, 1.0], [-1.0, 1.0]
    x0, x1 = min(xs) - 0.5, max(xs) + 0.5
    z0, z1 = min(zs) - 0.5, max(zs) + 0.5
    ax.set_facecolor(_FLOOR)
    # Let the equal aspect widen whichever range is short (no fixed limits to fight it).
    ax.set_xmargin(0.0)
    ax.set_ymargin(0.0)
    ax.update_datalim([(x0, z0), (x1, z1)])
    ax.autoscale_view()
    ax.set_aspect("equal", adjustable="datalim")
    ax.invert_yaxis()  # z down the page: the view from above
    ax.grid(True, color="white", lw=1.2, zorder=0)
    ax.set_axisbelow(True)
    ax.tick_params(labelsize=8, colors=_INK)
    ax.set_xlabel("x (m) →", fontsize=9, color=_INK)
    ax.set_ylabel("z (m) ↓", fontsize=9, color=_INK)
    for side in ax.spines.values():
        side.set_color((0.7, 0.7, 0.7))
    first, last = states[0].frame, states[-1].frame
    ax.set_title(
        title
        if title is not None
        else f"Plan view from above · frames {first}–{last} at {fps} fps",
        fontsize=10,
        color=_INK,
    )
    handles = [
        Line2D([], [], color=_INK, lw=2.2, label="path walked (root)"),
        Line2D(
            [], [], color=_INK, ls="none", marker="o", mfc="white", mec=_INK, label="every second"
        ),
    ]
    if planned:
        handles.append(Line2D([], [], color=_INK, ls=(0, (5, 3)), marker="x", label="planned"))
    handles += [
        Line2D([], [], ls="none", marker="o", ms=9, mfc=(*_INK, 0.08), mec=_INK, label="start"),
        Line2D([], [], ls="none", marker="o", ms=9, mfc=(*_INK, 0.3), mec=_INK, label="end"),
    ]
    if firsts:
        handles.append(Line2D([], [], color=_INK, ls=(0, (4, 3)), lw=0.9, label="prop bounds"))
    ax.legend(handles=handles, fontsize=7.5, loc="best", framealpha=0.85)
    return save_figure(fig, path)
