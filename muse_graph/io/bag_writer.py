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

The bag's log time of each message equals its header stamp.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any, Literal

import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys.store import Typestore

from muse_graph.config import TopicMap
from muse_graph.errors import DataError
from muse_graph.io import rosmsg as rm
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

# A topic to write: (topic, ROS type, iterator of (t_ns, message object)).
TopicMessages = tuple[str, str, Iterator[tuple[int, Any]]]

_EMPTY = np.zeros(0)


def _imu(s: ImuStream, ts: Typestore, v: rm.RosVersion) -> Iterator[tuple[int, Any]]:
    T = ts.types
    no_orientation = np.zeros(9)
    no_orientation[0] = -1.0  # REP 145: orientation not estimated
    quat0 = T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0)
    for i, t in enumerate(s.t_ns.tolist()):
        yield (
            t,
            T[rm.IMU](
                header=rm.make_header(ts, v, t, rm.FRAME_IMU),
                orientation=quat0,
                orientation_covariance=no_orientation,
                angular_velocity=rm.vector3(ts, s.gyro[i]),
                angular_velocity_covariance=np.zeros(9),
                linear_acceleration=rm.vector3(ts, s.acc[i]),
                linear_acceleration_covariance=np.zeros(9),
            ),
        )


def _joints(s: JointStream, ts: Typestore, v: rm.RosVersion) -> Iterator[tuple[int, Any]]:
    names = list(s.names)
    for i, t in enumerate(s.t_ns.tolist()):
        yield (
            t,
            ts.types[rm.JOINT_STATE](
                header=rm.make_header(ts, v, t, rm.FRAME_BASE),
                name=names,
                position=np.ascontiguousarray(s.q[i]),
                velocity=_EMPTY if s.dq is None else np.ascontiguousarray(s.dq[i]),
                effort=_EMPTY if s.tau is None else np.ascontiguousarray(s.tau[i]),
            ),
        )


def _wrench(s: FeetStream, leg: int, ts: Typestore, v: rm.RosVersion) -> Iterator[tuple[int, Any]]:
    T = ts.types
    if s.force is not None:
        f = s.force[:, leg, :]
    else:
        assert s.normal_force is not None
        f = np.full((len(s), 3), np.nan)  # NaN tangential part marks normal-force-only feet
        f[:, 2] = s.normal_force[:, leg]
    zero = np.zeros(3)
    for i, t in enumerate(s.t_ns.tolist()):
        yield (
            t,
            T[rm.WRENCH](
                header=rm.make_header(ts, v, t, rm.FRAME_BASE),
                wrench=T["geometry_msgs/msg/Wrench"](
                    force=rm.vector3(ts, f[i]), torque=rm.vector3(ts, zero)
                ),
            ),
        )


def _labels(
    s: FeetStream,
    contact: np.ndarray | None,
    slip: np.ndarray | None,
    ts: Typestore,
    v: rm.RosVersion,
) -> Iterator[tuple[int, Any]]:
    legs = list(s.legs)
    empty = np.zeros(0, dtype=np.bool_)
    for i, t in enumerate(s.t_ns.tolist()):
        yield (
            t,
            ts.types[rm.FOOT_LABELS](
                header=rm.make_header(ts, v, t, rm.FRAME_BASE),
                legs=legs,
                contact=empty if contact is None else np.ascontiguousarray(contact[i]),
                slip=empty if slip is None else np.ascontiguousarray(slip[i]),
            ),
        )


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
    position: np.ndarray,
    quat: np.ndarray,
    lin: np.ndarray,
    ang: np.ndarray,
    pose_var: np.ndarray | None,
) -> Any:
    T = ts.types
    pose = T["geometry_msgs/msg/Pose"](
        position=rm.vector3(ts, position, "Point"), orientation=rm.quat_wxyz_to_ros(ts, quat)
    )
    twist = T["geometry_msgs/msg/Twist"](linear=rm.vector3(ts, lin), angular=rm.vector3(ts, ang))
    return T[rm.ODOMETRY](
        header=rm.make_header(ts, v, t, frames[0]),
        child_frame_id=frames[1],
        pose=T["geometry_msgs/msg/PoseWithCovariance"](
            pose=pose, covariance=_covariance6(pose_var)
        ),
        twist=T["geometry_msgs/msg/TwistWithCovariance"](twist=twist, covariance=np.zeros(36)),
    )


def _camera(s: CameraStream, ts: Typestore, v: rm.RosVersion) -> Iterator[tuple[int, Any]]:
    for i, t in enumerate(s.t_ns.tolist()):
        var = None if s.pose_var is None else s.pose_var[i]
        yield (
            t,
            _odometry(
                ts,
                v,
                t,
                (rm.FRAME_CAM_ODOM, rm.FRAME_CAM),
                s.position[i],
                s.quat[i],
                s.lin_vel[i],
                s.ang_vel[i],
                var,
            ),
        )


