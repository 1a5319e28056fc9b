"""Goal-directed arm reach: Korein's analytic method as the seed applies it (4.3.5, 4.3.6).

The chain is *arm* (X, Y, Z at the shoulder, ``R = Rx @ Ry @ Rz``), *biceps* (Z only: the
elbow) and *hand* (X and Z), for either side. Given the world pose of the arm's parent (the
shoulder limb) and a goal point, :func:`solve_reach` finds the six angles that put the *tool
point* (by default the hand's tip) on the goal, one DOF at a time from proximal to distal
(seed Figure 4-13):

i.   reachability: a goal farther from the shoulder joint than the fully stretched arm, or
     nearer than the most folded one, is refused (``ok=False`` with the reason);
ii.  arm X, the "open wing": kept where it is, closed to ``wing_max_deg`` when wider; if the
     rest of the chain cannot reach the goal within its limits from there, X moves only as
     much as necessary (Korein: adjust q_i just enough that W_{i+1} contains the goal);
iii. the goal is expressed in the frame of the arm after its X rotation (the seed's alignment
     with the world axes, equation 3's idea: the whole arm and the goal rotated together);
iv.  the *segment* from the elbow to the tool point, hand X/Z included, is a fixed vector
     ``w`` of the biceps frame (current hand angles first, then straight, then other angles);
vii. the elbow (biceps Z) from the triangle shoulder-elbow-goal: ``|o_b + Rz(e) w| = |g|``;
vi.  arm Z from the two circles (arm about the shoulder, segment about the goal): the tool
     point's height in the arm's Y axis must equal the goal's; of the two intersections the
     lower elbow is preferred;
v.   arm Y, the turn about the arm's long axis that brings the tool point into the plane of
     the arm and the goal.

(vii is solved before vi because the segment's length fixes the elbow angle alone; the
composition is the seed's.) Every candidate is checked against the joint limits at every DOF;
when the analytic answer breaks a limit, the alternatives the geometry gives (the other circle
intersection, the other elbow branch, other wing angles, other hand angles) are tried, and
otherwise the goal is reported unreachable with the DOF that stands in the way.

Conventions: world right-handed, Y up, metres; angles in degrees at the API, radians inside.
The rotation at a joint composes as the figure says (arm: ``Rx @ Ry @ Rz``, hand: X before
Z). A limb's frame has its origin at its proximal joint. This module needs numpy only.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np

from bas.figure import Figure
from bas.geometry import rotations3_x, rotations3_y, rotations3_z

__all__ = ["UnreachableGoal", "ArmChain", "ReachSolution", "ReachBatch", "solve_reach",
           "solve_reach_batch", "arm_forward", "hand_angles_aligning", "arm_dofs"]

_LIMIT_TOL_DEG = 1e-7
_REFINE_SEEDS = 8
_X_CHUNK = 6  # wing candidates evaluated together, at least
_X_AMORTISE = 20_000  # ... or enough for about this many candidates at once
_CHUNK = 200_000  # candidates evaluated at once (each carries ~20 float64 temporaries)
_X_STEP_DEG = 5.0
# Hand X/Z grids (degrees) tried after the straight and current hand, coarse then fine: the
# configurations that reach a goal near the limits of arm Z and the elbow can be a band only
# a few degrees wide in hand Z.
_HAND_GRID_AXES = (((-30.0, -15.0, 0.0, 15.0, 30.0), tuple(np.arange(-70.0, 71.0, 17.5))),
                   ((-30.0, -15.0, 0.0, 15.0, 30.0), tuple(np.arange(-70.0, 71.0, 5.0))))


_CHAINS: "weakref.WeakKeyDictionary[Figure, dict]" = weakref.WeakKeyDictionary()


class UnreachableGoal(ValueError):
    """A goal no configuration of the arm within its joint limits reaches; the message says
    why (beyond the stretched arm, too close, or which DOF's limit stands in the way)."""


def arm_dofs(side: str) -> tuple[tuple[str, str], ...]:
    """The six DOFs of one arm in solution order: ``(limb, axis)`` pairs."""
    s = _side(side)
    return ((f"{s}_arm", "X"), (f"{s}_arm", "Y"), (f"{s}_arm", "Z"), (f"{s}_biceps", "Z"),
            (f"{s}_hand", "X"), (f"{s}_hand", "Z"))


def _side(side: str) -> str:
    s = str(side).lower()
    if s in ("r", "right"):
        return "r"
    if s in ("l", "left"):
        return "l"
    raise ValueError(f"side must be 'r'/'right' or 'l'/'left', got {side!r}")


# -- the chain's geometry ------------------------------------------------------------------
@dataclass(frozen=True)
class ArmChain:
    """The geometry of one arm of a figure, read from its limb definitions.

    Attributes
    ----------
    side : str
        "r" or "l".
    limbs : (3,) int
        Figure indices of arm, biceps, hand.
    parent : int
        Index of the arm's parent limb (the shoulder).
    joint_offset : (3,) float
        The arm's joint in the parent's frame, metres.
    elbow : (3,) float
        The biceps joint in the arm's frame (``o_b``), metres.
    wrist : (3,) float
        The hand joint in the biceps frame (``o_h``), metres.
    hand_tip : (3,) float
        The hand's tip in the hand's frame, metres.
    limits : (6, 2) float
        Degrees, in :func:`arm_dofs` order.
    abduction_sign : float
        -1 for the right arm (opening the wing is -X), +1 for the left.
    """

    side: str
    limbs: tuple[int, int, int]
    parent: int
    joint_offset: np.ndarray
    elbow: np.ndarray
    wrist: np.ndarray
    hand_tip: np.ndarray
    limits: np.ndarray
    abduction_sign: float

    @classmethod
    def from_figure(cls, figure: Figure, side: str = "r") -> "ArmChain":
        """Read the arm of ``side`` from ``figure``.

        Raises
        ------
        ValueError
            If the figure has no ``<s>_arm``/``<s>_biceps``/``<s>_hand`` chain of the seed's
            shape (arm X/Y/Z composed XYZ, biceps Z only, hand X and Z with X first).
        """
        s = _side(side)
        cache = _CHAINS.setdefault(figure, {})
        if s in cache:
            return cache[s]
        try:
            arm, bic, hand = (figure.limb_index(f"{s}_{n}") for n in ("arm", "biceps", "hand"))
        except KeyError as e:
            raise ValueError(f"figure {figure.name!r} has no reaching arm: {e}") from None
        dof = figure.has_dof
        if (figure.parents[bic] != arm or figure.parents[hand] != bic
                or not dof[arm].all() or figure.limbs[arm].order != "XYZ"
                or tuple(dof[bic]) != (False, False, True)
                or tuple(dof[hand]) != (True, False, True)
                or figure.limbs[hand].order.index("X") > figure.limbs[hand].order.index("Z")):
            raise ValueError(f"figure {figure.name!r}: {s}_arm/{s}_biceps/{s}_hand is not the "
                             "seed's arm (arm X/Y/Z in XYZ order, biceps Z, hand X then Z)")
        lim = figure.limits
        limits = np.array([lim[arm, 0], lim[arm, 1], lim[arm, 2], lim[bic, 2], lim[hand, 0],
                           lim[hand, 2]], dtype=float)
        ro = _readonly
        chain = cls(s, (arm, bic, hand), int(figure.parents[arm]),
                    ro(figure.offsets[arm].copy()), ro(figure.offsets[bic].copy()),
                    ro(figure.offsets[hand].copy()), ro(figure.tips[hand].copy()), ro(limits),
                    -1.0 if s == "r" else 1.0)
        cache[s] = chain
        return chain

    @property
    def dofs(self) -> tuple[tuple[str, str], ...]:
        return arm_dofs(self.side)

    def stretched_length(self, tool: np.ndarray | None = None) -> float:
        """The farthest the tool point can be from the shoulder joint, metres (the fully
        stretched arm: every link and the tool in one line)."""
        t = self.hand_tip if tool is None else np.asarray(tool, dtype=float)
        return float(np.linalg.norm(self.elbow) + np.linalg.norm(self.wrist)
                     + np.linalg.norm(t))


def _readonly(a: np.ndarray) -> np.ndarray:
    a.flags.writeable = False
    return a


# -- results -------------------------------------------------------------------------------
@dataclass(frozen=True)
class ReachSolution:
    """The answer of :func:`solve_reach`.

    Attributes
    ----------
    ok : bool
        True when every angle is within its limits and the tool point is on the goal.
    angles : dict of (limb, axis) -> float
        Degrees; on failure the closest configuration found (within limits), or empty.
    reason : str
        Why it failed ("" when ok).
    tip_error_m : float
        Distance from the tool point to the goal with these angles, metres (inf if none).
    elbow_world, tip_world : (3,) float
        Where the elbow and the tool point end up, metres.
    align_error_deg : float
        With ``align``: the angle left between the aligned axes (0 without).
    """

    ok: bool
    angles: dict
    reason: str
    tip_error_m: float
    elbow_world: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    tip_world: np.ndarray = field(default_factory=lambda: np.full(3, np.nan))
    align_error_deg: float = 0.0

    def require(self) -> "ReachSolution":
        """Return self, or raise :class:`UnreachableGoal` with the reason."""
        if not self.ok:
            raise UnreachableGoal(self.reason)
        return self

    def vector(self, side: str) -> np.ndarray:
        """The angles as a (6,) array in :func:`arm_dofs` order (NaN when there are none)."""
        return np.array([self.angles.get(d, np.nan) for d in arm_dofs(side)])


@dataclass(frozen=True)
class ReachBatch:
    """The answer of :func:`solve_reach_batch` for N goals.

    Attributes
    ----------
    ok : (N,) bool
    angles : (N, 6) float64
        Degrees in ``dofs`` order; NaN where no configuration was found.
    tip_error_m : (N,) float64
        Tool-point error of ``angles`` (inf where NaN), metres.
    reason : tuple of str, length N
        "" where ok.
    elbow_world, tip_world : (N, 3) float64
    dofs : tuple of (limb, axis)
    """

    ok: np.ndarray
    angles: np.ndarray
    tip_error_m: np.ndarray
    reason: tuple[str, ...]
    elbow_world: np.ndarray
    tip_world: np.ndarray
    dofs: tuple[tuple[str, str], ...]

    def __len__(self) -> int:
        return len(self.ok)

    def solution(self, i: int) -> ReachSolution:
        ang = {} if np.isnan(self.angles[i]).any() else \
            {d: float(a) for d, a in zip(self.dofs, self.angles[i])}
        return ReachSolution(bool(self.ok[i]), ang, self.reason[i], float(self.tip_error_m[i]),
                             self.elbow_world[i].copy(), self.tip_world[i].copy())


# -- forward kinematics of the arm ---------------------------------------------------------
def _joint2world(chain: ArmChain, parent2world: np.ndarray) -> np.ndarray:
    """The arm's joint frame in the world: at rest a limb has its parent's orientation."""
    j = np.array(parent2world, dtype=float, copy=True)
    j[..., :3, 3] = j[..., :3, 3] + np.einsum("...ij,j->...i", j[..., :3, :3],
                                              chain.joint_offset)
    return j


def arm_forward(chain: ArmChain, parent2world: np.ndarray, angles_deg: np.ndarray,
                tool: np.ndarray | None = None) -> dict[str, np.ndarray]:
    """Forward kinematics of one arm (the seed's equation 1 restricted to the arm).

    Parameters
    ----------
    chain : ArmChain
    parent2world : (..., 4, 4) float64
        World pose of the arm's parent limb (the shoulder).
    angles_deg : (..., 6) float64
        Degrees in :func:`arm_dofs` order.
    tool : (3,) float, optional
        A point in the hand's frame (default: the hand's tip).

    Returns
    -------
    dict
        ``arm``, ``biceps``, ``hand``: (..., 4, 4) limb2world; ``elbow``, ``tip``: (..., 3).
    """
    ang = np.asarray(angles_deg, dtype=float)
    p2w = np.asarray(parent2world, dtype=float)
    shape = np.broadcast_shapes(p2w.shape[:-2], ang.shape[:-1])
    j = np.broadcast_to(_joint2world(chain, p2w), shape + (4, 4))
    ang = np.broadcast_to(ang, shape + (6,))
    r_arm = rotations3_x(ang[..., 0]) @ rotations3_y(ang[..., 1]) @ rotations3_z(ang[..., 2])
    r_bic = rotations3_z(ang[..., 3])
    r_hand = rotations3_x(ang[..., 4]) @ rotations3_z(ang[..., 5])

    def h(r, o):
        m = np.zeros(shape + (4, 4))
        m[..., :3, :3] = r
        m[..., :3, 3] = o
        m[..., 3, 3] = 1.0
        return m

    arm = j @ h(r_arm, np.zeros(3))
    bic = arm @ h(r_bic, chain.elbow)
    hand = bic @ h(r_hand, chain.wrist)
    t = chain.hand_tip if tool is None else np.asarray(tool, dtype=float)
    tip = np.einsum("...ij,j->...i", hand[..., :3, :3], t) + hand[..., :3, 3]
    return {"arm": arm, "biceps": bic, "hand": hand, "elbow": bic[..., :3, 3], "tip": tip}


def _tip_forward(chain: ArmChain, joint2world: np.ndarray, angles_deg: np.ndarray, tool):
    """The elbow and tool point (N, 3) of :func:`arm_forward`, computed with 3x3 rotations
    only (the solver's check of its own answer)."""
    a = angles_deg
    r_arm = rotations3_x(a[:, 0]) @ rotations3_y(a[:, 1]) @ rotations3_z(a[:, 2])
    r_bic = r_arm @ rotations3_z(a[:, 3])
    r_hand = r_bic @ rotations3_x(a[:, 4]) @ rotations3_z(a[:, 5])
    elbow_j = r_arm @ chain.elbow
    tip_j = elbow_j + r_bic @ chain.wrist + r_hand @ tool
    rj, oj = joint2world[:, :3, :3], joint2world[:, :3, 3]
    return {"elbow": np.einsum("nij,nj->ni", rj, elbow_j) + oj,
            "tip": np.einsum("nij,nj->ni", rj, tip_j) + oj}


# -- the analytic solution -----------------------------------------------------------------
def _trig_roots(a, b, k):
    """Both solutions x of ``a cos x + b sin x = k`` (radians, a last axis of 2) and whether
    they are real (a last axis of 1). With ``a = b = 0`` only ``k = 0`` is solvable (any x)."""
    r = np.hypot(a, b)
    c = k / np.maximum(r, 1e-12)
    d = np.arccos(np.minimum(np.maximum(c, -1.0), 1.0))[..., None]
    phi = np.arctan2(b, a)[..., None]
    return phi + _PM * d, (np.abs(c) <= 1.0 + 1e-9)[..., None]


_PM = np.array([-1.0, 1.0])
_PM.flags.writeable = False


def _into_limits(x_deg, lo, hi):
    """Represent angles (any turn) inside [lo, hi] where possible; returns (angle, excess),
    excess being the circular distance to the interval in degrees (0 when inside)."""
    lo = np.where(np.isfinite(lo), lo, -180.0)
    span = np.where(np.isfinite(hi), hi, lo + 360.0)
    x = lo + np.mod(x_deg - lo, 360.0)
    over = x - span
    excess = np.where(over <= 0.0, 0.0, np.minimum(over, lo + 360.0 - x))
    # Prefer the in-range neighbour below lo when that is nearer (x just under lo wraps high).
    x = np.where((over > 0.0) & (lo + 360.0 - x < over), x - 360.0, x)
    return x, excess


def _candidates(chain: ArmChain, g, xa_deg, hands_deg, tool, joint_rot_y):
    """Every analytic configuration for goals ``g`` (N, 3) in the arm's joint frame.

    Parameters
    ----------
    xa_deg : (N, KX) arm X candidates; hands_deg : (N, KH, 2) hand X/Z candidates.
    joint_rot_y : (N, 3) the world-Y row of the joint frame's rotation (elbow height).

    Returns
    -------
    angles (N, KX, KH, 2, 2, 6) deg, excess (same shape without 6) deg (inf: no real root),
    elbow_y (N, KX, KH, 2, 2) world height of the elbow above the shoulder joint.
    """
    ob, oh = chain.elbow, chain.wrist
    hx, hz = np.radians(hands_deg[..., 0]), np.radians(hands_deg[..., 1])
    # iv. the segment elbow -> tool point in the biceps frame: w = o_h + Rx(hx) Rz(hz) tool.
    ch, sh = np.cos(hz), np.sin(hz)
    tx, ty, tz = tool
    ux, uy, uz = tx * ch - ty * sh, tx * sh + ty * ch, tz  # Rz(hz) tool
    cx, sx = np.cos(hx), np.sin(hx)
    wx, wy, wz = oh[0] + ux, oh[1] + uy * cx - uz * sx, oh[2] + uy * sx + uz * cx  # (N, KH)
    # vii. the elbow from the triangle: |o_b + Rz(e) w|^2 = |g|^2 is a cos e + b sin e = k.
    gg = np.einsum("ni,ni->n", g, g)[:, None]
    ww = wx * wx + wy * wy + wz * wz
    a = ob[0] * wx + ob[1] * wy
    b = ob[1] * wx - ob[0] * wy
    k = 0.5 * (gg - ob @ ob - ww) - ob[2] * wz
    e, e_real = _trig_roots(a, b, k)  # (N, KH, 2)
    ce, se = np.cos(e), np.sin(e)
    wx_, wy_, wz_ = wx[..., None], wy[..., None], wz[..., None]
    px = ob[0] + wx_ * ce - wy_ * se  # the tool point in the arm frame, (N, KH, 2)
    py = ob[1] + wx_ * se + wy_ * ce
    pz = ob[2] + wz_  # (N, KH, 1): Rz(e) keeps z
    # iii. the goal in the frame of the arm after its X rotation (g1 = Rx(a)^T g).
    xa = np.radians(xa_deg)
    ca, sa = np.cos(xa), np.sin(xa)  # (N, KX)
    g1x = g[:, 0:1]  # (N, 1)
    g1y = ca * g[:, 1:2] + sa * g[:, 2:3]
    g1z = -sa * g[:, 1:2] + ca * g[:, 2:3]
    # vi. arm Z: the tool point's height along the arm's Y axis equals the goal's
    # (px sin c + py cos c = g1y): the two circle intersections.
    P = (slice(None), None, slice(None), slice(None))  # (N, 1, KH, 2)
    G = (slice(None), slice(None), None, None)  # (N, KX, 1, 1)
    c, c_real = _trig_roots(py[P], px[P], g1y[G])  # (N, KX, KH, 2, 2)
    cc, sc = np.cos(c), np.sin(c)
    qx = px[P][..., None] * cc - py[P][..., None] * sc
    qz = pz[P][..., None]
    # v. arm Y: turn about the arm's long axis so the tool point comes into the plane of the
    # arm and the goal (Ry maps (qx, qz) onto (g1x, g1z)).
    by = np.arctan2(g1x[G][..., None], g1z[G][..., None]) - np.arctan2(qx, qz)
    shape = c.shape
    ang = np.empty(shape + (6,))
    ang[..., 0] = xa_deg[G][..., None]
    ang[..., 1] = np.degrees(by)
    ang[..., 2] = np.degrees(c)
    ang[..., 3] = np.degrees(e)[P][..., None]
    H = (slice(None), None, slice(None), None, None)  # (N, 1, KH, 1, 1)
    ang[..., 4] = hands_deg[..., 0][H]
    ang[..., 5] = hands_deg[..., 1][H]
    ang, excess = _into_limits(ang, chain.limits[:, 0], chain.limits[:, 1])
    excess = excess.sum(-1)  # degrees outside the limits, summed over the six DOFs
    real = e_real[P][..., None] & c_real
    excess = np.where(real, excess, np.inf)
    # The elbow's world height above the shoulder joint: R_joint Rx Ry Rz o_b.
    ex = ob[0] * cc - ob[1] * sc
    ey = ob[0] * sc + ob[1] * cc
    ez = ob[2]
    cb, sb = np.cos(by), np.sin(by)
    ex, ez = ex * cb + ez * sb, -ex * sb + ez * cb
    ca_, sa_ = ca[G][..., None], sa[G][..., None]
    ey, ez = ey * ca_ - ez * sa_, ey * sa_ + ez * ca_
    ry = joint_rot_y[:, None, None, None, None, :]
    elbow_y = ry[..., 0] * ex + ry[..., 1] * ey + ry[..., 2] * ez
    return ang, excess, elbow_y


def _x_candidates(chain: ArmChain, x_pref: np.ndarray, step_deg: float) -> np.ndarray:
    """Arm X candidates (N, KX): the preferred wing first, then the grid over the limits in
    order of distance from it (Korein: change q_1 only as much as necessary)."""
    lo, hi = chain.limits[0]
    grid = np.arange(np.ceil(lo / step_deg) * step_deg, hi + 1e-9, step_deg)
    grid = np.unique(np.concatenate([grid, [lo, hi]]))
    d = np.abs(grid[None, :] - x_pref[:, None])
    order = np.argsort(d, axis=1, kind="stable")
    return np.concatenate([x_pref[:, None], grid[order]], axis=1)


def _hand_grid(axes) -> np.ndarray:
    hx, hz = np.meshgrid(*axes, indexing="ij")
    g = np.stack([hx.ravel(), hz.ravel()], -1)
    return _readonly(g[np.argsort(np.abs(g).sum(1), kind="stable")])


_HAND_GRIDS = tuple(_hand_grid(a) for a in _HAND_GRID_AXES)


def _as_current(chain: ArmChain, current, n: int) -> np.ndarray:
    """Current arm angles (N, 6) degrees from a figure-shaped (L, 3)/(N, L, 3) array, a
    (6,)/(N, 6) vector, a dict of (limb, axis) -> deg, or None (rest)."""
    if current is None:
        return np.zeros((n, 6))
    if isinstance(current, dict):
        return np.broadcast_to(np.array([float(current.get(d, 0.0)) for d in chain.dofs]),
                               (n, 6)).copy()
    c = np.asarray(current, dtype=float)
    if c.shape[-1] == 6 and c.ndim <= 2:
        return np.broadcast_to(c, (n, 6)).copy()
    arm, bic, hand = chain.limbs
    v = np.stack([c[..., arm, 0], c[..., arm, 1], c[..., arm, 2], c[..., bic, 2],
                  c[..., hand, 0], c[..., hand, 2]], -1)
    return np.broadcast_to(v, (n, 6)).copy()


def _select(chain, g, xa, hands, tool, ry, seeds=1):
    """The best feasible configuration per goal of the candidate sets (see
    :func:`_candidates`; NaN where none), and the least-violating candidate (its limit excess
    in degrees and its angles; with ``seeds`` > 1 the that many best, (n, seeds[, 6])), which
    the refinement starts from."""
    ang, excess, elbow_y = _candidates(chain, g, xa, hands, tool, ry)
    n, kx, kh = ang.shape[:3]
    feasible = excess <= _LIMIT_TOL_DEG
    # Preference: the nearest wing (X index), then the hand candidate, then the lower elbow
    # (the "lower" circle intersection of step vi; elbow_y is within +-0.3 m).
    ix = np.arange(kx)[None, :, None, None, None]
    ih = np.arange(kh)[None, None, :, None, None]
    cost = np.where(feasible, ix * 100.0 + ih * 1.0 + 0.5 * elbow_y, np.inf).reshape(n, -1)
    best = np.argmin(cost, axis=1)
    flat = ang.reshape(n, -1, 6)
    rows = np.arange(n)
    found = np.isfinite(cost[rows, best])
    out = np.where(found[:, None], flat[rows, best], np.nan)
    ex = excess.reshape(n, -1)
    if seeds == 1:
        least = np.argmin(ex, axis=1)
        return out, found, ex[rows, least], flat[rows, least]
    least = np.argsort(ex, axis=1)[:, :seeds]
    return out, found, np.take_along_axis(ex, least, 1), flat[rows[:, None], least]


_OFFSETS3 = np.array([0.0, -1.0, 1.0])
_OFFSETS_HAND = _readonly(np.stack(np.meshgrid(_OFFSETS3, _OFFSETS3, indexing="ij"),
                                   -1).reshape(-1, 2))


def _refine(chain, g, tool, ry, params, excess, step, iterations=40):
    """Pattern search over the three free parameters (wing X, hand X, hand Z) for goals the
    grids missed: every probe is an exact analytic configuration, and the search minimises its
    largest limit excess until one is within the limits. Returns (angles, found)."""
    n = len(g)
    lim = chain.limits
    d = np.broadcast_to(np.asarray(step, dtype=float), (n, 3)).copy()
    angles = np.full((n, 6), np.nan)
    todo = np.arange(n)
    for _ in range(iterations):
        if todo.size == 0:
            break
        p = params[todo]
        xa = np.clip(p[:, 0:1] + d[todo, 0:1] * _OFFSETS3, *lim[0])
        hands = p[:, None, 1:3] + d[todo, None, 1:3] * _OFFSETS_HAND
        hands = np.clip(hands, lim[4:6, 0], lim[4:6, 1])
        out, found, lex, lang = _select(chain, g[todo], xa, hands, tool, ry[todo])
        angles[todo[found]] = out[found]
        better = lex < excess[todo] - 1e-12
        params[todo[better]] = lang[better][:, [0, 4, 5]]
        excess[todo[better]] = lex[better]
        d[todo[~better]] *= 0.5
        keep = ~found & (d[todo].max(1) > 1e-3)
        todo = todo[keep]
    return angles, ~np.isnan(angles[:, 0])


def solve_reach_batch(figure: Figure, parent2world: np.ndarray, goals_world: np.ndarray,
                      side: str = "r", current_angles=None, *, tool=None,
                      wing_max_deg: float = 45.0, hand: str = "free",
                      hand_angles: np.ndarray | None = None,
                      x_step_deg: float = _X_STEP_DEG) -> ReachBatch:
    """Solve the arm reach for N goals at once (vectorised :func:`solve_reach`).

    Parameters
    ----------
    figure : Figure
    parent2world : (4, 4) or (N, 4, 4) float64
        World pose of the arm's parent limb (``r_shoulder``/``l_shoulder``) for each goal.
    goals_world : (N, 3) float64
        Goal points in the world, metres.
    side : "r"/"right" or "l"/"left"
    current_angles : (L, 3) or (N, L, 3) degrees (an actor's ``angles``), (6,)/(N, 6) in
        :func:`arm_dofs` order, a dict of (limb, axis) -> deg, or None for the rest pose.
        The current arm X is the preferred wing; the current hand angles are tried first.
    tool : (3,) float, optional
        The point of the hand's frame to put on the goal (default: the hand's tip). A held
        object's point (``inv(hand2world) @ point``) makes it the end effector (seed 4.2.1).
    wing_max_deg : float
        The widest "open wing" (arm abduction) kept as it is; a wider one is closed to this
        (step ii's heuristic) before the search.
    hand : "free" or "keep"
        "keep" tries only the current hand angles (or ``hand_angles``).
    hand_angles : (2,) or (N, 2) degrees, optional
        Hand X/Z to use instead of the current ones.
    x_step_deg : float
        Grid step of the wing search.

    Returns
    -------
    ReachBatch

    Raises
    ------
    ValueError
        Bad side, shapes, or an arm that is not the seed's.
    """
    chain = ArmChain.from_figure(figure, side)
    goals = np.asarray(goals_world, dtype=float).reshape(-1, 3)
    n = len(goals)
    p2w = np.asarray(parent2world, dtype=float)
    if p2w.shape not in ((4, 4), (n, 4, 4)):
        raise ValueError(f"parent2world must be (4, 4) or ({n}, 4, 4), got {p2w.shape}")
    if hand not in ("free", "keep"):
        raise ValueError(f"hand must be 'free' or 'keep', got {hand!r}")
    tool = chain.hand_tip if tool is None else np.asarray(tool, dtype=float).reshape(3)
    j2w = np.broadcast_to(_joint2world(chain, p2w), (n, 4, 4))
    rj = j2w[:, :3, :3]
    g = np.einsum("nji,nj->ni", rj, goals - j2w[:, :3, 3])  # the goal in the joint frame
    cur = _as_current(chain, current_angles, n)
    lim = chain.limits
    # ii. the preferred wing: where it is, closed to wing_max_deg when opened wider.
    abd = chain.abduction_sign * np.clip(cur[:, 0], *lim[0])
    x_pref = chain.abduction_sign * np.minimum(abd, wing_max_deg)
    x_pref = np.clip(x_pref, *lim[0])
    h_cur = cur[:, 4:6] if hand_angles is None else \
        np.broadcast_to(np.asarray(hand_angles, dtype=float), (n, 2))
    h_cur = np.clip(h_cur, lim[4:6, 0], lim[4:6, 1])
    first_hands = h_cur[:, None] if hand == "keep" else \
        np.stack([h_cur, np.zeros_like(h_cur)], 1)
    ry = rj[:, 1, :]

    # i. reachability against the workspace (the stretched arm, the most folded one).
    dist = np.linalg.norm(g, axis=1)
    reach = chain.stretched_length(tool)
    beyond = dist > reach + 1e-9
    angles = np.full((n, 6), np.nan)
    least_excess = np.full(n, np.inf)
    least_angles = np.full((n, 6), np.nan)
    pending = np.flatnonzero(~beyond)
    # ii-vii with the preferred wing and hand; then other wings (nearest first); then other
    # hand angles; then a search between the grid points.
    def stages():
        yield x_pref[:, None], first_hands
        xs = _x_candidates(chain, x_pref, x_step_deg)
        yield xs, first_hands
        if hand == "free":
            for hg in _HAND_GRIDS:
                yield xs, np.concatenate([first_hands, np.broadcast_to(hg, (n,) + hg.shape)], 1)

    last = None
    for xa, hands in (stages() if pending.size else ()):
        last = xa, hands
        # The wings in order of preference, a few at a time: the nearest wing that reaches
        # wins, so the farther ones need not be computed. And about _CHUNK candidates at once.
        # (enough wings at once to amortise numpy's per-call cost when few goals are left)
        x_chunk = max(_X_CHUNK, -(-_X_AMORTISE // (4 * hands.shape[1] * pending.size)))
        for x0 in range(0, xa.shape[1], x_chunk):
            xc = xa[:, x0:x0 + x_chunk]
            per_goal = 4 * xc.shape[1] * hands.shape[1]
            size = max(1, _CHUNK // per_goal)
            solved = np.zeros(pending.size, dtype=bool)
            for k in range(0, pending.size, size):
                idx = pending[k:k + size]
                out, found, lex, lang = _select(chain, g[idx], xc[idx], hands[idx], tool,
                                                ry[idx])
                angles[idx[found]] = out[found]
                better = lex < least_excess[idx]
                least_excess[idx[better]] = lex[better]
                least_angles[idx[better]] = lang[better]
                solved[k:k + size] = found
            pending = pending[~solved]
            if pending.size == 0:
                break
        if pending.size == 0:
            break
    pending = pending[np.isfinite(least_excess[pending])]
    if pending.size and hand == "free":
        # Start from the few least-violating configurations of the last grid.
        k = _REFINE_SEEDS
        xa, hands = last
        _, _, lex, lang = _select(chain, g[pending], xa[pending], hands[pending], tool,
                                  ry[pending], seeds=k)
        k = lex.shape[1]
        rep = np.repeat(pending, k)
        out, found = _refine(chain, g[rep], tool, ry[rep], lang.reshape(-1, 6)[:, [0, 4, 5]],
                             lex.reshape(-1).copy(), (x_step_deg / 2, 2.5, 5.0))
        for j in np.flatnonzero(found)[::-1]:  # the best seed wins: write it last
            angles[rep[j]] = out[j]

    ok = ~np.isnan(angles[:, 0])
    fk = _tip_forward(chain, j2w, np.where(ok[:, None], angles, 0.0), tool)
    err = np.where(ok, np.linalg.norm(fk["tip"] - goals, axis=1), np.inf)
    ok &= err <= 1e-6
    reasons = [""] * n
    names = [f"{l} {a}" for l, a in chain.dofs]
    for i in np.flatnonzero(~ok):
        if beyond[i]:
            reasons[i] = (f"unreachable: the goal is {dist[i]:.3f} m from the {chain.side}_arm "
                          f"joint, beyond the fully stretched arm ({reach:.3f} m)")
        elif not np.isfinite(least_excess[i]):
            reasons[i] = (f"unreachable: the goal is {dist[i]:.3f} m from the {chain.side}_arm "
                          "joint, too close for the elbow to fold that far within its limits")
        elif not np.isnan(angles[i, 0]):
            reasons[i] = f"internal error: tool point {err[i]:.2e} m off the goal"
        else:
            la = least_angles[i]
            _, exc = _into_limits(la, lim[:, 0], lim[:, 1])
            k = int(np.argmax(exc))
            reasons[i] = (f"unreachable within the joint limits: the closest configuration "
                          f"needs {names[k]} = {la[k]:.1f} deg, outside "
                          f"[{lim[k, 0]:g}, {lim[k, 1]:g}]")
    return ReachBatch(ok, angles, err, tuple(reasons), np.where(ok[:, None], fk["elbow"], np.nan),
                      np.where(ok[:, None], fk["tip"], np.nan), chain.dofs)


def hand_angles_aligning(chain: ArmChain, biceps2world: np.ndarray, axis_hand, axis_world):
    """Hand X/Z (degrees, within limits) that turn ``axis_hand`` (a direction in the hand's
    frame) closest to ``axis_world``, given the forearm's world pose.

    Solves ``Rb @ Rx(hx) @ Rz(hz) @ u = v`` analytically: Rz keeps u's z, which fixes hx by
    ``v_z cos hx - v_y sin hx = u_z`` (v in the biceps frame), then hz turns the rest.

    Returns
    -------
    (2,) float64 degrees, and the angle left between the two axes in degrees.
    """
    u = np.asarray(axis_hand, dtype=float)
    u = u / np.linalg.norm(u)
    v = biceps2world[:3, :3].T @ (np.asarray(axis_world, dtype=float)
                                  / np.linalg.norm(axis_world))
    roots, real = _trig_roots(np.array(v[2]), np.array(-v[1]), np.array(u[2]))
    cands = list(roots) if real.all() else [np.arctan2(-v[1], v[2])]
    lim = chain.limits[4:6]
    best, best_err = np.zeros(2), np.inf
    for hx in cands:
        hx_deg = float(np.clip(_into_limits(np.degrees(hx), -180.0, 180.0)[0], *lim[0]))
        r = rotations3_x(hx_deg).T @ v
        hz = np.arctan2(r[1], r[0]) - np.arctan2(u[1], u[0])
        hz_deg = float(np.clip(_into_limits(np.degrees(hz), -180.0, 180.0)[0], *lim[1]))
        got = rotations3_x(hx_deg) @ rotations3_z(hz_deg) @ u
        err = float(np.degrees(np.arccos(np.clip(got @ v, -1.0, 1.0))))
        if err < best_err:
            best, best_err = np.array([hx_deg, hz_deg]), err
    return best, best_err


def solve_reach(figure: Figure, parent2world: np.ndarray, goal_world, side: str = "r",
                current_angles=None, *, tool=None, align=None, wing_max_deg: float = 45.0,
                hand: str = "free", align_iterations: int = 8) -> ReachSolution:
    """Put the hand's tip (or ``tool``) of one arm on a goal point (seed 4.3.6, i to vii).

    Parameters
    ----------
    figure : Figure
    parent2world : (4, 4) float64
        World pose of the arm's parent limb (``r_shoulder`` for the right arm), e.g.
        ``actor.limb2world("r_shoulder")``.
    goal_world : (3,) float
        The goal, world metres.
    side : "r"/"right" or "l"/"left"
    current_angles : optional
        The actor's angles (L, 3) degrees, or see :func:`solve_reach_batch`.
    tool : (3,) float, optional
        The point of the hand's frame to put on the goal (default: the hand's tip).
    align : pair of (3,) float, optional
        ``(axis_in_hand, axis_in_world)``: choose the hand's X/Z so that this hand direction
        points as near the world direction as the limits allow, e.g. a held glass's up axis
        and world +Y to carry it upright. Position always comes first.
    wing_max_deg, hand : see :func:`solve_reach_batch`.
    align_iterations : int
        Rounds of (hand angles from the forearm, then the arm for those hand angles).

    Returns
    -------
    ReachSolution
        ``ok=False`` with a reason when the goal is unreachable (never silently approximated);
        :meth:`ReachSolution.require` raises :class:`UnreachableGoal` then.
    """
    chain = ArmChain.from_figure(figure, side)
    p2w = np.asarray(parent2world, dtype=float)
    goal = np.asarray(goal_world, dtype=float).reshape(1, 3)
    batch = solve_reach_batch(figure, p2w, goal, side, current_angles, tool=tool,
                              wing_max_deg=wing_max_deg, hand=hand)
    sol = batch.solution(0)
    if align is None or not sol.ok:
        return sol
    axis_hand, axis_world = (np.asarray(v, dtype=float) for v in align)
    vec = batch.angles[0]
    best, best_err = sol, _align_error(chain, p2w, vec, axis_hand, axis_world)
    # Of every analytic configuration on the wing and hand grids, start from the one whose
    # hand is best aligned (a little preference for keeping the wing), then refine.
    if hand == "free":
        cand = _best_aligned(chain, p2w, goal[0], tool, axis_hand, axis_world, vec)
        if cand is not None:
            b = solve_reach_batch(figure, p2w, goal, side, cand, tool=tool, hand="keep",
                                  wing_max_deg=180.0)
            if b.ok[0]:
                err = _align_error(chain, p2w, b.angles[0], axis_hand, axis_world)
                if err < best_err:
                    vec, best, best_err = b.angles[0], b.solution(0), err
    for _ in range(int(align_iterations)):
        fk = arm_forward(chain, p2w, vec)
        h, _ = hand_angles_aligning(chain, fk["biceps"], axis_hand, axis_world)
        # Move the hand towards the aligning angles, less far when the arm cannot follow.
        moved = False
        for frac in (1.0, 0.5, 0.25, 0.125):
            cur = vec.copy()
            cur[4:6] = vec[4:6] + frac * (h - vec[4:6])
            b = solve_reach_batch(figure, p2w, goal, side, cur, tool=tool, hand="keep",
                                  wing_max_deg=180.0)
            if not b.ok[0]:
                continue
            err = _align_error(chain, p2w, b.angles[0], axis_hand, axis_world)
            if err < best_err - 1e-9:
                vec, moved = b.angles[0], True
                best, best_err = b.solution(0), err
                break
        if not moved or best_err < 1e-6:
            break
    return ReachSolution(best.ok, best.angles, best.reason, best.tip_error_m, best.elbow_world,
                         best.tip_world, float(best_err))


def _align_error(chain, p2w, vec, axis_hand, axis_world) -> float:
    hand = arm_forward(chain, p2w, vec)["hand"]
    a = hand[:3, :3] @ (axis_hand / np.linalg.norm(axis_hand))
    b = axis_world / np.linalg.norm(axis_world)
    return float(np.degrees(np.arccos(np.clip(a @ b, -1.0, 1.0))))


def _best_aligned(chain, p2w, goal, tool, axis_hand, axis_world, start):
    """The grid configuration (6,) reaching ``goal`` whose hand turns ``axis_hand`` nearest to
    ``axis_world`` (degrees of misalignment + 0.02 per degree of wing change), or None."""
    tool = chain.hand_tip if tool is None else np.asarray(tool, dtype=float).reshape(3)
    j2w = _joint2world(chain, p2w)
    g = (j2w[:3, :3].T @ (goal - j2w[:3, 3]))[None]
    xs = _x_candidates(chain, np.array([start[0]]), _X_STEP_DEG)
    hands = np.concatenate([start[None, 4:6], np.zeros((1, 2)), _HAND_GRIDS[-1]])[None]
    ang, excess, _ = _candidates(chain, g, xs, hands, tool, j2w[None, 1, :3])
    ang, excess = ang.reshape(-1, 6), excess.reshape(-1)
    ang = ang[excess <= _LIMIT_TOL_DEG]
    if len(ang) == 0:
        return None
    r = (rotations3_x(ang[:, 0]) @ rotations3_y(ang[:, 1]) @ rotations3_z(ang[:, 2])
         @ rotations3_z(ang[:, 3]) @ rotations3_x(ang[:, 4]) @ rotations3_z(ang[:, 5]))
    u = axis_hand / np.linalg.norm(axis_hand)
    v = j2w[:3, :3].T @ (axis_world / np.linalg.norm(axis_world))  # in the joint frame
    cos = np.clip((r @ u) @ v, -1.0, 1.0)
    cost = np.degrees(np.arccos(cos)) + 0.02 * np.abs(ang[:, 0] - start[0])
    return ang[int(np.argmin(cost))]
