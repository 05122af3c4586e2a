"""The shipped ``data/standing_still`` recording: size, rates and the physics of standing still."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from muse_graph.geometry import quat_to_rot, rotation_angle
from muse_graph.io import load_recording
from muse_graph.recording import Recording
from muse_graph.robot import load_robot

DATA = Path(__file__).resolve().parents[2] / "data"
FOLDER = DATA / "standing_still"
G = 9.81


@pytest.fixture(scope="module")
def rec() -> Recording:
    return load_recording(FOLDER)


def test_small_and_five_seconds(rec: Recording) -> None:
    size = sum(p.stat().st_size for p in FOLDER.iterdir())
    assert size < 1_000_000, f"shipped recording is {size} bytes, must stay under 1 MB"
    assert rec.duration_s == pytest.approx(5.0, abs=0.005), f"duration {rec.duration_s} s"
    for name, rate in {"imu": 250, "joints": 250, "feet": 250, "groundtruth": 250}.items():
        dt = np.diff(getattr(rec, name).t_ns)
        assert (dt == 1_000_000_000 // rate).all(), f"{name} is not uniformly {rate} Hz"
    assert rec.camera is not None
    assert (np.diff(rec.camera.t_ns) == 5_000_000).all(), "camera is not uniformly 200 Hz"


def test_imu_reads_gravity_through_T_b_imu(rec: Recording) -> None:
    T = rec.meta.T_b_imu
    assert isinstance(T, np.ndarray)
    assert rotation_angle(T[:3, :3]) == pytest.approx(np.pi, abs=1e-12), "T_b_imu is 180 deg"
    assert np.allclose(T[:3, :3] @ [0, 1, 0], [0, 1, 0]), "...about y"
    # At rest with R_wb = I: f_imu = R_b,imu^T (0, 0, g), i.e. about (0, 0, -g) for this mount.
    expected = T[:3, :3].T @ np.array([0.0, 0.0, G])
    n = len(rec.imu)
    acc_std = 1.7e-3 * np.sqrt(250.0)  # issue-3 density times sqrt(rate)
    gyro_std = 2.4e-4 * np.sqrt(250.0)
    mean_tol = 5 * acc_std / np.sqrt(n)  # 5 sigma of the mean
    assert np.allclose(rec.imu.acc.mean(0), expected, atol=mean_tol), (
        f"mean specific force {rec.imu.acc.mean(0)} vs {expected}"
    )
    assert np.allclose(rec.imu.acc.std(0), acc_std, rtol=0.1), f"acc std {rec.imu.acc.std(0)}"
    assert np.allclose(rec.imu.gyro.mean(0), 0.0, atol=5 * gyro_std / np.sqrt(n)), "gyro mean"
    assert np.allclose(rec.imu.gyro.std(0), gyro_std, rtol=0.1), f"gyro std {rec.imu.gyro.std(0)}"


def _com_b(q_model: np.ndarray) -> np.ndarray:
    """Whole-robot centre of mass in the base frame, m (trunk on pinocchio's universe body)."""
    m = load_robot("aliengo").model
    legs = pin.centerOfMass(m, m.createData(), q_model)
    legs_mass = sum(i.mass for i in m.inertias[1:])
    trunk = m.inertias[0]
    return (legs_mass * legs + trunk.mass * np.asarray(trunk.lever)) / (legs_mass + trunk.mass)


def test_feet_hold_the_robot_still(rec: Recording) -> None:
    robot = load_robot("aliengo")
    mass = 11.644 + 4 * (1.993 + 0.639 + 0.207 + 0.06)
    assert robot.total_mass == pytest.approx(mass, rel=1e-12), "model mass is the issue's sum"
    assert rec.feet is not None and rec.feet.force is not None
    n = len(rec.feet)
    tol = 5 * 5.0 / np.sqrt(n)  # 5 sigma of a mean of 5 N noise, N
    f = rec.feet.force.mean(0)  # (L, 3)
    assert f[:, 2].sum() == pytest.approx(mass * G, abs=2 * tol), f"sum fz {f[:, 2].sum()} vs m g"
    assert np.allclose(f[:, 2], mass * G / 4, rtol=0.06), f"fz {f[:, 2]} not ~ m g / 4"
    assert np.allclose(f[:, :2], 0.0, atol=tol), "no mean tangential force"
    # No net moment about the centre of mass, or the robot would tip.
    q = robot.joint_map(rec.joints.names).to_q(np.array([[0.0, 0.8, -1.5] * 4]))[0]
    lever = np.array([robot.foot_position(leg, q) for leg in rec.feet.legs]) - _com_b(q)
    moment = np.cross(lever, f).sum(0)
    assert np.abs(moment[:2]).max() < 0.5 * tol, f"net moment {moment} N m about the CoM"
    assert rec.feet.gt_contact is not None and rec.feet.gt_contact.all(), "all feet in contact"
    assert rec.feet.gt_slip is not None and not rec.feet.gt_slip.any(), "no foot slips"


def test_joint_torques_balance_the_foot_forces(rec: Recording) -> None:
    # tau = g(q) - J^T f (docs/frontend.md §2.3): the torque-based estimate gives back the mean f.
    robot = load_robot("aliengo")
    assert rec.feet is not None and rec.feet.force is not None and rec.joints.tau is not None
    jm = robot.joint_map(rec.joints.names)
    q = jm.to_q(rec.joints.q.mean(0)[None])[0]
    tau = jm.to_v(rec.joints.tau.mean(0)[None])[0]
    zero = np.zeros(robot.nv)
    f_est = robot.foot_forces_from_torque(q, zero, zero, tau)
    f_est = f_est[[list(robot.legs).index(leg) for leg in rec.feet.legs]]
    f_meas = rec.feet.force.mean(0)
    assert np.allclose(f_est, f_meas, atol=1.5), f"torque-based forces {f_est} vs {f_meas}"


def test_joints_hold_the_standing_pose(rec: Recording) -> None:
    q_mean = rec.joints.q.mean(0)
    for leg in ("FL", "FR", "RL", "RR"):
        idx = [rec.joints.index(f"{leg}_{j}_joint") for j in ("hip", "thigh", "calf")]
        assert np.allclose(q_mean[idx], [0.0, 0.8, -1.5], atol=5e-4), f"{leg} pose {q_mean[idx]}"
    assert rec.joints.dq is not None
    assert np.abs(rec.joints.dq.mean(0)).max() < 5 * 0.05 / np.sqrt(len(rec.joints)), "dq mean"


def test_camera_and_groundtruth_at_identity(rec: Recording) -> None:
    assert rec.groundtruth is not None and rec.camera is not None
    assert (rec.groundtruth.position == 0).all() and (rec.groundtruth.quat[:, 0] == 1).all()
    angles = rotation_angle(quat_to_rot(rec.camera.quat))
    assert angles.max() < np.deg2rad(0.2) * 6, f"camera attitude noise {np.rad2deg(angles.max())}"
    assert np.abs(rec.camera.position.mean(0)).max() < 1e-3, "camera position averages to 0"


def test_script_reproduces_the_shipped_files(tmp_path: Path) -> None:
    out = tmp_path / "again"
    subprocess.run(
        [sys.executable, str(DATA / "make_standing_still.py"), "--out", str(out)],
        check=True,
        capture_output=True,
    )
    for f in sorted(FOLDER.iterdir()):
        assert (out / f.name).read_bytes() == f.read_bytes(), f"{f.name} differs: not deterministic"
