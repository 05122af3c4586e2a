"""camera_smoothed: a centred moving average of the camera pose, rotations by the chordal mean."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from muse_graph.baselines import (
    camera_smoothed_trajectory,
    chordal_mean,
    smooth_camera,
    window_bounds,
)
from muse_graph.config import config_from_dict
from muse_graph.errors import ConfigError
from muse_graph.geometry import pose_to_matrix, quat_to_rot, rot_to_quat, rotvec_to_rot
from muse_graph.metrics import MetricsError, Trajectory, ate
from muse_graph.recording import CameraStream, ImuStream, JointStream, Meta, Recording
from muse_graph.run.experiment import run_experiment

T_B_C = pose_to_matrix(np.array([0.3, -0.05, 0.12]), rot_to_quat(rotvec_to_rot([1.2, -0.4, 0.3])))


def _recording(cam: CameraStream) -> Recording:
    t = cam.t_ns
    n = len(t)
    return Recording(
        meta=Meta(sequence="synthetic"),
        imu=ImuStream(t_ns=t, acc=np.zeros((n, 3)), gyro=np.zeros((n, 3))),
        joints=JointStream(t_ns=t, names=("j",), q=np.zeros((n, 1))),
        camera=cam,
    )


def _random_camera(n: int, seed: int = 0) -> CameraStream:
    """200 Hz camera samples with unrelated random poses and twists (no motion model)."""
    rng = np.random.default_rng(seed)
    return CameraStream(
        t_ns=1_000_000_000 + np.arange(n, dtype=np.int64) * 5_000_000,
        position=rng.normal(size=(n, 3)),
        quat=rot_to_quat(rotvec_to_rot(rng.normal(size=(n, 3)))),
        lin_vel=rng.normal(size=(n, 3)),
        ang_vel=rng.normal(size=(n, 3)),
    )


def test_a_window_of_one_sample_is_the_identity() -> None:
    cam = _random_camera(300)
    out = smooth_camera(cam, window_s=0.004)  # < the 5 ms sample period: one sample per window
    assert np.array_equal(out.position, cam.position), "one-sample mean returns the sample"
    assert np.array_equal(out.lin_vel, cam.lin_vel) and np.array_equal(out.ang_vel, cam.ang_vel)
    dR = np.abs(quat_to_rot(out.quat) - quat_to_rot(cam.quat)).max()
    assert dR < 1e-12, f"the SO(3) projection of one rotation moves it by {dR:.2g}"
    rec = _recording(cam)
    raw = Trajectory.from_camera(rec, T_B_C)
    sm = camera_smoothed_trajectory(rec, 0.004, T_B_C)
    dT = np.abs(sm.matrices() - raw.matrices()).max()
    assert dT < 1e-12, f"the base trajectory equals the raw camera baseline's, off by {dT:.2g}"
    assert sm.name == "camera_smoothed"


@pytest.mark.parametrize("seed", range(5))
def test_chordal_mean_of_rotations_symmetric_about_R_is_R(seed: int) -> None:
    # R Exp(δ) + R Exp(−δ) = R (2 cos θ I + 2 (1 − cos θ) a aᵀ): R times a symmetric positive
    # definite matrix for θ < 90°, whose polar (SVD) factor is R itself.
    rng = np.random.default_rng(seed)
    R = rotvec_to_rot(rng.normal(size=3) * 2.0)
    axes = rng.normal(size=(6, 3))
    deltas = axes / np.linalg.norm(axes, axis=1, keepdims=True) * rng.uniform(0.01, 1.4, (6, 1))
    Rs = np.concatenate([R @ rotvec_to_rot(deltas), R @ rotvec_to_rot(-deltas)])
    err = np.abs(chordal_mean(Rs) - R).max()
    assert err < 1e-12, f"chordal mean of a set symmetric about R is off R by {err:.2g}"
    assert chordal_mean(Rs).shape == (3, 3)
    # Batched: (2, K, 3, 3) -> (2, 3, 3).
    both = chordal_mean(np.stack([Rs, Rs[::-1]]))
    assert np.abs(both - R).max() < 1e-12, "batched chordal mean"


def test_chordal_mean_is_a_rotation_for_a_wide_spread() -> None:
    rng = np.random.default_rng(7)
    Rs = rotvec_to_rot(rng.normal(size=(50, 3)) * 2.0)
    M = chordal_mean(Rs)
    assert np.abs(M @ M.T - np.eye(3)).max() < 1e-12, "orthonormal"
    assert abs(np.linalg.det(M) - 1.0) < 1e-12, "proper rotation (det +1), not a reflection"


def test_the_window_is_centred_and_shrinks_symmetrically_at_the_ends() -> None:
    t = np.arange(100, dtype=np.int64) * 5_000_000  # 200 Hz
    lo, hi = window_bounds(t, 0.2)  # ±100 ms = ±20 samples inside
    idx = np.arange(100)
    assert (lo[0], hi[0]) == (0, 0) and (lo[-1], hi[-1]) == (99, 99), "raw samples at the ends"
    assert (lo[1], hi[1]) == (0, 2) and (lo[5], hi[5]) == (0, 10), "shrunk, still centred"
    assert np.array_equal(hi - idx, idx - lo), "every window is symmetric about its sample"
    assert (hi - lo + 1).max() == 41 and (hi[20:80] - lo[20:80] + 1 == 41).all(), "41 inside"
    # Jittered clock: every window stays inside ±min(W/2, distance to either end) in time.
    rng = np.random.default_rng(1)
    tj = np.cumsum(rng.integers(1_000_000, 9_000_000, 200)).astype(np.int64)
    lo, hi = window_bounds(tj, 0.2)
    h = np.minimum(np.minimum(100_000_000, tj - tj[0]), tj[-1] - tj)
    assert (tj[lo] >= tj - h).all() and (tj[hi] <= tj + h).all(), "window inside ±h_i"
    assert lo[0] == hi[0] == 0, "the first sample is raw on a jittered clock too"


def test_constant_velocity_motion_is_reproduced_up_to_the_ends() -> None:
    """A centred (shrinking) window has no lag: a pose moving at constant linear velocity and
    constant rate about a fixed axis comes out unchanged everywhere. A one-sided, truncated
    window would be off by up to v·W/4 = 0.025 m at the ends here."""
    n = 400
    t = 2_000_000_000 + np.arange(n, dtype=np.int64) * 5_000_000
    ts = (t - t[0]) * 1e-9
    v = np.array([0.5, -0.2, 0.1])
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    cam = CameraStream(
        t_ns=t,
        position=np.array([1.0, 2.0, 0.5]) + ts[:, None] * v,
        quat=rot_to_quat(rotvec_to_rot(ts[:, None] * 0.7 * axis)),
        lin_vel=np.tile(v, (n, 1)),
        ang_vel=np.tile(0.7 * axis, (n, 1)),
    )
    out = smooth_camera(cam, 0.2)
    dp = np.abs(out.position - cam.position).max()
    assert dp < 1e-12, f"constant-velocity position off by {dp:.2g} m (the window is centred)"
    dR = np.abs(quat_to_rot(out.quat) - quat_to_rot(cam.quat)).max()
    assert dR < 1e-12, f"constant-rate rotation off by {dR:.2g}"


def test_bad_window_and_missing_camera_are_errors() -> None:
    cam = _random_camera(10)
    with pytest.raises(MetricsError, match="must be > 0"):
        smooth_camera(cam, 0.0)
    rec = _recording(cam).replace(camera=None)
    with pytest.raises(MetricsError, match="no camera"):
        camera_smoothed_trajectory(rec, 0.2)
    with pytest.raises(ConfigError, match="camera_smoothed_window_s"):
        config_from_dict({"baselines": {"camera_smoothed_window_s": -1}})


# The simulator's camera noise (data/README.md): white 5 mm per axis on the position and 0.2°
# per axis on the rotation, at 200 Hz. The lever arm from the camera to the base origin turns
# the rotation noise into base-position noise: E|δθ × r|² = 2 σ_θ² |r|² for isotropic δθ.
SIGMA_P = 0.005
SIGMA_TH = np.deg2rad(0.2)
CAM_RATE_HZ = 200.0


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_on_stairs_it_beats_the_raw_camera_by_averaging_white_noise(
    sim: Callable[..., Any], record_property: Callable[[str, object], None], seed: int
) -> None:
    """The camera's error is white pose noise plus a slow drift. A 0.2-s mean over n = 41
    samples divides the white part's variance by n and leaves the drift (and the ground truth's
    own noise, common to both) as it is, so ATE_s² ≈ ATE_raw² − σ²(1 − 1/n), σ² the white
    noise's 3-D base-position variance. The crawl's motion is smooth enough (0.12 m/s) that the
    window's own smoothing error stays far below that (a·W²/24 ≲ 0.1 mm). Dev seeds 0-2, each
    must hold: the prediction is per recording."""
    rec = sim("stairs_crawl", duration=20.0, seed=seed)
    gt = Trajectory.from_groundtruth(rec)
    T_b_c = np.asarray(rec.meta.T_b_c)
    raw = ate(gt, Trajectory.from_camera(rec, T_b_c=T_b_c), align="se3").stats["rmse"]
    sm = ate(gt, camera_smoothed_trajectory(rec, 0.2, T_b_c), align="se3").stats["rmse"]
    assert sm < raw, (
        f"seed {seed}: smoothed camera ATE {sm:.4f} m not below the raw camera's {raw:.4f} m"
    )
    n = round(0.2 * CAM_RATE_HZ) + 1
    lever = np.linalg.norm(T_b_c[:3, 3])  # |p_cb| = |p_bc|
    white = 3 * SIGMA_P**2 + 2 * SIGMA_TH**2 * lever**2
    predicted = np.sqrt(raw**2 - white * (1 - 1 / n))
    record_property("raw_smoothed_predicted_m", [raw, sm, predicted])
    assert abs(sm - predicted) < 0.05 * predicted, (
        f"seed {seed}: smoothed ATE {sm * 1e3:.2f} mm vs {predicted * 1e3:.2f} mm predicted "
        f"from averaging {n} samples of white noise ({np.sqrt(white) * 1e3:.2f} mm) out of the raw "
        f"{raw * 1e3:.2f} mm"
    )


def test_it_is_an_estimator_of_the_run(sim: Callable[..., Any], tmp_path: Path) -> None:
    rec = sim("stairs_crawl", duration=20.0, seed=0)
    cfg = config_from_dict(
        {
            "estimators": ["camera", "camera_smoothed"],
            "outputs": {"figures": False},
            "baselines": {"camera_smoothed_window_s": 0.2},
        }
    )
    res = run_experiment(cfg, out=tmp_path / "run", recording=rec, quiet=True)
    est = res.metrics["estimators"]
    assert list(est) == ["camera", "camera_smoothed"], "reported next to camera, in that order"
    raw, sm = est["camera"]["ate_trans_rmse_m"], est["camera_smoothed"]["ate_trans_rmse_m"]
    assert sm < raw, f"metrics.json: camera_smoothed {sm} m not below camera {raw} m"
    assert (tmp_path / "run" / "trajectories" / "camera_smoothed.tum").is_file()
    assert res.config.baselines.camera_smoothed_window_s == 0.2
    # Without a camera the estimator is skipped with a warning, as `camera` is.
    res2 = run_experiment(
        cfg, out=tmp_path / "run2", recording=rec.replace(camera=None), quiet=True
    )
    assert "camera_smoothed" not in res2.metrics["estimators"]
    assert any("camera_smoothed estimator skipped" in w for w in res2.warnings), res2.warnings
