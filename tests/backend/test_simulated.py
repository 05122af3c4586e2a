"""Back end on the simulator's recordings (short versions of the issue's acceptance checks;
the 60-s figures are in benchmarks/bench_backend.py)."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.backend import run_smoother
from muse_graph.backend.compare import run_all
from muse_graph.config import BackendConfig, Config
from muse_graph.metrics import Trajectory, ate, nees
from muse_graph.robot import load_robot


def _robot(rec):
    return load_robot(rec.meta.robot, rec.meta.legs or None)


def test_imu_only_from_rest_within_preintegration_error(sim) -> None:
    """Noise-off flat trot, IMU factors and priors only: 10 s of dead reckoning from the true
    start stays within 2 cm (GTSAM's sample-held integration error at 250 Hz)."""
    rec = sim("flat_trot", duration=10.0, noise=False)
    cfg = BackendConfig()
    cfg.prior.source = "groundtruth"
    cfg.initial_values = "imu"
    cfg.covariances = False
    cfg.camera.mode = "off"
    r = run_smoother(rec, cfg=cfg, outputs=["batch"])["batch"]
    gt = rec.groundtruth
    inside = (r.t_ns >= gt.t_ns[0]) & (r.t_ns <= gt.t_ns[-1])
    g = gt.interpolate(r.t_ns[inside])
    err = np.linalg.norm(r.position[inside] - g.position, axis=1)
    assert err.max() < 0.02, f"IMU-only error {err.max():.4f} m over 10 s (limit 2 cm)"


@pytest.fixture(scope="module")
def noise_off_runs(sim):
    rec = sim("flat_trot", duration=10.0, noise=False)
    return rec, run_all(rec, _robot(rec), Config(), outputs=["isam2", "batch"])


def test_noise_off_smoothers_recover_truth(noise_off_runs) -> None:
    rec, cmp = noise_off_runs
    gt = Trajectory.from_groundtruth(rec)
    for name in ("isam2", "batch"):
        rmse = ate(gt, cmp.trajectories[name], align="se3").stats["rmse"]
        assert rmse < 5e-3, f"{name}: noise-off ATE {rmse * 1e3:.2f} mm (limit 5 mm)"
    assert set(cmp.trajectories) >= {"filter", "isam2", "batch", "groundtruth"}, "names"
    n = cmp.t_ns.size
    assert all(t.t_ns.size == n for k, t in cmp.trajectories.items() if k != "groundtruth"), (
        "filter and smoothers must share the IMU timestamps"
    )


@pytest.fixture(scope="module")
def rocks_no_camera(sim):
    rec = sim("rocks_slippery_trot", duration=20.0).replace(camera=None)
    cfg = Config()
    cfg.backend.prior.source = "groundtruth"  # same world as the truth, for NEES
    return rec, run_all(rec, _robot(rec), cfg, outputs=["isam2", "batch"])


def test_noisy_isam2_beats_filter_and_batch_tracks_isam2(rocks_no_camera) -> None:
    rec, cmp = rocks_no_camera
    gt = Trajectory.from_groundtruth(rec)
    a = {
        n: ate(gt, cmp.trajectories[n], align="se3").stats["rmse"]
        for n in ("filter", "isam2", "batch")
    }
    assert a["isam2"] <= 0.7 * a["filter"], (
        f"isam2 ATE {a['isam2']:.4f} m vs filter {a['filter']:.4f} m"
    )
    # The bound (batch <= isam2 + 5%) is checked on the 60-s runs in bench_backend. Here
    # both ATEs are ~8 mm and the Cauchy kernel's local minima move them by tenths of a mm
    # (batch reaches the lower cost), so 1 mm, the ground truth's own noise per axis, is allowed.
    assert a["batch"] <= 1.05 * a["isam2"] + 1e-3, (
        f"batch {a['batch']:.4f} m worse than isam2 {a['isam2']:.4f} m"
    )


@pytest.fixture(scope="module")
def documented_noise_run(sim):
    """Flat trot (no slips), camera off, with every noise value set from the simulator's
    documented model (data/README.md) instead of the defaults meant for real robots:

    - the truth is exact (ground-truth noise off), so NEES measures the smoother alone (with
      the default 0.1° reference noise the roll/pitch errors are mostly the reference's);
    - front-end R1: encoder velocity noise 0.05 rad/s (the default) and gyro white noise
      2.4e-4 rad/s/√Hz · √250 Hz, with no model-error floor: simulated feet are point contacts
      that never roll, and every unlabelled stance sample is exactly still;
    - bias prior: the initial biases have norm 0.05 m/s² and 0.005 rad/s in a random direction,
      i.e. a per-axis standard deviation of norm/√3;
    - no robust kernel: nothing to reject without slips, and a kernel's weights would inflate
      the marginals of the inliers.
    """
    rec = sim("flat_trot", duration=20.0, gt_position_noise=0.0, gt_rotation_noise=0.0).replace(
        camera=None
    )
    cfg = Config()
    cfg.frontend.camera = False
    cfg.frontend.leg_odometry.velocity_std_floor = 0.0
    cfg.frontend.leg_odometry.gyro_std = 2.4e-4 * np.sqrt(250.0)
    cfg.backend.camera.mode = "off"
    cfg.backend.prior.source = "groundtruth"
    cfg.backend.prior.acc_bias_sigma = 0.05 / np.sqrt(3.0)
    cfg.backend.prior.gyro_bias_sigma = 0.005 / np.sqrt(3.0)
    cfg.backend.leg.kernel = "none"
    return rec, run_all(rec, _robot(rec), cfg, outputs=["batch"])


def test_batch_keyframe_nees_is_consistent(documented_noise_run) -> None:
    """Mean pose NEES (6 dof) of the batch keyframes against the truth within [0.5, 2] x 6."""
    rec, cmp = documented_noise_run
    gt = Trajectory.from_groundtruth(rec)
    kf = cmp.smoothers["batch"].to_trajectory(keyframes_only=True)
    m = nees(gt, kf, kind="pose").mean
    assert 3.0 <= m <= 12.0, f"batch pose NEES mean {m:.2f} outside [3, 12]"
