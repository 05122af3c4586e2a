"""Read a ROS 1 ``.bag``, a ROS 2 bag directory or one ``.mcap``/``.db3`` file into a Recording.

Topics come from a :class:`~muse_graph.config.TopicMap`. ``imu`` and ``joint_states`` are required.
A topic the map names explicitly (``TopicMap.explicit()``) must exist; an optional default topic
that is absent leaves its stream None. Errors list the topics the bag has.

Timestamps are the messages' ``header.stamp`` (not the bag's log time). Feet: the legs are
``meta.legs`` when the bag carries ``/muse_graph/meta``, otherwise every topic matching the
``feet_wrench`` pattern. When all legs share the same stamps they are stacked as they are;
otherwise each leg's force is linearly interpolated at the first leg's stamps, restricted to the
span that every leg covers. FootLabels topics are held (zero-order) at the feet stamps.
See :mod:`muse_graph.io.bag_writer` for the message conventions.
"""

from __future__ import annotations

import re
import sqlite3
import struct
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import apsw
import numpy as np
from rosbags.highlevel import AnyReader, AnyReaderError
from rosbags.rosbag1 import ReaderError as ReaderError1
from rosbags.rosbag2 import ReaderError as ReaderError2
from rosbags.serde import SerdeError

from muse_graph.config import TopicMap
from muse_graph.errors import DataError, RecordingError
from muse_graph.io import rosmsg as rm
from muse_graph.io.loaded import LoadedRecording
from muse_graph.io.metadoc import meta_from_yaml
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)

# What a damaged bag raises inside rosbags and the storage libraries it uses.
_CORRUPT = (
    AnyReaderError,
    ReaderError1,
    ReaderError2,
    SerdeError,
    struct.error,
    sqlite3.Error,
    apsw.Error,  # rosbags reads sqlite3 bags through apsw
    OverflowError,
    EOFError,
    UnicodeDecodeError,
    KeyError,
    IndexError,
    ValueError,
    AssertionError,
)

_EXPECTED = {
    "imu": (rm.IMU,),
    "joint_states": (rm.JOINT_STATE,),
    "feet_wrench": (rm.WRENCH,),
    "feet_contact": (rm.FOOT_LABELS,),
    "groundtruth_feet": (rm.FOOT_LABELS,),
    "camera": (rm.ODOMETRY,),
    "groundtruth": (rm.POSE_STAMPED, rm.ODOMETRY),
    "meta": (rm.STRING,),
}


def read_bag(path: Path, topics: TopicMap | None = None) -> LoadedRecording:
    """Read the bag at ``path`` (see the module docstring for the rules)."""
    path = Path(path)
    topics = topics or TopicMap()
    fallback = rm.typestore(1 if path.suffix == ".bag" else 2)
    try:
        with AnyReader([path], default_typestore=fallback) as reader:
            return _Reader(reader, path, topics).read()
    except (DataError, RecordingError):
        raise
    except FileNotFoundError:
        raise DataError(f"bag not found: {path}") from None
    except _CORRUPT as exc:
        detail = str(exc) or type(exc).__name__
        raise DataError(f"cannot read bag {path} (truncated or corrupt?): {detail}") from None


@dataclass
class _Leg:
    t: list[int] = field(default_factory=list)
    f: list[tuple[float, float, float]] = field(default_factory=list)


@dataclass
class _Labels:
    t: list[int] = field(default_factory=list)
    contact: list[list[bool] | None] = field(default_factory=list)
    slip: list[list[bool] | None] = field(default_factory=list)


