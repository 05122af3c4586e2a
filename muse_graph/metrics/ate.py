"""Absolute trajectory error, the same numbers as evo 1.38.1's APE.

Per associated pose k after alignment: translation ‖p_est,k − p_ref,k‖ (m), rotation angle
|Log(R_est,kᵀ R_ref,k)| in degrees (from the rotation vector, as evo does), and the z-only
error |z_est,k − z_ref,k| (m) used on stairs.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.metrics.alignment import Alignment, compute_alignment
from muse_graph.metrics.association import Method, associate
from muse_graph.metrics.rotation import quat_angle, relative_quat
from muse_graph.metrics.stats import TransRotErrors, statistics
from muse_graph.metrics.trajectory import Trajectory

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]


@dataclass(frozen=True)
class AteResult(TransRotErrors):
    """Per-pose ATE errors (M,) over the M associated poses, and the alignment used.

    t_ns: (M,) the estimate's stamps. trans_m, rot_deg, z_m: errors. ref, est: the associated
    trajectories, the estimate already aligned.
    """

    t_ns: I64
    trans_m: F64
    rot_deg: F64
    z_m: F64
    alignment: Alignment
    ref: Trajectory
    est: Trajectory

    @property
    def z_stats(self) -> dict[str, float]:
        """Height (z-only) error statistics, m."""
        return statistics(self.z_m)

    def to_dict(self) -> dict[str, dict[str, float]]:
        """{"trans_m": stats, "rot_deg": stats, "z_m": stats}."""
        return {"trans_m": self.stats, "rot_deg": self.rot_stats, "z_m": self.z_stats}


def ate_from_associated(ref: Trajectory, est: Trajectory, alignment: Alignment) -> AteResult:
    """ATE of already associated trajectories (equal length), aligning ``est`` first."""
    est_a = alignment.apply(est)
    d = est_a.positions - ref.positions
    rot = np.rad2deg(quat_angle(relative_quat(est_a.quats, ref.quats)))
    return AteResult(
        t_ns=est_a.t_ns,
        trans_m=np.linalg.norm(d, axis=1),
        rot_deg=rot,
        z_m=np.abs(d[:, 2]),
        alignment=alignment,
        ref=ref,
        est=est_a,
    )


def ate(
    ref: Trajectory,
    est: Trajectory,
    align: str = "se3",
    *,
    n_align: int | None = None,
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
) -> AteResult:
    """Associate, align and compute the ATE of ``est`` against ``ref``.

    align: none | se3 | sim3 | posyaw | origin. n_align: align on the first n associated
    poses only. max_diff, offset (s) and method: see :func:`associate`. With the defaults this
    is ``evo_ape tum ref est -a`` (``--t_max_diff 0.01``).
    """
    r, e = associate(ref, est, max_diff=max_diff, offset=offset, method=method)
    return ate_from_associated(r, e, compute_alignment(r, e, align, n_align))
