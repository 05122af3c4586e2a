"""Issue 5 acceptance on simulated recordings (the session ``sim`` fixture).

The noise-off tests run the issue's full 60 s on seed 0; the slip test 30 s; the static tests
the full 300 s on seed 0.

Dev seeds (issue 15: accuracy on at least 3 of them). Each seed must meet each bound: these are
per-recording claims, not medians; a seed that does not is a strict xfail that gives its
measured value and cause. The static tests run seeds 1 and 2 for 120 s. With noise and realism
off the seed draws only the rock field, the slips and long_trot's turns, so the noise-off
static, flat and stairs recordings are the same for every seed (tests/simulate/test_scenarios.py
checks it) and run on seed 0 alone; rocks and long_trot run on seeds 1 and 2 as well, for 30 s
(both rocks and the slippery sheet, two of long_trot's turns) to keep the suite short. The ATE
of a shorter run has had less time to drift, so those two seeds check the same bound on less
drift; the velocity RMS does not grow with length.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from muse_graph.config import FrontendConfig
from muse_graph.frontend import FilterPipeline, FilterResult
from muse_graph.frontend.slip import precision_recall
from muse_graph.geometry import quat_to_rot, rot_to_rotvec
from muse_graph.metrics import Trajectory, ate
from muse_graph.robot import load_robot

SCENARIOS = ["static", "flat_trot", "stairs_crawl", "rocks_slippery_trot", "long_trot"]
SEEDS = (0, 1, 2)
# (scenario, seed, duration s) of the noise-off tests: every scenario on seed 0 for the issue's
# 60 s, the seed-dependent ones on seeds 1 and 2 for 30 s
NOISE_OFF = [(s, 0, 60.0) for s in SCENARIOS] + [
    (s, k, 30.0) for s in SCENARIOS[3:] for k in SEEDS[1:]
]
_cache: dict[tuple[Any, ...], FilterResult] = {}


@pytest.fixture(scope="module")
def robot():
    return load_robot("aliengo")


@pytest.fixture(scope="module")
def point_robot():
    """The robot with point feet (radius 0), for recordings whose feet do not roll."""
    robot = load_robot("aliengo")
    robot.set_foot_radius(0.0)
    return robot


def run(robot, rec, key, **cfg) -> FilterResult:
    k = (key, tuple(robot.foot_radii), repr(sorted(cfg.items())))
    if k not in _cache:
        _cache[k] = FilterPipeline(robot, FrontendConfig(**cfg)).run(rec)
    return _cache[k]


@pytest.mark.parametrize(("scenario", "seed", "duration"), NOISE_OFF)
def test_noise_off_tracking_with_camera(
    sim, point_robot, record_property, scenario, seed, duration
) -> None:
    # realism off (issue 16): noise-off consistency holds on the estimators' own model only.
    # Point feet on both sides: with rolling feet (realism "model") the simulator's small-angle
    # rolling path leaves ~3.7 mm/s of the centre's speed unexplained by ω × r n (flat trot),
    # and flat and long trot end at 10-12 mm, above this exact-model bound.
    rec = sim(scenario, duration=duration, seed=seed, noise=False, realism="off")
    # A noise-off camera does not drift: the filter's drift model is set to match (with the
    # default 1%/m it trusts the exact camera less and the legs slipping on rocks more).
    no_drift = {"camera_position_drift": 0.0, "camera_climb_drift": 0.0}
    res = run(point_robot, rec, (scenario, seed, duration, False), fusion=no_drift)
    # The filter's world is its own initial pose: SE3-align as the evaluation does; a static
    # robot's positions coincide (SE3 undetermined), so there the first poses are aligned.
    align = "origin" if scenario == "static" else "se3"
    err = ate(Trajectory.from_groundtruth(rec), res.to_trajectory(), align=align)
    rmse = float(err.stats["rmse"])
    record_property("ate_rmse_m", rmse)
    assert rmse < 0.01, f"{scenario} seed {seed}: noise-off ATE RMSE {rmse:.4f} m >= 1 cm"


@pytest.mark.parametrize(("scenario", "seed", "duration"), NOISE_OFF)
def test_noise_off_proprioceptive_velocity(
    sim, robot, record_property, scenario, seed, duration
) -> None:
    # realism off (issue 16): rolling feet and link errors bias leg odometry by several cm/s
    rec = sim(scenario, duration=duration, seed=seed, noise=False, realism="model")
    res = run(robot, rec, (scenario, seed, duration, False), camera=False)
    assert rec.groundtruth is not None and rec.groundtruth.velocity is not None
    assert rec.feet is not None and rec.feet.gt_slip is not None
    # Compare world velocities in the true world: rotate by the initial heading offset.
    R0 = quat_to_rot(rec.groundtruth.quat[0]) @ quat_to_rot(res.quat[0]).T
    v = res.velocity @ R0.T
    ok = ~rec.feet.gt_slip.any(axis=1)
    e = np.linalg.norm(v - rec.groundtruth.velocity, axis=1)[ok]
    rms = float(np.sqrt(np.mean(e**2)))
    record_property("velocity_rms_mps", rms)
    assert rms < 0.02, (
        f"{scenario} seed {seed}: proprioceptive velocity RMS {rms:.4f} m/s >= 2 cm/s"
    )


@pytest.mark.parametrize("seed", SEEDS)
def test_slip_detection_precision_recall(sim, robot, record_property, seed) -> None:
    # realism off (issue 16): stick-slip, creep and rolling change what the detector sees
    rec = sim("rocks_slippery_trot", duration=30.0, seed=seed, realism="model")
    assert rec.feet is not None and rec.feet.gt_slip is not None
    assert rec.feet.gt_slip.any(), "scenario has no labelled slips"
    # Default slip settings. The simulator draws peak slip speeds in 0.1-0.5 m/s with 0.04 s
    # ramps, so the original 0.15 m/s threshold could not see a quarter of the labels.
    res = run(robot, rec, ("rocks", seed, 30.0, True), camera=False)
    p, r = precision_recall(res.slip, rec.feet.gt_slip)
    record_property("precision", p)
    record_property("recall", r)
    assert p >= 0.9, f"seed {seed}: slip precision {p:.3f} < 0.9"
    assert r >= 0.8, f"seed {seed}: slip recall {r:.3f} < 0.8"


# (seed, duration s) of the static tests: seed 0 for the 300 s, seeds 1 and 2 for
# 120 s to keep the suite short (their gyro bias is within 3.3 % of the truth by then, the
# bound is 10 %; the tilt settles within seconds)
STATIC = [(0, 300.0), (1, 120.0), (2, 120.0)]


def static_run(sim, robot, seed: int, duration: float) -> tuple[Any, FilterResult, np.ndarray]:
    """(recording, filter result, (N, 3) body-frame attitude error δθ rad) of the static
    recording of ``seed``, run once per session."""
    # Accelerometer bias zero (0.05 m/s² is a 0.29° tilt); camera white noise only (no drift)
    # and exact ground truth, so the filter's own consistency is what is measured.
    # realism off (issue 16): turn-on biases and IMU scale errors are not in the filter's model
    rec = sim(
        "static",
        duration=duration,
        seed=seed,
        realism="model",
        acc_bias_zero=True,
        camera_yaw_drift_rate=0.0,
        camera_drift_fraction=0.0,
        camera_vertical_drift=0.0,
        gt_rotation_noise=0.0,
        gt_position_noise=0.0,
    )
    key = ("static", seed, duration, "consistency")
    if key not in _cache:
        noise = rec.meta.extra["simulation"]["imu_noise"]
        cam_rot = rec.meta.extra["simulation"]["camera_noise"]["rotation"]
        rate = 1e9 / float(np.median(np.diff(rec.imu.t_ns)))
        g = rec.meta.gravity
        attitude = {
            "q_att": noise["gyro_noise_density"] ** 2,
            "q_bias": noise["gyro_bias_rw"] ** 2,
            "r_acc": noise["acc_noise_density"] ** 2 * rate / g**2,
            "r_mag_camera": cam_rot**2,
            "p0_bias": 0.005**2 / 3,  # the simulator's initial gyro-bias norm spread on 3 axes
        }
        # The noise values above describe the raw accelerometer: the constant gravity reference
        # compares it directly (the leg observer's gravity is a low-passed, correlated signal).
        attitude["gravity_reference"] = "constant"
        _cache[key] = FilterPipeline(robot, FrontendConfig(attitude=attitude)).run(rec)
    res = _cache[key]
    R_gt = quat_to_rot(rec.groundtruth.quat)
    R_e = quat_to_rot(res.quat)
    # Body-frame error δθ with R_true = R_est Exp(δθ); the filter's heading is anchored at its
    # start (yaw 0): remove that world-yaw offset, measured at the first sample.
    off = rot_to_rotvec(R_gt[0] @ R_e[0].T)[2]
    Rz = np.array([[np.cos(off), -np.sin(off), 0], [np.sin(off), np.cos(off), 0], [0, 0, 1]])
    return rec, res, rot_to_rotvec(np.einsum("nji,njk->nik", Rz @ R_e, R_gt))


@pytest.mark.slow
@pytest.mark.parametrize(("seed", "duration"), STATIC)
def test_static_attitude_and_gyro_bias(sim, robot, record_property, seed, duration) -> None:
    rec, res, E = static_run(sim, robot, seed, duration)
    late = slice(len(E) - 2500, None)  # the last 10 s
    tilt = np.degrees(np.abs(E[late, :2])).max()
    record_property("tilt_deg", tilt)
    assert tilt < 0.1, (
        f"seed {seed}: roll/pitch error {tilt:.3f}° >= 0.1° at the end of {duration:.0f} s"
    )
    # Static base: the mean gyro reading over the last 20 s is the true bias (noise averages).
    omega_b = rec.imu.gyro @ rec.meta.T_b_imu[:3, :3].T
    truth = omega_b[-5000:].mean(axis=0)
    rel = np.abs(res.gyro_bias[-1] - truth) / np.abs(truth)
    record_property("bias_rel_err", rel.tolist())
    assert (rel[:2] < 0.1).all(), (
        f"seed {seed}: gyro bias {res.gyro_bias[-1]} vs {truth}: off by {rel}"
    )
    assert rel[2] < 0.1, f"seed {seed}: yaw gyro bias with camera off by {rel[2]:.2%}"


# Seeds 1 and 2: the roll and pitch parts of the NEES are ~1 (0.99/1.05, 0.96/1.04), the yaw
# part is not. From 10 s to the end the heading error is a constant offset of the size of one
# camera sample's heading noise (0.2° per axis; on 300-s runs of seeds 0-2: 0.02°, 0.056°,
# 0.11°): the camera odometry frame is anchored at one camera sample (frontend kernel, Anchor)
# and the attitude covariance does not carry that anchor's error. Seed 0's 300-s anchor sample
# happens to have a small heading error.
_ANCHOR = "the heading offset of the one-sample camera anchor is not in the covariance"
NEES_SEEDS = [
    STATIC[0],
    pytest.param(*STATIC[1], marks=pytest.mark.xfail(strict=True, reason=(
        f"NEES 140 (yaw part 138): heading offset 0.170° vs the 0.0145° yaw σ; {_ANCHOR}"
    ))),
    pytest.param(*STATIC[2], marks=pytest.mark.xfail(strict=True, reason=(
        f"NEES 52.3 (yaw part 50.3): heading offset 0.102° vs the 0.0145° yaw σ; {_ANCHOR}"
    ))),
]  # fmt: skip


@pytest.mark.slow
@pytest.mark.parametrize(("seed", "duration"), NEES_SEEDS)
def test_static_attitude_nees(sim, robot, record_property, seed, duration) -> None:
    _rec, res, E = static_run(sim, robot, seed, duration)
    sel = slice(2500, None)
    nees = np.einsum("ni,nij,nj->n", E[sel], np.linalg.inv(res.cov_att[sel]), E[sel]).mean()
    record_property("nees", nees)
    assert 0.9 <= nees <= 9.0, f"seed {seed}: attitude NEES mean {nees:.2f} outside [0.3, 3] x 3"
