"""The arm chain of the reach solver: its geometry read from a figure (:class:`ArmChain`),
the solver's answers (:class:`ReachSolution`, :class:`ReachBatch`) and the arm's forward
kinematics (:func:`arm_forward`)."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field

import numpy as np

from bas.errors import UnreachableGoal
from bas.figure import Figure
from bas.geometry import rotations3_x, rotations3_y, rotations3_z

_CHAINS: weakref.WeakKeyDictionary[Figure, dict] = weakref.WeakKeyDictionary()


def arm_dofs(side: str) -> tuple[tuple[str, str], ...]:
    """The six DOFs of one arm in solution order: ``(limb, axis)`` pairs."""
    s = _side(side)
    return (
        (f"{s}_arm", "X"),
        (f"{s}_arm", "Y"),
        (f"{s}_arm", "Z"),
        (f"{s}_biceps", "Z"),
        (f"{s}_hand", "X"),
        (f"{s}_hand", "Z"),
    )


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
    def from_figure(cls, figure: Figure, side: str = "r") -> ArmChain:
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
        if (
            figure.parents[bic] != arm
            or figure.parents[hand] != bic
            or not dof[arm].all()
            or figure.limbs[arm].order != "XYZ"
            or tuple(dof[bic]) != (False, False, True)
            or tuple(dof[hand]) != (True, False, True)
            or figure.limbs[hand].order.index("X") > figure.limbs[hand].order.index("Z")
        ):
            raise ValueError(
                f"figure {figure.name!r}: {s}_arm/{s}_biceps/{s}_hand is not the "
                "seed's arm (arm X/Y/Z in XYZ order, biceps Z, hand X then Z)"
            )
        lim = figure.limits
        limits = np.array(
            [lim[arm, 0], lim[arm, 1], lim[arm, 2], lim[bic, 2], lim[hand, 0], lim[hand, 2]],
            dtype=float,
        )
        ro = _readonly
        chain = cls(
            s,
            (arm, bic, hand),
            int(figure.parents[arm]),
            ro(figure.offsets[arm].copy()),
            ro(figure.offsets[bic].copy()),
            ro(figure.offsets[hand].copy()),
            ro(figure.tips[hand].copy()),
            ro(limits),
            -1.0 if s == "r" else 1.0,
        )
        cache[s] = chain
        return chain

    @property
    def dofs(self) -> tuple[tuple[str, str], ...]:
        return arm_dofs(self.side)

    def stretched_length(self, tool: np.ndarray | None = None) -> float:
        """The farthest the tool point can be from the shoulder joint, metres (the fully
        stretched arm: every link and the tool in one line)."""
        t = self.hand_tip if tool is None else np.asarray(tool, dtype=float)
        return float(np.linalg.norm(self.elbow) + np.linalg.norm(self.wrist) + np.linalg.norm(t))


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

    def require(self) -> ReachSolution:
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
        ang = (
            {}
            if np.isnan(self.angles[i]).any()
            else {d: float(a) for d, a in zip(self.dofs, self.angles[i])}
        )
        return ReachSolution(
            bool(self.ok[i]),
            ang,
            self.reason[i],
            float(self.tip_error_m[i]),
            self.elbow_world[i].copy(),
            self.tip_world[i].copy(),
        )


# -- forward kinematics of the arm ---------------------------------------------------------
def _joint2world(chain: ArmChain, parent2world: np.ndarray) -> np.ndarray:
    """The arm's joint frame in the world: at rest a limb has its parent's orientation."""
    j = np.array(parent2world, dtype=float, copy=True)
    j[..., :3, 3] = j[..., :3, 3] + np.einsum("...ij,j->...i", j[..., :3, :3], chain.joint_offset)
    return j


def arm_forward(
    chain: ArmChain,
    parent2world: np.ndarray,
    angles_deg: np.ndarray,
    tool: np.ndarray | None = None,
) -> dict[str, np.ndarray]:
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
    return {
        "elbow": np.einsum("nij,nj->ni", rj, elbow_j) + oj,
        "tip": np.einsum("nij,nj->ni", rj, tip_j) + oj,
    }
