"""Exact forward kinematics of hypothetical poses, for predicting where a swing goes.

While a foot is fixed, the body's world pose is ``foot2world @ inv(foot2floor) @ body2floor``
(the fix operator, :meth:`bas.skeleton.SkeletonPool.solve`), and ``foot2floor`` is the product
of the local poses of the few limbs between the floor frame and that foot: the body, then
pelvis, hip, femur, tibia and foot for the human figure. So a candidate swing needs the
forward kinematics of the body and the two leg chains only, not of the whole figure, and a
whole batch of candidates (every sample of every stage) costs a fixed handful of numpy
operations.

The products are the ones :class:`bas.skeleton.SkeletonPool` computes for those limbs, in the
same order (``R = R_a @ R_b @ R_c`` per limb, ``rel = rel[parent] @ local`` down the chain,
then ``fixed2world @ inv(rel[fixed]) @ rel[body]``): the same floating-point operations as a
traversal of a scratch pool of the whole figure, so the same results to the last bit (a
walker's choice between two mirror-image swings that tie exactly stays a tie), at a fraction
of the cost.
"""

from __future__ import annotations

import numpy as np

from bas.geometry import rigid_inverses
from bas.skeleton import SkeletonPool, each_times, local_poses
from bas.skills.walking._ballturn import ball_rel, ball_track, has_ball, plan_ball_turns
from bas.skills.walking._chains import rel_poses
from bas.skills.walking._gait import BallTurn, planned_swings, roll_flat, rolled
from bas.skills.walking._memo import Memo
from bas.skills.walking._phases import HumanSwing, interp_rows, plan_batch

# ---------------------------------------------------------------------------------------------
# Where a swing will leave the walker: exact forward kinematics of the keyframe poses.


#: What the predictions compute from a pose and its candidates alone (the swings' frames, their
#: poses relative to the floor frame), shared by the walkers that predict the same candidates
#: from poses equal to the bit (:class:`._memo.Memo`): only where each stands differs.
_SHARED = Memo(48)


