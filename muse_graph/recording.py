"""The in-memory contract between I/O and estimators: a Recording of typed sensor streams.

As in docs/conventions.md: timestamps are int64 nanoseconds, strictly increasing within a stream;
arrays are float64 with the sample index first; quaternions are Hamilton (w, x, y, z); SI units.
Every stream validates itself when built and raises :class:`RecordingError` naming the stream,
the field and the first bad index.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, ClassVar, TypeVar

import numpy as np
from numpy.typing import NDArray

from muse_graph.errors import RecordingError
from muse_graph.geometry import matrix_to_pose7, pose7_to_matrix, quat_slerp

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]

QUAT_TOL = 1e-6  # allowed deviation of a stored quaternion's norm from 1

S = TypeVar("S", bound="Stream")


def _first(mask: NDArray[np.bool_]) -> int:
    return int(np.flatnonzero(mask.reshape(mask.shape[0], -1).any(axis=1))[0])


@dataclass(frozen=True, eq=False, kw_only=True)
class Stream:
    """Base of every stream: ``t_ns`` (N,) int64 plus per-sample arrays whose first axis is N.

    Subclasses list their quaternion fields in ``_quat_fields``; optional arrays may be None.
    """

    name: ClassVar[str] = "stream"
    _quat_fields: ClassVar[tuple[str, ...]] = ()
    t_ns: I64

    def __post_init__(self) -> None:
        try:
            t = np.asarray(self.t_ns)
        except (TypeError, ValueError) as exc:
            raise RecordingError(f"{self.name}.t_ns is not an array ({exc})") from None
        if t.ndim != 1:
            raise RecordingError(f"{self.name}.t_ns must be 1-D, got shape {t.shape}")
        if (t.size or t.dtype.kind not in "biuf") and not np.issubdtype(t.dtype, np.integer):
            raise RecordingError(f"{self.name}.t_ns must be integer nanoseconds, got {t.dtype}")
        object.__setattr__(self, "t_ns", t.astype(np.int64))
        if t.size > 1:
            bad = np.diff(self.t_ns) <= 0
            if bad.any():
                i = int(np.argmax(bad)) + 1
                raise RecordingError(
                    f"{self.name}: timestamps not strictly increasing at index {i} "
                    f"({self.t_ns[i - 1]} ns then {self.t_ns[i]} ns)"
                )
        n = t.size
        required = self._required_fields()
        for f in self._array_fields():
            v = getattr(self, f)
            if v is None:
                if f in required:
                    raise RecordingError(f"{self.name}.{f} is required")
                continue
            try:
                arr = np.asarray(v)
                if arr.dtype.kind not in "biuf":  # complex, strings, objects: not sensor data
                    raise TypeError(f"dtype {arr.dtype}")
                if arr.dtype != np.bool_:
                    arr = arr.astype(np.float64)
            except (TypeError, ValueError) as exc:
                raise RecordingError(f"{self.name}.{f}: not a numeric array ({exc})") from None
            if arr.ndim == 0 or arr.shape[0] != n:
                raise RecordingError(
                    f"{self.name}.{f}: length {arr.shape[0] if arr.ndim else 0} does not match "
                    f"{n} timestamps"
                )
            if arr.dtype != np.bool_ and arr.size and not np.isfinite(arr).all():
                i = _first(~np.isfinite(arr))
                raise RecordingError(f"{self.name}.{f}: non-finite value at index {i}")
            if f in self._quat_fields:
                if arr.shape[1:] != (4,):
                    raise RecordingError(f"{self.name}.{f}: quaternions must be (N, 4)")
                if n:
                    err = np.abs(np.linalg.norm(arr, axis=1) - 1.0) > QUAT_TOL
                    if err.any():
                        i = int(np.argmax(err))
                        raise RecordingError(
                            f"{self.name}.{f}: quaternion at index {i} has norm "
                            f"{np.linalg.norm(arr[i]):.6g}, not 1"
                        )
            object.__setattr__(self, f, arr)
        self._check_shapes()

    def _check_shapes(self) -> None:
        """Hook for per-stream shape checks beyond the first axis."""

    @classmethod
    def _required_fields(cls) -> set[str]:
        return {
            f.name
            for f in dataclasses.fields(cls)
            if f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING
        }

    @classmethod
    def _array_fields(cls) -> list[str]:
        return [
            f.name
            for f in dataclasses.fields(cls)
            if f.name != "t_ns" and f.metadata.get("per_sample", False)
        ]

    def __len__(self) -> int:
        return int(self.t_ns.size)

    @property
    def t_s(self) -> F64:
        """Timestamps in float seconds (N,)."""
        return self.t_ns.astype(np.float64) * 1e-9

    def _take(self: S, idx: NDArray[np.intp] | slice) -> S:
        kw: dict[str, Any] = {"t_ns": self.t_ns[idx]}
        for f in self._array_fields():
            v = getattr(self, f)
            kw[f] = None if v is None else v[idx]
        return dataclasses.replace(self, **kw)

    def slice(self: S, t0_ns: int | None = None, t1_ns: int | None = None) -> S:
        """Samples with t0_ns <= t < t1_ns (either bound may be None)."""
        lo = 0 if t0_ns is None else int(np.searchsorted(self.t_ns, t0_ns, side="left"))
        hi = len(self) if t1_ns is None else int(np.searchsorted(self.t_ns, t1_ns, side="left"))
        return self._take(slice(lo, hi))

    def interpolate(self: S, t_ns: I64, hold_ends: bool = False) -> S:
        """This stream evaluated at other timestamps ``t_ns`` (M,), which must lie in its span
        unless ``hold_ends`` (then times before or after it take the first or last sample).

        Floats are interpolated linearly, quaternion fields by slerp, booleans take the earlier
        sample's value.
        """
        t_ns = np.asarray(t_ns, dtype=np.int64)
        if len(self) < 2:
            raise RecordingError(f"{self.name}: need at least 2 samples to interpolate")
        if hold_ends:
            t_at = np.clip(t_ns, self.t_ns[0], self.t_ns[-1])
        elif t_ns.size and (t_ns[0] < self.t_ns[0] or t_ns[-1] > self.t_ns[-1]):
            raise RecordingError(
                f"{self.name}: interpolation times [{t_ns[0]}, {t_ns[-1]}] ns leave the stream's "
                f"span [{self.t_ns[0]}, {self.t_ns[-1]}] ns"
            )
        else:
            t_at = t_ns
        hi = np.clip(np.searchsorted(self.t_ns, t_at, side="right"), 1, len(self) - 1)
        lo = hi - 1
        s = (t_at - self.t_ns[lo]) / (self.t_ns[hi] - self.t_ns[lo]).astype(np.float64)
        kw: dict[str, Any] = {"t_ns": t_ns}
        for f in self._array_fields():
            v = getattr(self, f)
            if v is None:
                kw[f] = None
            elif v.dtype == np.bool_:
                kw[f] = np.where(s.reshape(-1, *([1] * (v.ndim - 1))) >= 1.0, v[hi], v[lo])
            elif f in self._quat_fields:
                kw[f] = quat_slerp(v[lo], v[hi], s)
            else:
                w = s.reshape(-1, *([1] * (v.ndim - 1)))
                kw[f] = (1.0 - w) * v[lo] + w * v[hi]
        return dataclasses.replace(self, **kw)


def _per_sample(optional: bool = False) -> Any:
    if optional:
        return field(default=None, metadata={"per_sample": True})
    return field(metadata={"per_sample": True})


@dataclass(frozen=True, eq=False, kw_only=True)
class ImuStream(Stream):
    """IMU samples in the IMU frame.

    acc: (N, 3) specific force f = R_w,imu^T (a - g_w), m/s² (a level IMU at rest reads +9.81 z).
    gyro: (N, 3) angular rate of the IMU frame, expressed in the IMU frame, rad/s.
    """

    name: ClassVar[str] = "imu"
    acc: F64 = _per_sample()
    gyro: F64 = _per_sample()

    def _check_shapes(self) -> None:
        for f in ("acc", "gyro"):
            if getattr(self, f).shape[1:] != (3,):
                raise RecordingError(f"imu.{f} must be (N, 3), got {getattr(self, f).shape}")


@dataclass(frozen=True, eq=False, kw_only=True)
class JointStream(Stream):
    """Joint encoders, matched to the URDF by name.

    names: J joint names. q: (N, J) rad (or m for prismatic joints). dq: (N, J) rad/s, optional.
    tau: (N, J) measured joint torque, N·m, optional.
    """

    name: ClassVar[str] = "joints"
    names: tuple[str, ...] = ()
    q: F64 = _per_sample()
    dq: F64 | None = _per_sample(optional=True)
    tau: F64 | None = _per_sample(optional=True)

    def _check_shapes(self) -> None:
        object.__setattr__(self, "names", tuple(self.names))
        if len(set(self.names)) != len(self.names):
            raise RecordingError(f"joints.names has duplicates: {list(self.names)}")
        for f in ("q", "dq", "tau"):
            v = getattr(self, f)
            if v is not None and v.shape[1:] != (len(self.names),):
                raise RecordingError(
                    f"joints.{f} must be (N, {len(self.names)}) for {len(self.names)} names, "
                    f"got {v.shape}"
                )

    def index(self, joint: str) -> int:
        """Column of a joint by name."""
        try:
            return self.names.index(joint)
        except ValueError:
            raise RecordingError(
                f"joint {joint!r} is not in the recording; it has {list(self.names)}"
            ) from None


@dataclass(frozen=True, eq=False, kw_only=True)
class FeetStream(Stream):
    """Foot sensing per leg (legs named as in ``robot.legs``).

    force: (N, L, 3) ground's force on the foot in the base frame, N; or None when only
    normal_force: (N, L) the normal component, N, is logged.
    contact: (N, L) bool contact flags from the robot (a stream may hold only these, e.g. the
    DLS benchmark layout). At least one of force, normal_force and contact is given.
    gt_contact, gt_slip: (N, L) bool ground-truth labels (synthetic data), optional. A slip label
    means the foot slides faster than 0.01 m/s while in contact.
    """

    name: ClassVar[str] = "feet"
    legs: tuple[str, ...] = ()
    force: F64 | None = _per_sample(optional=True)
    normal_force: F64 | None = _per_sample(optional=True)
    contact: BoolA | None = _per_sample(optional=True)
    gt_contact: BoolA | None = _per_sample(optional=True)
    gt_slip: BoolA | None = _per_sample(optional=True)

    def _check_shapes(self) -> None:
        object.__setattr__(self, "legs", tuple(self.legs))
        n_legs = len(self.legs)
        if self.force is None and self.normal_force is None and self.contact is None:
            raise RecordingError(
                "feet: needs force (N, L, 3), normal_force (N, L) or contact flags (N, L)"
            )
        if self.force is not None and self.force.shape[1:] != (n_legs, 3):
            raise RecordingError(f"feet.force must be (N, {n_legs}, 3), got {self.force.shape}")
        for f in ("normal_force", "contact", "gt_contact", "gt_slip"):
            v = getattr(self, f)
            if v is not None and v.shape[1:] != (n_legs,):
                raise RecordingError(f"feet.{f} must be (N, {n_legs}), got {v.shape}")
        for f in ("contact", "gt_contact", "gt_slip"):
            v = getattr(self, f)
            if v is not None:
                object.__setattr__(self, f, np.asarray(v, dtype=np.bool_))

    @property
    def fz(self) -> F64:
        """Normal force per foot (N, L), N: force[..., 2] when the full vector is logged.

        Raises RecordingError for a stream of contact flags only."""
        if self.force is not None:
            return self.force[..., 2]
        if self.normal_force is None:
            raise RecordingError("feet: the recording has contact flags but no foot forces")
        return self.normal_force


@dataclass(frozen=True, eq=False, kw_only=True)
class CameraStream(Stream):
    """Tracking-camera odometry (T265-style), the ROS Odometry convention.

    position: (N, 3) origin of frame c in the camera's odometry frame o, m.
    quat: (N, 4) wxyz orientation of c in o (R_oc).
    lin_vel, ang_vel: (N, 3) twist of c expressed in c, m/s and rad/s.
    pose_var: (N, 6) variances of (px, py, pz, rx, ry, rz), m² and rad², optional.
    """

    name: ClassVar[str] = "camera"
    _quat_fields: ClassVar[tuple[str, ...]] = ("quat",)
    position: F64 = _per_sample()
    quat: F64 = _per_sample()
    lin_vel: F64 = _per_sample()
    ang_vel: F64 = _per_sample()
    pose_var: F64 | None = _per_sample(optional=True)

    def _check_shapes(self) -> None:
        for f in ("position", "lin_vel", "ang_vel"):
            if getattr(self, f).shape[1:] != (3,):
                raise RecordingError(f"camera.{f} must be (N, 3)")
        if self.pose_var is not None and self.pose_var.shape[1:] != (6,):
            raise RecordingError("camera.pose_var must be (N, 6)")


@dataclass(frozen=True, eq=False, kw_only=True)
class GroundTruthStream(Stream):
    """Motion-capture ground truth of the base in the world frame.

    position: (N, 3) m. quat: (N, 4) wxyz, R_wb. velocity: (N, 3) world-frame m/s, optional.
    """

    name: ClassVar[str] = "groundtruth"
    _quat_fields: ClassVar[tuple[str, ...]] = ("quat",)
    position: F64 = _per_sample()
    quat: F64 = _per_sample()
    velocity: F64 | None = _per_sample(optional=True)

    def _check_shapes(self) -> None:
        for f in ("position", "velocity"):
            v = getattr(self, f)
            if v is not None and v.shape[1:] != (3,):
                raise RecordingError(f"groundtruth.{f} must be (N, 3)")


Transform = F64 | str  # a (4, 4) homogeneous transform, or the name of a URDF frame


def transform_from_yaml(value: Any, what: str) -> Transform:
    """Parse ``[x, y, z, qw, qx, qy, qz]`` or a URDF frame name into a Transform."""
    if isinstance(value, str):
        return value
    arr = np.asarray(value, dtype=float)
    if arr.shape != (7,) or not np.isfinite(arr).all():
        raise RecordingError(f"{what} must be [x, y, z, qw, qx, qy, qz] or a URDF frame name")
    if abs(np.linalg.norm(arr[3:]) - 1.0) > QUAT_TOL:
        raise RecordingError(f"{what}: quaternion norm {np.linalg.norm(arr[3:]):.6g} is not 1")
    return pose7_to_matrix(arr)


def transform_to_yaml(value: Transform) -> str | list[float]:
    """Inverse of :func:`transform_from_yaml`."""
    if isinstance(value, str):
        return value
    return [float(x) for x in matrix_to_pose7(value)]


@dataclass(frozen=True, eq=False, kw_only=True)
class Meta:
    """What a recording says about itself (``meta.yaml`` in a CSV folder).

    robot: a built-in model name (e.g. ``aliengo``) or a URDF path, relative to ``base_dir``;
    "" when the recording does not say (then the run config must name it).
    legs: leg name -> foot frame name in the URDF, in the robot's order.
    T_b_imu, T_b_c: (4, 4) transforms of the IMU and camera frames expressed in the base, or the
    name of a URDF frame to read them from.
    gravity: magnitude of g, m/s². extra: free-form keys kept through round trips (e.g. noise).
    """

    sequence: str = "unnamed"
    robot: str = ""
    legs: dict[str, str] = field(default_factory=dict)
    T_b_imu: Transform = field(default_factory=lambda: np.eye(4))
    T_b_c: Transform = field(default_factory=lambda: np.eye(4))
    gravity: float = 9.81
    base_dir: Path | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    KEYS: ClassVar[tuple[str, ...]] = ("sequence", "robot", "legs", "T_b_imu", "T_b_c", "gravity")

    def to_dict(self) -> dict[str, Any]:
        """Plain YAML-able dict (transforms as 7-lists or frame names)."""
        d: dict[str, Any] = {
            "sequence": self.sequence,
            **({"robot": self.robot} if self.robot else {}),
            "legs": dict(self.legs),
            "T_b_imu": transform_to_yaml(self.T_b_imu),
            "T_b_c": transform_to_yaml(self.T_b_c),
            "gravity": float(self.gravity),
        }
        d.update(self.extra)
        return d

    def is_default(self) -> bool:
        """True when the meta says nothing a reader would not assume anyway (no robot, legs,
        extrinsics, gravity or extra keys): writers then write no meta at all."""
        eye = np.eye(4)

        def identity(t: Transform) -> bool:
            return not isinstance(t, str) and bool(np.array_equal(np.asarray(t), eye))

        return (
            self.sequence == "unnamed"
            and not self.robot
            and not self.legs
            and identity(self.T_b_imu)
            and identity(self.T_b_c)
            and self.gravity == 9.81
            and not self.extra
        )

    @classmethod
    def from_dict(cls, d: dict[str, Any], base_dir: Path | None = None) -> Meta:
        """Build from a parsed meta.yaml; unknown keys go to ``extra``."""
        if not isinstance(d, dict):
            raise RecordingError("meta must be a mapping")
        legs = d.get("legs", {}) or {}
        if not isinstance(legs, dict):
            raise RecordingError("meta.legs must map leg name -> foot frame")
        return cls(
            sequence=str(d.get("sequence", "unnamed")),
            robot=str(d.get("robot") or ""),
            legs={str(k): str(v) for k, v in legs.items()},
            T_b_imu=transform_from_yaml(d.get("T_b_imu", [0, 0, 0, 1, 0, 0, 0]), "meta.T_b_imu"),
            T_b_c=transform_from_yaml(d.get("T_b_c", [0, 0, 0, 1, 0, 0, 0]), "meta.T_b_c"),
            gravity=float(d.get("gravity", 9.81)),
            base_dir=base_dir,
            extra={k: v for k, v in d.items() if k not in cls.KEYS},
        )


STREAM_NAMES = ("imu", "joints", "feet", "camera", "groundtruth")


@dataclass(frozen=True, eq=False, kw_only=True)
class Recording:
    """A recorded (or simulated) sequence. ``imu`` and ``joints`` are required."""

    meta: Meta
    imu: ImuStream
    joints: JointStream
    feet: FeetStream | None = None
    camera: CameraStream | None = None
    groundtruth: GroundTruthStream | None = None

    def __post_init__(self) -> None:
        if self.feet is not None and self.meta.legs and set(self.feet.legs) != set(self.meta.legs):
            raise RecordingError(
                f"feet legs {list(self.feet.legs)} do not match meta.legs {list(self.meta.legs)}"
            )

    def streams(self) -> dict[str, Stream]:
        """The streams that are present, by name, in docs/interfaces.md §1 order."""
        out: dict[str, Stream] = {}
        for n in STREAM_NAMES:
            s = getattr(self, n)
            if s is not None:
                out[n] = s
        return out

    @property
    def t0_ns(self) -> int:
        """Earliest timestamp over all streams, ns."""
        return min(int(s.t_ns[0]) for s in self.streams().values() if len(s))

    @property
    def t1_ns(self) -> int:
        """Latest timestamp over all streams, ns."""
        return max(int(s.t_ns[-1]) for s in self.streams().values() if len(s))

    @property
    def duration_s(self) -> float:
        """Span of the IMU stream, s."""
        return float(self.imu.t_ns[-1] - self.imu.t_ns[0]) * 1e-9 if len(self.imu) else 0.0

    def slice(self, t0_ns: int | None = None, t1_ns: int | None = None) -> Recording:
        """Every stream restricted to t0_ns <= t < t1_ns."""
        kw: dict[str, Any] = {n: s.slice(t0_ns, t1_ns) for n, s in self.streams().items()}
        return dataclasses.replace(self, **kw)

    def replace(self, **changes: Any) -> Recording:
        """A copy with some streams or the meta replaced (None removes an optional stream)."""
        return dataclasses.replace(self, **changes)
