"""Noise models: slip inflation, variance floor, robust kernels' loss shapes."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from gtsam.symbol_shorthand import V, X

from factors import gaussian_noise, leg_velocity_factor, leg_velocity_noise


def _cost(noise: gtsam.noiseModel.Base, e: np.ndarray) -> float:
    """Factor cost of a leg-velocity error e (3,) at identity pose and v = e."""
    f = leg_velocity_factor(X(0), V(0), np.zeros(3), noise)
    vals = gtsam.Values()
    vals.insert(X(0), gtsam.Pose3())
    vals.insert(V(0), e)
    return float(f.error(vals))


def test_slip_gain_scales_cost_inversely() -> None:
    cov = np.diag([0.01, 0.02, 0.03]) ** 2
    e = np.array([0.01, -0.02, 0.005])
    ok = _cost(leg_velocity_noise(cov), e)
    slip = _cost(leg_velocity_noise(cov, slipping=True, slip_gain=1e3), e)
    assert slip == pytest.approx(ok / 1e3, rel=1e-9), "slip inflation must divide cost by gain"
    same = _cost(leg_velocity_noise(cov, slipping=False, slip_gain=1e3), e)
    assert same == pytest.approx(ok, rel=1e-12), "gain applies only when slipping"


def test_min_sigma_floor_adds_isotropic_variance() -> None:
    cov = np.eye(3) * 0.03**2
    e = np.array([0.05, 0.0, 0.0])
    c = _cost(leg_velocity_noise(cov, min_sigma=0.04), e)
    assert c == pytest.approx(0.5 * 0.05**2 / (0.03**2 + 0.04**2), rel=1e-9), "floor adds σ²I"


def test_huber_is_linear_beyond_threshold() -> None:
    sigma, k = 0.1, 1.345
    noise = leg_velocity_noise(np.eye(3) * sigma**2, kernel="huber", k=k)
    for r in (0.5, 3.0, 10.0):  # whitened residuals
        e = np.array([r * sigma, 0.0, 0.0])
        expected = 0.5 * r * r if r <= k else k * r - 0.5 * k * k
        assert _cost(noise, e) == pytest.approx(expected, rel=1e-9), f"Huber loss at r={r}"


def test_cauchy_grows_logarithmically() -> None:
    sigma, k = 0.1, 2.0
    noise = leg_velocity_noise(np.eye(3) * sigma**2, kernel="cauchy", k=k)
    for r in (0.5, 5.0, 50.0):
        e = np.array([0.0, r * sigma, 0.0])
        expected = 0.5 * k * k * np.log1p((r / k) ** 2)
        assert _cost(noise, e) == pytest.approx(expected, rel=1e-9), f"Cauchy loss at r={r}"


def test_non_positive_definite_covariance_is_rejected() -> None:
    with pytest.raises(ValueError, match="positive definite"):
        gaussian_noise(np.diag([1.0, 0.0, 1.0]))
    with pytest.raises(ValueError, match="unknown robust kernel"):
        leg_velocity_noise(np.eye(3), kernel="tukey")  # type: ignore[arg-type]
