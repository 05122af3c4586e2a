"""The vectorised codec gives byte-identical messages to rosbags, and falls back when it must."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from rosbags.rosbag1 import Writer as Writer1

from muse_graph.config import TopicMap
from muse_graph.errors import DataError
from muse_graph.io import fastcodec, load_recording
from muse_graph.io import rosmsg as rm
from muse_graph.io.bag_writer import serialize_topic, topic_data
from muse_graph.recording import Recording


def _serializer(version: rm.RosVersion, typ: str) -> Callable[[Any], bytes]:
    ts = rm.typestore(version)
    if version == 1:
        return lambda m: bytes(ts.serialize_ros1(m, typ))
    return lambda m: bytes(ts.serialize_cdr(m, typ))


@pytest.mark.parametrize("version", [1, 2])
@pytest.mark.parametrize("variant", [{}, {"full_force": False, "optional_fields": False}])
def test_fast_path_equals_rosbags_message_by_message(
    make_rec: Callable[..., Recording], version: rm.RosVersion, variant: dict[str, bool]
) -> None:
    rec = make_rec(**variant)
    for d in topic_data(rec, TopicMap(), rm.typestore(version), version):
        ser = _serializer(version, d.msgtype)
        if d.t_ns.size > 1:
            layout = fastcodec.probe(d.make(0), ser)
            assert layout is not None, f"{d.topic}: layout not probed"
            missing = [p for p in d.columns if p not in layout.offsets]
            assert not missing, f"{d.topic}: leaves {missing} not located"
        fast = [bytes(b) for b in serialize_topic(d, ser, fast=True)]
        slow = [bytes(b) for b in serialize_topic(d, ser, fast=False)]
        assert fast == slow, f"{d.topic}: vectorised bytes differ from rosbags' serializer"


@pytest.mark.parametrize("version", [1, 2])
def test_decode_reads_back_every_leaf(
    make_rec: Callable[..., Recording], version: rm.RosVersion
) -> None:
    rec = make_rec()
    ts = rm.typestore(version)
    for d in topic_data(rec, TopicMap(), ts, version):
        if d.t_ns.size < 2:
            continue
        ser = _serializer(version, d.msgtype)
        raws = [bytes(ser(d.make(i))) for i in range(d.t_ns.size)]
        layout = fastcodec.probe(d.make(0), ser)
        assert layout is not None
        kinds = {p: k for p, (k, _) in d.columns.items()}
        cols = fastcodec.decode(layout, raws, kinds)
        assert cols is not None, f"{d.topic}: uniform messages must decode"
        for path, (_, values) in d.columns.items():
            assert np.array_equal(cols[path], values, equal_nan=True), f"{d.topic} {path}"


def test_decode_refuses_messages_of_another_layout() -> None:
    ts = rm.typestore(1)
    typ = rm.WRENCH
    ser = _serializer(1, typ)

    def wrench(frame: str, fz: float) -> Any:
        return ts.types[typ](
            header=rm.make_header(ts, 1, 5, frame),
            wrench=ts.types["geometry_msgs/msg/Wrench"](
                force=rm.vector3(ts, np.array([0.0, 0.0, fz])),
                torque=rm.vector3(ts, np.zeros(3)),
            ),
        )

    layout = fastcodec.probe(wrench("base", 1.0), ser)
    assert layout is not None
    leaf = {("wrench", "force", "z"): "f64"}
    same = fastcodec.decode(layout, [ser(wrench("base", 2.0)), ser(wrench("base", 3.0))], leaf)
    assert same is not None and same[("wrench", "force", "z")].tolist() == [2.0, 3.0]
    other = [ser(wrench("base", 2.0)), ser(wrench("bas3", 3.0))]  # same length, other frame id
    assert fastcodec.decode(layout, other, leaf) is None, "a changed string byte is detected"
    longer = [ser(wrench("base", 2.0)), ser(wrench("base_link", 3.0))]
    assert fastcodec.decode(layout, longer, leaf) is None, "a changed length is detected"


def _foreign_bag(path: Path, n: int, names_at: Callable[[int], list[str]]) -> None:
    """A bag as another tool writes it: ROS 1 seq counting up, frame ids varying."""
    ts = rm.typestore(1)
    T = ts.types
    with Writer1(path) as w:
        ci = w.add_connection("/imu", rm.IMU, typestore=ts)
        cj = w.add_connection("/joint_states", rm.JOINT_STATE, typestore=ts)
        for i in range(n):
            t = 1_000_000_000 + i * 4_000_000
            stamp = T["builtin_interfaces/msg/Time"](sec=t // 10**9, nanosec=t % 10**9)
            frame = "imu_link" if i < n // 2 else "imu"
            hdr = T["std_msgs/msg/Header"](seq=i, stamp=stamp, frame_id=frame)
            imu = T[rm.IMU](
                header=hdr,
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=np.full(9, float(i)),
                angular_velocity=rm.vector3(ts, np.array([i, 0.0, 0.0])),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=rm.vector3(ts, np.array([0.0, 0.0, 9.81 + i])),
                linear_acceleration_covariance=np.zeros(9),
            )
            w.write(ci, t, ts.serialize_ros1(imu, rm.IMU))
            names = names_at(i)
            js = T[rm.JOINT_STATE](
                header=T["std_msgs/msg/Header"](seq=i, stamp=stamp, frame_id=""),
                name=names,
                position=np.arange(len(names), dtype=float) + i,
                velocity=np.zeros(0),
                effort=np.zeros(0),
            )
            w.write(cj, t, ts.serialize_ros1(js, rm.JOINT_STATE))


def test_foreign_bag_with_seq_and_changing_frame_ids(tmp_path: Path) -> None:
    out = tmp_path / "foreign.bag"
    _foreign_bag(out, 40, lambda i: ["a", "b"])
    rec = load_recording(out)
    i = np.arange(40)
    assert np.array_equal(rec.imu.gyro[:, 0], i), "values read whatever the frame id"
    assert np.array_equal(rec.imu.acc[:, 2], 9.81 + i), "acc read in order"
    assert np.array_equal(rec.joints.q, np.stack([i, i + 1.0], axis=1)), "joint positions"
    assert rec.joints.dq is None and rec.joints.tau is None, "empty arrays mean not logged"


def test_joint_names_changing_mid_bag_is_an_error(tmp_path: Path) -> None:
    out = tmp_path / "names.bag"
    _foreign_bag(out, 10, lambda i: ["a", "b"] if i < 7 else ["a", "c"])
    with pytest.raises(DataError, match=r"message 7 names joints \['a', 'c'\]"):
        load_recording(out)
