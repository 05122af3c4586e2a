"""Noise models for the custom and camera factors: Gaussian from a covariance, slip inflation,
optional robust kernels (Huber or Cauchy)."""

from __future__ import annotations

from typing import Literal

import gtsam
import numpy as np
from numpy.typing import ArrayLike

Kernel = Literal["none", "huber", "cauchy"]
KERNELS: tuple[str, ...] = ("none", "huber", "cauchy")


def gaussian_noise(cov: ArrayLike) -> gtsam.noiseModel.Base:
    """Gaussian noise model of a symmetric positive-definite covariance (n, n), in the factor's
    error units squared. The covariance is symmetrised first; a non-PD input raises ValueError."""
    c = np.asarray(cov, dtype=float)
    c = 0.5 * (c + c.T)
    if not np.all(np.isfinite(c)) or np.linalg.eigvalsh(c).min() <= 0.0:
        raise ValueError(f"noise covariance must be finite and positive definite, got\n{c}")
    return gtsam.noiseModel.Gaussian.Covariance(c)


def with_kernel(
    noise: gtsam.noiseModel.Base, kernel: Kernel = "none", k: float = 1.345
) -> gtsam.noiseModel.Base:
    """Wrap a noise model in a robust kernel. ``k`` is the kernel width in units of the whitened
    error (sigmas): Huber is quadratic below k and linear above, Cauchy down-weights by
    1/(1 + (e/k)²)."""
    if kernel == "none":
        return noise
    est: gtsam.noiseModel.mEstimator.Base
    if kernel == "huber":
        est = gtsam.noiseModel.mEstimator.Huber.Create(k)
    elif kernel == "cauchy":
        est = gtsam.noiseModel.mEstimator.Cauchy.Create(k)
    else:
        raise ValueError(f"unknown robust kernel {kernel!r}; known: {', '.join(KERNELS)}")
    return gtsam.noiseModel.Robust.Create(est, noise)


def leg_velocity_noise(
    cov_b: ArrayLike,
    *,
    slipping: bool = False,
    slip_gain: float = 1.0,
    min_sigma: float = 0.0,
    kernel: Kernel = "none",
    k: float = 1.345,
) -> gtsam.noiseModel.Base:
    """Noise of a leg-velocity factor from the base-frame velocity covariance ``cov_b`` (3, 3),
    (m/s)².

    When ``slipping`` the covariance is scaled by ``slip_gain`` (docs/frontend.md §4.4; pass 1 when
    ``cov_b`` already carries the front end's slip inflation). ``min_sigma`` (m/s) is added as
    an isotropic floor, min_sigma² I, for model errors the encoder noise does not cover.
    """
    c = np.asarray(cov_b, dtype=float).reshape(3, 3)
    if slipping:
        c = c * float(slip_gain)
    c = c + (float(min_sigma) ** 2) * np.eye(3)
    return with_kernel(gaussian_noise(c), kernel, k)
