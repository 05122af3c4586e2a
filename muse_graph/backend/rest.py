"""Initial standstill: the gyro bias measured while the robot is known to be still.

Legs and IMU alone do not observe the gyro's z bias at rest (the heading may turn without any
leg or accelerometer noticing), and on a steady trot they barely observe it at all. A log that
starts with the robot standing gives it directly: with the base still, the mean gyro reading
is the bias (plus the earth's rate, 7.3e-5 rad/s, which a smoother cannot tell from a bias).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from muse_graph.backend.imu import BaseImu

# Averages over 0.1 s: well above the IMU noise, far below a trot's 0.1-0.5 rad/s swings.
_WINDOW_S = 0.1


@dataclass(frozen=True)
class RestBias:
    """Gyro bias (3,) rad/s in base from the initial rest of ``duration_s`` s, with per-axis
    standard deviation ``sigma`` rad/s."""

    bias: np.ndarray
    sigma: float
    duration_s: float


def initial_rest(
    imu: BaseImu, gyro_max: float, acc_tol: float, gravity: float, probe_s: float
) -> tuple[int, float]:
    """(n, T): the first n samples, T s long, over which the robot is still. n = 0 when the
    log does not start at rest.

    Still means every 0.1-s mean of the gyro (3-vector) and of the specific force stays within
    6 standard errors of the mean over the first ``probe_s`` s, per axis, the per-sample spread
    being taken from that span too. Absolute gates guard a log that starts moving: the gyro mean's
    norm stays below ``gyro_max`` rad/s and the specific force's within ``acc_tol`` m/s² of
    ``gravity``.
    """
    t = (imu.t_ns - imu.t_ns[0]) * 1e-9
    if t.size < 2:
        return 0, 0.0
    w = max(1, round(_WINDOW_S / float(np.median(np.diff(t)))))
    n_probe = int(np.searchsorted(t, probe_s))
    if t.size < max(w, n_probe, 2):
        return 0, 0.0
    kernel = np.ones(w) / w
    moving = np.zeros(t.size - w + 1, dtype=bool)
    for x, floor in ((imu.gyro, 1e-4), (imu.acc, 1e-3)):  # rad/s, m/s²: noise-free logs
        mean = np.stack([np.convolve(x[:, i], kernel, "valid") for i in range(3)], axis=1)
        tol = 6.0 * np.maximum(x[:n_probe].std(axis=0) / np.sqrt(w), floor)
        moving |= (np.abs(mean - x[:n_probe].mean(axis=0)) > tol).any(axis=1)
        if x is imu.gyro:
            moving |= np.linalg.norm(mean, axis=1) > gyro_max
        else:
            moving |= np.abs(np.linalg.norm(mean, axis=1) - gravity) > acc_tol
    # Window j covers samples j..j+w-1: take the samples before the first moving window.
    n = int(np.argmax(moving)) if moving.any() else t.size
    if n < 2:
        return 0, 0.0
    return n, float(t[n - 1])


def rest_gyro_bias(
    imu: BaseImu,
    gyro_density: float,
    sigma_floor: float,
    min_s: float,
    gyro_max: float,
    acc_tol: float,
    gravity: float,
) -> RestBias | None:
    """The gyro bias from the initial rest, or None when the log starts with less than
    ``min_s`` s at rest. Its sigma is the white noise averaged over the rest, σ_g/√T, and
    ``sigma_floor`` rad/s for what a standing robot is not (perfectly still, rigid)."""
    n, dur = initial_rest(imu, gyro_max, acc_tol, gravity, min_s)
    if n == 0 or dur < min_s:
        return None
    bias = np.asarray(imu.gyro[:n].mean(axis=0), dtype=float)
    sigma = float(np.hypot(gyro_density / np.sqrt(dur), sigma_floor))
    return RestBias(bias=bias, sigma=sigma, duration_s=dur)
