"""Pose state of every actor of one figure: DOF angles, bends, forward kinematics, fix.

The seed's ``Skeleton`` (4.2.4) holds one figure's limbs and DOFs; here a
:class:`SkeletonPool` holds the same data for *all* actors of one figure in arrays, so that one
frame costs a fixed number of numpy operations however many actors there are (the traversal
from ``body``, proximal to distal, runs level by level of the limb tree over every actor at once).

Operators (seed 4.2.3, DESIGN.md):

* ``bend``: one DOF towards a target angle by linear interpolation between a start and an end
  frame (the seed's ``ProcessInstruction``/``TickDof``); a new bend on a DOF replaces the running
  one from the DOF's current angle.
* ``fix``: one limb keeps its world pose while the rest of the body moves relative to it. After
  the traversal from ``body`` the whole figure is moved rigidly by
  ``C = fixed2world @ inv(limb2world)``, which puts the fixed limb back where it was; the actor's
  floor frame (``base``) takes the same correction, so the displacement persists. This is how a
  walking figure moves forward: nothing translates the root.
* ``pivot`` is a bend during which the bent limb is the fixed one (the distal chain stays still and
  the rest of the figure rotates about the joint); it is scheduled by :mod:`bas.motion`.
"""

from __future__ import annotations

import functools

import numpy as np

from bas.figure import Figure
from bas.geometry import rigid_inverses

__all__ = ["SkeletonPool", "local_poses"]


