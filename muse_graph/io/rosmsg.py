"""ROS message plumbing shared by the bag reader and writer.

Holds the rosbags typestores (with the custom ``muse_graph_msgs/msg/FootLabels`` registered),
the ROS type names of every stream, stamp conversion and the ROS (x, y, z, w) <-> wxyz
quaternion swap. This package is the only place where the ROS quaternion order appears.
"""

from __future__ import annotations

from functools import cache
from typing import Any, Literal

import numpy as np
from numpy.typing import NDArray
from rosbags.typesys import Stores, get_types_from_msg, get_typestore
from rosbags.typesys.store import Typestore

from muse_graph.errors import DataError

RosVersion = Literal[1, 2]

FOOT_LABELS = "muse_graph_msgs/msg/FootLabels"
# Per-foot boolean labels; an empty array means "this label is not provided".
FOOT_LABELS_MSG = """std_msgs/Header header
string[] legs
bool[] contact
bool[] slip
"""

IMU = "sensor_msgs/msg/Imu"
JOINT_STATE = "sensor_msgs/msg/JointState"
WRENCH = "geometry_msgs/msg/WrenchStamped"
ODOMETRY = "nav_msgs/msg/Odometry"
POSE_STAMPED = "geometry_msgs/msg/PoseStamped"
STRING = "std_msgs/msg/String"

# Frame ids written into headers (informative only; the reader does not rely on them).
FRAME_IMU = "imu"
FRAME_BASE = "base"
FRAME_WORLD = "world"
FRAME_CAM_ODOM = "odom"
FRAME_CAM = "camera"

_NS = 1_000_000_000


@cache
def typestore(version: RosVersion) -> Typestore:
    """The typestore used to write (and as fallback to read) bags of ROS ``version``."""
    ts = get_typestore(Stores.ROS1_NOETIC if version == 1 else Stores.ROS2_HUMBLE)
    ts.register(get_types_from_msg(FOOT_LABELS_MSG, FOOT_LABELS))
    return ts


def check_stamp_range(t_ns: NDArray[np.int64], version: RosVersion, what: str) -> None:
    """Raise DataError when timestamps do not fit a ROS time (ROS 1: unsigned 32-bit seconds;
    ROS 2: signed 32-bit seconds; rosbag log times must be non-negative in both)."""
    if t_ns.size == 0:
        return
    lo, hi = int(t_ns.min()), int(t_ns.max())
    max_s = 2**32 - 1 if version == 1 else 2**31 - 1
    if lo < 0 or hi // _NS > max_s:
        raise DataError(
            f"{what}: timestamps [{lo}, {hi}] ns do not fit a ROS {version} time "
            f"(0 .. {max_s} s); shift the recording's time origin"
        )


def make_header(ts: Typestore, version: RosVersion, t_ns: int, frame_id: str) -> Any:
    """A ``std_msgs/Header`` at ``t_ns`` (ROS 1 headers also carry ``seq``, set to 0)."""
    types = ts.types
    stamp = types["builtin_interfaces/msg/Time"](sec=t_ns // _NS, nanosec=t_ns % _NS)
    extra = {"seq": 0} if version == 1 else {}
    return types["std_msgs/msg/Header"](**extra, stamp=stamp, frame_id=frame_id)


def quat_wxyz_to_ros(ts: Typestore, q: NDArray[np.float64]) -> Any:
    """``geometry_msgs/Quaternion`` from a wxyz (4,) array."""
    return ts.types["geometry_msgs/msg/Quaternion"](
        x=float(q[1]), y=float(q[2]), z=float(q[3]), w=float(q[0])
    )


def vector3(ts: Typestore, v: NDArray[np.float64], kind: str = "Vector3") -> Any:
    """``geometry_msgs/Vector3`` (or ``Point`` with kind="Point") from a (3,) array."""
    return ts.types[f"geometry_msgs/msg/{kind}"](x=float(v[0]), y=float(v[1]), z=float(v[2]))
