"""Per-estimator metrics by construction: known offsets, drifts and covariances."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.config import EvaluationConfig
from muse_graph.geometry import quat_multiply, rot_to_quat, rotvec_to_rot
from muse_graph.metrics import Trajectory
from muse_graph.run.evaluation import score, settings


def _gt(n: int = 1001, rate: float = 100.0) -> Trajectory:
    """A 10 s walk: 0.5 m/s along x with a gentle sway in y, heading along the path."""
    t = np.arange(n) / rate
    p = np.stack([0.5 * t, 0.2 * np.sin(0.5 * t), 0.3 + 0.02 * np.sin(3 * t)], axis=1)
    v = np.stack([np.full(n, 0.5), 0.1 * np.cos(0.5 * t), 0.06 * np.cos(3 * t)], axis=1)
    yaw = np.arctan2(v[:, 1], v[:, 0])
    q = rot_to_quat(rotvec_to_rot(np.stack([0 * t, 0 * t, yaw], axis=1)))
    return Trajectory.from_seconds(t, p, q, velocities=v, name="groundtruth")


def test_rigidly_moved_copy_scores_zero_after_se3() -> None:
    gt = _gt()
    R = rotvec_to_rot(np.array([0.0, 0.0, 0.7]))
    t = np.array([3.0, -1.0, 0.2])
    est = gt.transformed(R.T, -R.T @ t)  # the estimate lives in another world frame
    s = score(gt, est, EvaluationConfig())
    v = s.values
    assert v["ate_trans_rmse_m"] == pytest.approx(0.0, abs=1e-9), "se3 alignment undoes the move"
    assert v["ate_rot_rmse_deg"] == pytest.approx(0.0, abs=1e-6), "rotation error after se3"
    assert v["ate_posyaw_trans_rmse_m"] == pytest.approx(0.0, abs=1e-9), "yaw-only move"
    assert v["rpe_trans_rmse_m"] == pytest.approx(0.0, abs=1e-9), "RPE is frame-invariant"
    assert v["rpe1s_trans_rmse_m"] == pytest.approx(0.0, abs=1e-9), "RPE 1 s frame-invariant"
    assert v["drift_pct"] == pytest.approx(0.0, abs=1e-7), "no drift"
    assert v["vel_rmse_mps"] == pytest.approx(0.0, abs=1e-9), "velocities rotated back"
    assert v["nees_mean"] is None, "no covariance, no NEES"


def test_linear_drift_and_velocity_bias_by_construction() -> None:
    gt = _gt()
    n = len(gt)
    d_end = 0.25  # m of drift along y at the end
    drift = np.zeros((n, 3))
    drift[:, 1] = np.linspace(0.0, d_end, n)
    vel_bias = np.array([0.0, 0.0, 0.3])
    est = Trajectory(gt.t_ns, gt.positions + drift, gt.quats, gt.velocities + vel_bias)
    v = score(gt, est, EvaluationConfig(alignment="none")).values
    assert v["drift_pct"] == pytest.approx(100 * d_end / gt.path_length, rel=1e-9), "drift %"
    assert v["ate_trans_rmse_m"] == pytest.approx(np.sqrt(np.mean(drift[:, 1] ** 2)), rel=1e-9), (
        "unaligned ATE is the RMS of the constructed offset"
    )
    assert v["vel_rmse_mps"] == pytest.approx(0.3, rel=1e-9), "constant 0.3 m/s velocity error"
    assert v["ate_z_rmse_m"] == pytest.approx(0.0, abs=1e-9), "drift is horizontal only"


def test_height_error_survives_posyaw_alignment() -> None:
    gt = _gt()
    z_err = 0.05 * np.sin(np.linspace(0, 6 * np.pi, len(gt)))  # zero-mean height wobble
    est = Trajectory(gt.t_ns, gt.positions + np.outer(z_err, [0, 0, 1]), gt.quats)
    v = score(gt, est, EvaluationConfig()).values
    assert v["ate_z_rmse_m"] == pytest.approx(np.sqrt(np.mean(z_err**2)), rel=1e-3), "z RMSE"


def test_nees_of_consistent_and_inflated_covariances() -> None:
    gt = _gt()
    n = len(gt)
    sign = np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    e = np.outer(sign, [0.1, -0.2, 0.05])  # alternating offsets, zero mean
    P = np.diag([0.1**2, 0.2**2, 0.05**2])
    cov = np.broadcast_to(P, (n, 3, 3)).copy()
    est = Trajectory(gt.t_ns, gt.positions + e, gt.quats, covariances=cov)
    ev = EvaluationConfig(alignment="none")
    assert score(gt, est, ev).values["nees_mean"] == pytest.approx(3.0, rel=1e-9), (
        "each error is exactly one sigma per axis: NEES = 3"
    )
    est4 = Trajectory(gt.t_ns, gt.positions + e, gt.quats, covariances=4 * cov)
    assert score(gt, est4, ev).values["nees_mean"] == pytest.approx(0.75, rel=1e-9), "P x4"
    # A covariance-free IMU-rate estimate takes its NEES from a sparser keyframe trajectory.
    plain = Trajectory(gt.t_ns, gt.positions + e, gt.quats)
    kf = est.take(np.arange(0, n, 10))
    assert score(gt, plain, ev, covariances=kf).values["nees_mean"] == pytest.approx(3.0)


def test_rotation_error_in_degrees() -> None:
    gt = _gt()
    dq = rot_to_quat(rotvec_to_rot(np.array([0.0, np.deg2rad(2.0), 0.0])))
    est = Trajectory(gt.t_ns, gt.positions, quat_multiply(gt.quats, dq))
    v = score(gt, est, EvaluationConfig(alignment="none")).values
    assert v["ate_rot_rmse_deg"] == pytest.approx(2.0, rel=1e-9), "2 deg body-frame tilt"


def test_no_overlap_gives_reason_and_settings_record_choices() -> None:
    gt = _gt()
    far = Trajectory(gt.t_ns + 10**12, gt.positions, gt.quats)
    s = score(gt, far, EvaluationConfig())
    assert s.values == {} and s.ate is None and s.reason, "no common stamps: nothing scored"
    st = settings(EvaluationConfig())
    assert st["alignment"] == "se3" and st["max_diff_s"] == 0.01, "documented defaults recorded"
    assert st["rpe_delta_m"] == 1.0 and st["rpe_delta_s"] == 1.0, "RPE deltas recorded"
