"""BVH export: one actor's motion as a Biovision Hierarchy file.

Conventions (docs/exports.md):

* **Units**: centimetres by default (``units="cm"``; ``"m"`` writes metres). Y up, right-handed,
  the world of bas unchanged (Blender: import with ``axis_forward='-Z', axis_up='Y'``).
* **Hierarchy**: every limb of the figure is a joint, named as the limb, in the limb tree, so
  names match the pose track and the glTF export. ``OFFSET`` is the limb's joint in its parent's
  frame (:attr:`bas.figure.Limb.offset`). A leaf limb gets an ``End Site`` at its tip. The
  ``ROOT`` (``body``) has ``OFFSET 0 0 0`` and six channels; its position channels carry the
  absolute world position of the body joint, so readers that add the root offset to the position
  channels and readers that replace it agree.
* **Channels**: the root ``Xposition Yposition Zposition`` then three rotations, every other joint
  three rotations, always in the order the limb's rotations compose: ``R = R_a @ R_b @ R_c`` for
  order "abc" is written ``Arotation Brotation Crotation`` (the body of the human, order YZX:
  ``Yrotation Zrotation Xrotation``). A joint's transform in its parent is
  ``T(offset [+ position]) @ R_a @ R_b @ R_c``, the usual BVH reading. Limbs without a DOF
  (``l_hip``) and DOFs a limb lacks still get their channels; they are 0 on every frame. This
  keeps every reader happy (some refuse ``CHANNELS 0`` or fewer than three rotations).
* **Angles** in degrees. The root's rotation is its world rotation (``limb2world[root]``: the
  floor frame moved by the fix operator composed with the body's DOFs); every other joint's is
  ``parent2world^-1 @ limb2world``, both decomposed in the joint's order. Where the frame state's
  DOF angles reproduce that rotation (always, for joints below the root) they are written as they
  are, so the curves in a tool are the curves the skills drew; otherwise the decomposition
  nearest the DOF angles (root: nearest the previous frame) is chosen, so channels do not jump.
* **Time**: one BVH frame per frame state that has the actor, ``Frame Time`` = 1 / fps. BVH
  frame k (from 0) is scene frame ``first_frame + k``; ``first_frame`` and the rest of the take
  are in a sidecar ``NAME.bvh.json`` beside the file (:func:`take_info`). Not in a comment line:
  BVH has no comment syntax, and readers disagree on where a stray line may go (Blender's
  importer ignores unknown lines in the hierarchy but reads every line after ``Frame Time`` as a
  frame; bvhio wants ``ROOT`` right after ``HIERARCHY`` and nothing unknown in a joint).

The file is written atomically: a hidden ``.NAME.partial`` in the same folder renamed into place.
"""

from __future__ import annotations

import io
import json
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from bas.figure import AXES, Figure
from bas.geometry import rotations3_x, rotations3_y, rotations3_z
from bas.outfile import write_bytes_atomic
from bas.state import FrameState, figures_of

__all__ = [
    "write_bvh",
    "write_bvh_dir",
    "bvh_text",
    "matrices_from_euler",
    "euler_from_matrices",
    "take_info",
    "sidecar_path",
    "UNITS",
]

# Length of one metre in each supported BVH unit.
UNITS = {"cm": 100.0, "m": 1.0}

_ROT = (rotations3_x, rotations3_y, rotations3_z)
_TOL = 1e-9  # max abs matrix difference for the frame state's angles to be written as they are


def matrices_from_euler(angles_deg: np.ndarray, order: str) -> np.ndarray:
    """``R_a(a) @ R_b(b) @ R_c(c)`` for ``order`` "abc" and angles (..., 3) in that order.

    Parameters
    ----------
    angles_deg : (..., 3) float, degrees, column k about axis ``order[k]``
    order : str, a permutation of "XYZ"

    Returns
    -------
    (..., 3, 3) float64
    """
    a = np.asarray(angles_deg, dtype=float)
    axes = [AXES.index(c) for c in order.upper()]
    return _ROT[axes[0]](a[..., 0]) @ _ROT[axes[1]](a[..., 1]) @ _ROT[axes[2]](a[..., 2])


