"""Sensor-fusion Kalman filter on x = [p_w; v_w] (DESIGN §5.5), compiled with numba.

Input u = R_wb f_b + g_w (world acceleration, m/s²) with the current orientation at every step.
Prediction over dt with u varying linearly between the two IMU samples (exact for a linear u):
p ← p + v dt + dt² (2 u0 + u1)/6, v ← v + dt (u0 + u1)/2; that is Φ = [[I, dt I], [0, I]] and the
input matrix [dt²/2 I; dt I] for a constant u. Process noise is white acceleration of density
σ_a: Q = σ_a² [[dt³/3, dt²/2], [dt²/2, dt]] ⊗ I3. Measurements are velocity (legs z1, camera z2)
and position (camera z3), each a 3-vector in the world with a (3, 3) covariance. Where IMU
samples are missing the kernel predicts with u = 0 and a larger density (an unknown acceleration).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from muse_graph.frontend._so3 import inv3


@njit(cache=True)
def kf_predict(x, P, u0, u1, dt, acc_density):
    """Propagate x (6,) and P (6, 6) over dt with inputs u0, u1 (3,) at its ends; in place."""
    for i in range(3):
        x[i] += x[3 + i] * dt + dt * dt * (2.0 * u0[i] + u1[i]) / 6.0
        x[3 + i] += 0.5 * dt * (u0[i] + u1[i])
    # P ← Φ P Φ^T with Φ = [[I, dt I], [0, I]], written out block-wise.
    for i in range(6):
        for j in range(3):
            P[i, j] += dt * P[i, 3 + j]
    for i in range(3):
        for j in range(6):
            P[i, j] += dt * P[3 + i, j]
    q = acc_density * acc_density
    for i in range(3):
        P[i, i] += q * dt * dt * dt / 3.0
        P[i, 3 + i] += q * dt * dt / 2.0
        P[3 + i, i] += q * dt * dt / 2.0
        P[3 + i, 3 + i] += q * dt


@njit(cache=True)
def kf_update(x, P, z, Rz, offset):
    """Update with a 3-vector measurement z of x[offset:offset+3] (0: position, 3: velocity).

    z: (3,) world frame; Rz: (3, 3) its covariance. x (6,), P (6, 6) updated in place.
    Returns the squared Mahalanobis distance of the innovation (for diagnostics).
    """
    y = z - x[offset : offset + 3]
    S = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            S[i, j] = P[offset + i, offset + j] + Rz[i, j]
    Si = inv3(S)
    K = np.zeros((6, 3))  # P H^T S^-1
    for a in range(6):
        for j in range(3):
            for m in range(3):
                K[a, j] += P[a, offset + m] * Si[m, j]
    PHt = np.empty((6, 3))
    for a in range(6):
        for j in range(3):
            PHt[a, j] = P[a, offset + j]
    for a in range(6):
        x[a] += K[a, 0] * y[0] + K[a, 1] * y[1] + K[a, 2] * y[2]
        for c in range(6):
            P[a, c] -= K[a, 0] * PHt[c, 0] + K[a, 1] * PHt[c, 1] + K[a, 2] * PHt[c, 2]
    for i in range(6):
        for j in range(i + 1, 6):
            m = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = m
            P[j, i] = m
    d2 = 0.0
    for i in range(3):
        for j in range(3):
            d2 += y[i] * Si[i, j] * y[j]
    return d2
