"""Aligning an estimate to a reference: none, se3 / sim3 (Umeyama), posyaw (4-DoF), origin.

Every method finds a similarity S(x) = s·R·x + t that maps the estimate's world frame onto the
reference's; :meth:`Alignment.apply` left-applies it to a whole trajectory (positions,
orientations, velocities and covariances), as evo's ``align`` / ``align_origin`` do.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import quat_to_rot
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.trajectory import Trajectory

F64 = NDArray[np.float64]
AlignMethod = Literal["none", "se3", "sim3", "posyaw", "origin"]
ALIGN_METHODS: tuple[str, ...] = ("none", "se3", "sim3", "posyaw", "origin")

# Relative size of the second singular value (or of the horizontal spread for posyaw) below
# which the points are treated as collinear (or as stacked vertically).
_DEGENERATE_REL = 1e-10


@dataclass(frozen=True)
class Alignment:
    """The similarity x -> scale·R·x + t found by :func:`compute_alignment`.

    rotation: (3, 3). translation: (3,) m. scale: dimensionless (1 unless sim3). method: its name.
    n_used: how many leading pose pairs it was estimated from.
    """

    rotation: F64
    translation: F64
    scale: float
    method: str
    n_used: int

    @property
    def matrix(self) -> F64:
        """(4, 4) Sim(3) matrix [[sR, t], [0, 1]]."""
        T = np.eye(4)
        T[:3, :3] = self.scale * self.rotation
        T[:3, 3] = self.translation
        return T

    @property
    def yaw(self) -> float:
        """Heading of the rotation about world z, rad (meaningful for posyaw)."""
        return float(np.arctan2(self.rotation[1, 0], self.rotation[0, 0]))

    def apply(self, traj: Trajectory) -> Trajectory:
        """The trajectory mapped into the reference frame."""
        if self.method == "none":
            return traj
        return traj.transformed(self.rotation, self.translation, self.scale)


def umeyama(x: F64, y: F64, with_scale: bool) -> tuple[F64, F64, float]:
    """Least-squares (R, t, c) with y ≈ c·R·x + t (Umeyama 1991), points x, y (N, 3).

    Raises MetricsError when the points are collinear or coincide (rotation not determined).
    """
    n = x.shape[0]
    mx, my = x.mean(axis=0), y.mean(axis=0)
    xc, yc = x - mx, y - my
    sigma_x = float(np.sum(xc * xc)) / n
    cov = yc.T @ xc / n
    u, d, vt = np.linalg.svd(cov)
    if d[0] <= 0.0 or d[1] <= _DEGENERATE_REL * d[0]:
        raise MetricsError(
            f"{'sim3' if with_scale else 'se3'} alignment is degenerate: the {n} associated "
            "positions are collinear or coincide, so the rotation about that line is undetermined"
        )
    S = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0.0:
        S[2, 2] = -1.0  # keep a proper rotation (det +1)
    R = u @ S @ vt
    c = float(np.sum(d * np.diag(S))) / sigma_x if with_scale else 1.0
    return R, my - c * (R @ mx), c


def posyaw(x: F64, y: F64) -> tuple[F64, F64]:
    """Yaw-only rotation R_z(ψ) and translation t minimizing Σ‖R_z x + t − y‖², x, y (N, 3).

    Closed form: with centred points, ψ = atan2(Σ(x_x y_y − x_y y_x), Σ(x_x y_x + x_y y_y)).
    """
    mx, my = x.mean(axis=0), y.mean(axis=0)
    xc, yc = x - mx, y - my
    a = float(np.sum(xc[:, 0] * yc[:, 0] + xc[:, 1] * yc[:, 1]))
    b = float(np.sum(xc[:, 0] * yc[:, 1] - xc[:, 1] * yc[:, 0]))
    spread = float(np.sqrt(np.sum(xc[:, :2] ** 2) * np.sum(yc[:, :2] ** 2)))
    if spread == 0.0 or np.hypot(a, b) <= _DEGENERATE_REL * spread:
        raise MetricsError(
            "posyaw alignment is degenerate: the associated positions have no horizontal "
            "spread, so the yaw is undetermined"
        )
    psi = np.arctan2(b, a)
    c, s = np.cos(psi), np.sin(psi)
    R = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    return R, my - R @ mx


def compute_alignment(
    ref: Trajectory, est: Trajectory, method: str = "se3", n: int | None = None
) -> Alignment:
    """Alignment of the associated estimate ``est`` onto ``ref`` (equal lengths M).

    method: none | se3 | sim3 | posyaw | origin. n: use only the first n pose pairs (all when
    None); origin always uses the first pair: S = T_ref[0] · T_est[0]⁻¹.
    """
    if method not in ALIGN_METHODS:
        raise MetricsError(f"unknown alignment {method!r}; choose one of {list(ALIGN_METHODS)}")
    if len(ref) != len(est):
        raise MetricsError(
            "alignment needs associated trajectories of equal length, "
            f"got {len(ref)} and {len(est)}"
        )
    m = len(est) if n is None else int(n)
    if method in ("se3", "sim3", "posyaw") and not 3 <= m <= len(est):
        raise MetricsError(
            f"{method} alignment on the first {m} poses needs 3 <= n <= {len(est)} "
            "(the associated pose count)"
        )
    if method == "none":
        return Alignment(np.eye(3), np.zeros(3), 1.0, method, 0)
    if method == "origin":
        R_r, R_e = quat_to_rot(ref.quats[0]), quat_to_rot(est.quats[0])
        R = R_r @ R_e.T
        return Alignment(R, ref.positions[0] - R @ est.positions[0], 1.0, method, 1)
    x, y = est.positions[:m], ref.positions[:m]
    if method == "posyaw":
        R, t = posyaw(x, y)
        return Alignment(R, t, 1.0, method, m)
    R, t, c = umeyama(x, y, with_scale=method == "sim3")
    if c <= 0.0:
        raise MetricsError("sim3 alignment found a non-positive scale; the estimate has no extent")
    return Alignment(R, t, c, method, m)
