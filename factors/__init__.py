"""Custom GTSAM factors of muse-graph: plain error functions plus factor builders.

- :mod:`factors.foothold`: stance-foot position in the base on (Pose3, world foothold Point3).
- :mod:`factors.leg_velocity`: base-frame leg-odometry velocity on (Pose3, world velocity),
  optionally with a leg-velocity bias (Vector3).
- :mod:`factors.camera`: camera relative-pose (between), absolute-pose and drifting-anchor
  factors through ``T_b_c``.
- :mod:`factors.noise`: slip-aware Gaussian noise models and optional robust kernels.
"""

from factors.camera import (
    adjoint,
    camera_absolute_factor,
    camera_anchor_factor,
    camera_between_factor,
    camera_to_base_covariance,
)
from factors.foothold import foothold_covariance, foothold_error, foothold_factor
from factors.leg_velocity import (
    leg_velocity_bias_error,
    leg_velocity_bias_factor,
    leg_velocity_error,
    leg_velocity_factor,
)
from factors.noise import KERNELS, gaussian_noise, leg_velocity_noise, with_kernel

__all__ = [
    "KERNELS",
    "adjoint",
    "camera_absolute_factor",
    "camera_anchor_factor",
    "camera_between_factor",
    "camera_to_base_covariance",
    "foothold_covariance",
    "foothold_error",
    "foothold_factor",
    "gaussian_noise",
    "leg_velocity_bias_error",
    "leg_velocity_bias_factor",
    "leg_velocity_error",
    "leg_velocity_factor",
    "leg_velocity_noise",
    "with_kernel",
]
