"""Joint angles by inverse kinematics of the feet, and their time derivatives.

q(t) solves FK(q) = p_foot,b(t) for every leg and sample at once (Newton on each leg's joints,
batched over samples with ``RobotModel.leg_kinematics``). q̇ and q̈ are 5-point central
differences of q(t) evaluated at t ± h, t ± 2h: derivatives of the joint trajectory itself, never
the leg-odometry formula inverted.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray

from muse_graph.errors import RobotError
from muse_graph.robot import RobotModel

F64 = NDArray[np.float64]

IK_TOL = 1e-12  # m: every solved foot is this close to its target


def solve_ik(robot: RobotModel, targets_b: F64, q_init: F64, max_iter: int = 30) -> F64:
    """Joint configurations q (N, nq) putting every foot at targets_b (N, L, 3) in the base, m.

    q_init (N, nq) or (nq,) is the starting guess (a nearby solution converges in 2-3 steps).
    Raises RobotError if a target is not reached to IK_TOL or a joint leaves its URDF limits.
    """
    if robot.nq != robot.nv:
        raise RobotError(f"the simulator needs nq == nv (revolute/prismatic joints); {robot.name}")
    n = targets_b.shape[0]
    q = np.array(np.broadcast_to(q_init, (n, robot.nq)), dtype=float)
    idx = [np.asarray(robot.leg_v_indices(leg)) for leg in robot.legs]
    for _ in range(max_iter):
        p, J = robot.leg_kinematics(q)
        err = targets_b - p
        worst = float(np.max(np.linalg.norm(err, axis=-1))) if n else 0.0
        if worst <= IK_TOL:
            break
        for k, iv in enumerate(idx):
            Jl = J[:, k][:, :, iv]  # (N, 3, 3)
            q[:, iv] += np.linalg.solve(Jl, err[:, k, :, None])[..., 0]
    else:
        raise RobotError(f"simulated IK did not converge: a foot is {worst:.3g} m from its target")
    lo, hi = robot.lower_limits, robot.upper_limits
    bad = (q < lo - 1e-9) | (q > hi + 1e-9)
    if bad.any():
        i, j = np.argwhere(bad)[0]
        raise RobotError(
            f"simulated motion needs joint {robot.joint_names[j]} at {q[i, j]:.3f} rad, outside "
            f"its limits [{lo[j]:.3f}, {hi[j]:.3f}]: the scenario asks too much of the legs"
        )
    return q


def joint_trajectory(
    robot: RobotModel,
    targets: Callable[[F64], F64],
    t: F64,
    q_init: F64,
    h: float,
) -> tuple[F64, F64, F64]:
    """q, q̇, q̈ (N, nq) at times t (N,) s for foot targets ``targets(t) -> (N, L, 3)`` (base).

    h is the finite-difference step, s: small enough that the stencil t ± 2h never crosses a
    gait switch (see feet.py), large enough that IK rounding (~1e-15 rad) stays negligible.
    """
    # solve a coarse subset from the standing guess, then start every sample from its
    # interpolation: 2-3 batched Newton steps instead of ~8
    coarse = t[::10]
    qc = solve_ik(robot, targets(coarse), q_init)
    guess = np.column_stack([np.interp(t, coarse, qc[:, j]) for j in range(qc.shape[1])])
    q0 = solve_ik(robot, targets(t), guess)
    qs = {0: q0}
    for k in (-2, -1, 1, 2):
        qs[k] = solve_ik(robot, targets(t + k * h), q0)
    dq = (qs[-2] - 8 * qs[-1] + 8 * qs[1] - qs[2]) / (12 * h)
    ddq = (-qs[-2] + 16 * qs[-1] - 30 * q0 + 16 * qs[1] - qs[2]) / (12 * h * h)
    return q0, dq, ddq
