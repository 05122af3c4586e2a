"""Closed-form inverse kinematics of the common quadruped leg: hip about x, thigh and knee about y.

The leg (Unitree, and the built-in aliengo) is, in the base frame,

    p = h + Rx(q1) ( (0, d, 0) + Ry(q2) ( (0, 0, -l1) + Ry(q3) (0, 0, -l2) ) ),

with h the hip joint origin, d the lateral thigh offset and l1, l2 the thigh and calf lengths.
Writing the sagittal point as (u, d, w) with u = -l1 sin q2 - l2 sin(q2 + q3) and
w = -l1 cos q2 - l2 cos(q2 + q3):

- y^2 + z^2 = d^2 + w^2 gives w = ±sqrt(y^2 + z^2 - d^2), then q1 = atan2(z, y) - atan2(w, d);
- the law of cosines gives q3 = ±acos((u^2 + w^2 - l1^2 - l2^2) / (2 l1 l2));
- then q2 = atan2(-u, -w) - atan2(l2 sin q3, l1 + l2 cos q3).

That is four branches (foot below or above the hip line, knee bent either way). LegSolver
picks the branch inside the joint limits nearest a reference and checks it against forward
kinematics; chains of any other shape use its Levenberg-Marquardt solver instead.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.robot.chain import REVOLUTE, SerialChain

F64 = NDArray[np.float64]

_TOL = 1e-12


def _is(v: F64, ref: tuple[float, float, float]) -> bool:
    return bool(np.abs(v - np.asarray(ref)).max() < _TOL)


@dataclass(frozen=True)
class HipKneeLeg:
    """Geometry of a hip-x / thigh-y / knee-y leg: hip origin (3,) in the base, d, l1, l2 in m.

    iq: indices of (q1, q2, q3) in the model's q.
    """

    hip: F64
    d: float
    l1: float
    l2: float
    iq: tuple[int, int, int]

    @classmethod
    def from_chain(cls, chain: SerialChain | None) -> HipKneeLeg | None:
        """The leg's geometry if ``chain`` has exactly this shape, else None."""
        if chain is None or len(chain.joints) != 3:
            return None
        j1, j2, j3 = chain.joints
        if any(j.kind != REVOLUTE or np.abs(j.R - np.eye(3)).max() > _TOL for j in chain.joints):
            return None
        if not (_is(j1.axis, (1, 0, 0)) and _is(j2.axis, (0, 1, 0)) and _is(j3.axis, (0, 1, 0))):
            return None
        if not (abs(j2.p[0]) < _TOL and abs(j2.p[2]) < _TOL):
            return None
        if not (np.abs(j3.p[:2]).max() < _TOL and np.abs(chain.p_foot[:2]).max() < _TOL):
            return None
        l1, l2 = -float(j3.p[2]), -float(chain.p_foot[2])
        if l1 <= 0 or l2 <= 0:
            return None
        return cls(j1.p.copy(), float(j2.p[1]), l1, l2, (j1.iq, j2.iq, j3.iq))

    def branches(self, p_foot_b: F64) -> F64:
        """All four solutions (N, 4, 3) of (q1, q2, q3), rad, for targets p_foot_b (N, 3) in m.

        Branch order: (w<0, q3<0), (w<0, q3>0), (w>0, q3<0), (w>0, q3>0). NaN where the target
        is out of reach. Angles are wrapped to (-pi, pi].
        """
        r = np.asarray(p_foot_b, dtype=float) - self.hip
        x, y, z = r[:, 0], r[:, 1], r[:, 2]
        with np.errstate(invalid="ignore"):
            w_abs = np.sqrt(y * y + z * z - self.d * self.d)
            out = np.full((r.shape[0], 4, 3), np.nan)
            for b, (ws, ks) in enumerate(((-1, -1), (-1, 1), (1, -1), (1, 1))):
                w = ws * w_abs
                q1 = np.arctan2(z, y) - np.arctan2(w, self.d)
                c3 = (x * x + w * w - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2)
                q3 = ks * np.arccos(np.where(np.abs(c3) <= 1.0, c3, np.nan))
                q2 = np.arctan2(-x, -w) - np.arctan2(
                    self.l2 * np.sin(q3), self.l1 + self.l2 * np.cos(q3)
                )
                out[:, b] = np.stack([q1, q2, q3], -1)
        return np.angle(np.exp(1j * out))  # wrap to (-pi, pi]; NaN stays NaN

    def branches_one(self, p_foot_b: F64) -> list[tuple[float, float, float]]:
        """The reachable solutions of :meth:`branches` for one target (3,), in pure Python.

        Same formulas; leg_ik calls this per target, where numpy's per-call overhead would
        dominate.
        """
        x = float(p_foot_b[0]) - float(self.hip[0])
        y = float(p_foot_b[1]) - float(self.hip[1])
        z = float(p_foot_b[2]) - float(self.hip[2])
        w2 = y * y + z * z - self.d * self.d
        if w2 < 0.0:
            return []
        out = []
        for w in (-math.sqrt(w2), math.sqrt(w2)):
            q1 = math.atan2(z, y) - math.atan2(w, self.d)
            c3 = (x * x + w * w - self.l1**2 - self.l2**2) / (2 * self.l1 * self.l2)
            if abs(c3) > 1.0:
                continue
            for ks in (-1.0, 1.0):
                q3 = ks * math.acos(c3)
                q2 = math.atan2(-x, -w) - math.atan2(
                    self.l2 * math.sin(q3), self.l1 + self.l2 * math.cos(q3)
                )
                out.append((_wrap(q1), _wrap(q2), q3))
        return out


def _wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    return math.atan2(math.sin(a), math.cos(a))
