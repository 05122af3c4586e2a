"""Sensor-fusion Kalman filter on x = [p_w; v_w] (docs/frontend.md §7), compiled with numba.

Input u = R_wb f_b + g_w (world acceleration, m/s²) with the current orientation at every step.
Prediction over dt with u varying linearly between the two IMU samples (exact for a linear u):
p ← p + v dt + dt² (2 u0 + u1)/6, v ← v + dt (u0 + u1)/2; that is Φ = [[I, dt I], [0, I]] and the
input matrix [dt²/2 I; dt I] for a constant u. Process noise is white acceleration of density
σ_a: Q = σ_a² [[dt³/3, dt²/2], [dt²/2, dt]] ⊗ I3. Measurements are velocity (legs z1, camera z2)
and position (camera z3), each a 3-vector in the world with a (3, 3) covariance. Where IMU
samples are missing the kernel predicts with u = 0 and a larger density (an unknown acceleration).
The camera position's drift e is a consider (Schmidt) state: not estimated, but its covariance
and cov([p, v], e) are carried (C, (6, 3)), so that its many samples sharing one drift are not
averaged as if independent. With zero drift variance C stays 0 and this is the plain KF.
The attitude error a, which the KF's gain does not model, enters only its reported covariance:
``transition_propagate`` and ``consider_update`` carry the covariance of the error it causes
(docs/frontend.md §7.6).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from muse_graph.frontend._so3 import inv3


@njit(cache=True)
def _symmetrize(P):
    """Replace P (6, 6) by (P + Pᵀ)/2 in place: round-off must not make it asymmetric."""
    for i in range(6):
        for j in range(i + 1, 6):
            m = 0.5 * (P[i, j] + P[j, i])
            P[i, j] = m
            P[j, i] = m


@njit(cache=True, inline="always")
def transition_propagate(M, C, dt):
    """M (6, 6) ← Φ M Φᵀ and C (6, 3) ← Φ C with Φ = [[I, dt I], [0, I]] (position, velocity),
    written out block-wise, in place: the KF's P with its camera-drift cross-covariance, and the
    attitude-error part D with cov(G a, a) (docs/frontend.md §7.6)."""
    for i in range(3):
        for j in range(3):
            C[i, j] += dt * C[3 + i, j]
    for i in range(6):
        for j in range(3):
            M[i, j] += dt * M[i, 3 + j]
    for i in range(3):
        for j in range(6):
            M[i, j] += dt * M[3 + i, j]


@njit(cache=True)
def kf_predict(x, P, u0, u1, dt, acc_density, C):
    """Propagate x (6,) and P (6, 6) over dt with inputs u0, u1 (3,) at its ends; in place.

    C (6, 3): cross-covariance with the camera drift, propagated as Φ C (the drift is not moved).
    """
    for i in range(3):
        x[i] += x[3 + i] * dt + dt * dt * (2.0 * u0[i] + u1[i]) / 6.0
        x[3 + i] += 0.5 * dt * (u0[i] + u1[i])
    transition_propagate(P, C, dt)
    q = acc_density * acc_density
    for i in range(3):
        P[i, i] += q * dt * dt * dt / 3.0
        P[i, 3 + i] += q * dt * dt / 2.0
        P[3 + i, i] += q * dt * dt / 2.0
        P[3 + i, 3 + i] += q * dt


@njit(cache=True)
def kf_update(x, P, z, Rz, offset, C, K_out=None):
    """Update with a 3-vector measurement z of x[offset:offset+3] (0: position, 3: velocity).

    z: (3,) world frame; Rz: (3, 3) its covariance. x (6,), P (6, 6) updated in place, and
    C (6, 3) = cov(x, e), the cross-covariance with the camera drift e (see
    ``kf_update_camera_position``), which this update leaves out of the measurement.
    K_out: optional (6, 3), receives the gain. Returns the squared Mahalanobis distance of the
    innovation (for diagnostics).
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
    HC = C[offset : offset + 3].copy()
    for a in range(6):
        for j in range(3):
            C[a, j] -= K[a, 0] * HC[0, j] + K[a, 1] * HC[1, j] + K[a, 2] * HC[2, j]
    _symmetrize(P)
    if K_out is not None:
        K_out[:, :] = K
    d2 = 0.0
    for i in range(3):
        for j in range(3):
            d2 += y[i] * Si[i, j] * y[j]
    return d2


