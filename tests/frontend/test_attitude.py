"""NLO and XKF on inputs built by hand: a constant-rate rotation with exact gyro and gravity."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from muse_graph.frontend import _so3
from muse_graph.frontend.attitude import nlo_step, quat_continuous, xkf_step
from muse_graph.geometry import (
    level_attitude,
    quat_to_rot,
    rot_to_quat,
    rot_to_rotvec,
    rotvec_to_rot,
)

E_Z = np.array([0.0, 0.0, 1.0])
E_X = np.array([1.0, 0.0, 0.0])
DT = 0.004


def angle_deg(Ra: np.ndarray, Rb: np.ndarray) -> float:
    return float(np.degrees(np.linalg.norm(rot_to_rotvec(Ra.T @ Rb))))


def run_cascade(R_true0, omega, n, bias=None, R_init=None, with_mag=True, k_i=0.02):
    """Rotate at constant body rate ``omega``; feed exact gravity and pseudo-north directions."""
    R_true = R_true0.copy()
    R_bar = R_true0.copy() if R_init is None else R_init.copy()
    b_bar = np.zeros(3)
    q_bar = rot_to_quat(R_bar)
    q_hat, b_hat = q_bar.copy(), np.zeros(3)
    P = np.diag([1e-6] * 3 + [1e-6] * 3)
    step = rotvec_to_rot(omega * DT)
    for _ in range(n):
        R_true = R_true @ step
        f_b = R_true.T @ (9.81 * E_Z)
        m_b = R_true.T @ E_X if with_mag else R_bar.T @ E_X
        gyro = omega + (np.zeros(3) if bias is None else bias)
        R_new, b_new = nlo_step(R_bar, b_bar, gyro, f_b, m_b, E_X, DT, 10.0, k_i, 0.1)
        q_new = quat_continuous(R_new, q_bar)
        r_m = 1e-4 if with_mag else 16.0
        q_hat, b_hat, P = xkf_step(
            q_hat, b_hat, P, R_bar, b_bar, R_new, q_new, b_new, gyro, DT,
            f_b / np.linalg.norm(f_b), m_b / np.linalg.norm(m_b), E_X, True, 0.04, r_m, 1e-6, 1e-8,
        )  # fmt: skip
        R_bar, b_bar, q_bar = R_new, b_new, q_new
    return R_true, R_bar, b_bar, quat_to_rot(q_hat), b_hat, P


def test_constant_rate_rotation_is_tracked_exactly() -> None:
    omega = np.array([0.3, -0.2, 0.5])
    R0 = rotvec_to_rot(np.array([0.1, 0.2, -0.3]))
    R_true, R_bar, _, R_hat, b_hat, _ = run_cascade(R0, omega, 2500)
    assert angle_deg(R_true, R_bar) < 1e-6, "NLO drifts on an exact constant-rate rotation"
    assert angle_deg(R_true, R_hat) < 1e-6, "XKF drifts on an exact constant-rate rotation"
    assert np.abs(b_hat).max() < 1e-8, f"XKF invents a gyro bias {b_hat} from exact data"


def test_nlo_converges_from_a_large_initial_error() -> None:
    omega = np.array([0.0, 0.0, 0.2])
    R_init = rotvec_to_rot(np.array([0.5, -0.4, 0.6]))  # ~50° off
    R_true, R_bar, _, _, _, _ = run_cascade(np.eye(3), omega, 250, R_init=R_init)
    assert angle_deg(R_true, R_bar) < 0.2, "NLO not within 0.2° one second after a 50° error"
    # The transient disturbs the bias estimate, which relaxes with the slow pole near -k_I.
    R_true, R_bar, _, R_hat, _, _ = run_cascade(np.eye(3), omega, 30000, R_init=R_init)
    assert angle_deg(R_true, R_bar) < 0.02, "NLO not within 0.02° after 120 s"
    # The XKF starts from the same wrong attitude with the reference P0 = 1e-6 (it trusts
    # it) and R_f = 0.04, so it closes the gap slowly: require 99% of the 50° within 120 s.
    assert angle_deg(R_true, R_hat) < 0.5, "XKF not within 0.5° of truth 120 s after 50°"


def test_gyro_bias_is_estimated_with_camera_reference() -> None:
    bias = np.array([0.01, -0.008, 0.005])
    omega = np.array([0.05, 0.1, -0.1])
    _, _, b_bar, _, b_hat, P = run_cascade(np.eye(3), omega, 15000, bias=bias, k_i=0.2)
    assert np.allclose(b_hat, bias, atol=1e-4), f"XKF bias {b_hat} != true {bias} after 60 s"
    assert np.allclose(b_bar, bias, atol=5e-4), f"NLO bias {b_bar} != true {bias} after 60 s"
    assert np.all(np.linalg.eigvalsh(P) > 0), "XKF covariance lost positive definiteness"


def test_nlo_bias_saturates_on_both_sides() -> None:
    R = np.eye(3)
    for sign in (1.0, -1.0):
        b = np.zeros(3)
        # A huge, persistent innovation pushes the bias one way; it must stop at ±bound.
        f_b = rotvec_to_rot(np.array([sign * 1.0, sign * 1.0, 0.0])).T @ E_Z
        for _ in range(2000):
            _, b = nlo_step(R, b, np.zeros(3), f_b, E_X, E_X, 0.01, 10.0, 10.0, 0.05)
        assert np.all(np.abs(b) <= 0.05 + 1e-15), f"bias {b} leaves the ±0.05 bound"
        assert np.abs(b).max() > 0.049, f"bias {b} never reached the bound (sign {sign})"


def test_nlo_keeps_rotation_orthonormal() -> None:
    R = rotvec_to_rot(np.array([0.3, 0.1, -0.2]))
    b = np.zeros(3)
    rng = np.random.default_rng(0)
    for _ in range(500):
        f_b = rng.normal(size=3) + np.array([0, 0, 9.81])
        R, b = nlo_step(R, b, rng.normal(size=3), f_b, rng.normal(size=3), E_X, 0.01, 10, 0.02, 1)
    assert np.abs(R.T @ R - np.eye(3)).max() < 1e-12, "NLO estimate left SO(3)"
    assert abs(np.linalg.det(R) - 1) < 1e-12, "NLO estimate has det != 1"


@settings(max_examples=50, deadline=None)
@given(st.floats(-1.2, 1.2), st.floats(-1.2, 1.2), st.floats(-3.0, 3.0))
def test_initial_attitude_recovers_roll_and_pitch(roll: float, pitch: float, yaw: float) -> None:
    R = rotvec_to_rot(np.array([0, 0, yaw])) @ rotvec_to_rot(np.array([0, pitch, 0]))
    R = R @ rotvec_to_rot(np.array([roll, 0, 0]))
    f_b = R.T @ np.array([0.0, 0.0, 9.81])
    R0 = level_attitude(np.zeros(1, np.int64), f_b, 0.1)
    assert np.allclose(R0.T @ E_Z, R.T @ E_Z, atol=1e-12), "gravity direction not reproduced"
    assert abs(np.arctan2(R0[1, 0], R0[0, 0])) < 1e-12, "initial yaw is not zero"


@settings(max_examples=100, deadline=None)
@given(st.lists(st.floats(-3.0, 3.0), min_size=3, max_size=3))
def test_compiled_so3_matches_numpy_geometry(phi: list[float]) -> None:
    v = np.array(phi)
    R = _so3.exp_so3(v)
    assert np.allclose(R, rotvec_to_rot(v), atol=1e-12), "exp_so3 differs from Rodrigues"
    q = _so3.rot_to_quat(R)
    assert np.allclose(quat_to_rot(q), R, atol=1e-12), "rot_to_quat does not invert quat_to_rot"
    assert np.allclose(_so3.quat_to_rot(_so3.quat_exp(v)), R, atol=1e-12), "quat_exp != exp_so3"
    assert np.allclose(_so3.exp_so3(_so3.log_so3(R)), R, atol=1e-9), "log_so3 does not invert"
    noisy = R + 1e-3 * np.sin(np.arange(9.0)).reshape(3, 3)
    Rp = _so3.project_so3(noisy)
    U, _, Vt = np.linalg.svd(noisy)
    assert np.allclose(Rp, U @ Vt, atol=1e-12), "project_so3 is not the polar (SVD) projection"


def test_quaternion_is_normalized_by_its_norm() -> None:
    q = np.array([0.6, 0.0, 0.8, 0.0]) * 2.5
    assert np.allclose(_so3.quat_normalize(q), q / 2.5, atol=1e-15), "normalized by |q|² not |q|"
