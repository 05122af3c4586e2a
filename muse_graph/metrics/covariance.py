"""Converting GTSAM Pose3 covariances to the Trajectory convention.

GTSAM orders a Pose3 tangent vector ξ = [ω; v] (rotation, then translation) in the body frame:
T_true = T_est · Exp(ξ) (its retract agrees to first order). To first order that is
R_true = R Exp(ω) = Exp(R ω) R and p_true = p + R v, so the Trajectory's world-frame error
e = [δp; δθ] = J ξ with J = [[0, R], [R, 0]], and Σ_e = J Σ_ξ Jᵀ.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike, NDArray

from muse_graph.geometry import quat_to_rot
from muse_graph.metrics.errors import MetricsError

F64 = NDArray[np.float64]


def covariance_from_gtsam_pose(quats: ArrayLike, cov_gtsam: ArrayLike) -> F64:
    """World [δp, δθ] covariances (N, 6, 6) from GTSAM [rot, trans] body-frame ones (N, 6, 6).

    quats: (N, 4) wxyz R_wb of the poses the covariances belong to.
    """
    R = quat_to_rot(np.asarray(quats, dtype=np.float64).reshape(-1, 4))
    C = np.asarray(cov_gtsam, dtype=np.float64).reshape(-1, 6, 6)
    if C.shape[0] != R.shape[0]:
        raise MetricsError(f"{R.shape[0]} poses but {C.shape[0]} covariances")
    J = np.zeros((R.shape[0], 6, 6))
    J[:, :3, 3:] = R
    J[:, 3:, :3] = R
    return J @ C @ np.swapaxes(J, 1, 2)
