"""A figure definition: the limb tree, its DOFs, joint limits and lengths, read from data.

A figure is data, not code (seed 4.2.2, 4.2.5): ``figures/human.yaml`` defines the seed's human
and ``figures/stick.yaml`` a two-link arm. :meth:`Figure.from_mapping` builds a figure from the
plain mapping such a file holds; reading the file itself lives in :mod:`bas.figures` so that the
simulation core needs numpy alone.

Conventions (docs/conventions.md): every limb's frame has its origin at its proximal joint and,
in the rest pose (all angles 0, seed Figure 4-10), the orientation of its parent, hence of the
world. The local rotation at a joint is ``R = R_a @ R_b @ R_c`` for the limb's ``order`` "abc"
(default "XYZ": ``Rx @ Ry @ Rz``, i.e. intrinsic X, then the new Y, then the newest Z).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from bas.errors import FigureError, did_you_mean

__all__ = ["AXES", "FigureError", "Limb", "Figure", "axis_index"]

AXES = ("X", "Y", "Z")


def axis_index(axis: str) -> int:
    """0, 1, 2 for "X", "Y", "Z" (case-insensitive). Raises ValueError otherwise."""
    try:
        return AXES.index(axis.upper())
    except (ValueError, AttributeError):
        raise ValueError(f"unknown axis {axis!r}: expected X, Y or Z") from None


@dataclass(frozen=True)
class Limb:
    """One rigid limb of a figure.

    Attributes
    ----------
    name : str
    parent : int
        Index of the parent limb, -1 for the root.
    offset : (3,) float
        Position of the limb's joint in the parent's frame, metres (for the root: in the
        actor's floor frame, so the root's height above the floor).
    tip : (3,) float
        The distal end in the limb's own frame, metres.
    dofs : tuple of bool, (X, Y, Z)
        Which rotations the joint has.
    limits : (3, 2) float
        ``[min, max]`` per axis in degrees; ``-inf``/``inf`` when unbounded, 0/0 without a DOF.
    order : str
        Composition order of the joint's rotations, e.g. "XYZ".
    width : float
        Drawing thickness, metres.
    """

    name: str
    parent: int
    offset: tuple[float, float, float]
    tip: tuple[float, float, float]
    dofs: tuple[bool, bool, bool]
    limits: tuple[tuple[float, float], ...]
    order: str
    width: float

    @property
    def length(self) -> float:
        """Distance from the joint to the tip, metres."""
        return float(np.linalg.norm(self.tip))


class Figure:
    """An articulated figure: limbs in traversal order (parents before children).

    Array attributes (read-only) serve the vectorised forward kinematics:

    ``parents`` (L,) int, ``offsets`` (L, 3), ``tips`` (L, 3), ``has_dof`` (L, 3) bool,
    ``limits`` (L, 3, 2) degrees, ``orders`` (L, 3) int (axis indices in composition order),
    ``widths`` (L,), ``levels`` list of int arrays, the limbs at each depth of the tree.
    """

    def __init__(self, name: str, limbs: list[Limb], height: float, radius: float):
        self.name = name
        self.limbs: tuple[Limb, ...] = tuple(limbs)
        self.height = float(height)
        self.radius = float(radius)
        self.names: tuple[str, ...] = tuple(l.name for l in limbs)
        self.index: dict[str, int] = {n: i for i, n in enumerate(self.names)}

        def ro(a):
            a = np.asarray(a)
            a.flags.writeable = False
            return a

        self.parents = ro(np.array([l.parent for l in limbs], dtype=np.int64))
        self.offsets = ro(np.array([l.offset for l in limbs], dtype=float))
        self.tips = ro(np.array([l.tip for l in limbs], dtype=float))
        self.has_dof = ro(np.array([l.dofs for l in limbs], dtype=bool))
        self.limits = ro(np.array([l.limits for l in limbs], dtype=float))
        self.orders = ro(np.array([[axis_index(c) for c in l.order] for l in limbs]))
        self.widths = ro(np.array([l.width for l in limbs], dtype=float))
        depth = np.zeros(len(limbs), dtype=np.int64)
        for i, l in enumerate(limbs):
            depth[i] = 0 if l.parent < 0 else depth[l.parent] + 1
        self.depth = ro(depth)
        self.levels = [ro(np.flatnonzero(depth == d)) for d in range(int(depth.max()) + 1)]
        # limbs grouped by rotation order, for the vectorised traversal
        self.order_groups = [
            (
                tuple(axis_index(c) for c in o),
                ro(np.array([i for i, l in enumerate(limbs) if l.order == o])),
            )
            for o in sorted({l.order for l in limbs})
        ]
        self.root = int(self.levels[0][0])

    def __repr__(self) -> str:
        return f"Figure({self.name!r}, {len(self.limbs)} limbs)"

    # -- look-ups -------------------------------------------------------------------------
    def limb_index(self, name: str) -> int:
        """Index of a limb by name.

        Raises
        ------
        KeyError
            With the nearest limb names in the message.
        """
        try:
            return self.index[name]
        except KeyError:
            raise KeyError(self.unknown_limb_message(name)) from None

    def unknown_limb_message(self, name: str) -> str:
        hint = did_you_mean(name, self.names)
        return f"figure {self.name!r} has no limb {name!r}{hint}"

    def dof_axes(self, limb: str | int) -> str:
        """The axes a limb can bend about, e.g. "Z" for a biceps, "" for a shoulder blade."""
        i = limb if isinstance(limb, int) else self.limb_index(limb)
        return "".join(a for a, h in zip(AXES, self.has_dof[i]) if h)

    def clamp(self, limb: int, axis: int, angle_deg: float) -> tuple[float, bool]:
        """Clamp an angle to the joint limits; returns (angle, was_clamped)."""
        lo, hi = self.limits[limb, axis]
        a = min(max(angle_deg, lo), hi)
        return a, a != angle_deg

    def chain(self, distal: str, proximal: str | None = None) -> list[int]:
        """Limb indices from ``proximal`` (default: the root) down to ``distal``, inclusive."""
        i = self.limb_index(distal)
        stop = None if proximal is None else self.limb_index(proximal)
        out = [i]
        while self.parents[i] >= 0 and i != stop:
            i = int(self.parents[i])
            out.append(i)
        if stop is not None and out[-1] != stop:
            raise ValueError(f"{proximal!r} is not above {distal!r} in figure {self.name!r}")
        return out[::-1]

    def descendants(self, limb: int) -> np.ndarray:
        """Boolean mask (L,) of ``limb`` and every limb below it."""
        mask = np.zeros(len(self.limbs), dtype=bool)
        mask[limb] = True
        for i in range(limb + 1, len(self.limbs)):  # traversal order: parents come first
            if self.parents[i] >= 0 and mask[self.parents[i]]:
                mask[i] = True
        return mask

    # -- construction ---------------------------------------------------------------------
    @classmethod
    def from_mapping(cls, data: Mapping[str, Any]) -> Figure:
        """Build a figure from the mapping of a figure file.

        Raises
        ------
        FigureError
            On a missing field, an unknown parent, a duplicate name, a bad axis or limit.
        """
        if not isinstance(data, Mapping):
            raise FigureError("a figure definition must be a mapping with name and limbs")
        name = data.get("name")
        if not isinstance(name, str) or not name:
            raise FigureError("figure: 'name' must be a non-empty string")
        raw = data.get("limbs")
        if not isinstance(raw, list) or not raw:
            raise FigureError(f"figure {name!r}: 'limbs' must be a non-empty list")
        known = {"name", "parent", "offset", "tip", "dofs", "order", "width"}
        by_name: dict[str, int] = {}
        entries: list[tuple[str, Any, dict]] = []
        for k, item in enumerate(raw):
            where = f"figure {name!r}, limbs[{k}]"
            if not isinstance(item, Mapping) or not isinstance(item.get("name"), str):
                raise FigureError(f"{where}: each limb needs a string 'name'")
            extra = set(item) - known
            if extra:
                raise FigureError(
                    f"{where} ({item['name']}): unknown field(s) {sorted(extra)}; "
                    f"expected {sorted(known)}"
                )
            if item["name"] in by_name:
                raise FigureError(f"{where}: duplicate limb name {item['name']!r}")
            by_name[item["name"]] = k
            entries.append((item["name"], item.get("parent"), dict(item)))
        roots = [n for n, p, _ in entries if p is None]
        if len(roots) != 1:
            raise FigureError(
                f"figure {name!r}: exactly one limb must have parent null (found {roots or 'none'})"
            )
        for n, p, _ in entries:
            if p is not None and p not in by_name:
                raise FigureError(f"figure {name!r}, limb {n!r}: unknown parent {p!r}")
        # Traversal order: breadth-first from the root, file order among siblings.
        order_names: list[str] = [roots[0]]
        for n in order_names:
            order_names.extend(c for c, p, _ in entries if p == n)
        if len(order_names) != len(entries):
            raise FigureError(f"figure {name!r}: the limbs do not form one tree (a cycle?)")
        new_index = {n: i for i, n in enumerate(order_names)}
        limbs = []
        for n in order_names:
            item = entries[by_name[n]][2]
            where = f"figure {name!r}, limb {n!r}"
            dofs = item.get("dofs") or {}
            if not isinstance(dofs, Mapping):
                raise FigureError(f"{where}: 'dofs' must map X/Y/Z to [min, max] or null")
            has = [False, False, False]
            limits = [[0.0, 0.0], [0.0, 0.0], [0.0, 0.0]]
            for ax, lim in dofs.items():
                try:
                    a = axis_index(str(ax))
                except ValueError as e:
                    raise FigureError(f"{where}: {e}") from None
                has[a] = True
                if lim is None:
                    limits[a] = [-math.inf, math.inf]
                else:
                    try:
                        lo, hi = (float(v) for v in lim)
                    except (TypeError, ValueError):
                        raise FigureError(
                            f"{where}: limit of {ax} must be [min, max] in "
                            f"degrees or null, got {lim!r}"
                        ) from None
                    if lo > hi:
                        raise FigureError(f"{where}: limit of {ax} has min {lo} > max {hi}")
                    if not lo <= 0.0 <= hi:
                        raise FigureError(
                            f"{where}: limit of {ax} [{lo}, {hi}] must contain 0, the rest pose"
                        )
                    limits[a] = [lo, hi]
            order = str(item.get("order", "XYZ")).upper()
            if sorted(order) != ["X", "Y", "Z"]:
                raise FigureError(f"{where}: order must be a permutation of XYZ, got {order!r}")
            vecs = {}
            for key in ("offset", "tip"):
                try:
                    v = tuple(float(x) for x in item.get(key, (0, 0, 0)))
                    if len(v) != 3:
                        raise ValueError
                except (TypeError, ValueError):
                    raise FigureError(f"{where}: {key} must be [x, y, z] in metres") from None
                vecs[key] = v
            width = float(item.get("width", 0.05))
            if width < 0:
                raise FigureError(f"{where}: width must be >= 0, got {width}")
            p = item.get("parent")
            limbs.append(
                Limb(
                    n,
                    -1 if p is None else new_index[p],
                    vecs["offset"],
                    vecs["tip"],
                    tuple(has),
                    tuple(tuple(l) for l in limits),
                    order,
                    width,
                )
            )
        return cls(name, limbs, float(data.get("height", 1.75)), float(data.get("radius", 0.3)))
