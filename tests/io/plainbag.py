"""A ROS 1 bag written with plain ``rosbags`` (not our writer), as a user's robot would record it:
its own topic names, no meta topic."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore

from muse_graph.recording import Recording

TS = get_typestore(Stores.ROS1_NOETIC)
T = TS.types
IMU = "sensor_msgs/msg/Imu"
JOINTS = "sensor_msgs/msg/JointState"
WRENCH = "geometry_msgs/msg/WrenchStamped"


def _header(t_ns: int) -> object:
    stamp = T["builtin_interfaces/msg/Time"](sec=t_ns // 10**9, nanosec=t_ns % 10**9)
    return T["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id="")


def _vec(v: np.ndarray) -> object:
    return T["geometry_msgs/msg/Vector3"](x=float(v[0]), y=float(v[1]), z=float(v[2]))


def write_plain_bag(
    rec: Recording,
    path: Path,
    imu_topic: str = "/trunk_imu",
    joints_topic: str = "/joint_states",
    feet_topics: Mapping[str, str] | None = None,
    extra_types: Mapping[str, str] | None = None,
) -> Path:
    """Write ``rec``'s IMU, joints and full foot forces to a new ROS 1 bag at ``path``.

    feet_topics: leg -> topic (default ``/<leg>_force``). extra_types: further empty topics
    (topic -> message type, one message each) to make detection ambiguous.
    """
    feet = rec.feet
    assert feet is not None and feet.force is not None, "needs full foot forces"
    feet_topics = feet_topics or {leg: f"/{leg}_force" for leg in feet.legs}
    zero9 = np.zeros(9)
    with Writer(path) as w:
        c_imu = w.add_connection(imu_topic, IMU, typestore=TS)
        for k, t in enumerate(rec.imu.t_ns.tolist()):
            msg = T[IMU](
                header=_header(t),
                orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                orientation_covariance=zero9,
                angular_velocity=_vec(rec.imu.gyro[k]),
                angular_velocity_covariance=zero9,
                linear_acceleration=_vec(rec.imu.acc[k]),
                linear_acceleration_covariance=zero9,
            )
            w.write(c_imu, t, TS.serialize_ros1(msg, IMU))
        js = rec.joints
        c_js = w.add_connection(joints_topic, JOINTS, typestore=TS)
        for k, t in enumerate(js.t_ns.tolist()):
            msg = T[JOINTS](
                header=_header(t),
                name=list(js.names),
                position=js.q[k].copy(),
                velocity=np.zeros(0) if js.dq is None else js.dq[k].copy(),
                effort=np.zeros(0) if js.tau is None else js.tau[k].copy(),
            )
            w.write(c_js, t, TS.serialize_ros1(msg, JOINTS))
        for i, leg in enumerate(feet.legs):
            conn = w.add_connection(feet_topics[leg], WRENCH, typestore=TS)
            for k, t in enumerate(feet.t_ns.tolist()):
                wrench = T["geometry_msgs/msg/Wrench"](
                    force=_vec(feet.force[k, i]), torque=_vec(np.zeros(3))
                )
                msg = T[WRENCH](header=_header(t), wrench=wrench)
                w.write(conn, t, TS.serialize_ros1(msg, WRENCH))
        for topic, msgtype in (extra_types or {}).items():
            conn = w.add_connection(topic, msgtype, typestore=TS)
            t0 = int(rec.imu.t_ns[0])
            if msgtype == IMU:
                msg = T[IMU](
                    header=_header(t0),
                    orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
                    orientation_covariance=zero9,
                    angular_velocity=_vec(np.zeros(3)),
                    angular_velocity_covariance=zero9,
                    linear_acceleration=_vec(np.zeros(3)),
                    linear_acceleration_covariance=zero9,
                )
            else:
                zero = _vec(np.zeros(3))
                wrench = T["geometry_msgs/msg/Wrench"](force=zero, torque=zero)
                msg = T[WRENCH](header=_header(t0), wrench=wrench)
            w.write(conn, t0, TS.serialize_ros1(msg, msgtype))
    return path
