"""Bag reading rules: required/explicit/optional topics, types, damaged files, multi-rate feet."""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1

from muse_graph.config import TopicMap
from muse_graph.errors import DataError, RecordingError
from muse_graph.io import load_recording, read_recording, save_recording
from muse_graph.io import rosmsg as rm
from muse_graph.io.bag_writer import topic_data
from muse_graph.recording import Recording


@pytest.fixture
def bag_no_camera(tmp_path: Path, make_rec: Callable[..., Recording]) -> Path:
    out = tmp_path / "nocam.bag"
    save_recording(make_rec(camera=False), out, "ros1")
    return out


def test_absent_default_topic_leaves_stream_none(bag_no_camera: Path) -> None:
    loaded = read_recording(bag_no_camera)
    assert loaded.recording.camera is None, "no /camera/odom topic: camera stream is None"
    assert loaded.sources["camera"] == "/camera/odom", "the topic looked for is reported"
    assert loaded.recording.feet is not None and loaded.recording.groundtruth is not None


def test_explicit_missing_topic_lists_bag_topics(bag_no_camera: Path) -> None:
    with pytest.raises(DataError) as err:
        load_recording(bag_no_camera, topics=TopicMap(camera="/t265/odom"))
    msg = str(err.value)
    assert "/t265/odom" in msg and "nocam.bag" in msg, f"names the topic and the bag: {msg}"
    for t in ("/imu", "/joint_states", "/feet/FL/wrench", "/groundtruth/pose"):
        assert t in msg, f"lists the bag's topic {t}: {msg}"


def test_explicit_default_name_still_required(bag_no_camera: Path) -> None:
    # Naming the default topic explicitly makes it required too.
    with pytest.raises(DataError, match="/camera/odom"):
        load_recording(bag_no_camera, topics=TopicMap(camera="/camera/odom"))


def test_missing_required_imu_lists_topics(
    tmp_path: Path, make_rec: Callable[..., Recording]
) -> None:
    out = tmp_path / "other_imu.bag"
    save_recording(make_rec(camera=False), out, "ros1", topics=TopicMap(imu="/vectornav/imu"))
    # the bag's only Imu topic is taken by type (issue 20 item 5) ...
    loaded = read_recording(out)
    assert loaded.sources["imu"] == "/vectornav/imu", loaded.sources
    assert any("using /vectornav/imu" in n for n in loaded.notes), loaded.notes
    # ... but a topic the user names must exist
    with pytest.raises(DataError) as err:
        load_recording(out, topics=TopicMap(imu="/imu"))
    msg = str(err.value)
    assert "explicitly configured" in msg and "'/imu'" in msg, f"says /imu is missing: {msg}"
    assert "/vectornav/imu (sensor_msgs/msg/Imu)" in msg, f"lists the topic with its type: {msg}"


def test_wrong_message_type_is_named(bag_no_camera: Path) -> None:
    with pytest.raises(DataError, match=r"'/joint_states' \(camera\) has type .*JointState"):
        load_recording(bag_no_camera, topics=TopicMap(camera="/joint_states"))


def test_feet_topic_missing_for_a_meta_leg(
    tmp_path: Path, make_rec: Callable[..., Recording]
) -> None:
    rec = make_rec(camera=False)
    # meta says five legs, the bag has four wrench topics
    meta = dataclasses.replace(rec.meta, legs={**rec.meta.legs, "XX": "XX_foot"})
    out = tmp_path / "legs.bag"
    ts = rm.typestore(1)
    five_legs = Recording(meta=meta, imu=rec.imu, joints=rec.joints, feet=None)
    items = topic_data(five_legs, TopicMap(), ts, 1)
    items += [d for d in topic_data(rec, TopicMap(), ts, 1) if d.topic.endswith("/wrench")]
    with Writer1(out) as w:
        for d in items:
            conn = w.add_connection(d.topic, d.msgtype, typestore=ts)
            for t, m in d.messages():
                w.write(conn, t, ts.serialize_ros1(m, d.msgtype))
    with pytest.raises(DataError, match=r"/feet/XX/wrench"):
        load_recording(out)