class _Reader:
    def __init__(self, reader: AnyReader, path: Path, topics: TopicMap) -> None:
        self.r = reader
        self.path = path
        self.topics = topics
        self.available = {name: info.msgtype or "?" for name, info in reader.topics.items()}
        self.notes: list[str] = []

    # -- topic resolution ---------------------------------------------------------------

    def _listing(self) -> str:
        if not self.available:
            return "the bag has no topics"
        items = ", ".join(f"{t} ({typ})" for t, typ in sorted(self.available.items()))
        return f"the bag has: {items}"

    def _missing(self, key: str, topic: str, why: str) -> DataError:
        return DataError(
            f"{self.path}: {why} topic {topic!r} ({key}) is missing; {self._listing()}"
        )

    def _topic(self, key: str, required: bool = False) -> str | None:
        """The topic of stream ``key`` if present (checking its type), else None or an error."""
        topic = str(getattr(self.topics, key))
        if topic not in self.available:
            if required:
                raise self._missing(key, topic, "required")
            if key in self.topics.explicit():
                raise self._missing(key, topic, "explicitly configured")
            return None
        self._check_type(key, topic)
        return topic

    def _check_type(self, key: str, topic: str) -> None:
        typ = self.available[topic]
        if typ not in _EXPECTED[key]:
            raise DataError(
                f"{self.path}: topic {topic!r} ({key}) has type {typ}, expected "
                f"{' or '.join(_EXPECTED[key])}"
            )

    def _feet_topics(self, meta: Meta | None) -> dict[str, str]:
        pattern = self.topics.feet_wrench
        explicit = "feet_wrench" in self.topics.explicit()
        if "{leg}" not in pattern:
            raise DataError(f"topic map feet_wrench {pattern!r} must contain '{{leg}}'")
        if meta is not None and meta.legs:
            wanted = {leg: pattern.format(leg=leg) for leg in meta.legs}
            present = {leg: t for leg, t in wanted.items() if t in self.available}
            if (present and len(present) < len(wanted)) or (explicit and not present):
                lost = [t for t in wanted.values() if t not in self.available]
                raise DataError(
                    f"{self.path}: feet topics {lost} for meta.legs are missing; {self._listing()}"
                )
        else:
            head, _, tail = pattern.partition("{leg}")
            rx = re.compile(re.escape(head) + r"([^/]+)" + re.escape(tail) + r"\Z")
            present = {}
            for t in sorted(self.available):
                m = rx.match(t)
                if m:
                    present[m.group(1)] = t
            if explicit and not present:
                raise self._missing("feet_wrench", pattern, "explicitly configured")
        for t in present.values():
            self._check_type("feet_wrench", t)
        return present

    # -- message loop ---------------------------------------------------------------------

    def _each(self, handlers: dict[str, Callable[[int, Any], None]]) -> None:
        conns = [c for c in self.r.connections if c.topic in handlers]
        for conn, _, raw in self.r.messages(connections=conns):
            msg: Any = self.r.deserialize(raw, conn.msgtype)
            handlers[conn.topic](rm.stamp_to_ns(msg.header.stamp), msg)

    def _read_meta(self) -> Meta | None:
        topic = self._topic("meta")
        if topic is None:
            return None
        texts: list[str] = []
        conns = [c for c in self.r.connections if c.topic == topic]
        for conn, _, raw in self.r.messages(connections=conns):
            texts.append(self.r.deserialize(raw, conn.msgtype).data)  # type: ignore[attr-defined]
            break
        # Relative URDF paths in meta are relative to the folder that holds the bag.
        return meta_from_yaml(texts[0] if texts else "", f"{self.path} {topic}", self.path.parent)

    def read(self) -> LoadedRecording:
        meta = self._read_meta()
        imu_t = self._topic("imu", required=True)
        js_t = self._topic("joint_states", required=True)
        assert imu_t is not None and js_t is not None
        feet_t = self._feet_topics(meta)
        contact_t = self._topic("feet_contact") if feet_t else None
        labels_t = self._topic("groundtruth_feet") if feet_t else None
        cam_t = self._topic("camera")
        gt_t = self._topic("groundtruth")

        imu: list[tuple[Any, ...]] = []
        joints = _JointsCollector(js_t)
        legs = {leg: _Leg() for leg in feet_t}
        contact, labels = _Labels(), _Labels()
        cam: list[tuple[Any, ...]] = []
        gt: list[tuple[Any, ...]] = []

        def on_imu(t: int, m: Any) -> None:
            imu.append((t, *rm.xyz(m.linear_acceleration), *rm.xyz(m.angular_velocity)))

        def on_leg(leg: _Leg) -> Callable[[int, Any], None]:
            def f(t: int, m: Any) -> None:
                leg.t.append(t)
                leg.f.append(rm.xyz(m.wrench.force))

            return f

        def on_labels(lab: _Labels, topic: str) -> Callable[[int, Any], None]:
            def f(t: int, m: Any) -> None:
                lab.t.append(t)
                lab.contact.append(_by_leg(m.legs, m.contact, list(feet_t), topic, len(lab.t) - 1))
                lab.slip.append(_by_leg(m.legs, m.slip, list(feet_t), topic, len(lab.t) - 1))

            return f

        def on_cam(t: int, m: Any) -> None:
            p, tw = m.pose.pose, m.twist.twist
            cov = m.pose.covariance
            pose = (*rm.xyz(p.position), *rm.quat_ros_to_wxyz(p.orientation))
            cam.append((t, *pose, *rm.xyz(tw.linear), *rm.xyz(tw.angular), *cov[::7].tolist()))

        def on_gt(t: int, m: Any) -> None:
            if hasattr(m, "twist"):
                p = m.pose.pose
                vel: tuple[float, ...] = rm.xyz(m.twist.twist.linear)  # world frame, see writer
            else:
                p, vel = m.pose, ()
            gt.append((t, *rm.xyz(p.position), *rm.quat_ros_to_wxyz(p.orientation), *vel))

        handlers: dict[str, Callable[[int, Any], None]] = {imu_t: on_imu, js_t: joints.add}
        for leg, topic in feet_t.items():
            handlers[topic] = on_leg(legs[leg])
        if contact_t:
            handlers[contact_t] = on_labels(contact, contact_t)
        if labels_t:
            handlers[labels_t] = on_labels(labels, labels_t)
        if cam_t:
            handlers[cam_t] = on_cam
        if gt_t:
            handlers[gt_t] = on_gt
        self._each(handlers)

        sources = {
            "imu": imu_t,
            "joints": js_t,
            "feet": _feet_source(self.topics.feet_wrench, list(feet_t), contact_t, labels_t),
            "camera": cam_t or str(self.topics.camera),
            "groundtruth": gt_t or str(self.topics.groundtruth),
        }
        rec = Recording(
            meta=meta if meta is not None else Meta(base_dir=self.path.parent),
            imu=self._build(imu_t, _imu_stream, imu),
            joints=self._build(js_t, lambda _: joints.stream(), None),
            feet=self._feet(legs, feet_t, contact, contact_t, labels, labels_t),
            camera=self._build(cam_t, _camera_stream, cam) if cam_t else None,
            groundtruth=self._build(gt_t, _gt_stream, gt) if gt_t else None,
        )
        fmt = "ros1" if self.path.suffix == ".bag" else "ros2"
        return LoadedRecording(rec, fmt, sources, self.notes)

    def _build(self, topic: str | None, make: Callable[[Any], Any], rows: Any) -> Any:
        try:
            return make(rows)
        except (RecordingError, DataError) as exc:
            raise type(exc)(f"{self.path} topic {topic}: {exc}") from None

    # -- feet -----------------------------------------------------------------------------

    def _feet(
        self,
        legs: dict[str, _Leg],
        feet_t: dict[str, str],
        contact: _Labels,
        contact_t: str | None,
        labels: _Labels,
        labels_t: str | None,
    ) -> FeetStream | None:
        if not legs:
            return None
        names = list(legs)
        stamps = [np.asarray(legs[n].t, dtype=np.int64) for n in names]
        forces = [np.asarray(legs[n].f, dtype=np.float64).reshape(-1, 3) for n in names]
        for n, t in zip(names, stamps, strict=True):
            if t.size > 1 and (np.diff(t) <= 0).any():
                i = int(np.argmax(np.diff(t) <= 0)) + 1
                raise RecordingError(
                    f"{self.path} topic {feet_t[n]}: timestamps not strictly increasing at "
                    f"index {i}"
                )
        t_ref = stamps[0]
        if all(t.shape == t_ref.shape and (t == t_ref).all() for t in stamps):
            force = np.stack(forces, axis=1)
        else:
            lo = max(int(t[0]) for t in stamps if t.size)
            hi = min(int(t[-1]) for t in stamps if t.size)
            t_ref = t_ref[(t_ref >= lo) & (t_ref <= hi)]
            force = np.stack(
                [
                    np.stack([np.interp(t_ref, t, f[:, c]) for c in range(3)], axis=-1)
                    for t, f in zip(stamps, forces, strict=True)
                ],
                axis=1,
            )
            self.notes.append(
                f"feet: legs are stamped differently; forces interpolated at {names[0]}'s stamps "
                f"({t_ref.size} samples)"
            )
        tangential_nan = np.isnan(force[..., :2])
        normal_force: np.ndarray | None = None
        full_force: np.ndarray | None = force
        if tangential_nan.any():
            if not tangential_nan.all():
                raise DataError(
                    f"{self.path}: feet fx/fy are NaN (normal-force-only) in some messages but "
                    "not in all; a bag must log either full forces or normal forces only"
                )
            normal_force, full_force = force[..., 2], None
        c_flags = self._hold(contact, contact_t, t_ref, "contact") if contact_t else None
        gt_c = self._hold(labels, labels_t, t_ref, "contact") if labels_t else None
        gt_s = self._hold(labels, labels_t, t_ref, "slip") if labels_t else None
        try:
            return FeetStream(
                t_ns=t_ref,
                legs=tuple(names),
                force=full_force,
                normal_force=normal_force,
                contact=c_flags,
                gt_contact=gt_c,
                gt_slip=gt_s,
            )
        except RecordingError as exc:
            raise RecordingError(f"{self.path} feet topics: {exc}") from None

    def _hold(
        self, lab: _Labels, topic: str | None, t_ref: np.ndarray, which: str
    ) -> np.ndarray | None:
        """Labels held (zero-order) at the feet stamps; None when the topic leaves them empty."""
        rows = lab.contact if which == "contact" else lab.slip
        if not rows:
            return None
        given = [r is not None for r in rows]
        if not any(given):
            return None
        if not all(given):
            raise DataError(f"{self.path} topic {topic}: {which} is empty in some messages only")
        values = np.asarray(rows, dtype=np.bool_)
        t = np.asarray(lab.t, dtype=np.int64)
        if t.shape == t_ref.shape and (t == t_ref).all():
            return values
        if t.size > 1 and (np.diff(t) <= 0).any():
            raise RecordingError(f"{self.path} topic {topic}: timestamps not strictly increasing")
        idx = np.clip(np.searchsorted(t, t_ref, side="right") - 1, 0, t.size - 1)
        return values[idx]


