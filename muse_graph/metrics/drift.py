"""Final drift in % of distance travelled, and velocity error in the world frame."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from muse_graph.metrics.alignment import compute_alignment
from muse_graph.metrics.association import Method, associate
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.trajectory import Trajectory

F64 = NDArray[np.float64]

MIN_PATH_M = 1e-3  # below this travelled distance a drift percentage means nothing


def final_drift_pct(
    ref: Trajectory,
    est: Trajectory,
    *,
    align: str = "origin",
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
) -> float:
    """100 · ‖p_est − p_ref‖ at the last associated pose / the reference's path length there.

    The default ``origin`` alignment puts both at the same first pose, so the number is the
    drift accumulated over the run. Raises MetricsError when the reference travels < 1 mm.
    """
    r, e = associate(ref, est, max_diff=max_diff, offset=offset, method=method)
    e = compute_alignment(r, e, align).apply(e)
    dist = r.path_length
    if dist < MIN_PATH_M:
        raise MetricsError(
            f"the reference travels only {dist:.3g} m; drift in % of distance is undefined"
        )
    return 100.0 * float(np.linalg.norm(e.positions[-1] - r.positions[-1])) / dist


def velocity_errors(
    ref: Trajectory,
    est: Trajectory,
    *,
    align: str = "none",
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
) -> F64:
    """‖v_est − v_ref‖ (M,) m/s per associated pose, world frame.

    An alignment (estimated from positions) rotates (and for sim3 scales) the estimate's
    velocities too. Both trajectories must carry velocities.
    """
    for t, what in ((ref, "reference"), (est, "estimate")):
        if t.velocities is None:
            raise MetricsError(f"{what}{' ' + t.name if t.name else ''} has no velocities")
    r, e = associate(ref, est, max_diff=max_diff, offset=offset, method=method)
    e = compute_alignment(r, e, align).apply(e)
    assert r.velocities is not None and e.velocities is not None
    return np.linalg.norm(e.velocities - r.velocities, axis=1)


def velocity_rmse(
    ref: Trajectory,
    est: Trajectory,
    *,
    align: str = "none",
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
) -> float:
    """Root mean square of :func:`velocity_errors`, m/s (same options)."""
    v = velocity_errors(ref, est, align=align, max_diff=max_diff, offset=offset, method=method)
    return math.sqrt(float(np.mean(v * v)))
