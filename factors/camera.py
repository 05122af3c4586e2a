"""Camera (tracking-camera VIO) factors on base poses through the extrinsic ``T_b_c``.

Frames: ``o`` the camera's odometry frame, ``c`` the camera, ``b`` the base, ``w`` the world.
Transforms are (4, 4) homogeneous matrices; ``T_b_c`` is the camera expressed in the base.
Pose covariances use GTSAM's order and frame: tangent [rotation (rad), translation (m)] of the
right perturbation T·Exp(ξ), i.e. expressed in the child (body or camera) frame.

- Between mode (drifting VIO): the camera's relative motion Z_c = T_oc,i⁻¹ T_oc,j
  becomes the base relative motion Z_b = T_b_c Z_c T_b_c⁻¹, used by a ``BetweenFactorPose3``
  whose error is e = Log(Z_b⁻¹ X_i⁻¹ X_j) (6,) in the base frame at j.
- Absolute mode (anchored VIO): the camera pose T_oc and the anchor T_wo give the base pose
  Z = T_wo T_oc T_b_c⁻¹, used by a ``PriorFactorPose3`` with error e = Log(Z⁻¹ X) (6,).
- Anchor mode (drifting VIO with white pose noise): the anchor T_wo is a variable O that
  drifts slowly; the camera pose gives Z = T_oc T_b_c⁻¹ = O⁻¹ X, used by a
  ``BetweenFactorPose3(O, X)`` with error e = Log(Z⁻¹ O⁻¹ X) (6,) in the base frame.

In both, a camera-frame error e_c maps to the base frame as e_b = Ad(T_b_c) e_c, so the
covariance becomes Σ_b = Ad Σ_c Adᵀ (:func:`camera_to_base_covariance`).
"""

from __future__ import annotations

import gtsam
import numpy as np
from numpy.typing import ArrayLike, NDArray

from factors.noise import Kernel, gaussian_noise, with_kernel

F64 = NDArray[np.float64]


def _pose(T: ArrayLike) -> gtsam.Pose3:
    return gtsam.Pose3(np.asarray(T, dtype=float).reshape(4, 4))


def adjoint(T: ArrayLike) -> F64:
    """Adjoint (6, 6) of a transform T (4, 4) in GTSAM's [rotation, translation] order:
    Ad = [[R, 0], [S(t) R, R]], so that T Exp(ξ) T⁻¹ = Exp(Ad ξ)."""
    M = np.asarray(T, dtype=float)
    R, t = M[:3, :3], M[:3, 3]
    S = np.array([[0.0, -t[2], t[1]], [t[2], 0.0, -t[0]], [-t[1], t[0], 0.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = R
    out[3:, 3:] = R
    out[3:, :3] = S @ R
    return out


def camera_to_base_covariance(cov_c: ArrayLike, T_b_c: ArrayLike) -> F64:
    """Pose-error covariance (6, 6) [rot, trans] in the camera frame -> the same error in the
    base frame: Ad(T_b_c) Σ_c Ad(T_b_c)ᵀ."""
    A = adjoint(T_b_c)
    return np.asarray(A @ np.asarray(cov_c, dtype=float) @ A.T)


def _base_noise(
    cov_c: ArrayLike, Tbc: NDArray[np.float64], kernel: Kernel, k: float
) -> gtsam.noiseModel.Base:
    """The camera-frame covariance (6, 6) [rot, trans] moved to the base, as a noise model with
    the optional robust kernel."""
    return with_kernel(gaussian_noise(camera_to_base_covariance(cov_c, Tbc)), kernel, k)


def camera_between_factor(
    key_i: int,
    key_j: int,
    T_oc_i: ArrayLike,
    T_oc_j: ArrayLike,
    T_b_c: ArrayLike,
    cov_c: ArrayLike,
    kernel: Kernel = "none",
    k: float = 1.345,
) -> gtsam.BetweenFactorPose3:
    """Relative-pose factor between base poses X_i, X_j (Pose3, base in world) from the camera
    poses T_oc_i, T_oc_j (4, 4) in the odometry frame. ``cov_c`` (6, 6) is the covariance of the
    camera's relative motion in its own frame, [rad², m²] order [rot, trans]."""
    Z_c = np.linalg.inv(np.asarray(T_oc_i, dtype=float)) @ np.asarray(T_oc_j, dtype=float)
    Tbc = np.asarray(T_b_c, dtype=float)
    Z_b = Tbc @ Z_c @ np.linalg.inv(Tbc)
    noise = _base_noise(cov_c, Tbc, kernel, k)
    return gtsam.BetweenFactorPose3(key_i, key_j, _pose(Z_b), noise)


def camera_absolute_factor(
    key: int,
    T_w_o: ArrayLike,
    T_oc: ArrayLike,
    T_b_c: ArrayLike,
    cov_c: ArrayLike,
    kernel: Kernel = "none",
    k: float = 1.345,
) -> gtsam.PriorFactorPose3:
    """Absolute-pose factor on X (Pose3, base in world) from the camera pose T_oc (4, 4) in the
    odometry frame anchored in the world by T_w_o (4, 4). ``cov_c`` (6, 6) is the camera pose
    covariance in its own frame, order [rot, trans]."""
    Tbc = np.asarray(T_b_c, dtype=float)
    Z = np.asarray(T_w_o, dtype=float) @ np.asarray(T_oc, dtype=float) @ np.linalg.inv(Tbc)
    noise = _base_noise(cov_c, Tbc, kernel, k)
    return gtsam.PriorFactorPose3(key, _pose(Z), noise)


def camera_anchor_factor(
    anchor_key: int,
    pose_key: int,
    T_oc: ArrayLike,
    T_b_c: ArrayLike,
    cov_c: ArrayLike,
    kernel: Kernel = "none",
    k: float = 1.345,
) -> gtsam.BetweenFactorPose3:
    """Camera-pose factor between a drifting anchor O (Pose3, the odometry frame ``o`` in the
    world) and X (Pose3, base in world): the camera pose T_oc (4, 4) measures O⁻¹ X =
    T_oc T_b_c⁻¹. ``cov_c`` (6, 6) is the camera pose covariance in its own frame, order
    [rot, trans]; with O fixed this is :func:`camera_absolute_factor` with T_w_o = O."""
    Tbc = np.asarray(T_b_c, dtype=float)
    Z = np.asarray(T_oc, dtype=float) @ np.linalg.inv(Tbc)
    noise = _base_noise(cov_c, Tbc, kernel, k)
    return gtsam.BetweenFactorPose3(anchor_key, pose_key, _pose(Z), noise)