class _JointsCollector:
    def __init__(self, topic: str) -> None:
        self.topic = topic
        self.names: tuple[str, ...] | None = None
        self.t: list[int] = []
        self.q: list[Any] = []
        self.dq: list[Any] = []
        self.tau: list[Any] = []

    def add(self, t: int, m: Any) -> None:
        names = tuple(m.name)
        if self.names is None:
            self.names = names
        elif names != self.names:
            raise DataError(
                f"topic {self.topic}: message {len(self.t)} names joints "
                f"{list(names)}, the first message {list(self.names)}"
            )
        self.t.append(t)
        self.q.append(m.position)
        self.dq.append(m.velocity)
        self.tau.append(m.effort)

    def _optional(self, rows: list[Any], what: str) -> np.ndarray | None:
        sizes = {len(r) for r in rows}
        if sizes == {0} or not rows:
            return None
        if sizes != {len(self.names or ())}:
            raise DataError(
                f"{what} must be empty or have one value per "
                f"joint ({len(self.names or ())}); got lengths {sorted(sizes)}"
            )
        return np.asarray(rows, dtype=np.float64)

    def stream(self) -> JointStream:
        names = self.names or ()
        sizes = {len(r) for r in self.q}
        if self.q and sizes != {len(names)}:
            raise DataError(
                f"position must have one value per joint "
                f"({len(names)}); got lengths {sorted(sizes)}"
            )
        return JointStream(
            t_ns=np.asarray(self.t, dtype=np.int64),
            names=names,
            q=np.asarray(self.q, dtype=np.float64).reshape(len(self.t), len(names)),
            dq=self._optional(self.dq, "velocity"),
            tau=self._optional(self.tau, "effort"),
        )


