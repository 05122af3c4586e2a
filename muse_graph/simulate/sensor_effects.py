"""Sensor realism (issue 16, items 4-6): IMU, encoder, foot-force and camera errors.

Each function takes exact (or already noisy) sensor values on the true sample grid and the
resolved realism values; every effect at zero returns its input unchanged.
"""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import quat_multiply, rot_to_quat, rotvec_to_rot

F64 = NDArray[np.float64]

VIB_DECAY = 0.007  # s: touchdown ring time constant (decays in ~20 ms)
VIB_GYRO = 0.05  # rad/s of gyro ring per m/s² of accelerometer ring
RING_FREQ = 25.0  # Hz: swing-phase force ringing
RING_DECAY = 0.013  # s (decays in ~40 ms)


def _unit(rng: np.random.Generator) -> F64:
    v = rng.normal(size=3)
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def _error_matrix(rng: np.random.Generator, scale: float, misalign: float) -> F64:
    M = np.eye(3) + np.diag(rng.normal(0.0, 1.0, 3) * scale)
    off = ~np.eye(3, dtype=bool)
    M[off] += rng.normal(0.0, 1.0, 6) * misalign
    return M


def _rings(t: F64, events: F64, amp: F64, freq: F64, decay: float) -> F64:
    """Sum over events of amp_e exp(−τ/decay) sin(2π f_e τ), τ = t − event ≥ 0: (N,)."""
    out = np.zeros(t.size)
    for e, a, f in zip(events, amp, freq, strict=True):
        lo, hi = np.searchsorted(t, [e, e + 8 * decay])
        tau = t[lo:hi] - e
        out[lo:hi] += a * np.exp(-tau / decay) * np.sin(2 * np.pi * f * tau)
    return out


def imu_effects(
    rng: np.random.Generator,
    t: F64,
    acc: F64,
    gyro: F64,
    touchdowns: F64,
    r: SimpleNamespace,
) -> tuple[F64, F64]:
    """Scale/misalignment, turn-on bias and touchdown vibration on exact IMU values (N, 3)."""
    Ma = _error_matrix(rng, r.imu_scale_error, r.imu_misalignment)
    Mg = _error_matrix(rng, r.imu_scale_error, r.imu_misalignment)
    acc = acc @ Ma.T + _unit(rng) * r.acc_turn_on_bias
    gyro = gyro @ Mg.T + _unit(rng) * r.gyro_turn_on_bias
    if r.touchdown_vibration > 0 and touchdowns.size:
        n = touchdowns.size
        amp = r.touchdown_vibration * rng.uniform(0.5, 1.0, n)
        freq = rng.uniform(30.0, 60.0, n)
        ring = _rings(t, touchdowns, amp, freq, VIB_DECAY)
        da, dg = _unit(rng), _unit(rng)
        da[2] += 2.0  # mostly along the trunk's vertical
        acc = acc + ring[:, None] * (da / np.linalg.norm(da))
        gyro = gyro + VIB_GYRO * ring[:, None] * dg
    return acc, gyro


def force_effects(
    rng: np.random.Generator,
    t: F64,
    force: F64,
    liftoffs: list[F64],
    r: SimpleNamespace,
) -> F64:
    """Per-foot bias and scale, swing ringing after each lift-off, optional raw counts (N, L, 3)."""
    n_legs = force.shape[1]
    scale = 1.0 + rng.normal(0.0, 1.0, n_legs) * r.force_scale_error
    bias = rng.normal(0.0, 1.0, (n_legs, 3)) * r.force_bias
    out = force * scale[None, :, None] + bias[None]
    if r.swing_ringing > 0:
        for k, lo in enumerate(liftoffs):
            amp = r.swing_ringing * rng.uniform(0.5, 1.0, lo.size)
            out[:, k, 2] += _rings(t, lo, amp, np.full(lo.size, RING_FREQ), RING_DECAY)
    if r.force_raw_counts:
        gain = np.asarray(rng.uniform(2.0, 8.0, n_legs), dtype=float)
        counts = np.asarray(rng.uniform(-50.0, 50.0, (n_legs, 3)), dtype=float)
        out = np.round(out * gain[None, :, None] + counts[None])
    return np.asarray(out, dtype=float)


