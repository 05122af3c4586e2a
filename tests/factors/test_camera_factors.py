"""Camera between/absolute factors through T_b_c: zero error on consistent data, Jacobians vs
numerical derivatives of the documented error, and the covariance transport Ad(T_b_c)."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from factor_samples import random_pose, random_spd, random_transform
from gtsam.symbol_shorthand import O, X
from gtsam.utils.numerical_derivative import (
    numericalDerivative11,
    numericalDerivative21,
    numericalDerivative22,
)

from factors import (
    adjoint,
    camera_absolute_factor,
    camera_anchor_factor,
    camera_between_factor,
)

inv = np.linalg.inv


def _unit_base_cov(T_b_c: np.ndarray) -> np.ndarray:
    """Camera covariance whose base-frame image is I, so whitened Jacobians equal raw ones."""
    A_inv = inv(adjoint(T_b_c))
    return A_inv @ A_inv.T


def _camera_poses(rng: np.random.Generator, Xs: list[gtsam.Pose3], T_b_c: np.ndarray):
    """Camera poses in an arbitrary odometry frame o seen by base poses Xs: T_oc = T_ow X T_bc."""
    T_o_w = random_transform(rng, 2.0)
    return T_o_w, [T_o_w @ x.matrix() @ T_b_c for x in Xs]


@pytest.mark.parametrize("seed", range(10))
def test_adjoint_matches_gtsam(seed: int) -> None:
    rng = np.random.default_rng(seed)
    T = random_pose(rng)
    np.testing.assert_allclose(
        adjoint(T.matrix()), T.AdjointMap(), atol=1e-12, err_msg="adjoint differs from GTSAM's"
    )


@pytest.mark.parametrize("seed", range(10))
def test_between_factor_zero_error_and_jacobians(seed: int) -> None:
    rng = np.random.default_rng(seed)
    Xi, Xj = random_pose(rng), random_pose(rng)
    T_b_c = random_transform(rng)
    _, (Ti, Tj) = _camera_poses(rng, [Xi, Xj], T_b_c)
    f = camera_between_factor(X(0), X(1), Ti, Tj, T_b_c, _unit_base_cov(T_b_c))
    vals = gtsam.Values()
    vals.insert(X(0), Xi)
    vals.insert(X(1), Xj)
    assert f.error(vals) < 1e-18, "base poses that produced the camera poses must fit exactly"

    # Jacobians at a perturbed state, against the documented error e = Log(Z_b⁻¹ Xi⁻¹ Xj).
    Z_b = gtsam.Pose3(T_b_c @ inv(Ti) @ Tj @ inv(T_b_c))
    Xi2 = Xi.retract(rng.normal(scale=0.2, size=6))
    Xj2 = Xj.retract(rng.normal(scale=0.2, size=6))

    def h(a: gtsam.Pose3, b: gtsam.Pose3) -> np.ndarray:
        return gtsam.Pose3.Logmap(Z_b.between(a.between(b)))

    vals.update(X(0), Xi2)
    vals.update(X(1), Xj2)
    A, bvec = f.linearize(vals).jacobian()
    expected = np.hstack(
        [numericalDerivative21(h, Xi2, Xj2, 1e-5), numericalDerivative22(h, Xi2, Xj2, 1e-5)]
    )
    np.testing.assert_allclose(A, expected, atol=1e-6, err_msg="between Jacobian wrong")
    np.testing.assert_allclose(-bvec, h(Xi2, Xj2), atol=1e-9, err_msg="between error wrong")


@pytest.mark.parametrize("seed", range(10))
def test_absolute_factor_zero_error_and_jacobian(seed: int) -> None:
    rng = np.random.default_rng(50 + seed)
    Xk = random_pose(rng)
    T_b_c = random_transform(rng)
    T_o_w, (T_oc,) = _camera_poses(rng, [Xk], T_b_c)
    f = camera_absolute_factor(X(3), inv(T_o_w), T_oc, T_b_c, _unit_base_cov(T_b_c))
    vals = gtsam.Values()
    vals.insert(X(3), Xk)
    assert f.error(vals) < 1e-18, "the pose that produced the camera pose must fit exactly"

    Z = gtsam.Pose3(inv(T_o_w) @ T_oc @ inv(T_b_c))
    X2 = Xk.retract(rng.normal(scale=0.3, size=6))

    def h(a: gtsam.Pose3) -> np.ndarray:
        return gtsam.Pose3.Logmap(Z.between(a))

    vals.update(X(3), X2)
    A, bvec = f.linearize(vals).jacobian()
    np.testing.assert_allclose(
        A, numericalDerivative11(h, X2, 1e-5), atol=1e-6, err_msg="absolute Jacobian wrong"
    )
    np.testing.assert_allclose(-bvec, h(X2), atol=1e-9, err_msg="absolute error wrong")


@pytest.mark.parametrize("seed", range(6))
def test_anchor_factor_is_the_absolute_factor_with_the_anchor_as_variable(seed: int) -> None:
    """At the true anchor T_w_o the anchor factor's error equals the absolute factor's at any
    pose; a wrong anchor shifts every pose's error as Log(Z⁻¹ O⁻¹ X) with O the anchor."""
    rng = np.random.default_rng(70 + seed)
    Xk = random_pose(rng)
    T_b_c = random_transform(rng)
    T_o_w, (T_oc,) = _camera_poses(rng, [Xk], T_b_c)
    cov = random_spd(rng, 6, 1e-4)
    anchor = camera_anchor_factor(O(1), X(3), T_oc, T_b_c, cov)
    absolute = camera_absolute_factor(X(3), inv(T_o_w), T_oc, T_b_c, cov)
    vals = gtsam.Values()
    vals.insert(O(1), gtsam.Pose3(inv(T_o_w)))
    vals.insert(X(3), Xk)
    assert anchor.error(vals) < 1e-18, "the true anchor and pose must fit exactly"
    X2 = Xk.retract(rng.normal(scale=0.3, size=6))
    vals.update(X(3), X2)
    np.testing.assert_allclose(
        anchor.error(vals), absolute.error(vals), rtol=1e-9, err_msg="anchor != absolute"
    )
    O2 = gtsam.Pose3(inv(T_o_w)).retract(rng.normal(scale=0.2, size=6))
    vals.update(O(1), O2)
    Z = gtsam.Pose3(T_oc @ inv(T_b_c))
    want = gtsam.Pose3.Logmap(Z.between(O2.between(X2)))
    got = anchor.unwhitenedError(vals)
    np.testing.assert_allclose(got, want, atol=1e-9, err_msg="anchor error is not Log(Z⁻¹O⁻¹X)")


