"""FilterPipeline end to end on the hand-built swaying-stance recording (exact sensors)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from muse_graph.config import FrontendConfig
from muse_graph.errors import RecordingError
from muse_graph.frontend import CAMERA_OFF_WARNING, FilterPipeline
from muse_graph.geometry import quat_to_rot
from muse_graph.recording import FeetStream
from muse_graph.robot import load_robot
from tests.frontend.standing import rotation_error_deg, standing_recording

# The recording starts moving at t = 0: level the initial attitude from the first sample only.
CFG = {"attitude": {"init_window_s": 0.001}}


def point_feet(robot):
    """The robot with point feet (radius 0): the hand-built recording's feet do not roll."""
    robot.set_foot_radius(0.0)
    return robot


@pytest.fixture(scope="module")
def robot():
    return point_feet(load_robot("aliengo"))


@pytest.fixture(scope="module")
def rec(robot):
    return standing_recording(robot, duration=10.0)


def errors(res, rec):
    gt = rec.groundtruth
    e_p = np.linalg.norm(res.position - gt.position, axis=1)
    e_v = np.linalg.norm(res.velocity - gt.velocity, axis=1)
    return e_p.max(), float(np.sqrt(np.mean(e_v**2))), rotation_error_deg(res.quat, gt.quat).max()


def test_result_shapes_and_flags(robot, rec) -> None:
    res = FilterPipeline(robot, FrontendConfig(**CFG)).run(rec)
    n, L = len(rec.imu), len(robot.legs)
    assert res.position.shape == (n, 3) and res.quat.shape == (n, 4), "pose shapes wrong"
    assert res.cov_att.shape == res.cov_p.shape == res.leg_velocity_cov_b.shape == (n, 3, 3)
    assert res.contact.shape == res.slip.shape == (n, L) and res.legs == robot.legs
    assert res.contact.all() and not res.slip.any(), "standing feet: all stance, no slip"
    assert np.allclose(np.linalg.norm(res.quat, axis=1), 1, atol=1e-12), "quaternions not unit"
    assert (res.step_time_s[1:] > 0).all(), "per-step compute time missing"
    # The base sways from t = 0: no rest to calibrate on (issue 18), which is the one warning.
    assert len(res.warnings) == 1 and res.warnings[0].startswith("calibration: no rest"), (
        f"unexpected warnings {res.warnings}"
    )
    cov = res.to_trajectory().covariances
    assert cov is not None and cov.shape == (n, 6, 6), "trajectory pose covariance missing"


def test_tracks_truth_with_camera(robot, rec) -> None:
    e_p, e_v, e_r = errors(FilterPipeline(robot, FrontendConfig(**CFG)).run(rec), rec)
    # The camera's odometry frame is offset from the world: only a correct anchoring at the
    # filter's first pose brings the estimate onto the truth.
    assert e_p < 0.01, f"position error {e_p:.4f} m >= 1 cm with exact sensors"
    assert e_v < 0.01, f"velocity RMS {e_v:.4f} m/s >= 1 cm/s"
    assert e_r < 0.3, f"attitude error {e_r:.3f}° >= 0.3° (sway accelerations bias tilt)"


def test_proprioceptive_only(robot, rec) -> None:
    res = FilterPipeline(robot, FrontendConfig(camera=False, **CFG)).run(rec)
    e_p, e_v, _ = errors(res, rec)
    assert CAMERA_OFF_WARNING in res.warnings, "camera-off warning missing"
    assert e_v < 0.01, f"leg+IMU velocity RMS {e_v:.4f} m/s >= 1 cm/s"
    assert e_p < 0.03, f"leg+IMU position error {e_p:.4f} m >= 3 cm after 10 s"


def test_joint_velocity_from_finite_differences(robot) -> None:
    rec = standing_recording(robot, duration=6.0, with_dq=False, with_camera=False)
    res = FilterPipeline(robot, FrontendConfig(camera=False, **CFG)).run(rec)
    _, e_v, _ = errors(res, rec)
    assert e_v < 0.01, f"velocity RMS {e_v:.4f} m/s with dq from filtered differences"


def test_multirate_and_lever_arm(robot) -> None:
    # 400 Hz IMU, 100 Hz joints, 30 Hz camera: every stream associated by its own stamps.
    rec = standing_recording(robot, duration=6.0, imu_rate=400, joint_rate=100, camera_rate=30)
    e_p, e_v, _ = errors(FilterPipeline(robot, FrontendConfig(**CFG)).run(rec), rec)
    assert e_p < 0.01 and e_v < 0.015, f"multi-rate errors {e_p:.4f} m, {e_v:.4f} m/s"


def test_biped_normal_force_only_without_camera(robot) -> None:
    biped = point_feet(load_robot("aliengo", legs={"FL": "FL_foot", "RR": "RR_foot"}))
    rec = standing_recording(biped, duration=6.0, normal_force_only=True, with_camera=False)
    assert rec.feet is not None and rec.feet.force is None
    res = FilterPipeline(biped, FrontendConfig(**CFG)).run(rec)
    _, e_v, _ = errors(res, rec)
    assert res.contact.shape[1] == 2 and res.contact.all(), "biped stance not detected from fz"
    assert e_v < 0.015, f"biped velocity RMS {e_v:.4f} m/s"