def _groundtruth(
    s: GroundTruthStream, ts: Typestore, v: rm.RosVersion
) -> Iterator[tuple[int, Any]]:
    T = ts.types
    zero = np.zeros(3)
    for i, t in enumerate(s.t_ns.tolist()):
        if s.velocity is not None:
            yield (
                t,
                _odometry(
                    ts,
                    v,
                    t,
                    (rm.FRAME_WORLD, rm.FRAME_BASE),
                    s.position[i],
                    s.quat[i],
                    s.velocity[i],
                    zero,
                    np.zeros(6),
                ),
            )
        else:
            yield (
                t,
                T[rm.POSE_STAMPED](
                    header=rm.make_header(ts, v, t, rm.FRAME_WORLD),
                    pose=T["geometry_msgs/msg/Pose"](
                        position=rm.vector3(ts, s.position[i], "Point"),
                        orientation=rm.quat_wxyz_to_ros(ts, s.quat[i]),
                    ),
                ),
            )


def _meta(rec: Recording, ts: Typestore) -> Iterator[tuple[int, Any]]:
    yield rec.t0_ns, ts.types[rm.STRING](data=meta_to_yaml(rec.meta))


def _tagged(k: int, it: Iterator[tuple[int, Any]]) -> Iterator[tuple[int, int, Any]]:
    for t, msg in it:
        yield t, k, msg


def topic_messages(
    rec: Recording, topics: TopicMap, ts: Typestore, version: rm.RosVersion
) -> list[TopicMessages]:
    """Every topic the recording fills, with a lazy iterator of its (t_ns, message) pairs."""
    out: list[TopicMessages] = [
        (topics.meta, rm.STRING, _meta(rec, ts)),
        (topics.imu, rm.IMU, _imu(rec.imu, ts, version)),
        (topics.joint_states, rm.JOINT_STATE, _joints(rec.joints, ts, version)),
    ]
    if rec.feet is not None:
        feet = rec.feet
        for k, leg in enumerate(feet.legs):
            topic = topics.feet_wrench.format(leg=leg)
            out.append((topic, rm.WRENCH, _wrench(feet, k, ts, version)))
        if feet.contact is not None:
            labels = _labels(feet, feet.contact, None, ts, version)
            out.append((topics.feet_contact, rm.FOOT_LABELS, labels))
        if feet.gt_contact is not None or feet.gt_slip is not None:
            labels = _labels(feet, feet.gt_contact, feet.gt_slip, ts, version)
            out.append((topics.groundtruth_feet, rm.FOOT_LABELS, labels))
    if rec.camera is not None:
        out.append((topics.camera, rm.ODOMETRY, _camera(rec.camera, ts, version)))
    if rec.groundtruth is not None:
        gt = rec.groundtruth
        kind = rm.ODOMETRY if gt.velocity is not None else rm.POSE_STAMPED
        out.append((topics.groundtruth, kind, _groundtruth(gt, ts, version)))
    names = [t for t, _, _ in out]
    dup = sorted({t for t in names if names.count(t) > 1})
    if dup:
        raise DataError(f"topic map gives several streams the same topic: {dup}")
    return out


def write_bag(
    rec: Recording,
    path: Path,
    version: rm.RosVersion,
    storage: Storage = "mcap",
    topics: TopicMap | None = None,
) -> None:
    """Write ``rec`` to a new bag at ``path`` (ROS 1 file, or ROS 2 directory of ``storage``).

    Messages are written in time order across topics. ``path`` must not exist.
    """
    topics = topics or TopicMap()
    for name, s in rec.streams().items():
        rm.check_stamp_range(s.t_ns, version, name)
    ts = rm.typestore(version)
    items = topic_messages(rec, topics, ts, version)
    serialize: Callable[[Any, str], memoryview]
    writer: Writer1 | Writer2
    if version == 1:
        writer = Writer1(path)
        serialize = ts.serialize_ros1
    else:
        if storage not in ("mcap", "sqlite3"):
            raise DataError(f"unknown ROS 2 storage {storage!r}; expected mcap or sqlite3")
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        writer = Writer2(path, version=9, storage_plugin=plugin)
        serialize = ts.serialize_cdr
    with writer:
        conns = [writer.add_connection(t, typ, typestore=ts) for t, typ, _ in items]
        streams = [_tagged(k, it) for k, (_, _, it) in enumerate(items)]
        # k breaks stamp ties in topic order, so the output is deterministic.
        for t, k, msg in heapq.merge(*streams, key=lambda x: (x[0], x[1])):
            writer.write(conns[k], t, serialize(msg, items[k][1]))
