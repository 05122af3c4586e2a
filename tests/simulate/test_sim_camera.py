"""The simulated T265-like camera: exact through T_b_c with noise off, drifting with it on."""

from __future__ import annotations

import numpy as np
import pytest
from simhelpers import DUR

from muse_graph.geometry import (
    invert_transform,
    pose_to_matrix,
    quat_to_rot,
    rot_to_rotvec,
    rotation_angle,
)
from muse_graph.recording import Recording


def camera_as_base(rec: Recording, truth: Recording) -> tuple[np.ndarray, np.ndarray]:
    """Camera poses mapped to base poses in the world (M, 4, 4), anchored at the true first base
    pose: T_wb(t) = T_wb(t0) T_b_c T_oc(t) T_b_c^-1; and the matching truth (M, 4, 4)."""
    cam, gt = rec.camera, truth.groundtruth
    assert cam is not None and gt is not None
    T_b_c = np.asarray(rec.meta.T_b_c)
    common, ic, ig = np.intersect1d(cam.t_ns, gt.t_ns, return_indices=True)
    assert common.size > 0.2 * len(cam), "camera and truth share a 50-Hz clock"
    T_oc = pose_to_matrix(cam.position[ic], cam.quat[ic])
    T_true = pose_to_matrix(gt.position, gt.quat)
    T_est = T_true[0] @ T_b_c @ T_oc @ invert_transform(T_b_c)
    return T_est, T_true[ig]


@pytest.mark.parametrize("scenario", ["flat_trot", "stairs_crawl", "rocks_slippery_trot"])
def test_noise_off_camera_through_T_b_c_is_the_true_pose(sim, scenario):
    rec = sim(scenario, duration=DUR, noise=False)
    T_est, T_true = camera_as_base(rec, rec)
    dp = np.linalg.norm(T_est[:, :3, 3] - T_true[:, :3, 3], axis=1).max()
    da = rotation_angle(np.swapaxes(T_est[:, :3, :3], 1, 2) @ T_true[:, :3, :3]).max()
    assert dp < 1e-9, f"{scenario}: camera-derived base position off by {dp:.3g} m"
    assert da < 1e-9, f"{scenario}: camera-derived base attitude off by {da:.3g} rad"
    assert np.allclose(rec.camera.position[0], 0.0) and np.allclose(
        rec.camera.quat[0], [1, 0, 0, 0]
    ), "the odometry frame o starts at the camera"


def _pose_derivative(rec: Recording, lag: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Twist of c in c from pose differences over ±lag samples, and the reported twist there."""
    cam = rec.camera
    assert cam is not None
    t, R = cam.t_s, quat_to_rot(cam.quat)
    i = np.arange(lag, len(t) - lag)
    dt = t[i + lag] - t[i - lag]
    v_o = (cam.position[i + lag] - cam.position[i - lag]) / dt[:, None]
    lin = np.einsum("nji,nj->ni", R[i], v_o)
    ang = rot_to_rotvec(np.swapaxes(R[i - lag], 1, 2) @ R[i + lag]) / dt[:, None]
    rep_ang = 0.5 * (cam.ang_vel[i - lag] + cam.ang_vel[i + lag])
    return lin - cam.lin_vel[i], ang - rep_ang, dt


def test_noise_off_twist_is_the_pose_derivative(sim):
    rec = sim("flat_trot", duration=DUR, noise=False)
    dlin, dang, _ = _pose_derivative(rec, lag=1)
    # central difference over 10 ms: error dt²/6 · jerk ~ 1e-4 m/s for this gait
    assert np.abs(dlin).max() < 1e-3, f"linear twist vs pose derivative: {np.abs(dlin).max():.3g}"
    assert np.abs(dang).max() < 1e-3, f"angular twist vs pose derivative: {np.abs(dang).max():.3g}"


def test_noisy_twist_is_the_derivative_of_the_drifted_pose_within_noise(sim):
    rec = sim("flat_trot", duration=DUR, noise=True)
    ideal = sim("flat_trot", duration=DUR, noise=False)
    cfg_p = rec.meta.extra["simulation"]["camera_noise"]["position"]
    cfg_r = rec.meta.extra["simulation"]["camera_noise"]["rotation"]
    for lag in (1, 20):
        dlin, dang, dt = _pose_derivative(rec, lag)
        # the difference quotient's own truncation error, the same without noise, is removed
        dlin0, dang0, _ = _pose_derivative(ideal, lag)
        dlin, dang = dlin - dlin0, dang - dang0
        # white pose noise of sigma gives a difference-quotient noise of sigma·√2 / dt
        s_lin = cfg_p * np.sqrt(2) / dt.mean()
        s_ang = cfg_r * np.sqrt(2) / dt.mean()
        got_lin, got_ang = dlin.std(axis=0), dang.std(axis=0)
        assert np.all(np.abs(got_lin / s_lin - 1) < 0.1), (
            f"lag {lag}: twist residual std {got_lin} m/s, pose noise predicts {s_lin:.4g}"
        )
        assert np.all(np.abs(got_ang / s_ang - 1) < 0.1), (
            f"lag {lag}: angular residual std {got_ang} rad/s, pose noise predicts {s_ang:.4g}"
        )
        n_indep = len(dlin) / (2 * lag)
        bias = np.abs(dlin.mean(axis=0)).max()
        assert bias < 5 * s_lin / np.sqrt(n_indep), f"lag {lag}: twist biased by {bias:.3g} m/s"


def distance(pos: np.ndarray, t: np.ndarray) -> float:
    """Path length of positions (N, 3) sampled at 10 Hz (gait bobbing does not count), m."""
    keep = np.searchsorted(t, np.arange(t[0], t[-1], 0.1))
    return float(np.linalg.norm(np.diff(pos[keep], axis=0), axis=1).sum())


@pytest.mark.parametrize("scenario", ["flat_trot", "stairs_crawl"])
def test_camera_drift_is_about_one_percent_of_the_distance(sim, scenario):
    rec = sim(scenario, duration=DUR, noise=True)
    truth = sim(scenario, duration=DUR, noise=False)
    T_est, T_true = camera_as_base(rec, truth)
    final = float(np.linalg.norm(T_est[-1, :3, 3] - T_true[-1, :3, 3]))
    gt = truth.groundtruth
    d = distance(gt.position, gt.t_s)
    print(f"\n{scenario} {DUR:.0f} s: camera final error {final:.4f} m over {d:.2f} m")
    assert 0.003 < final / d < 0.03, f"{scenario}: camera drift {100 * final / d:.2f}% of distance"


def test_dropouts_remove_camera_samples_only_with_noise(sim):
    on = sim("flat_trot", duration=10.0, noise=True, camera_dropouts=((4.0, 6.0),))
    off = sim("flat_trot", duration=10.0, noise=False, camera_dropouts=((4.0, 6.0),))
    t = on.camera.t_s
    assert not ((t >= 4.0) & (t < 6.0)).any(), "samples inside the dropout"
    assert len(on.camera) == 2000 - 400, f"{len(on.camera)} camera samples, expected 1600"
    assert len(off.camera) == 2000, "noise off means no dropouts"
    assert on.meta.extra["simulation"]["camera_dropouts"] == [[4.0, 6.0]]
