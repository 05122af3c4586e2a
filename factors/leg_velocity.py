"""Leg-odometry body-velocity factor on (Pose3 X, world velocity V).

Error (3,), m/s, base frame:  e = R_wbᵀ v_w − v̄_b
  R_wb: rotation of the pose X (base -> world); v_w: base velocity in the world frame (V);
  v̄_b: measured base velocity in the base frame (stance-leg average, docs/backend.md §6.3).

Jacobians in GTSAM's tangent conventions (Pose3 tangent is [rotation, translation] in the
body frame, X ⊕ ξ = X·Exp(ξ); a Vector3 retracts additively):
  ∂e/∂ξ = [S(R_wbᵀ v_w), 0₃ₓ₃]   (3, 6), because Exp(−θ)Rᵀv ≈ Rᵀv + S(Rᵀv) θ,
  ∂e/∂v = R_wbᵀ                  (3, 3).

With a leg-velocity bias b (Vector3, base frame, m/s; VILENS-style, a random walk between
keyframes: backend.leg.bias_sigma) the measurement is v̄_b = R_wbᵀ v_w + b + noise:
  e = R_wbᵀ v_w + b − v̄_b,   ∂e/∂b = I₃.
"""

from __future__ import annotations

from functools import partial

import gtsam
import numpy as np
from numpy.typing import ArrayLike, NDArray

F64 = NDArray[np.float64]


def leg_velocity_error(
    pose: gtsam.Pose3, vel_w: ArrayLike, v_meas_b: ArrayLike, H: list[F64] | None = None
) -> F64:
    """e = R_wbᵀ v_w − v̄_b (3,) in m/s; fills ``H`` with [∂e/∂pose (3, 6), ∂e/∂v (3, 3)] if
    given (a list of length 2)."""
    Rt = pose.rotation().matrix().T
    v_b = Rt @ np.asarray(vel_w, dtype=float)
    if H is not None:
        # Built in place: this runs in Python at every linearization, so it is kept lean.
        J = np.zeros((3, 6))
        J[0, 1], J[0, 2] = -v_b[2], v_b[1]
        J[1, 0], J[1, 2] = v_b[2], -v_b[0]
        J[2, 0], J[2, 1] = -v_b[1], v_b[0]
        H[0] = J
        H[1] = Rt
    return v_b - np.asarray(v_meas_b)


def leg_velocity_bias_error(
    pose: gtsam.Pose3,
    vel_w: ArrayLike,
    bias_b: ArrayLike,
    v_meas_b: ArrayLike,
    H: list[F64] | None = None,
) -> F64:
    """e = R_wbᵀ v_w + b − v̄_b (3,) in m/s with the leg-velocity bias ``bias_b`` (3,) m/s, base
    frame; fills ``H`` with [∂e/∂pose (3, 6), ∂e/∂v (3, 3), ∂e/∂b = I (3, 3)] if given (a list
    of length 3)."""
    e = leg_velocity_error(pose, vel_w, v_meas_b, H)
    if H is not None:
        H[2] = np.eye(3)
    return e + np.asarray(bias_b, dtype=float)


def _error(
    v_meas_b: F64, this: gtsam.CustomFactor, values: gtsam.Values, H: list[F64] | None
) -> F64:
    keys = this.keys()
    return leg_velocity_error(values.atPose3(keys[0]), values.atVector(keys[1]), v_meas_b, H)


def leg_velocity_factor(
    pose_key: int, vel_key: int, v_meas_b: ArrayLike, noise: gtsam.noiseModel.Base
) -> gtsam.CustomFactor:
    """A CustomFactor on (pose_key: Pose3 base in world, vel_key: world velocity (3,) m/s)
    measuring the base-frame velocity ``v_meas_b`` (3,) m/s with a 3-D ``noise`` model
    (see :func:`factors.noise.leg_velocity_noise`)."""
    v = np.array(v_meas_b, dtype=float).reshape(3)
    return gtsam.CustomFactor(noise, [pose_key, vel_key], partial(_error, v))


def _bias_error(
    v_meas_b: F64, this: gtsam.CustomFactor, values: gtsam.Values, H: list[F64] | None
) -> F64:
    keys = this.keys()
    return leg_velocity_bias_error(
        values.atPose3(keys[0]), values.atVector(keys[1]), values.atVector(keys[2]), v_meas_b, H
    )


def leg_velocity_bias_factor(
    pose_key: int, vel_key: int, bias_key: int, v_meas_b: ArrayLike, noise: gtsam.noiseModel.Base
) -> gtsam.CustomFactor:
    """:func:`leg_velocity_factor` with a third key, ``bias_key``: the leg-velocity bias (3,)
    m/s in the base frame, added to the predicted base velocity (the module docstring)."""
    v = np.array(v_meas_b, dtype=float).reshape(3)
    return gtsam.CustomFactor(noise, [pose_key, vel_key, bias_key], partial(_bias_error, v))