def _damage(path: Path, keep: float) -> None:
    data = path.read_bytes()
    path.write_bytes(data[: int(len(data) * keep)])


@pytest.mark.parametrize(
    ("fmt", "storage", "name", "victim"),
    [
        ("ros1", "mcap", "t.bag", "t.bag"),
        ("ros2", "mcap", "tm", "tm/tm.mcap"),
        ("ros2", "sqlite3", "ts", "ts/ts.db3"),
    ],
)
@pytest.mark.parametrize("keep", [0.5, 0.02])
def test_truncated_bag_is_a_data_error_naming_the_file(
    tmp_path: Path,
    make_rec: Callable[..., Recording],
    fmt: str,
    storage: str,
    name: str,
    victim: str,
    keep: float,
) -> None:
    save_recording(make_rec(camera=False), tmp_path / name, fmt, storage)
    _damage(tmp_path / victim, keep)
    with pytest.raises(DataError) as err:
        load_recording(tmp_path / name)
    assert name in str(err.value), f"error names the bag: {err.value}"


def test_garbage_bag_file(tmp_path: Path) -> None:
    bad = tmp_path / "junk.bag"
    bad.write_bytes(b"this is not a rosbag\n" * 20)
    with pytest.raises(DataError, match=r"junk\.bag"):
        load_recording(bad)


def _write_bag(path: Path, topics: dict[str, tuple[str, list[tuple[int, object]]]]) -> None:
    ts = rm.typestore(1)
    with Writer1(path) as w:
        for topic, (typ, msgs) in topics.items():
            conn = w.add_connection(topic, typ, typestore=ts)
            for t, m in msgs:
                w.write(conn, t, ts.serialize_ros1(m, typ))