class SkeletonPool:
    """Arrays of pose state for the actors of one figure.

    Rows are actors; a row is stable until an actor is removed (:meth:`remove` compacts and
    returns the new row of every remaining actor).

    Attributes (A actors, L limbs)
    ------------------------------
    angles : (A, L, 3) float64, degrees, columns X, Y, Z
    base : (A, 4, 4) float64
        Each actor's floor frame: where ``body``'s joint offset is measured from.
    limb2world : (A, L, 4, 4) float64, the result of :meth:`solve`
    tip : (A, L, 3) float64, world position of every limb's distal end
    fixed_limb : (A,) int, the fixed limb or -1
    fixed2world : (A, 4, 4) float64, the world pose the fixed limb keeps
    """

    def __init__(self, figure: Figure):
        self.figure = figure
        L = len(figure.limbs)
        self.L = L
        self.angles = np.zeros((0, L, 3))
        self.bend_from = np.zeros((0, L, 3))
        self.bend_to = np.zeros((0, L, 3))
        self.bend_t0 = np.zeros((0, L, 3))
        self.bend_t1 = np.zeros((0, L, 3))
        self.bending = np.zeros((0, L, 3), dtype=bool)
        self.base = np.zeros((0, 4, 4))
        self.fixed_limb = np.zeros(0, dtype=np.int64)
        self.fixed2world = np.zeros((0, 4, 4))
        self.limb2world = np.zeros((0, L, 4, 4))
        self.tip = np.zeros((0, L, 3))
        # each limb's local pose as last solved, and the angles it was made at (_NOT_MADE: none)
        self._local = np.zeros((0, L, 4, 4))
        self._local_at = np.zeros((0, L, 3))
        self._arange_l = np.arange(L)
        # the traversal's steps, level by level below the root: the limbs and their parents
        self._steps = [(lv, figure.parents[lv]) for lv in figure.levels[1:]]

    def __len__(self) -> int:
        return self.angles.shape[0]

    # -- actors ---------------------------------------------------------------------------
    def add(self, base: np.ndarray) -> int:
        """Add an actor in the rest pose with floor frame ``base`` (4, 4); returns its row."""
        L = self.L
        grow = lambda a, row: np.concatenate([a, row[None]], axis=0)  # noqa: E731
        self.angles = grow(self.angles, np.zeros((L, 3)))
        self.bend_from = grow(self.bend_from, np.zeros((L, 3)))
        self.bend_to = grow(self.bend_to, np.zeros((L, 3)))
        self.bend_t0 = grow(self.bend_t0, np.zeros((L, 3)))
        self.bend_t1 = grow(self.bend_t1, np.zeros((L, 3)))
        self.bending = grow(self.bending, np.zeros((L, 3), dtype=bool))
        self.base = grow(self.base, np.asarray(base, dtype=float))
        self.fixed_limb = np.append(self.fixed_limb, -1)
        self.fixed2world = grow(self.fixed2world, np.eye(4))
        self.limb2world = grow(self.limb2world, np.zeros((L, 4, 4)))
        self.tip = grow(self.tip, np.zeros((L, 3)))
        self._local = grow(self._local, np.zeros((L, 4, 4)))
        self._local_at = grow(self._local_at, _NOT_MADE[None].repeat(L, 0))
        row = len(self) - 1
        self.solve(rows=np.array([row]))
        return row

    def remove(self, row: int) -> None:
        """Remove an actor; rows after it shift down by one."""
        for name in (
            "angles",
            "bend_from",
            "bend_to",
            "bend_t0",
            "bend_t1",
            "bending",
            "base",
            "fixed_limb",
            "fixed2world",
            "limb2world",
            "tip",
            "_local",
            "_local_at",
        ):
            setattr(self, name, np.delete(getattr(self, name), row, axis=0))

    # -- operators ------------------------------------------------------------------------
    def bend(
        self, row: int, limb: int, axis: int, target_deg: float, start: int, duration: int
    ) -> None:
        """Start a bend of one DOF to ``target_deg`` (already clamped), reaching it exactly at
        frame ``start + duration``. It replaces a running bend, starting from that bend's
        angle at ``start``; otherwise from the DOF's current angle."""
        if self.bending[row, limb, axis]:
            # Start from where the running bend is at ``start`` (its target if it ends there),
            # so consecutive bends on one DOF join without a held frame.
            t0, t1 = self.bend_t0[row, limb, axis], self.bend_t1[row, limb, axis]
            f, to = self.bend_from[row, limb, axis], self.bend_to[row, limb, axis]
            u = 1.0 if t1 <= t0 else min(max((start - t0) / (t1 - t0), 0.0), 1.0)
            self.bend_from[row, limb, axis] = to if u >= 1.0 else f + (to - f) * u
        else:
            self.bend_from[row, limb, axis] = self.angles[row, limb, axis]
        self.bend_to[row, limb, axis] = target_deg
        self.bend_t0[row, limb, axis] = start
        self.bend_t1[row, limb, axis] = start + max(int(duration), 0)
        self.bending[row, limb, axis] = True

    def bends(
        self,
        row: int,
        limbs: np.ndarray,
        axes: np.ndarray,
        targets: np.ndarray,
        start: int,
        duration: int,
    ) -> None:
        """:meth:`bend` of each DOF ``(limbs[k], axes[k])`` (D,) to ``targets[k]``, all from
        ``start`` over ``duration`` frames, in one step: the same numbers as D :meth:`bend`
        calls (the DOFs must differ: then those calls commute)."""
        at = (row * self.L + limbs) * 3 + axes  # into the arrays flattened (C order)
        angles, bending = _flat(self.angles), _flat(self.bending)
        t0s, t1s = _flat(self.bend_t0), _flat(self.bend_t1)
        froms, tos = _flat(self.bend_from), _flat(self.bend_to)
        b = bending[at]
        start_from = angles[at]
        if b.any():
            k = at[b]
            start_from[b] = _bent(start, t0s[k], t1s[k], froms[k], tos[k])
        froms[at] = start_from
        tos[at] = targets
        t0s[at] = start
        t1s[at] = start + max(int(duration), 0)
        bending[at] = True

    def stop(self, row: int, limb: int, axis: int) -> bool:
        """End a running bend where it is: the DOF keeps the angle of the last :meth:`advance`
        (its target is forgotten). Returns whether a bend was running."""
        was = bool(self.bending[row, limb, axis])
        self.bending[row, limb, axis] = False
        return was

    def fix(self, row: int, limb: int) -> None:
        """Fix ``limb`` (-1 releases) at its current world pose (from the last :meth:`solve`)."""
        self.fixed_limb[row] = limb
        if limb >= 0:
            self.fixed2world[row] = self.limb2world[row, limb]

    # -- per frame ------------------------------------------------------------------------
    def advance(self, frame: int) -> None:
        """Set every running bend's DOF to its linear interpolation at ``frame``."""
        b = self.bending
        if not b.any():
            return
        t1 = self.bend_t1[b]
        self.angles[b] = _bent(frame, self.bend_t0[b], t1, self.bend_from[b], self.bend_to[b])
        done = np.zeros_like(b)
        done[b] = frame >= t1
        self.bending &= ~done

    def solve(self, rows: np.ndarray | None = None) -> None:
        """Forward kinematics from ``body``, proximal to distal, then the fix correction.

        Updates :attr:`limb2world`, :attr:`tip` and (for fixed actors) :attr:`base`. With
        ``rows`` only those actors are solved.
        """
        fig = self.figure
        sel = slice(None) if rows is None else rows
        ang = self.angles[sel]
        if ang.shape[0] == 0:
            return
        local = self._local_poses(ang, sel)
        # Traverse relative to the floor frame, then place: base @ rel. For a fixed actor the
        # base is solved from the fixed pose, base = fixed2world @ inv(rel[fixed]), rather than
        # corrected incrementally, so rounding errors cannot accumulate frame after frame.
        rel = np.empty_like(local)
        root = fig.root
        rel[:, root] = local[:, root]
        for level, parents in self._steps:
            rel[:, level] = rel[:, parents] @ local[:, level]
        base = self.base[sel]
        fixed = self.fixed_limb[sel]
        fx = np.flatnonzero(fixed >= 0)
        if fx.size:
            base = base.copy()
            base[fx] = self.fixed2world[sel][fx] @ rigid_inverses(rel[fx, fixed[fx]])
            if rows is None:
                self.base[fx] = base[fx]
            else:
                self.base[rows[fx]] = base[fx]
        world = each_times(base, rel)  # base[:, None] @ rel
        # tip = world[..., :3, :3] @ tips + world[..., :3, 3]: per limb, every actor's rotation
        # rows side by side times its tip (one product a limb, not one a limb of each actor)
        r, L = rel.shape[:2]
        rot = world[..., :3, :3].transpose(1, 0, 2, 3).reshape(L, 3 * r, 3)
        tip = np.empty((r, L, 3))
        np.add(
            (rot @ fig.tips[:, :, None]).reshape(L, r, 3).transpose(1, 0, 2),
            world[..., :3, 3],
            out=tip,
        )
        if rows is None:
            self.limb2world, self.tip = world, tip
        else:
            self.limb2world[rows], self.tip[rows] = world, tip

    def _local_poses(self, ang: np.ndarray, sel) -> np.ndarray:
        """:func:`local_poses` of the actors ``sel`` at their angles ``ang`` (R, L, 3): (R, L,
        4, 4), the same numbers, made again only for the limbs whose angles have changed
        since the last solve, bit for bit (most limbs hold still in most frames); the others'
        kept from then (a limb's pose depends on its own angles only). A few actors' poses
        (under ``_HELD_MIN_LIMBS`` limbs in all) are all made again: the look costs more."""
        fig = self.figure
        ang = np.ascontiguousarray(ang)
        if ang.shape[0] * self.L < _HELD_MIN_LIMBS:
            local = local_poses(fig, ang)
            self._local[sel], self._local_at[sel] = local, ang
            return local
        ne = ang.view(np.int64) != np.ascontiguousarray(self._local_at[sel]).view(np.int64)
        changed = np.flatnonzero(ne[..., 0] | ne[..., 1] | ne[..., 2])
        if changed.size == ne.shape[0] * self.L:
            local = local_poses(fig, ang)
            self._local[sel], self._local_at[sel] = local, ang
            return local
        if changed.size:
            r, limb = np.divmod(changed, self.L)
            got = ang[r, limb]
            rr = r if isinstance(sel, slice) else sel[r]
            self._local[rr, limb] = local_poses(fig, got, limb, memo=False)
            self._local_at[rr, limb] = got
        return self._local[sel]


