"""Effective sample count of correlated leg-velocity samples (backend.leg.correlation_time_s)."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.backend.measurements import correlation_gain


def _exact_gain(m: int, rho: float) -> float:
    """m² Var(mean)/(m σ²) for AR(1) errors: (1/m) [m + 2 Σ_{k<m} (m − k) ρ^k]."""
    k = np.arange(1, m)
    return float((m + 2 * np.sum((m - k) * rho**k)) / m)


@pytest.mark.parametrize(("m", "tau_over_dt"), [(1000, 5.0), (2000, 20.0), (500, 0.5)])
def test_gain_matches_the_ar1_variance_of_the_mean(m: int, tau_over_dt: float) -> None:
    dt = 0.004
    rho = np.exp(-1.0 / tau_over_dt)
    got = correlation_gain(m, dt, tau_over_dt * dt)
    assert got == pytest.approx(_exact_gain(m, rho), rel=0.03), "AR(1) variance of the mean"


def test_white_and_fully_correlated_limits() -> None:
    assert correlation_gain(25, 0.004, 0.0) == 1.0, "τ = 0: white samples, no inflation"
    # τ ≫ window: all 25 samples share one error, the mean is worth a single sample.
    assert correlation_gain(25, 0.004, 100.0) == 25.0, "capped at m"


def test_monte_carlo_variance_of_the_mean() -> None:
    """Simulated AR(1) sequences of 25 samples at 250 Hz with τ = 20 ms: the sample variance of
    their means over 20000 draws, against σ²/m times the gain (within the cap's range)."""
    rng = np.random.default_rng(0)
    m, dt, tau = 25, 0.004, 0.02
    rho = np.exp(-dt / tau)
    x = np.empty((20000, m))
    x[:, 0] = rng.normal(size=20000)
    for i in range(1, m):
        x[:, i] = rho * x[:, i - 1] + np.sqrt(1 - rho**2) * rng.normal(size=20000)
    var_mean = x.mean(axis=1).var()
    predicted = correlation_gain(m, dt, tau) / m
    exact = _exact_gain(m, rho) / m
    assert var_mean == pytest.approx(exact, rel=0.05), "simulation vs exact AR(1) formula"
    # The asymptotic gain overstates a short window's variance (end effects), never understates.
    assert exact <= predicted <= 1.5 * exact, f"gain {predicted:.4f} vs exact {exact:.4f}"
