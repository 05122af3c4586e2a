"""Fusion KF, contact hysteresis, slip debounce and leg odometry on hand-made inputs."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.errors import RecordingError
from muse_graph.frontend.contact import hysteresis
from muse_graph.frontend.fusion import (
    consider_update,
    kf_predict,
    kf_update,
    kf_update_camera_position,
    transition_propagate,
)
from muse_graph.frontend.leg_odometry import (
    finite_difference_velocity,
    fuse_legs,
    leg_velocities,
)
from muse_graph.frontend.slip import debounce_step, friction_cone_violation, precision_recall
from muse_graph.geometry import rotvec_to_rot
from muse_graph.robot import load_robot


def test_kf_prediction_integrates_constant_and_linear_acceleration_exactly() -> None:
    x = np.zeros(6)
    x[3:] = [0.5, -0.2, 0.1]
    P = np.eye(6) * 1e-4
    a = np.array([0.3, 0.1, -0.4])
    dt, n = 0.004, 1000
    for _ in range(n):
        kf_predict(x, P, a, a, dt, 0.1, np.zeros((6, 3)))
    t = n * dt
    assert np.allclose(x[:3], [0.5, -0.2, 0.1] * np.array(t) + 0.5 * a * t**2, atol=1e-10), (
        "position does not follow p = v t + a t²/2"
    )
    assert np.allclose(x[3:], np.array([0.5, -0.2, 0.1]) + a * t, atol=1e-12), "v != v0 + a t"
    # A linearly varying acceleration a(t) = j t: p(t) = j t³ / 6 exactly with the ramp input.
    x, j = np.zeros(6), np.array([1.0, -2.0, 0.5])
    for k in range(n):
        kf_predict(x, P, j * k * dt, j * (k + 1) * dt, dt, 0.1, np.zeros((6, 3)))
    assert np.allclose(x[:3], j * t**3 / 6, atol=1e-9), "ramp input not integrated exactly"


def test_kf_covariance_matches_the_textbook_formulas() -> None:
    rng = np.random.default_rng(1)
    A = rng.normal(size=(6, 6))
    P0 = A @ A.T + np.eye(6)
    dt, sa = 0.01, 0.2
    P = P0.copy()
    kf_predict(np.zeros(6), P, np.zeros(3), np.zeros(3), dt, sa, np.zeros((6, 3)))
    Phi = np.block([[np.eye(3), dt * np.eye(3)], [np.zeros((3, 3)), np.eye(3)]])
    Q = sa**2 * np.kron(np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]]), np.eye(3))
    assert np.allclose(P, Phi @ P0 @ Phi.T + Q, atol=1e-12), "P != Φ P Φ^T + Q"
    # Velocity update: x += K (z − H x), P = (I − K H) P, with K = P H^T (H P H^T + R)^-1.
    x = rng.normal(size=6)
    z = rng.normal(size=3)
    Rz = np.diag([0.1, 0.2, 0.3])
    H = np.hstack([np.zeros((3, 3)), np.eye(3)])
    K = P @ H.T @ np.linalg.inv(H @ P @ H.T + Rz)
    x_ref = x + K @ (z - H @ x)
    P_ref = (np.eye(6) - K @ H) @ P
    x2, P2 = x.copy(), P.copy()
    kf_update(x2, P2, z, Rz, 3, np.zeros((6, 3)))
    assert np.allclose(x2, x_ref, atol=1e-12), "velocity update state differs from the textbook"
    assert np.allclose(P2, P_ref, atol=1e-12), "velocity update covariance differs"


def test_camera_position_consider_update_is_the_augmented_kf_without_drift_update() -> None:
    """The Schmidt update equals the 9-state KF on [p, v, e] (z3 = p + e + w) for x and the
    covariances, except that e and its variance are left as they were (a consider state)."""
    rng = np.random.default_rng(3)
    A = rng.normal(size=(9, 9))
    Pa = A @ A.T + np.eye(9) * 0.1  # joint covariance of [p, v, e]
    x = rng.normal(size=6)
    z = rng.normal(size=3)
    Rw = np.diag([0.02, 0.03, 0.01])
    H = np.hstack([np.eye(3), np.zeros((3, 3)), np.eye(3)])
    S = H @ Pa @ H.T + Rw
    K = Pa @ H.T @ np.linalg.inv(S)
    xa = np.concatenate([x, np.zeros(3)]) + K @ (z - H @ np.concatenate([x, np.zeros(3)]))
    Pa_ref = Pa - K @ S @ K.T
    P, C, Pee = Pa[:6, :6].copy(), Pa[:6, 6:].copy(), Pa[6:, 6:].copy()
    x2 = x.copy()
    kf_update_camera_position(x2, P, C, Pee, z, Rw)
    assert np.allclose(x2, xa[:6], atol=1e-12), "state differs from the augmented KF's"
    assert np.allclose(P, Pa_ref[:6, :6], atol=1e-12), "cov(x) differs from the augmented KF's"
    assert np.allclose(C, Pa_ref[:6, 6:], atol=1e-12), "cov(x, e) differs from the augmented KF's"
    assert np.allclose(Pee, Pa[6:, 6:]), "the consider state's covariance must not change"


def test_attitude_error_covariance_is_that_of_the_filter_run_on_the_true_errors() -> None:
    """P + D is the error covariance of the filter's own (attitude-blind) gain when each velocity
    measurement is also off by Ha a: propagate the joint covariance of the error [e_x; a]
    (9, 9) through e_x ← Φ e_x, e_x ← (I − K H) e_x − K (Ha a + w) independently and compare."""
    rng = np.random.default_rng(5)
    dt, sa = 0.004, 0.03
    Paa = np.diag([0.01, 0.02, 0.03])
    J = np.zeros((9, 9))  # joint covariance of [e_x, a]; e_x starts uncorrelated with a
    J[:6, :6] = np.eye(6) * 1e-3
    J[6:, 6:] = Paa
    x, P, C = np.zeros(6), np.eye(6) * 1e-3, np.zeros((6, 3))
    D, Ca, K = np.zeros((6, 6)), np.zeros((6, 3)), np.zeros((6, 3))
    Phi = np.eye(6)
    Phi[:3, 3:] = np.eye(3) * dt
    Qa = np.zeros((9, 9))  # white acceleration on e_x only
    Qa[:6, :6] = sa**2 * np.kron(np.array([[dt**3 / 3, dt**2 / 2], [dt**2 / 2, dt]]), np.eye(3))
    Rz = np.eye(3) * 0.01
    H = np.hstack([np.zeros((3, 3)), np.eye(3)])
    for _ in range(50):
        kf_predict(x, P, np.zeros(3), np.zeros(3), dt, sa, C)
        transition_propagate(D, Ca, dt)
        F = np.eye(9)
        F[:6, :6] = Phi
        J = F @ J @ F.T + Qa
        Ha = rng.normal(size=(3, 3)) * 0.5
        kf_update(x, P, rng.normal(size=3), Rz, 3, C, K)
        consider_update(D, Ca, K, 3, Ha, Paa)
        T = np.eye(9)
        T[:6, :6] -= K @ H
        T[:6, 6:] = -K @ Ha
        J = T @ J @ T.T
        J[:6, :6] += K @ Rz @ K.T
    assert np.allclose(P + D, J[:6, :6], rtol=1e-9, atol=1e-15), "P + D is not cov(e_x)"
    assert np.allclose(Ca, J[:6, 6:], rtol=1e-9, atol=1e-15), "Ca is not cov(e_x, a)"
    assert np.trace(D) > 0.01 * np.trace(P), "the attitude error left no mark: the test is weak"


def test_repeated_camera_positions_sharing_one_drift_are_not_averaged_away() -> None:
    """n samples of p + e + w (drift variance d, white variance r): the position variance must
    stay near d, the error the samples share, instead of shrinking like 1/n."""
    d, r, n = 0.04, 0.25, 2000
    P = np.eye(6)
    C = np.zeros((6, 3))
    Pee = np.eye(3) * d
    x = np.zeros(6)
    for _ in range(n):
        kf_update_camera_position(x, P, C, Pee, np.zeros(3), np.eye(3) * r)
    var = np.diag(P)[:3]
    # The optimum (the full KF on [p, v, e]) sees z̄ = p + e + w̄, var(e + w̄) = d + r/n, so its
    # posterior variance is 1 / (1 + 1 / (d + r/n)); a consider filter, which never updates e,
    # cannot beat it. A white KF (R = d + r per sample) would reach (d + r)/n instead.
    best = 1.0 / (1.0 + 1.0 / (d + r / n))
    assert (var >= best * (1 - 1e-9)).all(), f"position variance {var} below the optimum {best}"
    assert (var <= 1.1 * d).all(), f"position variance {var} not near the drift variance {d}"
    assert (var > 100 * (d + r) / n).all(), "the samples were averaged as if independent"


def test_hysteresis_enters_above_high_and_leaves_below_low() -> None:
    f = np.array([0, 20, 31, 25, 16, 14, 20, 29, 31, 10], dtype=float)[:, None]
    got = hysteresis(f, 30.0, 15.0)[:, 0]
    want = np.array([0, 0, 1, 1, 1, 0, 0, 0, 1, 0], dtype=bool)
    assert np.array_equal(got, want), f"hysteresis {got.astype(int)} != {want.astype(int)}"
    with pytest.raises(RecordingError, match="f_leave"):
        hysteresis(f, 10.0, 20.0)


def test_slip_debounce_needs_n_samples_and_releases_below_leave() -> None:
    speeds = [0.2, 0.2, 0.2, 0.2, 0.1, 0.04, 0.2, 0.2]
    c, s, out = 0, False, []
    for v in speeds:
        c, s = debounce_step(c, s, v, True, 0.15, 0.05, 3)
        out.append(s)
    assert out == [False, False, True, True, True, False, False, False], f"debounce {out}"
    c, s = debounce_step(5, True, 0.3, False, 0.15, 0.05, 3)
    assert (c, s) == (0, False), "a foot in swing must not be slipping"


def test_friction_cone_and_precision_recall() -> None:
    f = np.array([[[10.0, 0.0, 100.0], [70.0, 0.0, 100.0]]])
    assert friction_cone_violation(f, 0.6).tolist() == [[False, True]], "cone test wrong"
    p, r = precision_recall(np.array([[1, 1, 0, 0]], bool), np.array([[1, 0, 1, 0]], bool))
    assert (p, r) == (0.5, 0.5), f"precision/recall {p}, {r} != 0.5, 0.5"


def test_fused_covariance_grows_with_fewer_stance_legs() -> None:
    v = np.arange(12.0).reshape(4, 3)
    cov = np.tile(np.eye(3) * 0.01, (4, 1, 1))
    v4, c4, n4 = fuse_legs(v, cov, np.ones(4, bool))
    v1, c1, n1 = fuse_legs(v, cov, np.array([0, 0, 1, 0], bool))
    assert n4 == 4 and n1 == 1, "stance count wrong"
    assert np.allclose(v4, v.mean(0)) and np.allclose(v1, v[2]), "fused velocity not the mean"
    assert np.allclose(c1, 4 * c4), "covariance of one leg should be 4x that of four legs"
    v0, c0, n0 = fuse_legs(v, cov, np.zeros(4, bool))
    assert n0 == 0 and np.isnan(v0).all() and np.isnan(c0).all(), "no stance must give NaN"


def test_leg_odometry_sign_of_omega_cross_p() -> None:
    """Base spinning about its origin with feet fixed in the world: v_b must be zero."""
    robot = load_robot("aliengo")
    q0 = robot.neutral()
    feet_b0 = np.array([[*robot.foot_position(leg, q0)[:2], -0.4] for leg in robot.legs])
    omega = np.array([0.2, -0.3, 0.5])
    v_base = np.array([0.4, 0.1, -0.05])  # world = base frame at t = 0
    h = 1e-6
    qs = []
    for t in (-h, 0.0, h):
        R = rotvec_to_rot(omega * t)
        q = q0.copy()
        for k, leg in enumerate(robot.legs):
            q = robot.leg_ik(leg, R.T @ (feet_b0[k] - v_base * t), q)
        qs.append(q)
    dq = (qs[2] - qs[0]) / (2 * h)  # revolute joints: nq == nv
    p, J = robot.leg_kinematics(qs[1][None])
    v_legs = leg_velocities(p, J, dq[None], omega[None])[0]
    assert np.allclose(v_legs, v_base, atol=1e-6), (
        f"per-leg base velocity {v_legs} should equal the true {v_base} (ω×p sign?)"
    )


def test_finite_difference_joint_velocity() -> None:
    t = np.arange(0, 4.0, 0.004)
    q = np.sin(2 * np.pi * 1.5 * t)[:, None] * np.array([1.0, 0.5])
    dq = finite_difference_velocity((t * 1e9).astype(np.int64), q, 25.0)
    true = 2 * np.pi * 1.5 * np.cos(2 * np.pi * 1.5 * t)[:, None] * np.array([1.0, 0.5])
    inner = slice(50, -50)
    assert np.abs(dq[inner] - true[inner]).max() < 0.01, "filtered finite differences off"


def test_leg_drift_is_a_position_random_walk_of_the_speed() -> None:
    # fusion.leg_drift_std σ and leg_drift_time_s τ: a velocity error of relative std σ and
    # correlation time τ integrates to a position random walk of density 2 τ σ² |v|², so after
    # T s at a constant speed the position variance has grown by 2 τ σ² |v|² T on every axis
    # (with no acceleration noise, no velocity uncertainty and no measurement).
    from muse_graph.config import FrontendConfig
    from muse_graph.frontend.kernel import predict_step
    from muse_graph.frontend.prepare import kernel_params

    cfg = FrontendConfig(fusion={"leg_drift_std": 0.01, "leg_drift_time_s": 5.0})
    par = kernel_params(cfg, 9.81, False)._replace(acc_density=1e-12)
    n, h = 2500, 0.004
    dt, f_b = np.full(n, h), np.tile([0.0, 0.0, 9.81], (n, 1))
    x, P, C = np.array([0.0, 0, 0, 0.3, -0.4, 0.0]), np.zeros((6, 6)), np.zeros((6, 3))
    u = np.zeros(3)
    for k in range(1, n):
        u = predict_step(par, k, dt, f_b, np.eye(3), np.array([0, 0, -9.81]), True, x, P, C, u)
    expected = 2 * 5.0 * 0.01**2 * 0.5**2 * (n - 1) * h
    assert np.allclose(np.diag(P)[:3], expected, rtol=1e-9), (
        f"position variance {np.diag(P)[:3]} after {(n - 1) * h:.1f} s at 0.5 m/s, "
        f"expected 2 τ σ² |v|² T = {expected:.3e} m²"
    )
    assert np.allclose(x[3:], [0.3, -0.4, 0.0]), "the drift term moved the state"
