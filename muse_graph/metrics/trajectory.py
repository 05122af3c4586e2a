"""Trajectory: timed poses of the base in the world, the one input type of every metric.

As in docs/conventions.md: ``t_ns`` int64 ns; positions (N, 3) m in the world frame; quaternions
(N, 4) wxyz Hamilton giving R_wb (base -> world); velocities (N, 3) m/s in the world frame.

Covariance convention of this type (not GTSAM's): a (N, 6, 6) pose covariance is over the
world-frame error e = [δp; δθ] with p_true = p_est + δp and R_true = Exp(δθ) R_est, so position
first, then rotation, both in world axes, m² and rad². A (N, 3, 3) covariance is over δp only.
GTSAM reports a Pose3 covariance as [rotation, translation] in the body frame: convert it with
:func:`muse_graph.metrics.covariance_from_gtsam_pose`.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from muse_graph.geometry import (
    camera_to_base,
    pose_to_matrix,
    quat_multiply,
    quat_slerp,
    quat_to_rot,
    rot_to_quat,
)
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.tum import read_tum, write_tum

if TYPE_CHECKING:
    from muse_graph.recording import Recording

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

_MIN_QUAT_NORM = 1e-9  # below this a quaternion carries no orientation


@dataclass(frozen=True, eq=False)
class Trajectory:
    """Timed poses, optionally with world velocities and covariances.

    t_ns: (N,) int64, strictly increasing, ns. positions: (N, 3) m, world. quats: (N, 4) wxyz
    R_wb, normalized on construction (their sign is kept). velocities: (N, 3) m/s world, or None.
    covariances: (N, 6, 6) over [δp_w, δθ_w] or (N, 3, 3) over δp_w (see the module docstring),
    or None. name: a label for messages.
    """

    t_ns: I64
    positions: F64
    quats: F64
    velocities: F64 | None = None
    covariances: F64 | None = None
    name: str = ""

    def __post_init__(self) -> None:
        label = self.name or "trajectory"
        t = np.asarray(self.t_ns)
        if t.ndim != 1 or t.size == 0:
            raise MetricsError(f"{label}: t_ns must be a non-empty 1-D array, got shape {t.shape}")
        if not np.issubdtype(t.dtype, np.integer):
            raise MetricsError(
                f"{label}: t_ns must be integer nanoseconds, got {t.dtype} "
                "(use Trajectory.from_seconds for float seconds)"
            )
        t = t.astype(np.int64)
        bad = np.flatnonzero(np.diff(t) <= 0)
        if bad.size:
            i = int(bad[0]) + 1
            raise MetricsError(
                f"{label}: timestamps not strictly increasing at index {i} "
                f"({t[i - 1]} ns then {t[i]} ns)"
            )
        n = t.size
        p = self._array("positions", self.positions, (n, 3))
        q = self._array("quats", self.quats, (n, 4))
        norms = np.linalg.norm(q, axis=1)
        if (norms < _MIN_QUAT_NORM).any():
            i = int(np.argmax(norms < _MIN_QUAT_NORM))
            raise MetricsError(f"{label}: quaternion at index {i} has zero norm")
        object.__setattr__(self, "t_ns", t)
        object.__setattr__(self, "positions", p)
        object.__setattr__(self, "quats", q / norms[:, None])
        if self.velocities is not None:
            object.__setattr__(
                self, "velocities", self._array("velocities", self.velocities, (n, 3))
            )
        if self.covariances is not None:
            c = np.asarray(self.covariances, dtype=np.float64)
            if c.shape not in ((n, 3, 3), (n, 6, 6)):
                raise MetricsError(
                    f"{label}: covariances must be (N, 3, 3) or (N, 6, 6) with N={n}, got {c.shape}"
                )
            object.__setattr__(self, "covariances", self._array("covariances", c, c.shape))

    def _array(self, field: str, value: ArrayLike, shape: tuple[int, ...]) -> F64:
        arr = np.asarray(value, dtype=np.float64)
        if arr.shape != shape:
            raise MetricsError(
                f"{self.name or 'trajectory'}: {field} must have shape {shape}, got {arr.shape}"
            )
        finite = np.isfinite(arr).reshape(shape[0], -1).all(axis=1)
        if not finite.all():
            i = int(np.argmin(finite))
            raise MetricsError(f"{self.name or 'trajectory'}: {field} non-finite at index {i}")
        return arr

    @classmethod
    def _trusted(cls, **fields: Any) -> Trajectory:
        """Build without validation, for subsets of a valid trajectory (repeats allowed)."""
        obj = object.__new__(cls)
        for k in ("t_ns", "positions", "quats", "velocities", "covariances", "name"):
            object.__setattr__(obj, k, fields.get(k))
        if obj.name is None:
            object.__setattr__(obj, "name", "")
        return obj

    # ---- construction -------------------------------------------------------------------

    @classmethod
    def from_seconds(
        cls,
        t_s: ArrayLike,
        positions: ArrayLike,
        quats: ArrayLike,
        velocities: ArrayLike | None = None,
        covariances: ArrayLike | None = None,
        name: str = "",
    ) -> Trajectory:
        """Same as the constructor with float-second stamps (N,), rounded to the nearest ns."""
        t_ns = np.round(np.asarray(t_s, dtype=np.float64) * 1e9).astype(np.int64)
        return cls(t_ns, positions, quats, velocities, covariances, name)  # type: ignore[arg-type]

    @classmethod
    def from_tum(cls, path: Path | str, name: str | None = None) -> Trajectory:
        """Read a TUM file (``t x y z qx qy qz qw``, t float seconds parsed exactly to ns)."""
        t_ns, p, q = read_tum(Path(path))
        return cls(t_ns, p, q, name=Path(path).stem if name is None else name)

    def to_tum(self, path: Path | str) -> None:
        """Write a TUM file; stamps get nine decimals, so ``from_tum`` returns the same ns."""
        write_tum(Path(path), self.t_ns, self.positions, self.quats)

    @classmethod
    def from_groundtruth(cls, rec: Recording) -> Trajectory:
        """The recording's ground truth (base in world, world velocity if logged)."""
        gt = rec.groundtruth
        if gt is None:
            raise MetricsError(f"recording {rec.meta.sequence!r} has no groundtruth stream")
        return cls(gt.t_ns, gt.position, gt.quat, gt.velocity, name="groundtruth")

    @classmethod
    def from_camera(
        cls,
        rec: Recording,
        T_b_c: ArrayLike | None = None,
        anchor: ArrayLike | str | None = None,
    ) -> Trajectory:
        """The camera odometry mapped to the base and anchored in the world at its first sample.

        The camera reports T_o_c(t), frame c in its odometry frame o. With T_c_b = T_b_c⁻¹:

            T_w_b(t) = A · T_o_c(t) · T_c_b,   A = T_anchor · (T_o_c(t_0) · T_c_b)⁻¹,

        so T_w_b(t_0) = T_anchor at the first camera stamp t_0, and A = T_w_o is fixed.
        Velocity of the base origin in the world: v_w = R_wc (v_c + ω_c × p_cb), where
        (v_c, ω_c) is the camera twist in c and p_cb the base origin in c.

        T_b_c: (4, 4) camera pose in the base; default ``rec.meta.T_b_c`` (a URDF frame name must
        be resolved by the caller, e.g. with ``RobotModel.resolve_transform``).
        anchor: (4, 4) T_anchor; ``"groundtruth"`` = the ground truth interpolated at t_0;
        ``"identity"``; None (default) = ``"groundtruth"`` when the recording has ground truth,
        else ``"identity"``.
        """
        cam = rec.camera
        if cam is None or len(cam) == 0:
            raise MetricsError(f"recording {rec.meta.sequence!r} has no camera stream")
        T_bc = rec.meta.T_b_c if T_b_c is None else T_b_c
        if isinstance(T_bc, str):
            raise MetricsError(
                f"T_b_c is the URDF frame name {T_bc!r}; pass the (4, 4) transform "
                "(RobotModel.resolve_transform gives it)"
            )
        T_bc = np.asarray(T_bc, dtype=np.float64)
        if T_bc.shape != (4, 4):
            raise MetricsError(f"T_b_c must be a (4, 4) transform, got shape {T_bc.shape}")
        T_anchor = _anchor_pose(rec, int(cam.t_ns[0]), anchor)
        # T_o_b(t) = T_o_c(t) T_c_b, then left-multiply by A.
        R_ob, p_ob, v_ob = camera_to_base(T_bc, cam.quat, cam.position, cam.lin_vel, cam.ang_vel)
        R_w_ob0 = T_anchor[:3, :3] @ R_ob[0].T
        p_A = T_anchor[:3, 3] - R_w_ob0 @ p_ob[0]
        positions = p_ob @ R_w_ob0.T + p_A
        R_wb = R_w_ob0 @ R_ob
        velocities = v_ob @ R_w_ob0.T
        return cls(cam.t_ns, positions, rot_to_quat(R_wb), velocities, name="camera")

    # ---- views and transforms -------------------------------------------------------------

    def __len__(self) -> int:
        return int(self.t_ns.size)

    @property
    def t_s(self) -> F64:
        """Timestamps (N,), float s, equal to parsing our TUM text (sub-µs loss at epochs)."""
        return self.t_ns / 1e9

    @property
    def rotations(self) -> F64:
        """R_wb (N, 3, 3)."""
        return quat_to_rot(self.quats)

    def matrices(self) -> F64:
        """T_wb (N, 4, 4) homogeneous transforms."""
        return pose_to_matrix(self.positions, self.quats)

    @property
    def step_lengths(self) -> F64:
        """Distances between consecutive positions (N-1,), m."""
        return np.linalg.norm(np.diff(self.positions, axis=0), axis=1)

    @property
    def path_length(self) -> float:
        """Travelled distance: the sum of step lengths, m."""
        return float(self.step_lengths.sum())

    def take(self, idx: ArrayLike) -> Trajectory:
        """Poses at integer indices ``idx`` (M,); repeats are allowed (association repeats)."""
        i = np.asarray(idx, dtype=np.intp)
        return Trajectory._trusted(
            t_ns=self.t_ns[i],
            positions=self.positions[i],
            quats=self.quats[i],
            velocities=None if self.velocities is None else self.velocities[i],
            covariances=None if self.covariances is None else self.covariances[i],
            name=self.name,
        )

    def interpolate(self, t_ns: ArrayLike) -> Trajectory:
        """This trajectory at stamps ``t_ns`` (M,) inside its span: positions, velocities and
        covariances linearly, orientations by slerp."""
        t = np.asarray(t_ns, dtype=np.int64)
        if len(self) < 2:
            raise MetricsError(f"{self.name or 'trajectory'}: need 2 poses to interpolate")
        if t.size and (t.min() < self.t_ns[0] or t.max() > self.t_ns[-1]):
            raise MetricsError(
                f"{self.name or 'trajectory'}: interpolation stamps leave its span "
                f"[{self.t_ns[0]}, {self.t_ns[-1]}] ns"
            )
        hi = np.clip(np.searchsorted(self.t_ns, t, side="left"), 1, len(self) - 1)
        lo = hi - 1
        s = (t - self.t_ns[lo]).astype(np.float64) / (self.t_ns[hi] - self.t_ns[lo])

        def lerp(a: F64 | None) -> F64 | None:
            if a is None:
                return None
            w = s.reshape(-1, *([1] * (a.ndim - 1)))
            return (1.0 - w) * a[lo] + w * a[hi]  # exact at both ends

        return Trajectory._trusted(
            t_ns=t,
            positions=lerp(self.positions),
            quats=quat_slerp(self.quats[lo], self.quats[hi], s),
            velocities=lerp(self.velocities),
            covariances=lerp(self.covariances),
            name=self.name,
        )

    def transformed(self, R: ArrayLike, t: ArrayLike, scale: float = 1.0) -> Trajectory:
        """Left-apply the similarity x -> scale·R·x + t: p' = sRp + t, R_wb' = R R_wb, v' = sRv.

        Covariances follow the error map: δp' = sRδp, δθ' = Rδθ.
        """
        R = np.asarray(R, dtype=np.float64)
        t = np.asarray(t, dtype=np.float64)
        sR = scale * R
        vel = None if self.velocities is None else self.velocities @ sR.T
        cov = None
        if self.covariances is not None:
            M = sR if self.covariances.shape[1] == 3 else np.block([[sR, 0 * R], [0 * R, R]])
            cov = M @ self.covariances @ M.T
        return Trajectory._trusted(
            t_ns=self.t_ns,
            positions=self.positions @ sR.T + t,
            quats=quat_multiply(rot_to_quat(R), self.quats),
            velocities=vel,
            covariances=cov,
            name=self.name,
        )

    def with_name(self, name: str) -> Trajectory:
        """The same poses under another label."""
        return Trajectory._trusted(
            t_ns=self.t_ns,
            positions=self.positions,
            quats=self.quats,
            velocities=self.velocities,
            covariances=self.covariances,
            name=name,
        )


