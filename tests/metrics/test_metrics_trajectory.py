"""Trajectory: validation, TUM round trips, ground truth and camera conversion by construction."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from evo.tools import file_interface
from hypothesis import given
from hypothesis import strategies as st
from metrics_helpers import random_trajectory

from muse_graph.geometry import (
    invert_transform,
    pose_to_matrix,
    quat_to_rot,
    rot_to_quat,
    rotvec_to_rot,
)
from muse_graph.metrics import MetricsError, Trajectory
from muse_graph.metrics.tum import ns_to_seconds_text, seconds_text_to_ns
from muse_graph.recording import (
    CameraStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)


@given(st.integers(min_value=-(2**62), max_value=2**62))
def test_seconds_text_round_trips_every_ns(t_ns: int) -> None:
    text = ns_to_seconds_text(t_ns)
    assert seconds_text_to_ns(text) == t_ns, f"{t_ns} ns -> {text!r} does not round-trip"


def test_tum_round_trip_is_exact_at_unix_epochs(tmp_path: Path) -> None:
    rng = np.random.default_rng(0)
    base = random_trajectory(rng, 200)
    t_ns = 1_700_000_000_123_456_789 + np.cumsum(rng.integers(1, 20_000_000, 200))
    traj = Trajectory(t_ns, base.positions * 1e3, base.quats)
    path = tmp_path / "a.tum"
    traj.to_tum(path)
    back = Trajectory.from_tum(path)
    assert np.array_equal(back.t_ns, traj.t_ns), "TUM stamps must round-trip to the ns"
    assert np.array_equal(back.positions, traj.positions), "positions must round-trip exactly"
    assert np.abs(back.quats - traj.quats).max() < 1e-15, "quaternions must round-trip"
    evo = file_interface.read_tum_trajectory_file(str(path))
    assert np.array_equal(evo.positions_xyz, traj.positions), "evo reads other positions"
    assert np.abs(evo.orientations_quat_wxyz - traj.quats).max() < 1e-15, "evo quat order"
    # float64 seconds at 1.7e9 s resolve ~0.24 µs, which is the documented precision limit.
    assert np.abs(evo.timestamps - traj.t_ns * 1e-9).max() < 5e-7, "evo stamps off"


def test_tum_parse_errors_name_the_line(tmp_path: Path) -> None:
    bad = tmp_path / "bad.tum"
    bad.write_text("# header\n0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 1\n")
    with pytest.raises(MetricsError, match=r"bad\.tum:3: a TUM line needs 8 values"):
        Trajectory.from_tum(bad)
    bad.write_text("0.0 0 0 0 0 0 0 1\n0.0 1 0 0 0 0 0 1\n")
    with pytest.raises(MetricsError, match="not strictly increasing at index 1"):
        Trajectory.from_tum(bad)
    bad.write_text("0.0 0 0 0 0 0 0 1\n0.1 x 0 0 0 0 0 1\n")
    with pytest.raises(MetricsError, match=r"bad\.tum:2: not a number"):
        Trajectory.from_tum(bad)
    bad.write_text("0.0 0 0 0 0 0 0 0\n")
    with pytest.raises(MetricsError, match="zero norm"):
        Trajectory.from_tum(bad)
    with pytest.raises(MetricsError, match="cannot read"):
        Trajectory.from_tum(tmp_path / "missing.tum")


def test_constructor_validates_shapes() -> None:
    q = np.tile([1.0, 0, 0, 0], (3, 1))
    with pytest.raises(MetricsError, match="integer nanoseconds"):
        Trajectory(np.array([0.0, 1.0, 2.0]), np.zeros((3, 3)), q)  # type: ignore[arg-type]
    with pytest.raises(MetricsError, match=r"positions must have shape \(3, 3\)"):
        Trajectory(np.arange(3), np.zeros((3, 2)), q)
    with pytest.raises(MetricsError, match="non-finite"):
        Trajectory(np.arange(3), np.array([[0, 0, 0], [np.nan, 0, 0], [0, 0, 0]]), q)
    with pytest.raises(MetricsError, match="covariances must be"):
        Trajectory(np.arange(3), np.zeros((3, 3)), q, covariances=np.zeros((3, 2, 2)))
    t = Trajectory(np.arange(3), np.zeros((3, 3)), 2.0 * q)
    assert np.allclose(np.linalg.norm(t.quats, axis=1), 1.0, atol=1e-15), "quats normalized"


def test_interpolate_lerps_positions_and_slerps_rotations() -> None:
    q = rot_to_quat(rotvec_to_rot(np.array([[0, 0, 0.0], [0, 0, 1.0]])))
    traj = Trajectory(np.array([0, 1_000_000_000]), np.array([[0, 0, 0.0], [2, 4, 6.0]]), q)
    mid = traj.interpolate(np.array([250_000_000]))
    assert np.allclose(mid.positions[0], [0.5, 1.0, 1.5], atol=1e-15), "linear position"
    R = quat_to_rot(mid.quats[0])
    assert abs(np.arctan2(R[1, 0], R[0, 0]) - 0.25) < 1e-12, "slerp: 1/4 of a 1 rad yaw"
    with pytest.raises(MetricsError, match="leave its span"):
        traj.interpolate(np.array([2_000_000_000]))


# ---- Recording conversions -------------------------------------------------------------


def _motion(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Analytic base motion: p, R_wb, v_w and ω_w (a helix, yaw rate w, constant tilt)."""
    a, w, c = 2.0, 0.4, 0.1
    p = np.stack([a * np.cos(w * t), a * np.sin(w * t), c * t], 1)
    v = np.stack([-a * w * np.sin(w * t), a * w * np.cos(w * t), np.full_like(t, c)], 1)
    tilt = rotvec_to_rot(np.array([0.1, -0.05, 0.0]))
    R = rotvec_to_rot(np.stack([0 * t, 0 * t, w * t], 1)) @ tilt
    omega = np.tile([0.0, 0.0, w], (t.size, 1))  # d/dt Rz(wt)·tilt = [w e_z]× R
    return p, R, v, omega


