"""The one place keyframe k's X(k), V(k), B(k) are written into a ``gtsam.Values``.

X(k): Pose3 base in world; V(k): (3,) world velocity, m/s; B(k): imuBias.ConstantBias
([acc m/s², gyro rad/s], base frame).
"""

from __future__ import annotations

from typing import Protocol

import gtsam
import numpy as np
from gtsam.symbol_shorthand import B, V, X
from numpy.typing import NDArray


class _Estimator(Protocol):
    """iSAM2 or the incremental fixed-lag smoother (both answer per-key estimates; the
    method names are GTSAM's)."""

    def calculateEstimatePose3(self, key: int) -> gtsam.Pose3: ...
    def calculateEstimateVector(self, key: int) -> NDArray[np.float64]: ...
    def calculateEstimateConstantBias(self, key: int) -> gtsam.imuBias.ConstantBias: ...


def insert_state(
    dst: gtsam.Values,
    k: int,
    pose: gtsam.Pose3,
    velocity: NDArray[np.float64],
    bias: gtsam.imuBias.ConstantBias,
) -> gtsam.Values:
    """Insert keyframe k's pose, velocity (3,) m/s and bias into ``dst``; returns ``dst``."""
    dst.insert(X(k), pose)
    dst.insert(V(k), velocity)
    dst.insert(B(k), bias)
    return dst


def copy_state(dst: gtsam.Values, src: gtsam.Values, k: int) -> gtsam.Values:
    """Copy keyframe k's state from ``src`` into ``dst``."""
    return insert_state(dst, k, src.atPose3(X(k)), src.atVector(V(k)), src.atConstantBias(B(k)))


def estimated_state(solver: _Estimator, k: int, dst: gtsam.Values | None = None) -> gtsam.Values:
    """Keyframe k's current estimate in ``solver``, inserted into ``dst`` (default: new Values)."""
    return insert_state(
        gtsam.Values() if dst is None else dst,
        k,
        solver.calculateEstimatePose3(X(k)),
        solver.calculateEstimateVector(V(k)),
        solver.calculateEstimateConstantBias(B(k)),
    )
