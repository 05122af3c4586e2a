"""Inverse kinematics of one leg: closed form where the leg has the hip-knee shape, else
Levenberg-Marquardt on the leg's joints, always checked against pinocchio's forward kinematics.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator

import numpy as np
import pinocchio as pin
from numpy.typing import NDArray

from muse_graph.errors import RobotError
from muse_graph.robot.chain import SerialChain
from muse_graph.robot.ik import HipKneeLeg

F64 = NDArray[np.float64]

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_SLACK = 1e-9  # rad: tolerance on the URDF limits


class LegSolver:
    """IK of the foot frame ``frame_id`` of a fixed-base model over the joints ``joint_ids``.

    model, data: the pinocchio model and a Data to reuse. chain: the leg's 1-DoF chain (None if
    it has other joints); its closed form is used when it has the hip-x/thigh-y/knee-y shape.
    """

    def __init__(
        self,
        name: str,
        model: pin.Model,
        data: pin.Data,
        frame_id: int,
        joint_ids: tuple[int, ...],
        chain: SerialChain | None,
    ) -> None:
        self.name = name
        self.model, self.data, self.fid = model, data, frame_id
        self.joint_ids = joint_ids
        self.chain = chain
        self.hk = HipKneeLeg.from_chain(chain)
        self.iq = [int(model.idx_qs[j]) + k for j in joint_ids for k in range(model.nqs[j])]
        self.iv = np.array(
            [int(model.idx_vs[j]) + k for j in joint_ids for k in range(model.nvs[j])]
        )
        self.lo = np.asarray(model.lowerPositionLimit, dtype=float)[self.iq]
        self.hi = np.asarray(model.upperPositionLimit, dtype=float)[self.iq]
        self._bounds = [
            (float(a) - _SLACK, float(b) + _SLACK) for a, b in zip(self.lo, self.hi, strict=True)
        ]

    # ----------------------------------------------------------------------------- one target
    def solve(
        self, target: F64, base: F64, from_base: bool, tol: float, max_iter: int, limits: bool
    ) -> F64:
        """q (nq,) with the foot at target (3,); other joints from base (nq,).

        from_base: base holds a guess for this leg too (start there, prefer its branch).
        """
        if self.hk is not None:  # closed form, then checked (and polished) by pinocchio
            ref = base[self.iq] if from_base else self._mid_range()
            sol = self._pick_branch_one(target, ref, limits)
            if sol is not None:
                q = base.copy()
                q[self.iq] = sol
                q, err = self._lm(target, q, tol, max_iter)
                if err <= tol and (not limits or self._within_limits(q)):
                    return q
        best_err = np.inf
        # usually the first start converges; the grid guards against the other IK branches
        starts = itertools.chain([base] if from_base else [], self._starts(base))
        for q0 in starts:
            q, err = self._lm(target, q0, tol, max_iter)
            best_err = min(best_err, err)
            if err <= tol and (not limits or self._within_limits(q)):
                return q
        if best_err <= tol:
            raise RobotError(
                f"leg_ik: leg {self.name} reaches {target.tolist()} only outside its joint limits"
            )
        raise RobotError(
            f"leg_ik: leg {self.name} cannot reach {target.tolist()} m in the base "
            f"(closest {best_err:.3g} m away)"
        )

    def _lm(self, target: F64, q: F64, tol: float, max_iter: int) -> tuple[F64, float]:
        """Levenberg-Marquardt on the leg's joints; returns (q, final distance to target, m)."""
        model, data, fid, iv = self.model, self.data, self.fid, self.iv
        dv = np.zeros(model.nv)
        eye = np.eye(len(iv))
        lam = 1e-6
        J = pin.computeFrameJacobian(model, data, q, fid, _LWA)[:3, iv]
        e = target - data.oMf[fid].translation
        err = float(np.linalg.norm(e))
        for _ in range(max_iter):
            if err <= tol:
                break
            dv[iv] = np.linalg.solve(J.T @ J + lam * eye, J.T @ e)
            q_new = pin.integrate(model, q, dv)
            J_new = pin.computeFrameJacobian(model, data, q_new, fid, _LWA)[:3, iv]
            e_new = target - data.oMf[fid].translation
            err_new = float(np.linalg.norm(e_new))
            if err_new < err:  # accept, and move towards Gauss-Newton
                q, J, e, err = q_new, J_new, e_new, err_new
                lam = max(lam * 0.1, 1e-15)
            else:  # reject, and move towards gradient descent
                lam *= 10.0
                if lam > 1e8:
                    break
        return np.asarray(q, dtype=float), err

    def _starts(self, base: F64) -> Iterator[F64]:
        """Starting configurations: mid-range, then a 3-per-joint grid inside the limits.

        A 3-DoF leg has up to four IK branches (hip and knee flips); starting inside the limits
        from several places finds the one within them. Continuous joints use 0 and ±2.1 rad.
        """
        m = self.model
        per_joint: list[list[list[float]]] = []
        for j in self.joint_ids:
            iq0, nq = int(m.idx_qs[j]), int(m.nqs[j])
            lo, hi = float(m.lowerPositionLimit[iq0]), float(m.upperPositionLimit[iq0])
            if nq == 2:
                per_joint.append([[math.cos(a), math.sin(a)] for a in (0.0, 2.1, -2.1)])
            elif nq == 1 and math.isfinite(lo) and math.isfinite(hi) and hi - lo < 1e3:
                per_joint.append([[lo + f * (hi - lo)] for f in (0.5, 0.2, 0.8)])
            elif nq == 1:
                per_joint.append([[0.0], [1.0], [-1.0]])
            else:
                per_joint.append([list(base[iq0 : iq0 + nq])])
        combos = list(itertools.product(*per_joint))
        if len(combos) > 64:  # long chains: mid-range plus a fixed sample of the grid
            rng = np.random.default_rng(0)
            combos = [combos[0]] + [combos[i] for i in rng.choice(len(combos), 63, replace=False)]
        for combo in combos:
            q = base.copy()
            q[self.iq] = [x for vals in combo for x in vals]
            yield q

    def _within_limits(self, q: F64) -> bool:
        qi = q[self.iq]
        return bool(np.all(qi >= self.lo - _SLACK) and np.all(qi <= self.hi + _SLACK))

    def _mid_range(self) -> F64:
        finite = np.isfinite(self.lo) & np.isfinite(self.hi) & (self.hi - self.lo < 1e3)
        return np.where(finite, 0.5 * (self.lo + self.hi), 0.0)

    def _pick_branch_one(self, target: F64, ref: F64, limits: bool) -> list[float] | None:
        """The closed-form branch nearest ``ref`` (3,) (inside the limits if asked), or None.

        Pure Python: called once per leg_ik, where numpy's per-call overhead would dominate.
        """
        if self.hk is None:
            return None
        rf = [float(x) for x in ref]
        best, best_d = None, math.inf
        for sol in self.hk.branches_one(target):
            cand, inside = [], True
            for a, (lo_j, hi_j), r_j in zip(sol, self._bounds, rf, strict=True):
                # the 2*pi shift of the angle that lies within the limits, nearest the reference
                pick, pick_d = a, math.inf
                for s in (a, a - 2 * math.pi, a + 2 * math.pi):
                    if lo_j <= s <= hi_j and abs(s - r_j) < pick_d:
                        pick, pick_d = s, abs(s - r_j)
                inside = inside and pick_d < math.inf
                cand.append(pick)
            if limits and not inside:
                continue
            d = sum((c - r) ** 2 for c, r in zip(cand, rf, strict=True))
            if d < best_d:
                best, best_d = cand, d
        return best

    # ----------------------------------------------------------------------------- many targets
    def solve_batch(self, target: F64, q: F64, from_base: bool, tol: float, limits: bool) -> F64:
        """q (N, nq) with the foot at target (N, 3); q (N, nq) gives the other joints.

        The closed form runs for all rows at once and is checked by forward kinematics; rows
        that miss ``tol`` (and legs of other shapes) go through :meth:`solve` one by one.
        """
        q = q.copy()
        n = target.shape[0]
        todo = np.ones(n, dtype=bool)
        if self.hk is not None and self.chain is not None:
            ref = q[:, self.iq] if from_base else np.tile(self._mid_range(), (n, 1))
            sol, ok = self._pick_branch(target, ref, limits)
            q[np.ix_(np.flatnonzero(ok), np.asarray(self.iq))] = sol[ok]
            p, _ = self.chain.evaluate(q, self.model.nv)
            todo = ~ok | (np.linalg.norm(p - target, axis=1) > tol)
        for i in np.flatnonzero(todo):
            q[i] = self.solve(target[i], q[i], from_base, tol, 100, limits)
        return q

    def _pick_branch(self, target: F64, ref: F64, limits: bool) -> tuple[F64, NDArray[np.bool_]]:
        """Vectorised :meth:`_pick_branch_one`: branch (N, 3) nearest ref (N, 3), and ok (N,)."""
        if self.hk is None:
            return np.full((len(target), len(self.iq)), np.nan), np.zeros(len(target), bool)
        sols = self.hk.branches(target)  # (N, 4, 3)
        cand = sols[..., None] + 2 * np.pi * np.array([-1.0, 0.0, 1.0])  # (N, 4, 3, 3)
        with np.errstate(invalid="ignore"):
            inlim = (cand >= self.lo[:, None] - _SLACK) & (cand <= self.hi[:, None] + _SLACK)
            dist = np.abs(cand - ref[:, None, :, None])
            # per joint: the 2*pi shift inside the limits (else nearest ref), then per branch
            score = np.where(inlim, dist, dist + 1e6)
            score = np.where(np.isnan(score), np.inf, score)
        k = np.argmin(score, axis=-1)
        best = np.take_along_axis(cand, k[..., None], -1)[..., 0]  # (N, 4, 3)
        joint_ok = np.take_along_axis(inlim, k[..., None], -1)[..., 0]
        finite = np.isfinite(best).all(-1)
        good = finite & joint_ok.all(-1) if limits else finite
        total = np.where(good, np.sum((best - ref[:, None]) ** 2, -1), np.inf)
        b = np.argmin(total, axis=1)
        rows = np.arange(len(b))
        return best[rows, b], np.isfinite(total[rows, b])