def _recording(t_ns: np.ndarray, camera: CameraStream | None, with_gt: bool) -> Recording:
    t = t_ns * 1e-9
    p, R, v, _ = _motion(t)
    n = t_ns.size
    gt = GroundTruthStream(t_ns=t_ns, position=p, quat=rot_to_quat(R), velocity=v)
    return Recording(
        meta=Meta(sequence="synthetic"),
        imu=ImuStream(t_ns=t_ns, acc=np.zeros((n, 3)), gyro=np.zeros((n, 3))),
        joints=JointStream(t_ns=t_ns, names=("j",), q=np.zeros((n, 1))),
        camera=camera,
        groundtruth=gt if with_gt else None,
    )


def _camera_of(t_ns: np.ndarray, T_b_c: np.ndarray, T_w_o: np.ndarray) -> CameraStream:
    """What a camera rigidly mounted at T_b_c reports in odometry frame o: T_o_c and its twist."""
    p, R, v, omega = _motion(t_ns * 1e-9)
    T_w_c = pose_to_matrix(p, rot_to_quat(R)) @ T_b_c
    T_o_c = invert_transform(T_w_o) @ T_w_c
    R_wc = T_w_c[:, :3, :3]
    r_w = np.einsum("nij,j->ni", R, T_b_c[:3, 3])  # base -> camera lever arm in world
    v_wc = v + np.cross(omega, r_w)
    return CameraStream(
        t_ns=t_ns,
        position=T_o_c[:, :3, 3],
        quat=rot_to_quat(T_o_c[:, :3, :3]),
        lin_vel=np.einsum("nji,nj->ni", R_wc, v_wc),
        ang_vel=np.einsum("nji,nj->ni", R_wc, omega),
    )


T_B_C = pose_to_matrix(np.array([0.3, -0.05, 0.12]), rot_to_quat(rotvec_to_rot([1.2, -0.4, 0.3])))
T_W_O = pose_to_matrix(np.array([5.0, -1.0, 0.7]), rot_to_quat(rotvec_to_rot([0.1, 0.2, 2.0])))


def test_from_groundtruth_copies_the_stream() -> None:
    t_ns = np.arange(100) * 5_000_000
    rec = _recording(t_ns, None, with_gt=True)
    traj = Trajectory.from_groundtruth(rec)
    assert rec.groundtruth is not None
    assert np.array_equal(traj.positions, rec.groundtruth.position), "positions copied"
    assert traj.velocities is not None and np.array_equal(
        traj.velocities, rec.groundtruth.velocity
    ), "ground-truth velocity copied"
    with pytest.raises(MetricsError, match="no groundtruth"):
        Trajectory.from_groundtruth(_recording(t_ns, None, with_gt=False))


def test_from_camera_recovers_base_pose_and_velocity() -> None:
    t_ns = 1_000_000_000 + np.arange(300) * 10_000_000
    t_cam = t_ns[7::3]  # the camera starts later and runs slower than the ground truth
    rec = _recording(t_ns, _camera_of(t_cam, T_B_C, T_W_O), with_gt=True)
    traj = Trajectory.from_camera(rec, T_B_C)
    p, R, v, _ = _motion(t_cam * 1e-9)
    assert np.array_equal(traj.t_ns, t_cam), "camera stamps kept"
    assert np.abs(traj.positions - p).max() < 1e-9, "base position from the camera"
    dR = np.abs(traj.rotations - R).max()
    assert dR < 1e-9, f"base orientation from the camera off by {dR:.3g}"
    assert traj.velocities is not None
    dv = np.abs(traj.velocities - v).max()
    assert dv < 1e-9, f"base world velocity from the camera twist off by {dv:.3g} m/s"


def test_from_camera_identity_anchor_without_groundtruth() -> None:
    t_ns = np.arange(100) * 10_000_000
    rec = _recording(t_ns, _camera_of(t_ns, T_B_C, T_W_O), with_gt=False)
    traj = Trajectory.from_camera(rec, T_B_C)
    assert np.abs(traj.matrices()[0] - np.eye(4)).max() < 1e-12, "first pose is the identity"
    # Relative motion is still the base's: T_w_b(0)⁻¹ T_w_b(k) equals the truth's.
    p, R, _, _ = _motion(t_ns * 1e-9)
    T = pose_to_matrix(p, rot_to_quat(R))
    rel_true = invert_transform(T[0]) @ T
    assert np.abs(traj.matrices() - rel_true).max() < 1e-9, "relative base motion preserved"
    with pytest.raises(MetricsError, match="outside the ground truth"):
        rec2 = _recording(t_ns[10:], _camera_of(t_ns, T_B_C, T_W_O), with_gt=True)
        Trajectory.from_camera(rec2, T_B_C)