def driver_dq(q: F64, rate: float, r: SimpleNamespace) -> F64:
    """dq (N, J) as a driver computes it: difference of quantized q, first-order low-pass."""
    res = r.encoder_resolution
    qq = np.round(q / res) * res if res > 0 else q
    raw = np.zeros_like(qq)
    raw[1:] = np.diff(qq, axis=0) * rate
    alpha = 1.0 - np.exp(-2.0 * np.pi * r.dq_cutoff / rate)
    out = np.empty_like(raw)
    acc = raw[0]
    for k in range(raw.shape[0]):
        acc = acc + alpha * (raw[k] - acc)
        out[k] = acc
    return out


def _gauss_markov(rng: np.random.Generator, n: int, dt: float, tau: float, std: float) -> F64:
    """(n, 3) first-order Gauss-Markov process of stationary std, correlation time tau."""
    if std <= 0:
        return np.zeros((n, 3))
    rho = np.exp(-dt / tau)
    w = rng.normal(0.0, std * np.sqrt(1 - rho**2), (n, 3))
    x = np.empty((n, 3))
    x[0] = rng.normal(0.0, std, 3)
    for k in range(1, n):
        x[k] = rho * x[k - 1] + w[k]
    return x - x[0]  # the odometry frame stays anchored at the first sample


def camera_effects(
    rng: np.random.Generator,
    t: F64,
    pos: F64,
    quat: F64,
    lin: F64,
    ang: F64,
    r: SimpleNamespace,
) -> tuple[F64, F64, F64, F64]:
    """Scale drift, correlated pose noise, jumps and twist noise of camera odometry (N, ...)."""
    n = t.size
    dt = float(np.median(np.diff(t))) if n > 1 else 1.0
    sign = 1.0 if rng.random() < 0.5 else -1.0
    s = 1.0 + sign * r.camera_scale_drift * np.clip((t - t[0]) / 60.0, 0.0, 1.0)
    pos = pos * s[:, None] + _gauss_markov(
        rng, n, dt, r.camera_noise_time, r.camera_correlated_position
    )
    rot = _gauss_markov(rng, n, dt, r.camera_noise_time, r.camera_correlated_rotation)
    n_jump = rng.poisson(r.camera_jump_rate * float(t[-1] - t[0])) if n else 0
    for tj in rng.uniform(t[0], t[-1], n_jump) if n else []:
        after = t >= tj
        pos[after] += _unit(rng) * rng.uniform(0.02, 0.05)
        rot[after] += _unit(rng) * np.deg2rad(0.5)
    quat = quat_multiply(quat, rot_to_quat(rotvec_to_rot(rot)))
    lin = lin * s[:, None] + rng.normal(0.0, 1.0, (n, 3)) * r.camera_lin_vel_noise
    ang = ang + rng.normal(0.0, 1.0, (n, 3)) * r.camera_ang_vel_noise
    return pos, quat, lin, ang


def tracking_kept(
    rng: np.random.Generator, t: F64, yaw_rate: F64, threshold: float
) -> NDArray[np.bool_]:
    """Camera samples kept (N,): tracking is lost for 0.2-0.5 s where |yaw rate| > threshold."""
    keep = np.ones(t.size, dtype=bool)
    if threshold <= 0:
        return keep
    fast = np.abs(yaw_rate) > threshold
    k = 0
    while k < t.size:
        if fast[k]:
            end = t[k] + rng.uniform(0.2, 0.5)
            j = int(np.searchsorted(t, end))
            keep[k:j] = False
            k = max(j, k + 1)
        else:
            k += 1
    return keep


__all__ = ["camera_effects", "driver_dq", "force_effects", "imu_effects", "tracking_kept"]
