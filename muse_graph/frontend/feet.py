"""Foot geometry for the smoother's foothold factors: J Jᵀ of each leg's foot-position Jacobian."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]


def foot_jacobian_products(J: F64, cols: list[list[int]]) -> F64:
    """J_ℓ J_ℓᵀ (N, L, 3, 3), m²/rad², of the foot position in the base with respect to the
    leg's own joints: J (N, L, 3, nv) the feet's Jacobians from ``RobotModel.leg_kinematics``,
    cols each leg's columns of nv (``robot.legs`` order). Times the encoder variance σ_q² (rad²)
    it is the FK covariance of the foot position."""
    out = np.empty((J.shape[0], len(cols), 3, 3))
    for i, c in enumerate(cols):
        Jl = J[:, i][:, :, c]
        out[:, i] = Jl @ np.swapaxes(Jl, 1, 2)
    return out
