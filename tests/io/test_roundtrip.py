"""Recording -> file -> Recording is exact for every format, and the files follow the documented
layout (checked by reading them with rosbags / the csv module directly, not with our reader)."""

from __future__ import annotations

import csv
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
import yaml
from iohelpers import JOINTS, LEGS, T0_NS, assert_same_recording
from rosbags.highlevel import AnyReader

from muse_graph.config import TopicMap
from muse_graph.io import detect_format, load_recording, save_recording
from muse_graph.recording import Recording

TARGETS = [
    ("ros1", "mcap", "rec.bag"),
    ("ros2", "mcap", "rec_mcap"),
    ("ros2", "sqlite3", "rec_sqlite3"),
    ("csv", "mcap", "rec_csv"),
]
VARIANTS = {
    "full": {},
    "no_camera": {"camera": False},
    "normal_force_minimal": {"full_force": False, "optional_fields": False},
}


@pytest.mark.parametrize("variant", list(VARIANTS))
@pytest.mark.parametrize(("fmt", "storage", "name"), TARGETS)
def test_round_trip_is_exact(
    tmp_path: Path,
    make_rec: Callable[..., Recording],
    fmt: str,
    storage: str,
    name: str,
    variant: str,
) -> None:
    rec = make_rec(**VARIANTS[variant])
    out = tmp_path / name
    save_recording(rec, out, fmt, storage)
    assert detect_format(out) == fmt, f"{out} is not recognised as {fmt}"
    back = load_recording(out)
    assert_same_recording(rec, back)
    assert back.meta.base_dir is not None, "a loaded recording knows its folder"


def test_round_trip_with_renamed_topics(tmp_path: Path, make_rec: Callable[..., Recording]) -> None:
    rec = make_rec()
    topics = TopicMap(
        imu="/robot/imu",
        joint_states="/robot/joints",
        feet_wrench="/robot/{leg}_foot/force",
        camera="/t265/odom/sample",
        groundtruth="/vicon/base",
    )
    out = tmp_path / "renamed.bag"
    save_recording(rec, out, "ros1", topics=topics)
    with AnyReader([out]) as r:
        names = set(r.topics)
    assert {"/robot/imu", "/robot/FL_foot/force", "/t265/odom/sample"} <= names, names
    assert_same_recording(rec, load_recording(out, topics=topics))


def test_single_mcap_file_is_readable(tmp_path: Path, make_rec: Callable[..., Recording]) -> None:
    rec = make_rec(camera=False)
    out = tmp_path / "bagdir"
    save_recording(rec, out, "ros2", "mcap")
    mcap = out / "bagdir.mcap"
    assert mcap.is_file(), f"mcap storage file named after the bag: {sorted(out.iterdir())}"
    assert detect_format(mcap) == "ros2", "a .mcap file is a ROS 2 recording"
    assert_same_recording(rec, load_recording(mcap))


def _raw_messages(path: Path) -> dict[str, list[object]]:
    out: dict[str, list[object]] = {}
    with AnyReader([path]) as r:
        for conn, _, raw in r.messages():
            out.setdefault(conn.topic, []).append(r.deserialize(raw, conn.msgtype))
        types = {t: info.msgtype for t, info in r.topics.items()}
    out["__types__"] = [types]
    return out


@pytest.mark.parametrize(("fmt", "name"), [("ros1", "x.bag"), ("ros2", "x2")])
def test_bag_layout_follows_design_table(
    tmp_path: Path, make_rec: Callable[..., Recording], fmt: str, name: str
) -> None:
    rec = make_rec()
    out = tmp_path / name
    save_recording(rec, out, fmt)
    msgs = _raw_messages(out)
    types = msgs["__types__"][0]
    expected = {
        "/imu": "sensor_msgs/msg/Imu",
        "/joint_states": "sensor_msgs/msg/JointState",
        "/camera/odom": "nav_msgs/msg/Odometry",
        "/groundtruth/pose": "nav_msgs/msg/Odometry",  # Odometry because velocity exists
        "/groundtruth/feet": "muse_graph_msgs/msg/FootLabels",
        "/feet/contact": "muse_graph_msgs/msg/FootLabels",
        "/muse_graph/meta": "std_msgs/msg/String",
        **{f"/feet/{leg}/wrench": "geometry_msgs/msg/WrenchStamped" for leg in LEGS},
    }
    assert types == expected, f"topics/types {types}"

    imu0 = msgs["/imu"][0]
    stamp = imu0.header.stamp
    assert stamp.sec * 10**9 + stamp.nanosec == rec.imu.t_ns[0], "stamp is header.stamp, exact ns"
    acc = imu0.linear_acceleration
    assert (acc.x, acc.y, acc.z) == tuple(rec.imu.acc[0]), "specific force in linear_acceleration"
    assert imu0.orientation_covariance[0] == -1.0, "REP 145: no orientation estimate"

    js = msgs["/joint_states"][5]
    assert list(js.name) == list(JOINTS), "joint names in order"
    assert np.array_equal(js.effort, rec.joints.tau[5]), "tau in effort"
    assert np.array_equal(js.velocity, rec.joints.dq[5]), "dq in velocity"

    cam = msgs["/camera/odom"][7]
    q = cam.pose.pose.orientation
    w, x, y, z = rec.camera.quat[7]
    assert (q.x, q.y, q.z, q.w) == (x, y, z, w), "ROS quaternion fields hold x, y, z, w"
    cov = np.asarray(cam.pose.covariance).reshape(6, 6)
    assert np.array_equal(np.diag(cov), rec.camera.pose_var[7]), "pose variances on the diagonal"
    assert np.count_nonzero(cov - np.diag(np.diag(cov))) == 0, "off-diagonal covariance is zero"

    gt = msgs["/groundtruth/pose"][3]
    v = gt.twist.twist.linear
    assert (v.x, v.y, v.z) == tuple(rec.groundtruth.velocity[3]), "gt twist.linear = world vel"

    fl = msgs["/feet/RL/wrench"][2]
    f = fl.wrench.force
    assert (f.x, f.y, f.z) == tuple(rec.feet.force[2, 2]), "RL force at the RL topic"

    lab = msgs["/groundtruth/feet"][4]
    assert list(lab.legs) == list(LEGS), "labels name their legs"
    assert np.array_equal(lab.slip, rec.feet.gt_slip[4]), "slip labels"

    meta = yaml.safe_load(msgs["/muse_graph/meta"][0].data)
    assert meta["sequence"] == "io_fixture" and meta["legs"] == LEGS, f"meta.yaml in String {meta}"
    assert len(msgs["/muse_graph/meta"]) == 1, "exactly one meta message"


