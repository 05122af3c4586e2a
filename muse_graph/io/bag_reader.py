"""Read a ROS 1 ``.bag``, a ROS 2 bag directory or one ``.mcap``/``.db3`` file into a Recording.

Topics come from a :class:`~muse_graph.config.TopicMap`. ``imu`` and ``joint_states`` are required.
A topic the map names explicitly (``TopicMap.explicit()``) must exist; an optional default topic
that is absent leaves its stream None. Errors list the topics the bag has. A default topic that
is absent is looked for by message type (:mod:`muse_graph.io.topic_guess`), said in a note.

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
from muse_graph.io import fastcodec
from muse_graph.io import rosmsg as rm
from muse_graph.io.fastcodec import Leaf, get_leaf
from muse_graph.io.loaded import LoadedRecording
from muse_graph.io.metadoc import meta_from_yaml
from muse_graph.io.topic_guess import ambiguous, candidates, leg_topics
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.sanitize import InputPolicy, clean_samples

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

_XYZ = ("x", "y", "z")
_WXYZ = ("w", "x", "y", "z")  # wxyz order of our arrays; ROS stores x, y, z, w by name
_NP_KIND = {"f64": np.float64, "u32": np.int64, "i32": np.int64, "bool": np.bool_}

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
# Streams found by message type when their default topic is absent (see topic_guess).
_BY_TYPE = ("imu", "joint_states", "camera")


def read_bag(
    path: Path, topics: TopicMap | None = None, policy: InputPolicy | None = None
) -> LoadedRecording:
    """Read the bag at ``path`` (see the module docstring for the rules).

    policy: sort, de-duplicate and drop non-finite messages of each topic as
    :mod:`muse_graph.sanitize` says (noted in ``notes``); None: any such message is an error.
    """
    path = Path(path)
    topics = topics or TopicMap()
    fallback = rm.typestore(1 if path.suffix == ".bag" else 2)
    try:
        with AnyReader([path], default_typestore=fallback) as reader:
            return _Reader(reader, path, topics, policy).read()
    except (DataError, RecordingError):
        raise
    except FileNotFoundError:
        raise DataError(f"bag not found: {path}") from None
    except _CORRUPT as exc:
        detail = str(exc) or type(exc).__name__
        raise DataError(f"cannot read bag {path} (truncated or corrupt?): {detail}") from None


class _Reader:
    def __init__(
        self, reader: AnyReader, path: Path, topics: TopicMap, policy: InputPolicy | None
    ) -> None:
        self.r = reader
        self.path = path
        self.topics = topics
        self.policy = policy
        self.available = {name: info.msgtype or "?" for name, info in reader.topics.items()}
        self.notes: list[str] = []
        # topics a type-based guess must not take (the ground truth may be an Odometry too)
        self._taken = {str(topics.groundtruth)}
        self._feet_guessed: str | None = None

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
            if key in self.topics.explicit():
                raise self._missing(key, topic, "explicitly configured")
            found = self._by_type(key, topic, required)
            if found is None and required:
                raise self._missing(key, topic, "required")
            return found
        self._check_type(key, topic)
        self._taken.add(topic)
        return topic

    def _by_type(self, key: str, topic: str, required: bool) -> str | None:
        """The bag's only topic of stream ``key``'s type, said in one note; several: an error
        for a required stream, a note for an optional one."""
        if key not in _BY_TYPE:
            return None
        msgtype = _EXPECTED[key][0]
        found = candidates(self.available, _EXPECTED[key], self._taken)
        if len(found) == 1:
            self.notes.append(f"{key}: no {topic}; using {found[0]}, the only {msgtype} topic")
            self._taken.add(found[0])
            return found[0]
        if len(found) > 1 and required:
            raise DataError(f"{self.path}: {ambiguous(key, msgtype, found)}")
        if found:
            self.notes.append(
                f"{key}: {len(found)} {msgtype} topics ({', '.join(found)}), none used; "
                f"set dataset.topics.{key} to use one"
            )
        return None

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
        if not present and not explicit:
            present = self._feet_by_type(list(meta.legs) if meta is not None else [])
        for t in present.values():
            self._check_type("feet_wrench", t)
        return present

    def _feet_by_type(self, legs: list[str]) -> dict[str, str]:
        """One WrenchStamped topic per leg whose name holds the leg name (see topic_guess)."""
        wrenches = candidates(self.available, (rm.WRENCH,))
        if not wrenches:
            return {}
        try:
            picked = leg_topics(wrenches, legs or None)
        except DataError as exc:
            raise DataError(f"{self.path}: {exc}") from None
        if picked is None:
            self.notes.append(
                f"feet: {len(wrenches)} {rm.WRENCH} topics, but not one per leg by name; none "
                "used (set dataset.topics.feet_wrench, a pattern with {leg})"
            )
            return {}
        self._feet_guessed = ", ".join(picked.values())
        self.notes.append(f"feet: no {self.topics.feet_wrench}; using {self._feet_guessed}")
        return picked

    # -- messages -> columns -----------------------------------------------------------------

    def _load_raw(self, topics: list[str]) -> None:
        """Every raw message of ``topics`` in one pass through the bag."""
        self.raw: dict[str, list[bytes]] = {t: [] for t in topics}
        self.msgtype: dict[str, str] = {}
        conns = [c for c in self.r.connections if c.topic in self.raw]
        for conn, _, raw in self.r.messages(connections=conns):
            self.raw[conn.topic].append(raw)
            self.msgtype[conn.topic] = conn.msgtype

    def _deserialize(self, topic: str, raw: bytes) -> Any:
        return self.r.deserialize(raw, self.msgtype[topic])

    def _columns(
        self,
        topic: str,
        leaves: Callable[[Any], dict[Leaf, str]],
        check: Callable[[Any, Any, int], None] | None = None,
        skip_all_nan: bool = False,
    ) -> tuple[Any, np.ndarray, dict[Leaf, np.ndarray]]:
        """(first message, stamps (N,) int64 ns, leaf -> (N,) values) of one topic.

        ``leaves(first)`` names the leaves to read (with their codec kinds). All messages are
        decoded at once when they share the first one's layout; otherwise each is deserialized,
        and ``check(first, msg, i)`` validates its structure (names, array lengths).
        """
        raws = self.raw.get(topic, [])
        if not raws:
            return None, np.zeros(0, dtype=np.int64), {}
        first = self._deserialize(topic, raws[0])
        sec_kind = "u32" if self.path.suffix == ".bag" else "i32"
        want: dict[Leaf, str] = {
            ("header", "stamp", "sec"): sec_kind,
            ("header", "stamp", "nanosec"): "u32",
        }
        want |= leaves(first)
        typ = self.msgtype[topic]
        serialize = (
            (lambda m: self.r.typestore.serialize_ros1(m, typ))
            if not self.r.is2
            else (lambda m: self.r.typestore.serialize_cdr(m, typ))
        )
        cols = None
        if len(raws) > 1:
            layout = fastcodec.probe(first, serialize)
            cols = None if layout is None else fastcodec.decode(layout, raws, want)
        if cols is None:  # mixed layouts (or a single message): one by one through rosbags
            msgs = [first] + [self._deserialize(topic, r) for r in raws[1:]]
            if check is not None:
                for i, m in enumerate(msgs):
                    check(first, m, i)
            cols = {
                leaf: np.array([get_leaf(m, leaf) for m in msgs], dtype=_NP_KIND[kind])
                for leaf, kind in want.items()
            }
        sec = cols.pop(("header", "stamp", "sec")).astype(np.int64)
        nsec = cols.pop(("header", "stamp", "nanosec")).astype(np.int64)
        stamps = sec * 1_000_000_000 + nsec
        if self.policy is not None:
            stamps, cols = clean_samples(
                f"topic {topic}", stamps, cols, self.policy, self.notes, skip_all_nan
            )
        return first, stamps, cols

    def _vectors(self, cols: dict[Leaf, np.ndarray], *prefixes: Leaf) -> np.ndarray:
        """(N, 3 per prefix) float64 of the x, y, z leaves under each prefix (w too for quats)."""
        out = []
        for p in prefixes:
            names = _WXYZ if p[-1] == "orientation" else _XYZ
            out += [cols.get((*p, n), np.zeros(0)) for n in names]  # absent: a topic of 0 msgs
        return np.stack(out, axis=1).astype(np.float64)

    def _imu(self, topic: str) -> ImuStream:
        _, t, c = self._columns(
            topic, lambda _: _vec_leaves(("linear_acceleration",), ("angular_velocity",))
        )
        v = self._vectors(c, ("linear_acceleration",), ("angular_velocity",))
        return self._build(topic, lambda: ImuStream(t_ns=t, acc=v[:, :3], gyro=v[:, 3:]))

    def _joints(self, topic: str) -> JointStream:
        def leaves(m: Any) -> dict[Leaf, str]:
            out: dict[Leaf, str] = {}
            for field in ("position", "velocity", "effort"):
                out |= {(field, j): "f64" for j in range(len(getattr(m, field)))}
            return out

        def check(first: Any, m: Any, i: int) -> None:
            if list(m.name) != list(first.name):
                raise DataError(
                    f"{self.path} topic {topic}: message {i} names joints {list(m.name)}, the "
                    f"first message {list(first.name)}"
                )
            j = len(first.name)
            for field in ("position", "velocity", "effort"):
                n, n0 = len(getattr(m, field)), len(getattr(first, field))
                if n != n0 or n not in ((j,) if field == "position" else (0, j)):
                    raise DataError(
                        f"{self.path} topic {topic}: message {i} has {n} {field} values; every "
                        f"message needs {'' if field == 'position' else '0 or '}{j} (one per "
                        "joint), as the first"
                    )

        first, t, c = self._columns(topic, leaves, check)
        names = tuple(first.name) if first is not None else ()
        if first is not None:
            check(first, first, 0)

        def block(field: str) -> np.ndarray | None:
            if first is None or len(getattr(first, field)) == 0:
                return None
            return np.stack([c[(field, j)] for j in range(len(names))], axis=1)

        q = block("position")
        return self._build(
            topic,
            lambda: JointStream(
                t_ns=t,
                names=names,
                q=q if q is not None else np.zeros((t.size, len(names))),
                dq=block("velocity"),
                tau=block("effort"),
            ),
        )

    def _camera(self, topic: str) -> CameraStream:
        def leaves(_: Any) -> dict[Leaf, str]:
            out = _vec_leaves(("pose", "pose", "position"), ("pose", "pose", "orientation"))
            out |= _vec_leaves(("twist", "twist", "linear"), ("twist", "twist", "angular"))
            return out | {("pose", "covariance", 7 * k): "f64" for k in range(6)}

        _, t, c = self._columns(topic, leaves)
        v = self._vectors(
            c,
            ("pose", "pose", "position"),
            ("pose", "pose", "orientation"),
            ("twist", "twist", "linear"),
            ("twist", "twist", "angular"),
        )
        var = np.stack([c.get(("pose", "covariance", 7 * k), np.zeros(0)) for k in range(6)], 1)
        flag = var[:, 0] == -1.0  # the writer's "no variances" marker
        if flag.all() or not var.any():
            pose_var = None
        elif flag.any():
            raise DataError(
                f"{self.path} topic {topic}: pose variances are marked absent in some messages only"
            )
        else:
            pose_var = var
        return self._build(
            topic,
            lambda: CameraStream(
                t_ns=t,
                position=v[:, 0:3],
                quat=v[:, 3:7],
                lin_vel=v[:, 7:10],
                ang_vel=v[:, 10:13],
                pose_var=pose_var,
            ),
        )

    def _groundtruth(self, topic: str) -> GroundTruthStream:
        odom = self.available[topic] == rm.ODOMETRY
        pose: Leaf = ("pose", "pose") if odom else ("pose",)

        def leaves(_: Any) -> dict[Leaf, str]:
            out = _vec_leaves((*pose, "position"), (*pose, "orientation"))
            return out | (_vec_leaves(("twist", "twist", "linear")) if odom else {})

        _, t, c = self._columns(topic, leaves)
        v = self._vectors(c, (*pose, "position"), (*pose, "orientation"))
        # Odometry ground truth: twist.linear is the WORLD-frame velocity (see the writer).
        vel = self._vectors(c, ("twist", "twist", "linear")) if odom else None
        return self._build(
            topic,
            lambda: GroundTruthStream(t_ns=t, position=v[:, :3], quat=v[:, 3:], velocity=vel),
        )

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
        wanted = [imu_t, js_t, *feet_t.values(), contact_t, labels_t, cam_t, gt_t]
        self._load_raw([t for t in wanted if t])

        sources = {
            "imu": imu_t,
            "joints": js_t,
            "feet": self._feet_guessed
            or _feet_source(self.topics.feet_wrench, list(feet_t), contact_t, labels_t),
            "camera": cam_t or str(self.topics.camera),
            "groundtruth": gt_t or str(self.topics.groundtruth),
        }
        rec = Recording(
            meta=meta if meta is not None else Meta(base_dir=self.path.parent),
            imu=self._imu(imu_t),
            joints=self._joints(js_t),
            feet=self._feet(feet_t, contact_t, labels_t),
            camera=self._camera(cam_t) if cam_t else None,
            groundtruth=self._groundtruth(gt_t) if gt_t else None,
        )
        fmt = "ros1" if self.path.suffix == ".bag" else "ros2"
        return LoadedRecording(rec, fmt, sources, self.notes)

    def _build(self, topic: str, make: Callable[[], Any]) -> Any:
        try:
            return make()
        except (RecordingError, DataError) as exc:
            raise type(exc)(f"{self.path} topic {topic}: {exc}") from None

    # -- feet -----------------------------------------------------------------------------

    def _feet(
        self, feet_t: dict[str, str], contact_t: str | None, labels_t: str | None
    ) -> FeetStream | None:
        if not feet_t:
            return None
        names = list(feet_t)
        stamps, forces = [], []
        for n in names:
            _, t, c = self._columns(
                feet_t[n], lambda _: _vec_leaves(("wrench", "force")), skip_all_nan=True
            )
            if t.size > 1 and (np.diff(t) <= 0).any():
                i = int(np.argmax(np.diff(t) <= 0)) + 1
                raise RecordingError(
                    f"{self.path} topic {feet_t[n]}: timestamps not strictly increasing at "
                    f"index {i}"
                )
            stamps.append(t)
            forces.append(self._vectors(c, ("wrench", "force")) if t.size else np.zeros((0, 3)))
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
        c_flags = self._labels(contact_t, names, t_ref)["contact"] if contact_t else None
        gt = self._labels(labels_t, names, t_ref) if labels_t else {}
        try:
            return FeetStream(
                t_ns=t_ref,
                legs=tuple(names),
                force=full_force,
                normal_force=normal_force,
                contact=c_flags,
                gt_contact=gt.get("contact"),
                gt_slip=gt.get("slip"),
            )
        except RecordingError as exc:
            raise RecordingError(f"{self.path} feet topics: {exc}") from None

    def _labels(
        self, topic: str, legs: list[str], t_ref: np.ndarray
    ) -> dict[str, np.ndarray | None]:
        """FootLabels of ``topic`` for ``legs``, held (zero-order) at the feet stamps ``t_ref``.

        Returns {"contact": (N, L) bool or None, "slip": ...}; None when the arrays are empty.
        """

        def leaves(m: Any) -> dict[Leaf, str]:
            return {(f, k): "bool" for f in ("contact", "slip") for k in range(len(getattr(m, f)))}

        def check(first: Any, m: Any, i: int) -> None:
            if list(m.legs) != list(first.legs):
                raise DataError(
                    f"{self.path} topic {topic}: message {i} lists legs {list(m.legs)}, the first "
                    f"{list(first.legs)}"
                )
            for f in ("contact", "slip"):
                if len(getattr(m, f)) != len(getattr(first, f)):
                    raise DataError(f"{self.path} topic {topic}: message {i} {f} length changes")

        first, t, c = self._columns(topic, leaves, check)
        out: dict[str, np.ndarray | None] = {"contact": None, "slip": None}
        if first is None:
            return out
        check(first, first, 0)
        msg_legs = list(first.legs)
        missing = [leg for leg in legs if leg not in msg_legs]
        if t.size > 1 and (np.diff(t) <= 0).any():
            raise RecordingError(f"{self.path} topic {topic}: timestamps not strictly increasing")
        idx = np.clip(np.searchsorted(t, t_ref, side="right") - 1, 0, t.size - 1)
        same = t.shape == t_ref.shape and bool((t == t_ref).all())
        for f in ("contact", "slip"):
            n = len(getattr(first, f))
            if n == 0:
                continue
            if n != len(msg_legs):
                raise DataError(f"{self.path} topic {topic}: {n} {f} labels for legs {msg_legs}")
            if missing:
                raise DataError(
                    f"{self.path} topic {topic}: no label for legs {missing} (has {msg_legs})"
                )
            values = np.stack([c[(f, msg_legs.index(leg))] for leg in legs], axis=1)
            out[f] = values if same else values[idx]
        return out


def _vec_leaves(*prefixes: Leaf) -> dict[Leaf, str]:
    out: dict[Leaf, str] = {}
    for p in prefixes:
        names = _WXYZ if p[-1] == "orientation" else _XYZ
        out |= {(*p, n): "f64" for n in names}
    return out


def _feet_source(pattern: str, legs: list[str], *extra: str | None) -> str:
    if not legs:
        return pattern.replace("{leg}", "<leg>")
    out = pattern.replace("{leg}", "{" + ",".join(legs) + "}")
    more = [e for e in extra if e]
    return out + (" + " + " + ".join(more) if more else "")
