"""Foot geometry for the smoother's foothold factors: J Jᵀ of each leg's foot-position Jacobian."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.robot import RobotModel

F64 = NDArray[np.float64]


def foot_jacobian_products(robot: RobotModel, q_all: F64) -> F64:
    """J_ℓ J_ℓᵀ (N, L, 3, 3), m²/rad², of the foot position in the base with respect to the
    leg's own joints (``robot.legs`` order), for joint positions q_all (N, nq). Times the
    encoder variance σ_q² (rad²) it is the FK covariance of the foot position."""
    _, J = robot.leg_kinematics(q_all)
    out = np.empty((J.shape[0], len(robot.legs), 3, 3))
    for i, leg in enumerate(robot.legs):
        Jl = J[:, i][:, :, list(robot.leg_v_indices(leg))]
        out[:, i] = Jl @ np.swapaxes(Jl, 1, 2)
    return out
