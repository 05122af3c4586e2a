"""GTSAM legged peers on hand-built recordings with exact IMU readings (noise off).

The feet stay planted and the foot positions in the base are exact, so the only error sources
are the peers' zero-order hold of the IMU over one 2.5 ms sample and their filter lag: both
are far below a millimetre per second here. A frame mistake (IMU rotation, lever arm, body vs
IMU state) shows up as metres (gravity reversed) or centimetres (lever arm), so the bounds
below sit an order of magnitude above the measured errors and well under any such mistake.
"""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.errors import ConfigError
from muse_graph.geometry import quat_to_rot, rotation_angle
from muse_graph.peers import KINDS, run_on_feet
from muse_graph.peers.inputs import default_contact, reorder_legs
from muse_graph.recording import Recording

from .handmade import LEGS, planted_recording


def _errors(rec: Recording, res) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    gt = rec.groundtruth
    assert gt is not None and gt.velocity is not None
    dp = np.linalg.norm(res.position - gt.position, axis=1)
    R_e, R_g = quat_to_rot(res.quat), quat_to_rot(gt.quat)
    ang = np.degrees(rotation_angle(np.swapaxes(R_e, -1, -2) @ R_g))
    dv = np.linalg.norm(res.velocity - gt.velocity, axis=1)
    return dp, ang, dv


@pytest.fixture(scope="module")
def still() -> tuple[Recording, np.ndarray]:
    return planted_recording(duration=10.0)


@pytest.fixture(scope="module")
def sway() -> tuple[Recording, np.ndarray]:
    return planted_recording(duration=6.0, amp=0.05, rot_amp=0.2, lever=(0.1, 0.02, 0.05))


@pytest.mark.parametrize("kind", KINDS)
def test_standing_still_drifts_under_1cm_in_10s(kind: str, still) -> None:
    rec, feet = still
    # A ground-truth start (the explicit option) isolates the adapter's drift from levelling.
    res = run_on_feet(
        rec, feet, np.ones(feet.shape[:2], bool), LEGS, kind, init_from_groundtruth=True
    )
    dp, ang, dv = _errors(rec, res)
    assert dp.max() < 0.01, f"{kind}: position drift {dp.max():.4f} m over 10 s standing still"
    assert ang.max() < 0.01, f"{kind}: attitude drift {ang.max():.4f} deg standing still"
    assert dv.max() < 0.001, f"{kind}: velocity {dv.max():.4f} m/s standing still"
    assert res.init_source == "groundtruth", "init_from_groundtruth: the truth seeds the peer"


@pytest.mark.parametrize("kind", KINDS)
def test_swaying_base_with_lever_arm_tracks_truth(kind: str, sway) -> None:
    # 5 cm / 0.2 rad sway over planted feet; the IMU sits 11 cm off the base origin, so dropping
    # the lever arm would cost up to |R r - r| ≈ 2 cm and a wrong IMU rotation metres.
    rec, feet = sway
    c = np.ones(feet.shape[:2], bool)
    res = run_on_feet(rec, feet, c, LEGS, kind, rest_bias_s=0.0, init_from_groundtruth=True)
    dp, ang, dv = _errors(rec, res)
    assert dp.max() < 5e-3, f"{kind}: position error {dp.max():.4f} m on a 5 cm sway"
    assert ang.max() < 0.2, f"{kind}: attitude error {ang.max():.3f} deg on a 0.2 rad sway"
    assert np.sqrt(np.mean(dv**2)) < 0.01, f"{kind}: velocity RMSE {np.sqrt(np.mean(dv**2)):.4f}"


def test_wrong_imu_frame_is_caught(sway) -> None:
    # The same data with T_b_imu forced to identity: gravity appears reversed, the peer must fail
    # to track. Guards the tests above against passing for a frame-blind adapter.
    rec, feet = sway
    res = run_on_feet(
        rec,
        feet,
        np.ones(feet.shape[:2], bool),
        LEGS,
        "ekf",
        T_b_imu=np.eye(4),
        rest_bias_s=0.0,
        init_from_groundtruth=True,
    )
    dp, ang, _ = _errors(rec, res)
    assert ang.max() > 90.0 or dp.max() > 0.5, "an upside-down IMU treated as level went unnoticed"


