"""Leg odometry: base velocity from stance legs (docs/frontend.md §3).

Per leg ℓ: v_b,ℓ = −(J_ℓ(q) q̇ + ω_b × p_ℓ), with p_ℓ, J_ℓ the foot position and its Jacobian in
the base frame (fixed-base model, LOCAL_WORLD_ALIGNED). The fused velocity is the mean over the
legs used, v_b = Σ α_ℓ v_b,ℓ / n_s, and it is rotated to the world exactly once, by the filter
(v_w = R_wb v_b). Everything except the gyro-bias correction of ω is independent of the filter
state and is computed for all samples at once.
"""

from __future__ import annotations

import numpy as np
from numba import njit
from numpy.typing import NDArray
from scipy.signal import butter, sosfiltfilt

F64 = NDArray[np.float64]


def leg_velocities(p: F64, J: F64, v: F64, omega_b: F64) -> F64:
    """Per-leg base velocity v_b,ℓ = −(J_ℓ v + ω_b × p_ℓ), (N, L, 3) m/s in base.

    p: (N, L, 3) foot positions in base, m; J: (N, L, 3, n) foot Jacobians; v: (N, n) joint
    velocities, or (N, L, n) per leg when J holds only each leg's own joint columns;
    omega_b: (N, 3) base angular rate in base, rad/s.
    """
    if v.ndim == 2:
        v = np.broadcast_to(v[:, None, :], (v.shape[0], J.shape[1], v.shape[1]))
    jv = np.matmul(J, v[..., None])[..., 0]
    return -(jv + np.cross(omega_b[:, None, :], p))


def leg_covariances(
    p: F64, J: F64, joint_velocity_std: float | F64, gyro_std: float, floor_std: float
) -> F64:
    """Per-leg covariance of v_b,ℓ (N, L, 3, 3), m²/s².

    Encoder velocity noise σ_dq propagated through J (σ_dq² J J^T, or J diag(σ²) J^T for
    per-joint σ of shape (L, n_l) matching J's columns), gyro noise through the ω×p term
    (σ_ω² S(p) S(p)^T = σ_ω² (|p|² I − p p^T)), plus an isotropic model-error floor.
    """
    if np.ndim(joint_velocity_std) == 0:
        cov = float(joint_velocity_std) ** 2 * np.matmul(J, np.swapaxes(J, -1, -2))
    else:
        var = np.asarray(joint_velocity_std, dtype=float) ** 2  # (L, n_l)
        cov = np.matmul(J * var[None, :, None, :], np.swapaxes(J, -1, -2))
    pp = p[..., :, None] * p[..., None, :]
    p2 = np.sum(p * p, axis=-1)[..., None, None]
    eye = np.eye(3)
    cov += gyro_std**2 * (p2 * eye - pp) + floor_std**2 * eye
    return cov


def finite_difference_velocity(t_ns: NDArray[np.int64], q: F64, cutoff_hz: float) -> F64:
    """Joint velocity (N, J) from positions q (N, J) by central differences, low-passed.

    A zero-phase 2nd-order Butterworth at cutoff_hz removes the noise that differencing amplifies
    (the sample rate is taken from the median step). Used when the log has no dq.
    """
    t = t_ns.astype(np.float64) * 1e-9
    if q.shape[0] < 3:
        return np.zeros_like(q)
    dq = np.gradient(q, t, axis=0)
    fs = 1.0 / float(np.median(np.diff(t)))
    if cutoff_hz >= 0.5 * fs or q.shape[0] < 16:
        return np.asarray(dq)
    sos = butter(2, cutoff_hz, fs=fs, output="sos")
    return np.asarray(sosfiltfilt(sos, dq, axis=0))


@njit(cache=True)
def fuse_legs(v_legs, cov_legs, use):
    """Mean velocity (3,) and covariance (3, 3) of the legs flagged in ``use`` (L,) bool.

    v_legs: (L, 3), cov_legs: (L, 3, 3). Independent legs: cov = Σ cov_ℓ / n_s², so fewer
    stance legs give a larger covariance. Returns n_s as well (0: no measurement, NaNs).
    """
    v = np.zeros(3)
    cov = np.zeros((3, 3))
    n = 0
    for leg in range(v_legs.shape[0]):
        if use[leg]:
            v += v_legs[leg]
            cov += cov_legs[leg]
            n += 1
    if n == 0:
        v[:] = np.nan
        cov[:, :] = np.nan
        return v, cov, 0
    return v / n, cov / (n * n), n