#: :meth:`SkeletonPool.solve` keeps the local poses of limbs that hold still from this many
#: limbs of a pool on (about four actors of the human figure: below, making them all is cheaper
#: than finding those that moved)
_HELD_MIN_LIMBS = 96
#: The angles of a local pose not made yet: a NaN whose bits no arithmetic produces (all ones),
#: so a new actor's limbs, whatever their angles (a NaN too), are made at its first solve.
_NOT_MADE = np.full(3, -1, dtype=np.int64).view(float)
_NOT_MADE.flags.writeable = False


def _bent(frame, t0, t1, f, to) -> np.ndarray:
    """The angles (degrees, (B,)) at ``frame`` of bends from ``f`` at ``t0`` to ``to`` at
    ``t1`` (frames, (B,) each), linear between: exactly ``to`` from ``t1`` on (no rounding
    drift from increments), and at once for a bend of no span."""
    span = t1 - t0
    u = np.where(span > 0, (frame - t0) / np.where(span > 0, span, 1.0), 1.0)
    u = np.clip(u, 0.0, 1.0)
    return np.where(u >= 1.0, to, f + (to - f) * u)


def _flat(a: np.ndarray) -> np.ndarray:
    """A C-contiguous array's elements as a 1-D view (writes go through)."""
    if not a.flags.c_contiguous:  # pragma: no cover (the pool's arrays always are)
        raise ValueError("not C-contiguous")
    return a.reshape(-1)


