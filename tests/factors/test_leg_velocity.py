"""Leg body-velocity factor: error definition, analytic vs numerical Jacobians, whitening."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from factor_samples import random_pose, random_spd
from gtsam.symbol_shorthand import L, V, X
from gtsam.utils.numerical_derivative import (
    numericalDerivative21,
    numericalDerivative22,
    numericalDerivative31,
    numericalDerivative32,
    numericalDerivative33,
)

from factors import (
    leg_velocity_bias_error,
    leg_velocity_bias_factor,
    leg_velocity_error,
    leg_velocity_factor,
    leg_velocity_noise,
)

SEEDS = range(25)


@pytest.mark.parametrize("seed", SEEDS)
def test_jacobians_match_numerical_derivative(seed: int) -> None:
    rng = np.random.default_rng(seed)
    pose = random_pose(rng)
    v_w = rng.normal(scale=1.5, size=3)
    v_meas = rng.normal(scale=1.0, size=3)
    H: list[np.ndarray] = [np.zeros(0), np.zeros(0)]
    leg_velocity_error(pose, v_w, v_meas, H)

    def h(p: gtsam.Pose3, v: np.ndarray) -> np.ndarray:
        return leg_velocity_error(p, v, v_meas)

    num_pose = numericalDerivative21(h, pose, v_w, 1e-5)
    num_vel = numericalDerivative22(h, pose, v_w, 1e-5)
    assert H[0].shape == (3, 6) and H[1].shape == (3, 3), "Jacobian shapes must be (3,6),(3,3)"
    np.testing.assert_allclose(H[0], num_pose, atol=1e-6, err_msg="d e / d pose is wrong")
    np.testing.assert_allclose(H[1], num_vel, atol=1e-6, err_msg="d e / d velocity is wrong")


@pytest.mark.parametrize("seed", range(5))
def test_linearized_custom_factor_matches_numerical(seed: int) -> None:
    """The CustomFactor, as GTSAM linearizes it (unit noise: A = H, b = -e), agrees with the
    numerical derivative of the error definition e = Rᵀv - v̄."""
    rng = np.random.default_rng(100 + seed)
    pose = random_pose(rng)
    v_w = rng.normal(size=3)
    v_meas = rng.normal(size=3)
    f = leg_velocity_factor(X(1), V(1), v_meas, gtsam.noiseModel.Unit.Create(3))
    vals = gtsam.Values()
    vals.insert(X(1), pose)
    vals.insert(V(1), v_w)
    A, b = f.linearize(vals).jacobian()

    def h(p: gtsam.Pose3, v: np.ndarray) -> np.ndarray:
        return p.rotation().matrix().T @ v - v_meas

    expected = np.hstack(
        [numericalDerivative21(h, pose, v_w, 1e-5), numericalDerivative22(h, pose, v_w, 1e-5)]
    )
    np.testing.assert_allclose(A, expected, atol=1e-6, err_msg="linearized factor Jacobian")
    np.testing.assert_allclose(-b, h(pose, v_w), atol=1e-12, err_msg="linearized factor error")


def test_zero_error_for_consistent_velocity() -> None:
    """A base moving at v_b in its own frame has world velocity R v_b: the error vanishes."""
    rng = np.random.default_rng(7)
    pose = random_pose(rng)
    v_b = np.array([0.5, -0.1, 0.02])
    e = leg_velocity_error(pose, pose.rotation().matrix() @ v_b, v_b)
    np.testing.assert_allclose(e, 0.0, atol=1e-14, err_msg="consistent velocity must give e=0")


def test_whitened_error_is_mahalanobis_distance() -> None:
    """factor.error = ½ eᵀ Σ⁻¹ e for a full (non-diagonal) base-frame covariance."""
    rng = np.random.default_rng(3)
    pose = random_pose(rng)
    v_w = rng.normal(size=3)
    v_meas = rng.normal(size=3)
    cov = random_spd(rng, 3, 0.05)
    f = leg_velocity_factor(X(0), V(0), v_meas, leg_velocity_noise(cov))
    vals = gtsam.Values()
    vals.insert(X(0), pose)
    vals.insert(V(0), v_w)
    e = leg_velocity_error(pose, v_w, v_meas)
    assert f.error(vals) == pytest.approx(0.5 * e @ np.linalg.solve(cov, e), rel=1e-9), (
        "factor error must be half the squared Mahalanobis distance"
    )


@pytest.mark.parametrize("seed", range(10))
def test_bias_factor_jacobians_match_numerical_derivative(seed: int) -> None:
    """e = Rᵀv + b − v̄: the analytic Jacobians of the error definition and of the linearized
    CustomFactor (unit noise: A = H, b = −e) against numerical derivatives."""
    rng = np.random.default_rng(200 + seed)
    pose = random_pose(rng)
    v_w = rng.normal(scale=1.5, size=3)
    b = rng.normal(scale=0.05, size=3)
    v_meas = rng.normal(size=3)

    def h(p: gtsam.Pose3, v: np.ndarray, bb: np.ndarray) -> np.ndarray:
        return p.rotation().matrix().T @ v + bb - v_meas

    num = [d(h, pose, v_w, b, 1e-5) for d in (numericalDerivative31, numericalDerivative32)]
    num.append(numericalDerivative33(h, pose, v_w, b, 1e-5))
    H: list[np.ndarray] = [np.zeros(0)] * 3
    e = leg_velocity_bias_error(pose, v_w, b, v_meas, H)
    np.testing.assert_allclose(e, h(pose, v_w, b), atol=1e-12, err_msg="bias error definition")
    for got, want, what in zip(H, num, ("pose", "velocity", "bias"), strict=True):
        np.testing.assert_allclose(got, want, atol=1e-6, err_msg=f"d e / d {what} is wrong")
    f = leg_velocity_bias_factor(X(1), V(1), L(1), v_meas, gtsam.noiseModel.Unit.Create(3))
    vals = gtsam.Values()
    vals.insert(X(1), pose)
    vals.insert(V(1), v_w)
    vals.insert(L(1), b)
    A, rhs = f.linearize(vals).jacobian()
    np.testing.assert_allclose(A, np.hstack(num), atol=1e-6, err_msg="linearized Jacobian")
    np.testing.assert_allclose(-rhs, h(pose, v_w, b), atol=1e-12, err_msg="linearized error")


def test_a_bias_equal_to_the_leg_offset_cancels_it() -> None:
    """Legs reading the true base velocity plus an offset b: with L = b the error vanishes, and
    it is the plain factor's error minus b otherwise."""
    rng = np.random.default_rng(11)
    pose = random_pose(rng)
    v_b = np.array([0.5, -0.1, 0.02])
    off = np.array([0.004, -0.002, 0.003])
    v_w = pose.rotation().matrix() @ v_b
    e = leg_velocity_bias_error(pose, v_w, off, v_b + off)
    np.testing.assert_allclose(e, 0.0, atol=1e-14, err_msg="the bias must absorb the offset")
    e0 = leg_velocity_bias_error(pose, v_w, np.zeros(3), v_b + off)
    np.testing.assert_allclose(e0, -off, atol=1e-14, err_msg="zero bias: the plain error")
