"""Relative rotations and their angles straight from quaternions (cheap to vectorize)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import quat_conjugate, quat_multiply

F64 = NDArray[np.float64]


def relative_quat(q_a: F64, q_b: F64) -> F64:
    """q_a⁻¹ ⊗ q_b for unit wxyz quaternions (..., 4): the rotation R_aᵀ R_b."""
    return quat_multiply(quat_conjugate(q_a), q_b)


def quat_angle(q: F64) -> F64:
    """Rotation angle in [0, π] rad of unit quaternions (..., 4): the rotation vector's norm.

    2·atan2(‖v‖, |w|) is accurate at every angle, unlike arccos of the trace near 0.
    """
    return 2.0 * np.arctan2(np.linalg.norm(q[..., 1:], axis=-1), np.abs(q[..., 0]))


def quat_rotate(q: F64, v: F64) -> F64:
    """R(q) v for unit wxyz quaternions q (..., 4) and vectors v (..., 3)."""
    w = q[..., :1]
    u = q[..., 1:]
    uv = np.cross(u, v)
    return v + 2.0 * (w * uv + np.cross(u, uv))