def each_times(m: np.ndarray, stack: np.ndarray) -> np.ndarray:
    """``m[:, None] @ stack`` for ``m`` (R, 4, 4) and ``stack`` (R, N, 4, 4): (R, N, 4, 4),
    C-contiguous, the same numbers, as one product of each ``m[r]`` with its row's N matrices
    side by side (R, 4, 4N): each entry is the same dot product, in the same order, as in
    the N small products (numpy makes one BLAS call per matrix of a stack, the call costing
    more than the arithmetic of a 4x4)."""
    r, n = stack.shape[:2]
    wide = stack.transpose(0, 2, 1, 3).reshape(r, 4, 4 * n)
    return np.ascontiguousarray((m @ wide).reshape(r, 4, n, 4).transpose(0, 2, 1, 3))


@functools.lru_cache(maxsize=64)
def _groups_of(fig: Figure) -> np.ndarray:
    """(L,) int, read-only: each limb's rotation-order group (an index into
    ``fig.order_groups``); a memo per figure (a figure's limbs never change)."""
    got = np.empty(len(fig.offsets), dtype=np.intp)
    for g, (_, idx) in enumerate(fig.order_groups):
        got[idx] = g
    got.flags.writeable = False
    return got


# The rotations about X, Y and Z (axis-major, then row, then column: 27 entries) as picks from
# one row of [cos X, Y, Z, sin X, Y, Z, -sin X, Y, Z, 0, 1] (:func:`_trig_table`): the values
# that :func:`bas.geometry.rotations3_from_cos_sin` puts in each entry.
_PICK = np.full(27, 9, dtype=np.intp)
# the plane each rotation turns (bas.geometry's: +angle turns its first axis to its second)
for _a, (_i, _j) in enumerate(((1, 2), (2, 0), (0, 1))):
    _PICK[[_a * 9 + _a * 4]] = 10
    _PICK[[_a * 9 + _i * 4, _a * 9 + _j * 4]] = _a
    _PICK[_a * 9 + _j * 3 + _i] = 3 + _a  # out[j, i] = s
    _PICK[_a * 9 + _i * 3 + _j] = 6 + _a  # out[i, j] = -s
_PICK.flags.writeable = False


def _trig_table(rad: np.ndarray) -> np.ndarray:
    """(..., 11): each row's numpy cosines, sines and negated sines of its three angles
    ``rad`` (..., 3), then 0 and 1: every value a rotation's entries take (:data:`_PICK`)."""
    src = np.empty(rad.shape[:-1] + (11,))
    np.cos(rad, out=src[..., 0:3])
    np.sin(rad, out=src[..., 3:6])
    np.negative(src[..., 3:6], out=src[..., 6:9])
    src[..., 9:] = _ZERO_ONE
    return src


_ZERO_ONE = np.array([0.0, 1.0])
_ZERO_ONE.flags.writeable = False


@functools.lru_cache(maxsize=16)
def _order_picks(order: tuple[int, int, int]) -> np.ndarray:
    """For ``R = R_a @ R_b @ R_c`` (``order`` = (a, b, c), a != b), (27,): where in a row of
    :func:`_trig_table` the two factors of each entry of ``R_a @ R_b`` lie (9 and 9), then
    the entries of ``R_c`` (9), row-major. Rotations about two different axes each turn a
    plane that holds the other's axis, so each entry (i, j) of ``R_a @ R_b`` is at most one
    product ``R_a[i, k] R_b[k, j]`` that is not zero by structure (0 * 0 where there is
    none)."""
    a, b, c = order
    if a == b:
        raise ValueError(f"rotation order {order}: the first two axes must differ")
    pa, pb = np.full(9, 9, np.intp), np.full(9, 9, np.intp)
    for i in range(3):
        for j in range(3):
            ks = [
                k
                for k in range(3)
                if _PICK[a * 9 + i * 3 + k] != 9 and _PICK[b * 9 + k * 3 + j] != 9
            ]
            if len(ks) > 1:
                raise ValueError(f"rotation order {order}: entry {i, j} sums {len(ks)} products")
            if ks:
                pa[i * 3 + j] = _PICK[a * 9 + i * 3 + ks[0]]
                pb[i * 3 + j] = _PICK[b * 9 + ks[0] * 3 + j]
    out = np.concatenate([pa, pb, _PICK[c * 9 : c * 9 + 9]])
    out.flags.writeable = False
    return out