def test_no_stance_gives_nan_leg_velocity(robot, rec) -> None:
    assert rec.feet is not None and rec.feet.force is not None
    force = rec.feet.force.copy()
    lift = slice(1000, 1050)
    force[lift] = 0.0  # every foot unloaded for 0.2 s
    feet = dataclasses.replace(rec.feet, force=force)
    res = FilterPipeline(robot, FrontendConfig(**CFG)).run(rec.replace(feet=feet))
    assert not res.contact[lift].any(), "unloaded feet still in stance"
    assert np.isnan(res.leg_velocity_b[lift]).all(), "leg velocity should be NaN without stance"
    assert np.isfinite(res.velocity).all(), "filter velocity must stay finite"


def test_missing_feet_leg_is_an_error(robot, rec) -> None:
    assert rec.feet is not None and rec.feet.force is not None
    feet = FeetStream(t_ns=rec.feet.t_ns, legs=("FL", "FR", "RL", "XX"), force=rec.feet.force)
    bad = dataclasses.replace(rec, feet=feet, meta=dataclasses.replace(rec.meta, legs={}))
    with pytest.raises(RecordingError, match="RR"):
        FilterPipeline(robot, FrontendConfig()).run(bad)
    with pytest.raises(RecordingError, match="torques"):
        FilterPipeline(robot, FrontendConfig(contact={"mode": "torque"})).run(rec)


def test_suspect_leg_is_left_out_before_the_slip_flag(robot, rec) -> None:
    # FL's knee reports an extra 3 rad/s from sample k0 on: its foot appears to slide at
    # ~0.7 m/s while the other three feet stay still. Before the debounce flags FL, the fused
    # leg velocity must already follow the three clean legs (FL alone would bias it ~0.2 m/s).
    js = rec.joints
    assert js.dq is not None
    dq = js.dq.copy()
    k0 = 1000
    knee = js.names.index(robot.leg_joints("FL")[-1])
    dq[k0:, knee] += 3.0
    res = FilterPipeline(robot, FrontendConfig(camera=False, **CFG)).run(
        rec.replace(joints=dataclasses.replace(js, dq=dq))
    )
    fl = res.legs.index("FL")
    # The slip is reported once FL has been above the gate for report_s (in steps, at least
    # n_debounce), from its first sample on; the estimate leaves FL out from the first sample.
    sc = FrontendConfig().slip
    step = float(np.median(np.diff(res.t_ns))) * 1e-9
    n_rep = max(sc.n_debounce, math.ceil(max(sc.debounce_s, sc.report_s) / step - 1e-9))
    assert n_rep < 50, f"report debounce {n_rep} samples: the test needs a shorter one"
    assert not res.slip[k0 - 20 : k0, fl].any(), "FL reported before its slide"
    assert res.slip[k0 + 1 : k0 + 100, fl].all(), "FL's slide not reported from its start"
    gt = rec.groundtruth
    assert gt is not None and gt.velocity is not None
    R = quat_to_rot(gt.quat[k0 : k0 + 100])
    v_b = np.einsum("nji,nj->ni", R, gt.velocity[k0 : k0 + 100])
    err = np.linalg.norm(res.leg_velocity_b[k0 : k0 + 100] - v_b, axis=1).max()
    assert err < 0.02, f"fused leg velocity off by {err:.3f} m/s while FL slides"


@pytest.mark.parametrize("camera", [False, True])
def test_acceleration_aiding_removes_the_tilt_error_of_sustained_accelerations(
    robot, sim, camera
) -> None:
    """Noise-off flat trot (it speeds up from standing and turns): the constant gravity
    reference tilts the estimate by about atan(|a_lf| / g) under sustained accelerations (the
    start alone: 0.5 m/s in ~1 s, over 1°); with gravity from the leg observer, or the KF's
    acceleration in the reference, the tilt follows the truth."""
    from muse_graph.geometry import rot_to_rotvec

    # realism off (issue 16): "the model's error only" needs the estimators' own model, and
    # the simulated feet roll as the URDF's spheres (the module's robot has point feet)
    rec = sim("flat_trot", duration=15.0, noise=False, realism="model")
    rolling = load_robot("aliengo")
    g = rec.groundtruth
    tilt = {}
    for ref in ("constant", "leg_observer", "kf_acceleration"):
        cfg = FrontendConfig(camera=camera, attitude={"gravity_reference": ref})
        fr = FilterPipeline(rolling, cfg).run(rec)
        j = np.clip(np.searchsorted(g.t_ns, fr.t_ns), 0, len(g.t_ns) - 1)
        E = quat_to_rot(fr.quat) @ np.swapaxes(quat_to_rot(g.quat[j]), 1, 2)
        tilt[ref] = float(np.degrees(np.linalg.norm(rot_to_rotvec(E)[:, :2], axis=1)).max())
    assert tilt["constant"] > 0.5, f"constant-reference tilt {tilt['constant']:.3f}° <= 0.5°"
    assert tilt["kf_acceleration"] < 0.05, f"KF-aided tilt {tilt['kf_acceleration']:.3f}° >= 0.05°"
    assert tilt["leg_observer"] < 0.1, f"leg-observer tilt {tilt['leg_observer']:.3f}° >= 0.1°"