@pytest.mark.parametrize("seed", range(8))
def test_camera_frame_error_maps_with_adjoint_and_keeps_mahalanobis(seed: int) -> None:
    """Perturb the camera by Exp(e_c) in its own frame: the base-frame error is Ad(T_b_c) e_c and
    the factor's whitened cost equals ½ e_cᵀ Σ_c⁻¹ e_c (the noise was transported correctly)."""
    rng = np.random.default_rng(200 + seed)
    Xi, Xj = random_pose(rng), random_pose(rng)
    T_b_c = random_transform(rng)
    _, (Ti, Tj) = _camera_poses(rng, [Xi, Xj], T_b_c)
    cov_c = random_spd(rng, 6, 0.02)
    f = camera_between_factor(X(0), X(1), Ti, Tj, T_b_c, cov_c)
    e_c = rng.normal(scale=0.03, size=6)
    # The camera at j moved by Exp(e_c) in its own frame: X_j' T_bc = X_j T_bc Exp(e_c).
    Xj_pert = gtsam.Pose3(Xj.matrix() @ T_b_c @ gtsam.Pose3.Expmap(e_c).matrix() @ inv(T_b_c))
    vals = gtsam.Values()
    vals.insert(X(0), Xi)
    vals.insert(X(1), Xj_pert)
    e_b = f.unwhitenedError(vals)
    np.testing.assert_allclose(e_b, adjoint(T_b_c) @ e_c, atol=1e-10, err_msg="e_b != Ad e_c")
    assert f.error(vals) == pytest.approx(0.5 * e_c @ np.linalg.solve(cov_c, e_c), rel=1e-8), (
        "whitened cost must equal the camera-frame Mahalanobis distance"
    )