def test_bag_normal_force_only_marks_tangential_nan(
    tmp_path: Path, make_rec: Callable[..., Recording]
) -> None:
    rec = make_rec(full_force=False, optional_fields=False)
    out = tmp_path / "n.bag"
    save_recording(rec, out, "ros1")
    msgs = _raw_messages(out)
    f = msgs["/feet/FR/wrench"][0].wrench.force
    assert np.isnan(f.x) and np.isnan(f.y), "fx, fy NaN mark normal-force-only feet"
    assert f.z == rec.feet.normal_force[0, 1], "fz holds the normal force"
    types = msgs["__types__"][0]
    assert types["/groundtruth/pose"] == "geometry_msgs/msg/PoseStamped", "no velocity: PoseStamped"
    assert "/groundtruth/feet" not in types and "/feet/contact" not in types, "no labels, no topic"


def test_csv_layout_follows_design_table(
    tmp_path: Path, make_rec: Callable[..., Recording]
) -> None:
    rec = make_rec()
    out = tmp_path / "c"
    save_recording(rec, out, "csv")

    def rows(name: str) -> list[list[str]]:
        with (out / name).open(newline="") as fh:
            return list(csv.reader(fh))

    imu = rows("imu.csv")
    assert imu[0] == ["t_ns", "ax", "ay", "az", "wx", "wy", "wz"], imu[0]
    assert int(imu[1][0]) == rec.imu.t_ns[0] >= T0_NS, "t_ns written as an exact integer"
    assert [float(x) for x in imu[1][1:]] == [*rec.imu.acc[0], *rec.imu.gyro[0]], "imu row 0"
    assert len(imu) == len(rec.imu) + 1, "one row per sample"

    joints = rows("joints.csv")[0]
    assert joints == ["t_ns"] + [f"{p}{j}" for p in ("q_", "dq_", "tau_") for j in JOINTS], joints

    feet = rows("feet.csv")
    expected = ["t_ns"] + [f"f{a}_{leg}" for leg in LEGS for a in "xyz"]
    expected += [f"{p}{leg}" for p in ("contact_", "gt_contact_", "gt_slip_") for leg in LEGS]
    assert feet[0] == expected, feet[0]
    assert set(feet[1][13:]) <= {"0", "1"}, "flags written 0/1"

    cam = rows("camera.csv")[0]
    pose_twist = ["t_ns", "px", "py", "pz", "qw", "qx", "qy", "qz", "vx", "vy", "vz", "wx"]
    assert cam[:14] == [*pose_twist, "wy", "wz"], cam
    assert cam[14:] == ["var_px", "var_py", "var_pz", "var_rx", "var_ry", "var_rz"], cam
    assert rows("groundtruth.csv")[0][8:] == ["vx", "vy", "vz"], "optional gt velocity columns"

    meta = yaml.safe_load((out / "meta.yaml").read_text())
    assert meta["T_b_imu"] == pytest.approx([0, 0, 0, 0, 0, 1, 0], abs=1e-15), meta["T_b_imu"]
    assert meta["imu_noise"]["gyro_noise_density"] == 2.4e-4, "extras kept in meta.yaml"


@pytest.mark.parametrize(("fmt", "storage", "name"), TARGETS)
def test_simulated_recording_round_trips(
    tmp_path: Path, sim: Callable[..., Recording], fmt: str, storage: str, name: str
) -> None:
    # The simulator's output (slip labels, camera variances, meta extras) through every format.
    rec = sim("rocks_slippery_trot", duration=2.0)
    save_recording(rec, tmp_path / name, fmt, storage)
    assert_same_recording(rec, load_recording(tmp_path / name))