def _plane(axis: int) -> tuple[int, int]:
    # For a rotation about ``axis``: R[q, p] = sin, R[p, p] = cos.
    return [(1, 2), (2, 0), (0, 1)][axis]


def euler_from_matrices(
    r: np.ndarray, order: str, hint_deg: np.ndarray | None = None
) -> np.ndarray:
    """Decompose rotations into Euler angles for ``R = R_a @ R_b @ R_c`` (intrinsic "abc").

    Of the two solutions (and their 360-degree aliases) the one nearest ``hint_deg`` is returned;
    at gimbal lock (middle angle +-90) the first angle is taken from the hint.

    Parameters
    ----------
    r : (..., 3, 3) float, rotation matrices
    order : str, a permutation of "XYZ"
    hint_deg : (..., 3) float, optional, angles in the same order (default 0)

    Returns
    -------
    (..., 3) float64, degrees, column k about axis ``order[k]``
    """
    r = np.asarray(r, dtype=float)
    i, j, k = (AXES.index(c) for c in order.upper())
    s = 1.0 if (j - i) % 3 == 1 else -1.0  # +1 for the cyclic orders XYZ, YZX, ZXY
    hint = np.zeros(r.shape[:-2] + (3,)) if hint_deg is None else np.asarray(hint_deg, float)
    hint = np.broadcast_to(hint, r.shape[:-2] + (3,))
    sb = np.clip(s * r[..., i, k], -1.0, 1.0)
    b = np.arcsin(sb)
    a = np.arctan2(-s * r[..., j, k], r[..., k, k])
    c = np.arctan2(-s * r[..., i, j], r[..., i, i])
    sol1 = np.degrees(np.stack([a, b, c], axis=-1))
    sol2 = np.degrees(np.stack([a + np.pi, np.pi - b, c + np.pi], axis=-1))
    # Gimbal lock: a and c are coupled. Keep the hint's first angle and solve the last from
    # R_c = R_b^T R_a^T R.
    lock = np.abs(np.cos(b)) < 1e-7
    if lock.any():
        a_l = np.radians(hint[lock][:, 0])
        b_l = b[lock]
        rest = (
            np.swapaxes(_ROT[j](np.degrees(b_l)), -1, -2)
            @ np.swapaxes(_ROT[i](np.degrees(a_l)), -1, -2)
            @ r[lock]
        )
        p, q = _plane(k)
        c_l = np.arctan2(rest[:, q, p], rest[:, p, p])
        locked = np.degrees(np.stack([a_l, b_l, c_l], axis=-1))
        sol1[lock] = locked
        sol2[lock] = locked
    best = None
    best_d = None
    for sol in (sol1, sol2):
        sol = sol + 360.0 * np.round((hint - sol) / 360.0)
        d = np.sum((sol - hint) ** 2, axis=-1)
        if best is None:
            best, best_d = sol, d
        else:
            take = d < best_d
            best = np.where(take[..., None], sol, best)
            best_d = np.where(take, d, best_d)
    return best


def _actor_frames(states: Sequence[FrameState], actor: str):
    """The frame states that contain ``actor`` (one contiguous run), and its states."""
    present = [k for k, s in enumerate(states) if actor in s.actors]
    if not present:
        raise ValueError(f"actor {actor!r} is in none of the {len(states)} frame states")
    if present[-1] - present[0] + 1 != len(present):
        raise ValueError(
            f"actor {actor!r} is missing from some frame states between its first "
            f"({states[present[0]].frame}) and last ({states[present[-1]].frame}) "
            "frame: a BVH holds one contiguous take"
        )
    return [states[k].actors[actor] for k in present], states[present[0]].fps