def _anchor_pose(rec: Recording, t0_ns: int, anchor: ArrayLike | str | None) -> F64:
    """T_anchor (4, 4) for :meth:`Trajectory.from_camera`."""
    if anchor is None:
        anchor = "groundtruth" if rec.groundtruth is not None else "identity"
    if isinstance(anchor, str):
        if anchor == "identity":
            return np.eye(4)
        if anchor != "groundtruth":
            raise MetricsError(
                f"anchor must be 'groundtruth', 'identity' or a (4, 4) pose, got {anchor!r}"
            )
        gt = rec.groundtruth
        if gt is None:
            raise MetricsError("anchor='groundtruth' but the recording has no groundtruth stream")
        if not gt.t_ns[0] <= t0_ns <= gt.t_ns[-1]:
            raise MetricsError(
                f"the first camera stamp {t0_ns} ns lies outside the ground truth's span "
                f"[{gt.t_ns[0]}, {gt.t_ns[-1]}] ns; pass an explicit anchor pose"
            )
        g = Trajectory.from_groundtruth(rec)
        g0 = g.interpolate(np.array([t0_ns])) if len(g) > 1 else g
        return g0.matrices()[0]
    T = np.asarray(anchor, dtype=np.float64)
    if T.shape != (4, 4):
        raise MetricsError(f"anchor must be a (4, 4) transform, got shape {T.shape}")
    return T