@njit(cache=True)
def kf_update_camera_position(x, P, C, Pee, z, Rw, K_out=None):
    """Schmidt (consider) update with a camera position z = p + e + w.

    e (3,) is the camera's drift, a correlated error that the filter does not estimate (its
    mean stays 0) but whose covariance Pee (3, 3) and cross-covariance C = cov(x, e) (6, 3)
    it carries, so that the many samples sharing one drift are not averaged as if independent.
    w: white noise of covariance Rw (3, 3). x (6,), P (6, 6), C (6, 3) updated in place;
    K_out: optional (6, 3), receives the gain.
    """
    y = z - x[0:3]
    S = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            S[i, j] = P[i, j] + C[i, j] + C[j, i] + Pee[i, j] + Rw[i, j]
    Si = inv3(S)
    M = np.empty((6, 3))  # cov(x, z)
    for a in range(6):
        for j in range(3):
            M[a, j] = P[a, j] + C[a, j]
    K = np.zeros((6, 3))
    for a in range(6):
        for j in range(3):
            for m in range(3):
                K[a, j] += M[a, m] * Si[m, j]
    Ez = np.empty((3, 3))  # cov(z, e)
    for i in range(3):
        for j in range(3):
            Ez[i, j] = C[i, j] + Pee[i, j]
    for a in range(6):
        x[a] += K[a, 0] * y[0] + K[a, 1] * y[1] + K[a, 2] * y[2]
        for c in range(6):
            P[a, c] -= K[a, 0] * M[c, 0] + K[a, 1] * M[c, 1] + K[a, 2] * M[c, 2]
        for j in range(3):
            C[a, j] -= K[a, 0] * Ez[0, j] + K[a, 1] * Ez[1, j] + K[a, 2] * Ez[2, j]
    _symmetrize(P)
    if K_out is not None:
        K_out[:, :] = K


@njit(cache=True)
def consider_update(D, Ca, K, offset, Ha, Paa):
    """The attitude-error part of the covariance after an update of x[offset:offset+3] with
    the gain K (6, 3) (the filter's own, which does not model a): the error part G a becomes
    (I − K H) G a − K Ha a, with Ha (3, 3) the measurement's sensitivity to a (zeros when it
    does not depend on a). D (6, 6) = cov(G a), Ca (6, 3) = cov(G a, a), Paa (3, 3) = cov(a);
    D and Ca in place."""
    # with A = I − K H: D ← A D Aᵀ − A Ca (K Ha)ᵀ − (K Ha) Caᵀ Aᵀ
    # + (K Ha) Paa (K Ha)ᵀ, and Ca ← A Ca − (K Ha) Paa.
    KH = np.zeros((6, 3))  # K Ha
    for a in range(6):
        for j in range(3):
            KH[a, j] = K[a, 0] * Ha[0, j] + K[a, 1] * Ha[1, j] + K[a, 2] * Ha[2, j]
    HD = D[offset : offset + 3].copy()  # H D (3, 6)
    AD = D.copy()  # A D = D − K H D
    for a in range(6):
        for c in range(6):
            AD[a, c] -= K[a, 0] * HD[0, c] + K[a, 1] * HD[1, c] + K[a, 2] * HD[2, c]
    HCa = Ca[offset : offset + 3].copy()
    ACa = Ca.copy()  # A Ca
    for a in range(6):
        for j in range(3):
            ACa[a, j] -= K[a, 0] * HCa[0, j] + K[a, 1] * HCa[1, j] + K[a, 2] * HCa[2, j]
    KHP = np.zeros((6, 3))  # K Ha Paa
    for a in range(6):
        for j in range(3):
            KHP[a, j] = KH[a, 0] * Paa[0, j] + KH[a, 1] * Paa[1, j] + KH[a, 2] * Paa[2, j]
    for a in range(6):  # D ← (A D) Aᵀ = A D − (A D) Hᵀ Kᵀ
        for c in range(6):
            s = AD[a, c]
            for j in range(3):
                s -= AD[a, offset + j] * K[c, j]
                s -= ACa[a, j] * KH[c, j] + KH[a, j] * ACa[c, j] - KHP[a, j] * KH[c, j]
            D[a, c] = s
    for a in range(6):
        for j in range(3):
            Ca[a, j] = ACa[a, j] - KHP[a, j]
