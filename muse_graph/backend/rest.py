"""Initial standstill: the gyro bias measured while the robot is known to be still.

Legs and IMU alone do not observe the gyro's z bias at rest (the heading may turn without any
leg or accelerometer noticing), and on a steady trot they barely observe it at all. A log that
starts with the robot standing gives it directly: with the base still, the mean gyro reading
is the bias (plus the earth's rate, 7.3e-5 rad/s, which a smoother cannot tell from a bias).
Whether and how long the log starts at rest is decided by :func:`muse_graph.rest.find_rest`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from muse_graph.backend.imu import BaseImu
from muse_graph.rest import find_rest


@dataclass(frozen=True)
class RestBias:
    """Gyro bias (3,) rad/s in base from the initial rest of ``duration_s`` s, with per-axis
    standard deviation ``sigma`` rad/s."""

    bias: np.ndarray
    sigma: float
    duration_s: float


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
    rest = find_rest(
        imu.t_ns,
        imu.acc,
        imu.gyro,
        min_s=min_s,
        gravity=gravity,
        gyro_max=gyro_max,
        acc_tol=acc_tol,
    )
    if rest is None:
        return None
    dur = rest.duration_s
    bias = np.asarray(rest.gyro_mean, dtype=float)
    sigma = float(np.hypot(gyro_density / np.sqrt(dur), sigma_floor))
    return RestBias(bias=bias, sigma=sigma, duration_s=dur)