def _by_leg(
    msg_legs: list[str], values: Any, legs: list[str], topic: str, i: int
) -> list[bool] | None:
    """Reorder one FootLabels array to ``legs`` by name; None when the array is empty."""
    if len(values) == 0:
        return None
    if len(values) != len(msg_legs):
        raise DataError(f"topic {topic} message {i}: {len(values)} labels for legs {msg_legs}")
    pos = {leg: k for k, leg in enumerate(msg_legs)}
    missing = [leg for leg in legs if leg not in pos]
    if missing:
        raise DataError(f"topic {topic} message {i}: no label for legs {missing} (has {msg_legs})")
    return [bool(values[pos[leg]]) for leg in legs]


def _feet_source(pattern: str, legs: list[str], *extra: str | None) -> str:
    if not legs:
        return pattern.replace("{leg}", "<leg>")
    out = pattern.replace("{leg}", "{" + ",".join(legs) + "}")
    more = [e for e in extra if e]
    return out + (" + " + " + ".join(more) if more else "")


def _table(rows: list[tuple[Any, ...]], width: int) -> tuple[np.ndarray, np.ndarray]:
    t = np.asarray([r[0] for r in rows], dtype=np.int64)
    v = np.asarray([r[1:] for r in rows], dtype=np.float64).reshape(len(rows), width)
    return t, v


def _imu_stream(rows: list[tuple[Any, ...]]) -> ImuStream:
    t, v = _table(rows, 6)
    return ImuStream(t_ns=t, acc=v[:, 0:3], gyro=v[:, 3:6])


def _camera_stream(rows: list[tuple[Any, ...]]) -> CameraStream:
    t, v = _table(rows, 19)
    var = v[:, 13:19]
    flag = var[:, 0] == -1.0  # writer's "no variances" marker
    if flag.all() or not var.any():
        pose_var = None
    elif flag.any():
        raise DataError("pose variances are marked absent in some messages only")
    else:
        pose_var = var
    return CameraStream(
        t_ns=t,
        position=v[:, 0:3],
        quat=v[:, 3:7],
        lin_vel=v[:, 7:10],
        ang_vel=v[:, 10:13],
        pose_var=pose_var,
    )


def _gt_stream(rows: list[tuple[Any, ...]]) -> GroundTruthStream:
    width = len(rows[0]) - 1 if rows else 7
    t, v = _table(rows, width)
    return GroundTruthStream(
        t_ns=t, position=v[:, 0:3], quat=v[:, 3:7], velocity=v[:, 7:10] if width == 10 else None
    )