def _channels(figure: Figure, world: np.ndarray, angles: np.ndarray):
    """Root positions (F, 3) metres and rotation channels (F, L, 3) degrees, in each limb's
    order, from world transforms (F, L, 4, 4) and DOF angles (F, L, 3) X/Y/Z."""
    F, L = world.shape[:2]
    rot = world[..., :3, :3]
    rot_channels = np.zeros((F, L, 3))
    for li, limb in enumerate(figure.limbs):
        order = limb.order
        perm = [AXES.index(c) for c in order]
        hint = angles[:, li, perm]
        if limb.parent < 0:
            local = rot[:, li]
            # The root's rotation includes the floor frame's: follow the previous frame.
            out = np.empty((F, 3))
            prev = hint[0]
            for f in range(F):
                if np.abs(matrices_from_euler(hint[f], order) - local[f]).max() <= _TOL:
                    out[f] = hint[f]
                else:
                    out[f] = euler_from_matrices(local[f], order, prev)
                prev = out[f]
        else:
            local = np.swapaxes(rot[:, limb.parent], -1, -2) @ rot[:, li]
            out = euler_from_matrices(local, order, hint)
            exact = np.abs(matrices_from_euler(hint, order) - local).max(axis=(-1, -2)) <= _TOL
            out[exact] = hint[exact]
        rot_channels[:, li] = out
    return world[:, figure.root, :3, 3], rot_channels


def bvh_text(states: Sequence[FrameState], actor: str, figure: Figure, units: str = "cm") -> str:
    """The BVH file of one actor as a string (see the module docstring for the conventions).

    Raises
    ------
    ValueError
        Unknown ``units``, the actor in no frame state (or with gaps), or a figure whose limbs
        differ from the actor's.
    """
    if units not in UNITS:
        raise ValueError(f"units must be one of {sorted(UNITS)}, got {units!r}")
    scale = UNITS[units]
    states = list(states)
    actor_states, fps = _actor_frames(states, actor)
    if tuple(actor_states[0].limbs) != tuple(figure.names):
        raise ValueError(
            f"actor {actor!r} has limbs {actor_states[0].limbs}, figure "
            f"{figure.name!r} has {figure.names}: pass the actor's own figure"
        )
    world = np.stack([a.limb2world for a in actor_states])
    angles = np.stack([a.angles for a in actor_states])
    root_pos, rot_ch = _channels(figure, world, angles)

    out = io.StringIO()
    w = out.write
    w("HIERARCHY\n")
    children = {i: [] for i in range(len(figure.limbs))}
    for i, limb in enumerate(figure.limbs):
        if limb.parent >= 0:
            children[limb.parent].append(i)
    num = lambda v: " ".join(f"{x * scale:.6f}" for x in v)  # noqa: E731

    def joint(i: int, depth: int) -> None:
        limb = figure.limbs[i]
        ind = "\t" * depth
        rot = " ".join(f"{c}rotation" for c in limb.order)
        if limb.parent < 0:
            w(f"{ind}ROOT {limb.name}\n{ind}{{\n")
            w(f"{ind}\tOFFSET {num((0.0, 0.0, 0.0))}\n")
            w(f"{ind}\tCHANNELS 6 Xposition Yposition Zposition {rot}\n")
        else:
            w(f"{ind}JOINT {limb.name}\n{ind}{{\n")
            w(f"{ind}\tOFFSET {num(limb.offset)}\n")
            w(f"{ind}\tCHANNELS 3 {rot}\n")
        for c in children[i]:
            joint(c, depth + 1)
        if not children[i]:
            w(f"{ind}\tEnd Site\n{ind}\t{{\n{ind}\t\tOFFSET {num(limb.tip)}\n{ind}\t}}\n")
        w(f"{ind}}}\n")

    joint(figure.root, 0)
    F = world.shape[0]
    w(f"MOTION\nFrames: {F}\nFrame Time: {1.0 / fps:.8f}\n")
    # Channel values in hierarchy order (depth first), which the traversal order is not.
    dfs: list[int] = []

    def visit(i: int) -> None:
        dfs.append(i)
        for c in children[i]:
            visit(c)

    visit(figure.root)
    rows = np.concatenate([root_pos * scale, rot_ch[:, dfs].reshape(F, -1)], axis=1)
    rows[np.abs(rows) < 5e-7] = 0.0  # no "-0.000000"
    for row in rows:
        w(" ".join(f"{v:.6f}" for v in row))
        w("\n")
    return out.getvalue()


