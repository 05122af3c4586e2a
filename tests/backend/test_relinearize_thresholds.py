"""The iSAM2 accelerometer-bias relinearization threshold costs less linearization error than
the rotation threshold it sits next to (backend/solvers.py, _threshold_map)."""

from __future__ import annotations

import gtsam
import numpy as np
from gtsam.symbol_shorthand import B, V, X

from muse_graph.backend.imu import imu_noise, preintegration_params
from muse_graph.backend.solvers import ACC_BIAS_THRESHOLD
from muse_graph.config import BackendConfig


def _factor_and_state() -> tuple[gtsam.CombinedImuFactor, gtsam.Pose3, np.ndarray, gtsam.NavState]:
    """A 0.1-s CombinedImuFactor of a trotting base (250 Hz, turning at 0.4 rad/s, 0.5 m/s
    walking speed), with the default sensors' noise, and the state at both of its ends."""
    cfg = BackendConfig()
    noise, _ = imu_noise(cfg.sensors.imu)
    pim = gtsam.PreintegratedCombinedMeasurements(
        preintegration_params(noise, 9.81, cfg.imu.integration_sigma),
        gtsam.imuBias.ConstantBias(),
    )
    rng = np.random.default_rng(3)
    for _ in range(25):
        acc = np.array([0.3, -0.2, 9.81]) + rng.normal(0.0, 0.5, 3)
        gyro = np.array([0.1, -0.05, 0.4]) + rng.normal(0.0, 0.05, 3)
        pim.integrateMeasurement(acc, gyro, 0.004)
    factor = gtsam.CombinedImuFactor(X(0), V(0), X(1), V(1), B(0), B(1), pim)
    x0 = gtsam.Pose3(gtsam.Rot3.RzRyRx(0.02, -0.01, 0.5), np.array([1.0, 2.0, 0.3]))
    v0 = np.array([0.5, 0.1, 0.0])
    end = pim.predict(gtsam.NavState(x0, v0), gtsam.imuBias.ConstantBias())
    return factor, x0, v0, end


def _jacobian(
    factor: gtsam.CombinedImuFactor,
    x0: gtsam.Pose3,
    v0: np.ndarray,
    end: gtsam.NavState,
    d_acc_bias: float = 0.0,
    d_rot: float = 0.0,
) -> np.ndarray:
    """The factor's whitened Jacobian (15, 30) at the state moved by ``d_acc_bias`` m/s² on
    every accelerometer-bias axis and ``d_rot`` rad on every rotation axis of X(0)."""
    vals = gtsam.Values()
    vals.insert(X(0), x0.retract(np.r_[np.full(3, d_rot), np.zeros(3)]))
    vals.insert(V(0), v0)
    vals.insert(X(1), end.pose())
    vals.insert(V(1), end.velocity())
    bias = gtsam.imuBias.ConstantBias(np.full(3, d_acc_bias), np.zeros(3))
    vals.insert(B(0), bias)
    vals.insert(B(1), bias)
    A, _ = factor.linearize(vals).jacobian()
    return np.asarray(A)


def test_acc_bias_threshold_moves_the_imu_jacobian_less_than_the_rotation_threshold() -> None:
    factor, x0, v0, end = _factor_and_state()
    A0 = _jacobian(factor, x0, v0, end)
    scale = float(np.abs(A0).max())
    by_bias = np.abs(_jacobian(factor, x0, v0, end, d_acc_bias=ACC_BIAS_THRESHOLD) - A0).max()
    thr = BackendConfig().isam2.relinearize_threshold
    by_rot = np.abs(_jacobian(factor, x0, v0, end, d_rot=thr) - A0).max()
    # Preintegration corrects the accelerometer bias to first order: the Jacobian moves only
    # through the predicted state, less than for a rotation at the rotation threshold (0.7x).
    assert by_bias < by_rot, (
        f"relative Jacobian change {by_bias / scale:.2e} for {ACC_BIAS_THRESHOLD} m/s² of "
        f"acc bias vs {by_rot / scale:.2e} for {thr} rad of rotation"
    )
    assert by_rot > 0, "the rotation must change the Jacobian (the test would be vacuous)"
