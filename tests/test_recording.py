"""Recording streams: validation errors, slicing and interpolation."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.errors import RecordingError
from muse_graph.geometry import quat_to_rotvec, rot_to_quat, rotvec_to_rot
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)

N = 50
T = np.arange(N, dtype=np.int64) * 4_000_000  # 250 Hz


def _imu(**kw: object) -> ImuStream:
    args: dict[str, object] = {"t_ns": T, "acc": np.zeros((N, 3)), "gyro": np.zeros((N, 3))}
    args.update(kw)
    return ImuStream(**args)  # type: ignore[arg-type]


def test_backwards_time_names_stream_and_index() -> None:
    t = T.copy()
    t[17] = t[15]
    with pytest.raises(
        RecordingError, match=r"imu: timestamps not strictly increasing at index 17"
    ):
        _imu(t_ns=t)


def test_nan_names_field_and_index() -> None:
    acc = np.zeros((N, 3))
    acc[23, 2] = np.nan
    with pytest.raises(RecordingError, match=r"imu\.acc: non-finite value at index 23"):
        _imu(acc=acc)


def test_inf_in_joints_is_rejected() -> None:
    q = np.zeros((N, 2))
    q[4, 1] = np.inf
    with pytest.raises(RecordingError, match=r"joints\.q: non-finite value at index 4"):
        JointStream(t_ns=T, names=("a", "b"), q=q)


def test_bad_quaternion_names_index() -> None:
    quat = np.tile([1.0, 0.0, 0.0, 0.0], (N, 1))
    quat[9] = [0.9, 0.0, 0.0, 0.0]
    with pytest.raises(RecordingError, match=r"groundtruth\.quat: quaternion at index 9"):
        GroundTruthStream(t_ns=T, position=np.zeros((N, 3)), quat=quat)


def test_length_mismatch() -> None:
    with pytest.raises(RecordingError, match=r"imu\.gyro: length 49 does not match 50"):
        _imu(gyro=np.zeros((N - 1, 3)))


def test_joint_width_and_duplicates() -> None:
    with pytest.raises(RecordingError, match=r"joints\.q must be"):
        JointStream(t_ns=T, names=("a", "b", "c"), q=np.zeros((N, 2)))
    with pytest.raises(RecordingError, match="duplicates"):
        JointStream(t_ns=T, names=("a", "a"), q=np.zeros((N, 2)))


def test_feet_need_some_force_and_match_meta_legs() -> None:
    with pytest.raises(RecordingError, match="needs force"):
        FeetStream(t_ns=T, legs=("L", "R"))
    feet = FeetStream(t_ns=T, legs=("L", "R"), normal_force=np.full((N, 2), 40.0))
    assert np.allclose(feet.fz, 40.0), "fz falls back to the logged normal force"
    joints = JointStream(t_ns=T, names=("a",), q=np.zeros((N, 1)))
    with pytest.raises(RecordingError, match=r"do not match meta\.legs"):
        Recording(meta=Meta(legs={"FL": "FL_foot"}), imu=_imu(), joints=joints, feet=feet)


def test_slice_is_half_open_over_every_stream() -> None:
    joints = JointStream(t_ns=T, names=("a",), q=np.arange(N, dtype=float)[:, None])
    rec = Recording(meta=Meta(), imu=_imu(), joints=joints)
    part = rec.slice(int(T[10]), int(T[20]))
    assert len(part.imu) == 10 and part.imu.t_ns[0] == T[10], "slice keeps [t0, t1)"
    assert np.array_equal(part.joints.q[:, 0], np.arange(10, 20)), "slice keeps aligned values"
    assert np.isclose(rec.duration_s, (N - 1) * 0.004), "duration is the IMU span"


def test_interpolation_linear_slerp_and_bool() -> None:
    # Rotation about z at constant rate 0.5 rad/s: slerp at midpoints is exact.
    ang = 0.5 * T * 1e-9
    quat = rot_to_quat(rotvec_to_rot(np.stack([0 * ang, 0 * ang, ang], 1)))
    pos = np.stack([T * 1e-9, 2 * T * 1e-9, np.zeros(N)], 1)
    gt = GroundTruthStream(t_ns=T, position=pos, quat=quat)
    tq = T[:-1] + 1_000_000  # a quarter of the way between samples
    out = gt.interpolate(tq)
    assert np.allclose(out.position[:, 0], tq * 1e-9, atol=1e-12), "linear interpolation of x"
    assert np.allclose(quat_to_rotvec(out.quat)[:, 2], 0.5 * tq * 1e-9, atol=1e-12), (
        "slerp of a constant-rate rotation must be exact"
    )
    flags = np.zeros((N, 2), dtype=bool)
    flags[5:, 0] = True
    feet = FeetStream(t_ns=T, legs=("L", "R"), normal_force=np.ones((N, 2)), contact=flags)
    fi = feet.interpolate(tq)
    assert fi.contact is not None
    assert not fi.contact[4, 0] and fi.contact[5, 0], "booleans take the earlier sample's value"
    with pytest.raises(RecordingError, match="leave the stream's span"):
        gt.interpolate(np.array([T[-1] + 1]))


def test_camera_and_meta_round_trip() -> None:
    cam = CameraStream(
        t_ns=T,
        position=np.zeros((N, 3)),
        quat=np.tile([1.0, 0, 0, 0], (N, 1)),
        lin_vel=np.zeros((N, 3)),
        ang_vel=np.zeros((N, 3)),
        pose_var=np.full((N, 6), 1e-4),
    )
    assert cam.pose_var is not None and cam.pose_var.shape == (N, 6), "pose variances kept"
    meta = Meta(sequence="s", legs={"FL": "FL_foot"}, T_b_c="camera_link", extra={"note": 1})
    back = Meta.from_dict(meta.to_dict())
    assert back.T_b_c == "camera_link" and back.extra == {"note": 1}, "meta round trip"
    with pytest.raises(RecordingError, match="quaternion norm"):
        Meta.from_dict({"T_b_imu": [0, 0, 0, 2, 0, 0, 0]})
