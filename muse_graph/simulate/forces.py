"""Ground-reaction forces and joint torques.

The whole robot's mass m is lumped at the base: the ground pushes with F = m (a − g_w) in
total, shared across the stance feet by their load weights (each ramps in after touch-down and
out before lift-off). Every foot carries the same ratio of tangential to vertical force, so the
cone holds wherever the base's horizontal acceleration is inside it (checked in the tests); a
slipping foot carries its share too (its cone is not enforced: it slides).
Joint torques: tau = tau_dyn(q, q̇, q̈) − Σ_l J_l^T f_l (docs/simulator.md §6), with tau_dyn the
fixed-base RNEA of the legs under the apparent gravity R_wb^T (g_w − a) of the moving base.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.robot import RobotModel
from muse_graph.simulate.trajectory import BaseState

F64 = NDArray[np.float64]
G_W = np.array([0.0, 0.0, -9.81])


def contact_forces(st: BaseState, weights: F64, mass: float) -> F64:
    """Ground's force on each foot (N, L, 3) in the world, N, from load weights (N, L) in [0, 1]."""
    total = mass * (st.a - G_W)  # (N, 3)
    wsum = weights.sum(axis=1, keepdims=True)
    share = np.divide(weights, wsum, out=np.zeros_like(weights), where=wsum > 0)
    return share[:, :, None] * total[:, None, :]


def joint_torques(robot: RobotModel, q: F64, dq: F64, ddq: F64, f_b: F64, st: BaseState) -> F64:
    """Joint torques (N, nv), N·m: leg RNEA minus J^T f, foot forces f_b (N, L, 3) in the base."""
    n = q.shape[0]
    g_app = np.einsum("nji,nj->ni", st.R, G_W - st.a)  # apparent gravity in the base frame
    tau = np.empty((n, robot.nv))
    for i in range(n):
        tau[i] = robot.rnea(q[i], dq[i], ddq[i], g_app[i])
    _, J = robot.leg_kinematics(q)
    tau -= np.einsum("nlji,nlj->ni", J, f_b)
    return tau