def _rotations(picked: np.ndarray) -> np.ndarray:
    """``R_a @ R_b @ R_c`` from each row's :func:`_order_picks` of a :func:`_trig_table`
    (..., 27): (..., 3, 3). ``R_a @ R_b`` entry by entry: its one product plus +0.0 (the
    matrix product's sum adds the other, zero, terms to it: a -0.0 product comes out +0.0),
    or 0 * 0 + 0.0, the numbers ``@`` gives for it, without a 3x3 product per matrix; then
    ``@ R_c`` (tests/test_skeleton_poses.py: the chain of matrix products to the bit)."""
    shape = picked.shape[:-1] + (3, 3)
    ab = picked[..., :9] * picked[..., 9:18]
    ab += 0.0
    return ab.reshape(shape) @ np.ascontiguousarray(picked[..., 18:]).reshape(shape)


def local_poses(fig: Figure, angles_deg: np.ndarray, limbs=None, memo: bool = True) -> np.ndarray:
    """Limb poses in their parents' frames, ``T(offset) @ R``, ``R = R_a @ R_b @ R_c`` in each
    limb's rotation order: the products :meth:`SkeletonPool.solve` makes (it calls this), so
    a caller that predicts poses gets its numbers exactly.

    Parameters
    ----------
    angles_deg : (..., L, 3) float, degrees
        Every limb's angles (``limbs`` None); or (N, 3), the angles of ``limbs``.
    limbs : (N,) int, optional
        Limb indices, in any order and with repeats.
    memo : bool
        Keep the layout of ``limbs`` for the next call (the prediction's few chains, asked
        again and again); False for sets of limbs that seldom come again (the limbs that moved
        in a frame), which would push those out.

    Returns
    -------
    (..., L, 4, 4) or (N, 4, 4) float
    """
    ang = np.asarray(angles_deg, dtype=float)
    src = _trig_table(np.radians(ang))
    if limbs is None:
        out = np.zeros(ang.shape[:-1] + (4, 4))
        lead = ang.shape[:-2]
        picks = src.reshape(lead + (-1,)).take(_figure_picks(fig), axis=-1)
        out[..., :3, :3] = _rotations(picks.reshape(lead + (len(fig.offsets), 27)))
        out[..., :3, 3] = fig.offsets
        out[..., 3, 3] = 1.0
        return out
    limbs = np.asarray(limbs, dtype=np.intp)
    at, offsets = _limb_layout(fig, limbs.tobytes()) if memo else _layout(fig, limbs)
    out = np.zeros((len(limbs), 4, 4))
    out[:, :3, :3] = _rotations(src.reshape(-1).take(at).reshape(-1, 27))
    out[:, :3, 3] = offsets
    out[:, 3, 3] = 1.0
    return out


@functools.lru_cache(maxsize=64)
def _figure_picks(fig: Figure) -> np.ndarray:
    """(L * 27,): for a figure's limbs' :func:`_trig_table` rows, flattened, each limb's
    :func:`_order_picks` of its rotation order (a memo per figure)."""
    of = _groups_of(fig)
    picks = [_order_picks(tuple(order)) for order, _ in fig.order_groups]
    out = np.concatenate([li * 11 + picks[g] for li, g in enumerate(of.tolist())])
    out.flags.writeable = False
    return out


@functools.lru_cache(maxsize=128)  # lane_25 and the bar ask for 115 layouts
def _limb_layout(fig: Figure, limbs: bytes):
    """For :func:`local_poses` of the limbs ``limbs`` (an intp array's bytes), N of them:
    where each one's :func:`_order_picks` lie in their flattened :func:`_trig_table` rows
    (N * 27,), and their offsets (N, 3). A memo: callers ask for the same few chains again
    and again."""
    return _layout(fig, np.frombuffer(limbs, dtype=np.intp))


def _layout(fig: Figure, idx: np.ndarray):
    """:func:`_limb_layout` of the limbs ``idx`` (N,) intp, made afresh."""
    of = _groups_of(fig)[idx]
    picks = np.stack([_order_picks(tuple(order)) for order, _ in fig.order_groups])
    at = (np.arange(len(idx))[:, None] * 11 + picks[of]).ravel()
    offsets = fig.offsets[idx]
    at.flags.writeable = offsets.flags.writeable = False
    return at, offsets