class _Kinematics:
    """The body and leg chains of one figure, and where hypothetical poses put its body."""

    def __init__(self, figure, stage: int = 5):
        self.figure = figure
        self.stage = int(stage)  # frames a stage: a swing with human phases is planned per frame
        pool = SkeletonPool(figure)  # the rest pose, floor frame = identity
        pool.add(np.eye(4))
        zero = pool.limb2world[0]
        body = zero[figure.root]
        # foot2body of the feet-together stance: the rest position over each foot.
        self.rest_of = {s: rigid_inverses(zero[figure.index[f"{s}_foot"]]) @ body for s in "lr"}
        # heel2body of that stance: the heel limb lies level on the floor while the foot rolls
        # flat about it after a heel strike (the foot itself is still tilted then)
        self.heel = {s: f"{s}_heel" if f"{s}_heel" in figure.index else f"{s}_foot" for s in "lr"}
        self.rest_of_heel = {
            s: rigid_inverses(zero[figure.index[self.heel[s]]]) @ body for s in "lr"
        }
        # The limbs below the body down to each foot, proximal first.
        self.leg = {s: np.array(figure.chain(f"{s}_foot")[1:], dtype=np.intp) for s in "lr"}
        self._layouts: dict[tuple, tuple] = {}
        self._held: dict[tuple, list] = {}  # the local poses of limbs that hold still

    def rest_pose(self, actor, side: str) -> np.ndarray:
        """Where ``actor``'s body stands once its feet close over its support foot ``side``
        (4, 4, world): the feet-together stance about its heel limb, level on the floor even
        while the foot still rolls flat about it (the end of a swing with human phases), so
        the same point as about the foot once it is flat."""
        return actor.limb2world(self.heel[side]) @ self.rest_of_heel[side]

    def limbs(self, support: str) -> np.ndarray:
        """The limbs a swing's prediction needs: the body (root), then the support leg and
        the swing leg, each proximal first (1 + 2h,)."""
        swing = "l" if support == "r" else "r"
        return np.concatenate([[self.figure.root], self.leg[support], self.leg[swing]])

    def _layout(self, support: str, targets: list[dict]) -> tuple:
        """Where the targets of a swing's three keyframes (:func:`swing_targets`, whose keys
        depend on the legs only) go among the angles of :meth:`limbs`: for each keyframe
        ``(values, rows, cols, lo, hi)`` (the positions of its DOFs among all the targets'
        values, their row and axis, their limits), and the rows that any keyframe moves.
        Cached by the targets' keys."""
        key = (support, tuple(tuple(k) for k in targets))
        got = self._layouts.get(key)
        if got is None:
            fig = self.figure
            limbs = self.limbs(support)
            where = {li: row for row, li in enumerate(limbs.tolist())}
            frames, v0, moved = [], 0, set()
            for kf in targets:
                sel, rows, cols = [], [], []
                for v, (limb, axis) in enumerate(kf, start=v0):
                    li = fig.index[limb]
                    if li in where:
                        sel.append(v)
                        rows.append(where[li])
                        cols.append("XYZ".index(axis))
                v0 += len(kf)
                moved |= set(rows)
                li = limbs[rows]
                frames.append(
                    (
                        np.array(sel, dtype=np.intp),
                        np.array(rows, dtype=np.intp),
                        np.array(cols, dtype=np.intp),
                        fig.limits[li, cols, 0],
                        fig.limits[li, cols, 1],
                    )
                )
            got = self._layouts[key] = (frames, sorted(moved))
        return got

    def swing_track(
        self,
        support: str,
        support2world: np.ndarray,
        angles: np.ndarray,
        targets: list[list[dict]],
        samples: int,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Where the body goes during the swings whose three keyframes are ``targets`` (one
        :func:`swing_targets` list for each of K candidates, the same legs), from the figure
        pose ``angles`` (L, 3), with the support foot fixed at ``support2world`` in stages 1-2
        and the landing foot where it is at the end of stage 2 in stage 3. Each target is
        clamped to its DOF's limits, as a bend is; ``samples`` evenly spaced poses a stage
        (the angles interpolate linearly from keyframe to keyframe).

        A swing with human phases (a :class:`HumanSwing` in ``targets``, from
        :func:`swing_targets`) is planned frame by frame (:func:`plan_swing`, at
        :attr:`stage` frames a stage) and its frames forward-kinematicked with its fixes: the
        support heel, its toe from heel off, the landing heel from heel strike. A turn in
        place on the ball (a :class:`BallTurn`) is planned frame by frame too
        (:func:`plan_ball_turns`), with the support toe fixed to the end of stage 2 and the
        landing foot after (:func:`ball_track`); for a figure without a ball to turn on
        (:func:`has_ball`) it is the compass swing's turn (:meth:`BallTurn.compass`).

        Returns
        -------
        rest : (K, 2) the rest position over the landing foot (feet together)
        track : (K, 3 * samples, 2) the body's floor positions
        """
        ball = has_ball(self.figure, support)
        targets = [t.compass() if isinstance(t, BallTurn) and not ball else t for t in targets]
        planned = [i for i, t in enumerate(targets) if isinstance(t, (HumanSwing, BallTurn))]
        if planned:
            rest = np.empty((len(targets), 2))
            track = np.empty((len(targets), 3 * samples, 2))
            for kind, fn in ((HumanSwing, self._human_tracks), (BallTurn, self._ball_tracks)):
                some = [i for i in planned if isinstance(targets[i], kind)]
                if some:
                    rest[some], track[some] = fn(
                        support2world, angles, [targets[i] for i in some], samples
                    )
            rest_c = [i for i in range(len(targets)) if i not in set(planned)]
            if rest_c:
                r, t = self._compass_track(
                    support, support2world, angles, [targets[i] for i in rest_c], samples
                )
                rest[rest_c], track[rest_c] = r, t
            return rest, track
        return self._compass_track(support, support2world, angles, targets, samples)

    def _ball_tracks(self, support2world, angles, turns: list[BallTurn], samples: int):
        """Turns in place on the ball, all of the same leg: (rest (K, 2), track (K, 3 *
        samples, 2)), from their frames (:func:`plan_ball_turns`) forward-kinematicked with
        their fixes (:func:`ball_track`); the frames and their poses relative to the floor
        frame (:func:`ball_rel`) shared by the walkers that predict the same turns from the
        same pose (:data:`_SHARED`)."""
        w = turns[0].side
        key = (
            "ball",
            self.figure,
            self.stage,
            np.ascontiguousarray(angles, dtype=float).tobytes(),
            np.array([b.turn for b in turns], dtype=float).tobytes(),
            tuple(b.side for b in turns),
        )
        rel = _SHARED.get(key)
        if rel is None:
            a = plan_ball_turns(self.figure, angles, turns, self.stage)
            rel = ball_rel(self.figure, a, w, self.stage)
            _SHARED.put(key, rel)
        body, landing = ball_track(self.figure, support2world, rel, w, self.stage)
        n = body.shape[1] - 1
        pos = body[..., [0, 2], 3]
        t = np.arange(1, 3 * samples + 1) * (self.stage / samples)
        track = np.swapaxes(interp_rows(t, np.arange(n + 1), np.swapaxes(pos, 1, 2)), 1, 2)
        return (landing @ self.rest_of[w])[:, [0, 2], 3], track

    def _human_tracks(self, support2world, angles, swings: list[HumanSwing], samples: int):
        """Swings with human phases, all of the same leg: (rest (K, 2), track (K, 3 * samples,
        2)). Planned together (:func:`plan_batch`), their frames forward-kinematicked in one
        batch; what depends on the pose and the swings only (:meth:`_human_rel`) is shared by
        every walker that predicts the same swings from the same pose (:data:`_SHARED`)."""
        n, ic, phases, body, land_n = self._human_rel(angles, swings)
        w = swings[0].side
        inv_foot0, heel0 = phases[0][0], phases[0][1]
        base0 = support2world @ inv_foot0  # (K, 4, 4)
        bases = np.empty((len(swings), n + 1, 4, 4))
        fixed = base0 @ heel0
        # the fixed limb of each phase, frames lo .. hi; the next phase's, at hi
        for lo, hi, inv_at, nxt in phases[1:]:
            bases[:, lo : hi + 1] = each_times(fixed, inv_at)
            if nxt is not None:
                fixed = bases[:, hi] @ nxt
        pos = (bases @ body)[..., [0, 2], 3]  # (K, N + 1, 2)
        t = np.arange(1, 3 * samples + 1) * (self.stage / samples)
        track = np.swapaxes(interp_rows(t, np.arange(n + 1), np.swapaxes(pos, 1, 2)), 1, 2)
        # the landing heel (fixed, level on the floor; the foot still rolls flat about it)
        landing = bases[:, n] @ land_n
        return (landing @ self.rest_of_heel[w])[:, [0, 2], 3], track

    def _human_rel(self, angles, swings: list[HumanSwing]) -> tuple:
        """What :meth:`_human_tracks` needs that depends on the pose ``angles`` and the swings
        only, not on where the walker stands: ``(N, ic, phases, body (K, N + 1, 4, 4), the
        landing heel at N (K, 4, 4))``, ``phases`` the support foot's inverse and heel at frame
        0, then ``(lo, hi, inverses of the fixed limb's poses over frames lo .. hi, the next
        fixed limb's pose at hi or None)`` for each phase. Read-only, kept in :data:`_SHARED`."""
        fig = self.figure
        key = (
            "human",
            fig,
            self.stage,
            np.ascontiguousarray(angles, dtype=float).tobytes(),
            np.array([[sw.forward, sw.turn] for sw in swings], dtype=float).tobytes(),
            tuple(sw.side for sw in swings),
        )
        got = _SHARED.get(key)
        if got is not None:
            return got
        w = swings[0].side
        s = "l" if w == "r" else "r"
        # the same frames (heel off, heel strike) for every swing of a stage
        # each at the fraction its phases are planned at for its stride (:func:`gait_forward`)
        planned = planned_swings(fig, swings)
        a, ho, ic = plan_batch(fig, angles, planned, self.stage, solve_trailing=False)
        n = a.shape[1] - 1
        # the poses each phase needs, relative to the floor frame: the support leg's up to
        # heel strike (it holds the body until then), the swing leg's from it, the body's in
        # every frame (the same products as the whole batch's: a frame's do not depend on
        # another's)
        root = fig.names[fig.root]
        sup = rel_poses(fig, a[:, : ic + 1], (f"{s}_foot", f"{s}_heel", f"{s}_toe", root))
        land = rel_poses(fig, a[:, ic:], (f"{w}_heel", f"{w}_foot", root))
        body = np.concatenate([sup[root], land[root][:, 1:]], axis=1)
        phases: list = [(rigid_inverses(sup[f"{s}_foot"][:, 0]), sup[f"{s}_heel"][:, 0])]
        for lo, hi, rel, nxt in (
            (0, ho, sup[f"{s}_heel"], sup[f"{s}_toe"][:, ho]),
            (ho, ic, sup[f"{s}_toe"], land[f"{w}_heel"][:, 0]),
            (ic, n, land[f"{w}_heel"], None),
        ):
            at = rel[:, lo - ic : hi - ic + 1] if lo >= ic else rel[:, lo : hi + 1]
            phases.append((lo, hi, rigid_inverses(at), nxt))
        got = (n, ic, tuple(phases), body, land[f"{w}_heel"][:, n - ic])
        _SHARED.put(key, got)
        return got

    def _compass_track(self, support, support2world, angles, targets, samples):
        """:meth:`swing_track` for compass swings (three keyframes each)."""
        swing = "l" if support == "r" else "r"
        st = self.stage
        roll = None
        if rolled(self.figure, angles, support) != 0.0 and st > 1:
            # the support foot finishes its landing roll about the heel in frame 1 and is
            # fixed then: the swing's stage 1 runs from there, one frame shorter
            roll = (support2world, angles)
            support2world, angles = self._rolled_flat(support, support2world, angles)
        flat = np.array([[v for kf in tg for v in kf.values()] for tg in targets])
        key = (
            "compass",
            self.figure,
            st,
            support,
            roll is not None,
            samples,
            np.ascontiguousarray(angles, dtype=float).tobytes(),
            tuple(tuple(k) for k in targets[0]),
            flat.tobytes(),
        )
        rel = _SHARED.get(key)
        if rel is None:
            rel = self._compass_rel(support, angles, targets, flat, samples, roll is not None)
            _SHARED.put(key, rel)
        inv_s, root12, root3, inv_w, rel_w0 = rel
        body12 = each_times(support2world[None], inv_s.reshape(1, -1, 4, 4)).reshape(inv_s.shape)
        body12 = body12 @ root12
        landing = (support2world @ inv_s[:, -1]) @ rel_w0
        body3 = each_times(landing, inv_w) @ root3
        track = np.concatenate([body12[..., [0, 2], 3], body3[..., [0, 2], 3]], axis=1)
        if roll is not None:  # samples within frame 0-1: the foot rolling flat about the heel
            n = samples
            early = np.flatnonzero(np.arange(1, n + 1) * st < n)
            if early.size:
                track[:, early] = self._rolling(support, *roll, angles, early, n)
        rest = (landing @ self.rest_of[swing])[:, [0, 2], 3]
        return rest, track

    def _compass_rel(self, support, angles, targets, flat, samples: int, rolling: bool):
        """What :meth:`_compass_track` needs that depends on the pose ``angles`` (flat on the
        support foot) and the candidates' targets (``flat``: their values) only, not on where
        the walker stands: the support leg's poses over stages 1-2 inverted, the body's over
        stages 1-2 and 3, the swing leg's over stage 3 inverted (but its first) and its first,
        each relative to the floor frame. Read-only in use (:data:`_SHARED`)."""
        st = self.stage
        limbs = self.limbs(support)
        h = len(self.leg[support])
        frames, moved = self._layout(support, targets[0])
        keys = np.empty((len(targets), 4) + angles[limbs].shape)
        keys[:] = angles[limbs]
        for i, (sel, rows, cols, lo, hi) in enumerate(frames):
            keys[:, i + 1] = keys[:, i]
            keys[:, i + 1, rows, cols] = np.minimum(np.maximum(flat[:, sel], lo), hi)
        n = samples
        us = np.arange(1, n + 1)[:, None, None] / n
        u1 = us  # stage 1's progress at its samples; after a roll, from frame 1 on
        if rolling:
            u1 = np.maximum(us * st - 1.0, 0.0) / (st - 1)
        ang = np.concatenate(
            [
                keys[:, i, None]
                + (u1 if i == 0 else us) * (keys[:, i + 1, None] - keys[:, i, None])
                for i in range(3)
            ],
            axis=1,
        )  # (K, 3n, 1 + 2h, 3)
        # rel = rel[parent] @ local down each leg: the support leg over stages 1-2, the
        # swing leg from the end of stage 2. The local poses of the limbs that move only where
        # they are needed, of those that hold still once. The body's poses are the same for
        # the candidates with the same body keyframes (the same turn): them, and the limbs
        # that hold still just below the body, once for each such group.
        e = 2 * n - 1
        groups: dict[bytes, int] = {}
        which = np.array([groups.setdefault(k.tobytes(), len(groups)) for k in keys[:, :, 0]])
        firsts = np.unique(which, return_index=True)[1]
        parts = [ang[firsts, :, :1], ang[:, : e + 1, 1 : 1 + h], ang[:, e:, 1 + h :]]
        local = self._locals(limbs, moved, parts, keys[0, 0])
        root = np.broadcast_to(local[0], (len(firsts),) + ang.shape[1:2] + (4, 4))
        rel_s, rel_w = root[:, : e + 1], root[:, e:]
        top = 1
        while top <= h and local[top].ndim == 2 and local[h + top].ndim == 2:
            rel_s, rel_w, top = rel_s @ local[top], rel_w @ local[h + top], top + 1
        root, rel_s, rel_w = root[which], rel_s[which], rel_w[which]
        for j in range(top, h + 1):
            rel_s = rel_s @ local[j]
            rel_w = rel_w @ local[h + j]
        # the fix: body2world = fixed2world @ inv(rel[fixed]) @ rel[body]
        inv_s = rigid_inverses(rel_s)
        return inv_s, root[:, : e + 1], root[:, e + 1 :], rigid_inverses(rel_w[:, 1:]), rel_w[:, 0]

    def _rolling(self, support, support2world, angles, flat, early, n):
        """The body's floor position (2,) at the samples ``early`` (indices k: instants (k + 1)
        stage / n within frame 0-1) while the support foot rolls flat about its held heel, from
        ``angles`` (the pose now) to ``flat``, its foot's pose now ``support2world``."""
        fig = self.figure
        root = fig.names[fig.root]
        names = (f"{support}_foot", f"{support}_heel", root)
        t = ((early + 1) * self.stage / n)[:, None, None]
        poses = angles[None] + t * (flat - angles)[None]
        r0 = rel_poses(fig, angles, names)
        heel2world = support2world @ rigid_inverses(r0[names[0]]) @ r0[names[1]]
        r = rel_poses(fig, poses, names)
        body = heel2world @ rigid_inverses(r[names[1]]) @ r[names[2]]
        return body[:, [0, 2], 3]

    def _rolled_flat(self, support, support2world, angles):
        """The support foot's world pose and the figure's angles once the foot has rolled flat
        about its heel (:func:`roll_flat`), the heel holding: ``(support2world (4, 4), angles
        (L, 3))``."""
        fig = self.figure
        flat = roll_flat(fig, angles, support)
        names = (f"{support}_foot", f"{support}_heel")
        r0, r1 = rel_poses(fig, angles, names), rel_poses(fig, flat, names)
        heel2world = support2world @ rigid_inverses(r0[names[0]]) @ r0[names[1]]
        return heel2world @ rigid_inverses(r1[names[1]]) @ r1[names[0]], flat

    def _locals(
        self, limbs: np.ndarray, moved: list[int], parts: list[np.ndarray], now: np.ndarray
    ) -> list[np.ndarray]:
        """The local poses ``T(offset) R`` of ``limbs``: for those of rows ``moved``, at the
        angles of ``parts`` (the body's (G, S0, 1, 3), the support leg's (K, S1, h, 3), the
        swing leg's (K, S2, h, 3), degrees), each (G or K, S, 4, 4); for the others (4, 4), at
        ``now`` (1 + 2h, 3), kept while they hold."""
        out: list = [None] * len(limbs)
        still = [j for j in range(len(limbs)) if j not in moved]
        key = (limbs.tobytes(), tuple(still), now[still].tobytes())
        held = self._held.get(key)
        if held is None:
            if len(self._held) > 64:  # the still limbs' angles have changed many times
                self._held.clear()
            held = self._held[key] = [
                m[0]
                for m in _local_poses(
                    self.figure, limbs[still].tolist(), [now[j][None] for j in still]
                )
            ]
        for j, m in zip(still, held):
            out[j] = m
        h = parts[1].shape[2]
        blocks = [
            parts[0][:, :, 0] if j == 0 else parts[1 + (j - 1) // h][:, :, (j - 1) % h]
            for j in moved
        ]
        poses = _local_poses(self.figure, limbs[moved].tolist(), [b.reshape(-1, 3) for b in blocks])
        for j, b, m in zip(moved, blocks, poses):
            out[j] = m.reshape(b.shape[:-1] + (4, 4))
        return out


def _local_poses(fig, limbs: list[int], blocks: list[np.ndarray]) -> list[np.ndarray]:
    """``T(offset) R`` (N_i, 4, 4) of each limb of ``limbs`` at its angles ``blocks[i]``
    (N_i, 3), degrees: :func:`bas.skeleton.local_poses` in one batch."""
    sizes = [len(b) for b in blocks]
    poses = local_poses(fig, np.concatenate(blocks), np.repeat(limbs, sizes))
    return np.split(poses, np.cumsum(sizes)[:-1])