def test_peers_start_from_the_log_by_default(still) -> None:
    """Ground truth present or not, a peer starts by gravity levelling at rest, like ours."""
    rec, feet = still
    res = run_on_feet(rec, feet, np.ones(feet.shape[:2], bool), LEGS, "ekf")
    gt = still[0].groundtruth
    assert res.init_source == "gravity", "the default start must not read the ground truth"
    bare = run_on_feet(
        rec.replace(groundtruth=None), feet, np.ones(feet.shape[:2], bool), LEGS, "ekf"
    )
    assert np.array_equal(bare.position, res.position), "ground truth changed the default run"
    drift = np.linalg.norm(res.position - res.position[0], axis=1).max()
    assert drift < 0.01, f"gravity-aligned peer drifts {drift:.4f} m standing still"
    tilt = np.degrees(rotation_angle(quat_to_rot(res.quat[0]).T @ quat_to_rot(gt.quat[0])))
    assert tilt < 1e-6, f"level robot at rest: initial attitude off by {tilt:.2e} deg"


def test_rest_bias_removes_a_constant_gyro_and_acc_bias() -> None:
    rec, feet = planted_recording(duration=6.0)
    b_g, b_a = np.array([0.01, -0.02, 0.015]), np.array([0.1, -0.05, 0.08])
    biased = rec.replace(
        imu=type(rec.imu)(t_ns=rec.imu.t_ns, acc=rec.imu.acc + b_a, gyro=rec.imu.gyro + b_g)
    )
    c = np.ones(feet.shape[:2], bool)
    # Ground-truth start: levelling on the biased accelerometer would tilt the start by b_a/g.
    on = run_on_feet(biased, feet, c, LEGS, "ekf", init_from_groundtruth=True)
    off = run_on_feet(biased, feet, c, LEGS, "ekf", rest_bias_s=0.0, init_from_groundtruth=True)
    _, ang_on, _ = _errors(rec, on)
    _, ang_off, _ = _errors(rec, off)
    # 0.015 rad/s of unobservable yaw-rate bias integrates to ~5 deg in 6 s when not removed.
    assert ang_off.max() > 2.0, f"bias not removed should turn yaw; got {ang_off.max():.3f} deg"
    assert ang_on.max() < 0.01, f"rest bias left {ang_on.max():.4f} deg of attitude error"


def test_default_contact_and_leg_order_by_name(still) -> None:
    rec, _ = still
    heavy = rec.replace(
        feet=type(rec.feet)(t_ns=rec.feet.t_ns, legs=rec.feet.legs, force=rec.feet.force * 2.0)
    )  # 58.9 N per foot
    c = default_contact(heavy, ("RR", "FL"), 30.0, 15.0)
    assert c.shape == (len(rec.imu), 2) and c.all(), "58.9 N on every foot must read as stance"
    assert not default_contact(rec, LEGS, 30.0, 15.0).any(), "29.4 N never crosses 30 N"
    flags = np.zeros((3, 4), bool)
    flags[:, 1] = True  # FR only, columns in LEGS order
    got = reorder_legs(flags, LEGS, ("RR", "FR", "FL"))
    assert np.array_equal(got[0], [False, True, False]), f"FR column lost in reordering: {got[0]}"


def test_unknown_setting_is_a_config_error(still) -> None:
    rec, feet = still
    with pytest.raises(ConfigError, match="lag_seconds"):
        run_on_feet(rec, feet, np.ones(feet.shape[:2], bool), LEGS, "ekf", lag_seconds=2.0)
    with pytest.raises(ConfigError, match="unknown GTSAM legged peer"):
        run_on_feet(rec, feet, np.ones(feet.shape[:2], bool), LEGS, "ukf")
