"""Write a Recording as a ROS 1 ``.bag`` or a ROS 2 bag directory (mcap or sqlite3).

Message layout (``data/README.md`` has the full table):

- ``imu``: ``sensor_msgs/Imu``; orientation unknown (``orientation_covariance[0] = -1``).
- ``joint_states``: ``sensor_msgs/JointState``; q in position, dq in velocity, tau in effort
  (an absent field is an empty array).
- ``feet_wrench``: one ``geometry_msgs/WrenchStamped`` topic per leg, all legs at the feet
  stream's stamps; force in the base frame. Normal-force-only feet write fx = fy = NaN.
- ``feet_contact`` / ``groundtruth_feet``: ``muse_graph_msgs/msg/FootLabels`` at the feet stamps.
- ``camera``: ``nav_msgs/Odometry``, pose of c in o, twist in c, the 6 pose variances on the
  pose covariance diagonal (``covariance[0] = -1`` when they are absent).
- ``groundtruth``: ``geometry_msgs/PoseStamped``, or ``nav_msgs/Odometry`` when a velocity exists,
  whose twist.linear is the WORLD-frame velocity (not the child frame), angular part zero.
- ``meta``: one ``std_msgs/String`` holding meta.yaml, stamped at the recording's first time.

The bag's log time of each message equals its header stamp. Each topic's messages are
serialized together through :mod:`muse_graph.io.fastcodec` (rosbags gives the byte layout); a
topic whose layout the codec cannot take is serialized by rosbags message by message.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys.store import Typestore

from muse_graph.config import TopicMap
from muse_graph.errors import DataError
from muse_graph.io import fastcodec
from muse_graph.io import rosmsg as rm
from muse_graph.io.fastcodec import Leaf
from muse_graph.io.metadoc import meta_to_yaml
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Recording,
)

Storage = Literal["mcap", "sqlite3"]
Columns = dict[Leaf, tuple[str, np.ndarray]]

_EMPTY = np.zeros(0)
_NS = 1_000_000_000
_XYZ = ("x", "y", "z")
_WXYZ = ("w", "x", "y", "z")


@dataclass(frozen=True)
class TopicData:
    """One topic to write.

    t_ns: (N,) stamps. make(i): the i-th message as a rosbags object. columns: every numeric leaf
    that differs between messages -> (codec kind, (N,) values); make(i) equals make(0) with
    these leaves set to their i-th values (the fast path relies on it, the tests check it).
    """

    topic: str
    msgtype: str
    t_ns: np.ndarray
    make: Callable[[int], Any]
    columns: Columns

    def messages(self) -> Iterator[tuple[int, Any]]:
        """(t_ns, message) pairs, built one by one."""
        for i, t in enumerate(self.t_ns.tolist()):
            yield t, self.make(i)


def _stamp_columns(t_ns: np.ndarray, version: rm.RosVersion) -> Columns:
    return {
        ("header", "stamp", "sec"): ("u32" if version == 1 else "i32", t_ns // _NS),
        ("header", "stamp", "nanosec"): ("u32", t_ns % _NS),
    }


def _vec_columns(prefix: Leaf, values: np.ndarray, names: tuple[str, ...] = _XYZ) -> Columns:
    return {(*prefix, n): ("f64", values[:, k]) for k, n in enumerate(names)}


def _imu(s: ImuStream, ts: Typestore, v: rm.RosVersion, topic: str) -> TopicData:
    T = ts.types
    no_orientation = np.zeros(9)
    no_orientation[0] = -1.0  # REP 145: orientation not estimated
    t_list = s.t_ns.tolist()

    def make(i: int) -> Any:
        return T[rm.IMU](
            header=rm.make_header(ts, v, t_list[i], rm.FRAME_IMU),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
            orientation_covariance=no_orientation.copy(),
            angular_velocity=rm.vector3(ts, s.gyro[i]),
            angular_velocity_covariance=np.zeros(9),
            linear_acceleration=rm.vector3(ts, s.acc[i]),
            linear_acceleration_covariance=np.zeros(9),
        )

    cols = _stamp_columns(s.t_ns, v)
    cols |= _vec_columns(("linear_acceleration",), s.acc)
    cols |= _vec_columns(("angular_velocity",), s.gyro)
    return TopicData(topic, rm.IMU, s.t_ns, make, cols)


def _joints(s: JointStream, ts: Typestore, v: rm.RosVersion, topic: str) -> TopicData:
    names = list(s.names)
    t_list = s.t_ns.tolist()

    def make(i: int) -> Any:
        return ts.types[rm.JOINT_STATE](
            header=rm.make_header(ts, v, t_list[i], rm.FRAME_BASE),
            name=list(names),
            position=np.array(s.q[i]),
            velocity=_EMPTY.copy() if s.dq is None else np.array(s.dq[i]),
            effort=_EMPTY.copy() if s.tau is None else np.array(s.tau[i]),
        )

    cols = _stamp_columns(s.t_ns, v)
    for field, arr in (("position", s.q), ("velocity", s.dq), ("effort", s.tau)):
        if arr is not None:
            cols |= {(field, j): ("f64", arr[:, j]) for j in range(len(names))}
    return TopicData(topic, rm.JOINT_STATE, s.t_ns, make, cols)


def _wrench(s: FeetStream, leg: int, ts: Typestore, v: rm.RosVersion, topic: str) -> TopicData:
    T = ts.types
    if s.force is not None:
        f = s.force[:, leg, :]
    else:
        assert s.normal_force is not None
        f = np.full((len(s), 3), np.nan)  # NaN tangential part marks normal-force-only feet
        f[:, 2] = s.normal_force[:, leg]
    t_list = s.t_ns.tolist()

    def make(i: int) -> Any:
        return T[rm.WRENCH](
            header=rm.make_header(ts, v, t_list[i], rm.FRAME_BASE),
            wrench=T["geometry_msgs/msg/Wrench"](
                force=rm.vector3(ts, f[i]), torque=rm.vector3(ts, np.zeros(3))
            ),
        )

    cols = _stamp_columns(s.t_ns, v) | _vec_columns(("wrench", "force"), f)
    return TopicData(topic, rm.WRENCH, s.t_ns, make, cols)


def _labels(
    s: FeetStream,
    contact: np.ndarray | None,
    slip: np.ndarray | None,
    ts: Typestore,
    v: rm.RosVersion,
    topic: str,
) -> TopicData:
    legs = list(s.legs)
    t_list = s.t_ns.tolist()

    def flags(a: np.ndarray | None, i: int) -> np.ndarray:
        return np.zeros(0, dtype=np.bool_) if a is None else np.array(a[i], dtype=np.bool_)

    def make(i: int) -> Any:
        return ts.types[rm.FOOT_LABELS](
            header=rm.make_header(ts, v, t_list[i], rm.FRAME_BASE),
            legs=list(legs),
            contact=flags(contact, i),
            slip=flags(slip, i),
        )

    cols = _stamp_columns(s.t_ns, v)
    for field, arr in (("contact", contact), ("slip", slip)):
        if arr is not None:
            cols |= {(field, k): ("bool", arr[:, k]) for k in range(len(legs))}
    return TopicData(topic, rm.FOOT_LABELS, s.t_ns, make, cols)


def _covariance6(diag: np.ndarray | None) -> np.ndarray:
    cov = np.zeros(36)
    if diag is None:
        cov[0] = -1.0  # marks "no pose variances" (mirrors REP 145's unknown-covariance flag)
    else:
        cov[::7] = diag
    return cov


def _odometry(
    ts: Typestore,
    v: rm.RosVersion,
    t: int,
    frames: tuple[str, str],
    pose: tuple[np.ndarray, np.ndarray],
    twist: tuple[np.ndarray, np.ndarray],
    pose_var: np.ndarray | None,
) -> Any:
    T = ts.types
    msg_pose = T["geometry_msgs/msg/Pose"](
        position=rm.vector3(ts, pose[0], "Point"), orientation=rm.quat_wxyz_to_ros(ts, pose[1])
    )
    msg_twist = T["geometry_msgs/msg/Twist"](
        linear=rm.vector3(ts, twist[0]), angular=rm.vector3(ts, twist[1])
    )
    return T[rm.ODOMETRY](
        header=rm.make_header(ts, v, t, frames[0]),
        child_frame_id=frames[1],
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=msg_pose, covariance=_covariance6(pose_var)
        ),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=msg_twist, covariance=np.zeros(36)),
    )


def _pose_columns(prefix: Leaf, position: np.ndarray, quat: np.ndarray) -> Columns:
    return _vec_columns((*prefix, "position"), position) | _vec_columns(
        (*prefix, "orientation"), quat, _WXYZ
    )


def _camera(s: CameraStream, ts: Typestore, v: rm.RosVersion, topic: str) -> TopicData:
    t_list = s.t_ns.tolist()

    def make(i: int) -> Any:
        var = None if s.pose_var is None else s.pose_var[i]
        frames = (rm.FRAME_CAM_ODOM, rm.FRAME_CAM)
        pose, twist = (s.position[i], s.quat[i]), (s.lin_vel[i], s.ang_vel[i])
        return _odometry(ts, v, t_list[i], frames, pose, twist, var)

    cols = _stamp_columns(s.t_ns, v) | _pose_columns(("pose", "pose"), s.position, s.quat)
    cols |= _vec_columns(("twist", "twist", "linear"), s.lin_vel)
    cols |= _vec_columns(("twist", "twist", "angular"), s.ang_vel)
    if s.pose_var is not None:
        cols |= {("pose", "covariance", 7 * k): ("f64", s.pose_var[:, k]) for k in range(6)}
    return TopicData(topic, rm.ODOMETRY, s.t_ns, make, cols)


def _groundtruth(s: GroundTruthStream, ts: Typestore, v: rm.RosVersion, topic: str) -> TopicData:
    T = ts.types
    t_list = s.t_ns.tolist()
    vel = s.velocity

    def make(i: int) -> Any:
        if vel is not None:
            frames = (rm.FRAME_WORLD, rm.FRAME_BASE)
            pose, twist = (s.position[i], s.quat[i]), (vel[i], np.zeros(3))
            return _odometry(ts, v, t_list[i], frames, pose, twist, np.zeros(6))
        return T[rm.POSE_STAMPED](
            header=rm.make_header(ts, v, t_list[i], rm.FRAME_WORLD),
            pose=T["geometry_msgs/msg/Pose"](
                position=rm.vector3(ts, s.position[i], "Point"),
                orientation=rm.quat_wxyz_to_ros(ts, s.quat[i]),
            ),
        )

    cols = _stamp_columns(s.t_ns, v)
    if vel is not None:
        cols |= _pose_columns(("pose", "pose"), s.position, s.quat)
        cols |= _vec_columns(("twist", "twist", "linear"), vel)
        return TopicData(topic, rm.ODOMETRY, s.t_ns, make, cols)
    cols |= _pose_columns(("pose",), s.position, s.quat)
    return TopicData(topic, rm.POSE_STAMPED, s.t_ns, make, cols)


def _meta(rec: Recording, ts: Typestore, topic: str) -> TopicData:
    text = meta_to_yaml(rec.meta)
    t = np.array([rec.t0_ns], dtype=np.int64)
    return TopicData(topic, rm.STRING, t, lambda _: ts.types[rm.STRING](data=text), {})


def topic_data(
    rec: Recording, topics: TopicMap, ts: Typestore, version: rm.RosVersion
) -> list[TopicData]:
    """Every topic the recording fills (see the module docstring for the layout)."""
    out = [
        _imu(rec.imu, ts, version, topics.imu),
        _joints(rec.joints, ts, version, topics.joint_states),
    ]
    if not rec.meta.is_default():  # never invent a meta topic the source did not have
        out.insert(0, _meta(rec, ts, topics.meta))
    if rec.feet is not None:
        feet = rec.feet
        for k, leg in enumerate(feet.legs):
            out.append(_wrench(feet, k, ts, version, topics.feet_wrench.format(leg=leg)))
        if feet.contact is not None:
            out.append(_labels(feet, feet.contact, None, ts, version, topics.feet_contact))
        if feet.gt_contact is not None or feet.gt_slip is not None:
            gt = _labels(feet, feet.gt_contact, feet.gt_slip, ts, version, topics.groundtruth_feet)
            out.append(gt)
    if rec.camera is not None:
        out.append(_camera(rec.camera, ts, version, topics.camera))
    if rec.groundtruth is not None:
        out.append(_groundtruth(rec.groundtruth, ts, version, topics.groundtruth))
    names = [d.topic for d in out]
    dup = sorted({t for t in names if names.count(t) > 1})
    if dup:
        raise DataError(f"topic map gives several streams the same topic: {dup}")
    return out


def serialize_topic(
    d: TopicData, serialize: Callable[[Any], bytes | memoryview], fast: bool = True
) -> list[bytes | memoryview]:
    """Serialized messages of one topic: all at once through the codec when its layout allows
    (``fast``), else one by one through rosbags."""
    n = d.t_ns.size
    if fast and n > 1:
        layout = fastcodec.probe(d.make(0), serialize)
        if layout is not None and all(p in layout.offsets for p in d.columns):
            rows = fastcodec.encode(layout, d.columns)
            buf = memoryview(rows.tobytes())
            size = layout.size
            return [buf[i * size : (i + 1) * size] for i in range(n)]
    return [serialize(d.make(i)) for i in range(n)]


def _bind(ser: Callable[[Any, str], memoryview], msgtype: str) -> Callable[[Any], memoryview]:
    return lambda msg: ser(msg, msgtype)


def write_bag(
    rec: Recording,
    path: Path,
    version: rm.RosVersion,
    storage: Storage = "mcap",
    topics: TopicMap | None = None,
) -> None:
    """Write ``rec`` to a new bag at ``path`` (ROS 1 file, or ROS 2 directory of ``storage``).

    Messages are written in time order across topics (ties in topic order). ``path`` must not
    exist.
    """
    topics = topics or TopicMap()
    for name, s in rec.streams().items():
        rm.check_stamp_range(s.t_ns, version, name)
    ts = rm.typestore(version)
    data = topic_data(rec, topics, ts, version)
    writer: Writer1 | Writer2
    if version == 1:
        writer = Writer1(path)
        ser: Callable[[Any, str], memoryview] = ts.serialize_ros1
    else:
        if storage not in ("mcap", "sqlite3"):
            raise DataError(f"unknown ROS 2 storage {storage!r}; expected mcap or sqlite3")
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer2(path, version=9, storage_plugin=plugin)
        ser = ts.serialize_cdr
    payloads = [serialize_topic(d, _bind(ser, d.msgtype)) for d in data]
    stamps = np.concatenate([d.t_ns for d in data])
    topic_idx = np.concatenate([np.full(d.t_ns.size, k) for k, d in enumerate(data)])
    row_idx = np.concatenate([np.arange(d.t_ns.size) for d in data])
    order = np.lexsort((topic_idx, stamps))
    with writer:
        conns = [writer.add_connection(d.topic, d.msgtype, typestore=ts) for d in data]
        for t, k, i in zip(
            stamps[order].tolist(), topic_idx[order].tolist(), row_idx[order].tolist(), strict=True
        ):
            writer.write(conns[k], t, payloads[k][i])
