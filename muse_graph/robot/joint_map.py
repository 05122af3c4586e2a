"""Matching a log's joint columns to a pinocchio model's configuration, by joint name."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from muse_graph.errors import RobotError

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]


@dataclass(frozen=True)
class JointMap:
    """Where each of a log's J joint columns goes in the model's q (nq,) and v (nv,).

    names: the log's J joint names, in the log's column order.
    cols: (K,) the log columns that the model has (all J unless unknown names were ignored).
    iq, iv: (K,) index of each used column's joint in q and in v (its first coordinate).
    continuous: (K,) True for URDF ``continuous`` joints, stored in q as (cos θ, sin θ).
    q_neutral: (nq,) the model's neutral configuration; joints the log lacks keep this value.
    nv: the model's velocity dimension. held: model joints absent from the log (held neutral).
    """

    names: tuple[str, ...]
    cols: I64
    iq: I64
    iv: I64
    continuous: NDArray[np.bool_]
    q_neutral: F64
    nv: int
    held: tuple[str, ...] = ()

    @property
    def nq(self) -> int:
        """Configuration dimension of the model."""
        return int(self.q_neutral.shape[0])

    def _check(self, x: ArrayLike, what: str) -> F64:
        a = np.asarray(x, dtype=float)
        if a.ndim == 1:
            a = a[None, :]
        if a.ndim != 2 or a.shape[1] != len(self.names):
            raise RobotError(
                f"{what} must be (N, {len(self.names)}) for joints {list(self.names)}, "
                f"got shape {np.shape(x)}"
            )
        return a

    def to_q(self, q_log: ArrayLike) -> F64:
        """Model configurations (N, nq) from logged joint positions q_log (N, J), rad or m."""
        ql = self._check(q_log, "q_log")[:, self.cols]
        q = np.tile(self.q_neutral, (ql.shape[0], 1))
        rev = ~self.continuous
        q[:, self.iq[rev]] = ql[:, rev]
        ic = self.iq[self.continuous]
        q[:, ic] = np.cos(ql[:, self.continuous])
        q[:, ic + 1] = np.sin(ql[:, self.continuous])
        return q

    def to_v(self, dq_log: ArrayLike) -> F64:
        """Model velocities (N, nv) from logged joint velocities dq_log (N, J), rad/s or m/s.

        Joints the log lacks get zero velocity; ignored unknown columns are skipped.
        """
        dl = self._check(dq_log, "dq_log")[:, self.cols]
        v = np.zeros((dl.shape[0], self.nv))
        v[:, self.iv] = dl
        return v

    def from_q(self, q: ArrayLike) -> F64:
        """Inverse of :meth:`to_q`: log columns (N, J) from configurations q (N, nq).

        Continuous joints come back as atan2(sin, cos), in (-pi, pi]. Ignored unknown columns
        are NaN.
        """
        qa = np.atleast_2d(np.asarray(q, dtype=float))
        if qa.shape[1] != self.nq:
            raise RobotError(f"q must be (N, {self.nq}), got shape {np.shape(q)}")
        used = qa[:, self.iq].copy()
        ic = self.iq[self.continuous]
        used[:, self.continuous] = np.arctan2(qa[:, ic + 1], qa[:, ic])
        out = np.full((qa.shape[0], len(self.names)), np.nan)
        out[:, self.cols] = used
        return out

    def from_v(self, v: ArrayLike) -> F64:
        """Inverse of :meth:`to_v`: log columns (N, J) from model velocities v (N, nv)."""
        va = np.atleast_2d(np.asarray(v, dtype=float))
        if va.shape[1] != self.nv:
            raise RobotError(f"v must be (N, {self.nv}), got shape {np.shape(v)}")
        out = np.full((va.shape[0], len(self.names)), np.nan)
        out[:, self.cols] = va[:, self.iv]
        return out