def take_info(states: Sequence[FrameState], actor: str, units: str = "cm") -> dict:
    """What the BVH of ``actor`` does not say: where its frames sit in the scene.

    Returns
    -------
    dict
        ``actor``, ``figure``, ``fps``, ``first_frame`` and ``last_frame`` (scene frames of BVH
        frames 0 and ``frames - 1``), ``frames`` and ``units``: what ``NAME.bvh.json`` holds.

    Raises
    ------
    ValueError
        As :func:`bvh_text`.
    """
    states = list(states)
    actor_states, fps = _actor_frames(states, actor)
    frames = [s.frame for s in states if actor in s.actors]
    return {
        "actor": actor,
        "figure": actor_states[0].figure,
        "fps": int(fps),
        "first_frame": int(frames[0]),
        "last_frame": int(frames[-1]),
        "frames": len(frames),
        "units": units,
    }


def sidecar_path(path: str | Path) -> Path:
    """The take's sidecar beside a BVH: ``ann.bvh`` -> ``ann.bvh.json``."""
    path = Path(path)
    return path.with_name(path.name + ".json")


def write_bvh(
    path: str | Path, states: Iterable[FrameState], actor: str, figure: Figure, units: str = "cm"
) -> Path:
    """Write one actor's motion as a BVH file, and its take (:func:`take_info`) beside it as
    ``NAME.bvh.json``, both atomically.

    Parameters
    ----------
    path : path of the ``.bvh`` to write (its folder is created)
    states : frame states in time order; those without ``actor`` before or after it are skipped
    actor : str
    figure : Figure
        The actor's figure (offsets, tips and rotation orders come from it).
    units : "cm" (default) or "m"
        The unit of ``OFFSET`` and position channels.

    Returns
    -------
    Path
        The file written.

    Raises
    ------
    ValueError
        As :func:`bvh_text`.
    """
    states = list(states)
    text = bvh_text(states, actor, figure, units)
    info = json.dumps(take_info(states, actor, units), indent=2, sort_keys=True) + "\n"
    write_bytes_atomic(Path(path), text.encode("ascii"))
    write_bytes_atomic(sidecar_path(path), info.encode("utf-8"))
    return Path(path)


def write_bvh_dir(
    directory: str | Path,
    states: Iterable[FrameState],
    figures: Mapping[str, Figure] | None = None,
    units: str = "cm",
) -> list[Path]:
    """Write ``directory/ACTOR.bvh`` (and ``ACTOR.bvh.json``) for every actor of the frame
    states; returns the BVH paths.

    ``figures`` maps a figure name (:attr:`ActorState.figure`) to its :class:`Figure`; by
    default the ones the states carry (:attr:`FrameState.figures`).

    Raises
    ------
    KeyError
        An actor's figure is missing from ``figures``.
    """
    states = list(states)
    if figures is None:
        figures = figures_of(states)
    actors: dict[str, str] = {}
    for s in states:
        for name, a in s.actors.items():
            actors.setdefault(name, a.figure)
    paths = []
    for name, fig_name in actors.items():
        if fig_name not in figures:
            raise KeyError(
                f"actor {name!r} uses figure {fig_name!r}, not in figures "
                f"({', '.join(figures) or 'none'})"
            )
        paths.append(
            write_bvh(Path(directory) / f"{name}.bvh", states, name, figures[fig_name], units)
        )
    return paths
