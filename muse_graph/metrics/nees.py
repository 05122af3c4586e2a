"""Normalized estimation error squared (NEES) against the estimate's own covariances.

NEES_k = e_kᵀ Σ_k⁻¹ e_k with the world-frame error e_k = [p_ref − p_est; Log(R_ref R_estᵀ)]
(position only: the first three). For a consistent estimator each NEES_k ~ χ²(d), d = 3 or 6,
and the mean of M independent ones lies in [χ²_{Md}(α/2), χ²_{Md}(1 − α/2)] / M with
probability 1 − α. Consecutive filter errors are correlated, so the mean bounds are optimistic
for densely sampled trajectories; the per-sample fraction inside [χ²_d(α/2), χ²_d(1 − α/2)]
does not depend on independence.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import quat_conjugate, quat_multiply, quat_to_rotvec
from muse_graph.metrics.alignment import compute_alignment
from muse_graph.metrics.association import Method, associate
from muse_graph.metrics.chi2 import chi2_ppf
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.trajectory import Trajectory

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class NeesResult:
    """values: (M,) NEES per associated pose. dim: 3 (position) or 6 (pose).

    mean_bounds / sample_bounds: two-sided chi-square bounds at ``confidence`` for the mean of
    M values and for one value. fraction_inside: share of values within sample_bounds.
    """

    values: F64
    dim: int
    confidence: float
    mean_bounds: tuple[float, float]
    sample_bounds: tuple[float, float]

    @property
    def mean(self) -> float:
        """Mean NEES (ideally ``dim``)."""
        return float(np.mean(self.values))

    @property
    def fraction_inside(self) -> float:
        """Share of NEES values inside the per-sample bounds (ideally ``confidence``)."""
        lo, hi = self.sample_bounds
        return float(np.mean((self.values >= lo) & (self.values <= hi)))

    @property
    def consistent(self) -> bool:
        """Whether the mean NEES lies inside its chi-square bounds."""
        return self.mean_bounds[0] <= self.mean <= self.mean_bounds[1]


def chi2_bounds(dim: int, n: int = 1, confidence: float = 0.95) -> tuple[float, float]:
    """Two-sided bounds for the mean of n independent χ²(dim) values at ``confidence``."""
    if not 0.0 < confidence < 1.0:
        raise MetricsError(f"confidence must be in (0, 1), got {confidence}")
    alpha = 1.0 - confidence
    k = dim * n
    return chi2_ppf(0.5 * alpha, k) / n, chi2_ppf(1.0 - 0.5 * alpha, k) / n


def nees_values(errors: F64, covariances: F64) -> F64:
    """eᵀ Σ⁻¹ e per row for errors (M, d) and covariances (M, d, d)."""
    try:
        sol = np.linalg.solve(covariances, errors[..., None])[..., 0]
    except np.linalg.LinAlgError:
        raise MetricsError("a covariance is singular; NEES needs positive-definite ones") from None
    return np.einsum("nd,nd->n", errors, sol)


def pose_errors_world(ref: Trajectory, est: Trajectory) -> F64:
    """World-frame errors (M, 6) [p_ref − p_est; Log(R_ref R_estᵀ)], m and rad."""
    dtheta = quat_to_rotvec(quat_multiply(ref.quats, quat_conjugate(est.quats)))
    return np.concatenate([ref.positions - est.positions, dtheta], axis=1)


def nees(
    ref: Trajectory,
    est: Trajectory,
    kind: Literal["position", "pose"] = "position",
    *,
    align: str = "none",
    n_align: int | None = None,
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
    confidence: float = 0.95,
) -> NeesResult:
    """NEES of ``est`` (which must carry covariances) against ``ref``.

    kind ``"position"`` uses the δp block (est covariances (N, 3, 3) or (N, 6, 6)); ``"pose"``
    needs (N, 6, 6). An alignment also rotates the covariances (see Trajectory.transformed).
    """
    if est.covariances is None:
        raise MetricsError(f"estimate{' ' + est.name if est.name else ''} has no covariances")
    if kind not in ("position", "pose"):
        raise MetricsError(f"NEES kind must be 'position' or 'pose', got {kind!r}")
    if kind == "pose" and est.covariances.shape[1] != 6:
        raise MetricsError("pose NEES needs (N, 6, 6) covariances; the estimate has (N, 3, 3)")
    r, e = associate(ref, est, max_diff=max_diff, offset=offset, method=method)
    e = compute_alignment(r, e, align, n_align).apply(e)
    assert e.covariances is not None
    err = pose_errors_world(r, e)
    dim = 3 if kind == "position" else 6
    vals = nees_values(err[:, :dim], e.covariances[:, :dim, :dim])
    return NeesResult(
        values=vals,
        dim=dim,
        confidence=confidence,
        mean_bounds=chi2_bounds(dim, vals.size, confidence),
        sample_bounds=chi2_bounds(dim, 1, confidence),
    )