def _imu_joints(t_ns: np.ndarray) -> dict[str, tuple[str, list[tuple[int, object]]]]:
    ts = rm.typestore(1)
    T = ts.types
    v0 = T["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=9.81)
    q0 = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    imu = [
        (
            int(t),
            T[rm.IMU](
                header=rm.make_header(ts, 1, int(t), "imu"),
                orientation=q0,
                orientation_covariance=np.zeros(9),
                angular_velocity=v0,
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=v0,
                linear_acceleration_covariance=np.zeros(9),
            ),
        )
        for t in t_ns
    ]
    js = [
        (
            int(t),
            T[rm.JOINT_STATE](
                header=rm.make_header(ts, 1, int(t), ""),
                name=["j1"],
                position=np.array([0.5]),
                velocity=np.zeros(0),
                effort=np.zeros(0),
            ),
        )
        for t in t_ns
    ]
    return {"/imu": (rm.IMU, imu), "/joint_states": (rm.JOINT_STATE, js)}


def _wrenches(t_ns: np.ndarray, f: Callable[[float], np.ndarray]) -> list[tuple[int, object]]:
    ts = rm.typestore(1)
    T = ts.types
    out: list[tuple[int, object]] = []
    for t in t_ns:
        force = f(float(t) * 1e-9)
        out.append(
            (
                int(t),
                T[rm.WRENCH](
                    header=rm.make_header(ts, 1, int(t), "base"),
                    wrench=T["geometry_msgs/msg/Wrench"](
                        force=rm.vector3(ts, force), torque=rm.vector3(ts, np.zeros(3))
                    ),
                ),
            )
        )
    return out


def test_legs_with_different_stamps_are_interpolated_to_the_first_leg(tmp_path: Path) -> None:
    # Forces linear in time: linear interpolation reproduces them exactly (up to rounding),
    # so the merged stream must equal the analytic value at the first leg's stamps.
    t_a = 1_000_000_000 + np.arange(100, dtype=np.int64) * 4_000_000
    t_b = t_a[:-1] + 1_500_000  # 1.5 ms later; ends before A's last stamp

    def fa(t: float) -> np.ndarray:
        return np.array([1.0 + t, 2.0 - 3.0 * t, 50.0 + 10.0 * t])

    def fb(t: float) -> np.ndarray:
        return np.array([-1.0 + 2.0 * t, 0.5 * t, 40.0 - 5.0 * t])

    topics = _imu_joints(t_a)
    topics["/feet/A/wrench"] = (rm.WRENCH, _wrenches(t_a, fa))
    topics["/feet/B/wrench"] = (rm.WRENCH, _wrenches(t_b, fb))
    out = tmp_path / "multirate.bag"
    _write_bag(out, topics)
    loaded = read_recording(out)
    feet = loaded.recording.feet
    assert feet is not None and feet.legs == ("A", "B"), "legs found from the topic pattern"
    expect_t = t_a[(t_a >= t_b[0]) & (t_a <= t_b[-1])]
    assert np.array_equal(feet.t_ns, expect_t), "A's stamps inside the span both legs cover"
    assert feet.force is not None
    ts_s = expect_t * 1e-9
    exp_a = np.array([fa(t) for t in ts_s])
    exp_b = np.array([fb(t) for t in ts_s])
    assert np.array_equal(feet.force[:, 0], exp_a), "leg A is taken as recorded"
    assert np.allclose(feet.force[:, 1], exp_b, rtol=0, atol=1e-9), (
        f"leg B interpolated: max err {np.abs(feet.force[:, 1] - exp_b).max()} N"
    )
    assert any("interpolated" in n for n in loaded.notes), f"resampling noted: {loaded.notes}"


def test_labels_held_at_feet_stamps(tmp_path: Path) -> None:
    t = 1_000_000_000 + np.arange(40, dtype=np.int64) * 4_000_000
    topics = _imu_joints(t)
    topics["/feet/A/wrench"] = (rm.WRENCH, _wrenches(t, lambda s: np.array([0.0, 0.0, 10.0])))
    ts = rm.typestore(1)
    t_lab = t[::10] + 1  # labels every 10th sample, 1 ns late
    lab = [
        (
            int(tl),
            ts.types[rm.FOOT_LABELS](
                header=rm.make_header(ts, 1, int(tl), "base"),
                legs=["A"],
                contact=np.array([k % 2 == 0]),
                slip=np.zeros(0, dtype=bool),
            ),
        )
        for k, tl in enumerate(t_lab)
    ]
    topics["/groundtruth/feet"] = (rm.FOOT_LABELS, lab)
    out = tmp_path / "labels.bag"
    _write_bag(out, topics)
    feet = load_recording(out).feet
    assert feet is not None and feet.gt_contact is not None
    assert feet.gt_slip is None, "an empty slip array means no slip labels"
    # sample i takes the last label stamped at or before it; sample 0 (before any label) the first
    k = np.clip(np.searchsorted(t_lab, t, side="right") - 1, 0, None)
    assert np.array_equal(feet.gt_contact[:, 0], k % 2 == 0), "zero-order hold of the labels"


def test_backwards_header_stamps_are_rejected(tmp_path: Path) -> None:
    t = 1_000_000_000 + np.arange(20, dtype=np.int64) * 4_000_000
    log_t = t.copy()
    t[10], t[11] = t[11], t[10]  # header stamps go back once; the bag's log times do not
    topics = {
        name: (typ, [(int(lt), m) for lt, (_, m) in zip(log_t, msgs, strict=True)])
        for name, (typ, msgs) in _imu_joints(t).items()
    }
    out = tmp_path / "back.bag"
    _write_bag(out, topics)
    with pytest.raises(RecordingError, match=r"back\.bag topic /imu.*not strictly increasing"):
        load_recording(out)


def test_negative_stamps_cannot_be_written_to_ros(
    tmp_path: Path, make_rec: Callable[..., Recording]
) -> None:
    rec = make_rec(camera=False)
    imu = dataclasses.replace(rec.imu, t_ns=rec.imu.t_ns - rec.imu.t_ns[5])
    with pytest.raises(DataError, match="do not fit a ROS 1 time"):
        save_recording(rec.replace(imu=imu), tmp_path / "neg.bag", "ros1")
    assert list(tmp_path.iterdir()) == [], "a failed write leaves nothing behind"
