"""Attitude: Grip et al. (2015) nonlinear observer cascaded with an XKF (Johansen & Fossen 2017).

docs/frontend.md §5–6. State: R_wb (base to world), gyro bias b (in base, rad/s). Measurements are
normalized direction pairs: the accelerometer direction f_b/|f_b| against its world reference
f_n (quasi-static (0, 0, 1): a level IMU at rest reads +g on z; with acceleration aiding the
world specific force a_w − g_w of the fusion KF, Grip et al. 2015), and a pseudo-magnetometer
m_b against its world reference m_n. Functions take f_n=None for the quasi-static reference.

The XKF is an error-state Kalman filter on (δθ, δb) with R = R̄ Exp(δθ), b = b̄ + δb: its state
prediction and measurement Jacobians are evaluated at the NLO estimate (R̄, b̄), never at its own
estimate, which is what makes the cascade globally stable. Kernels are compiled with numba.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from muse_graph.frontend._so3 import (
    add_outer3,
    cross,
    dot3,
    exp_so3,
    log_so3,
    mm3,
    mmt3,
    mtm3,
    mtv3,
    mv3,
    project_so3,
    quat_exp,
    quat_mul,
    quat_to_rot,
    rot_to_quat,
    skew,
)
from muse_graph.geometry import level_from_specific_force

F64 = NDArray[np.float64]


MOVING_SPEED = 0.05  # m/s: leg velocity spread in the window above which the robot moves
MOVING_RATE = 0.1  # rad/s: gyro norm above which the robot moves


def gravity_in_motion(t_s: F64, omega: F64, f_b: F64, v_b: F64, ok: NDArray[np.bool_]) -> F64:
    """Specific force at rest −R_wb0^T g_w (3,) in the first base frame, m/s², from a window
    in which the robot may move.

    t_s: (M,) s; omega, f_b: (M, 3) gyro (rad/s) and specific force (m/s²) in base; v_b: (M, 3)
    base velocity in base from the legs, m/s, valid where ok (M,). In the frame of the first
    base pose, u = R_0k v_k obeys u̇ = R_0k f_k + γ_0 with γ_0 = R_wb0^T g_w constant, so
    u(t) − ∫ R_0s f_s ds = u(0) + γ_0 t: γ_0 is the least-squares slope (no derivative of a
    noisy velocity is taken, and the rotation within the window is the gyro's).
    """
    n = t_s.size
    R = np.empty((n, 3, 3))
    R[0] = np.eye(3)
    for k in range(1, n):
        R[k] = R[k - 1] @ exp_so3(0.5 * (omega[k - 1] + omega[k]) * (t_s[k] - t_s[k - 1]))
    f0 = np.einsum("kij,kj->ki", R, f_b)
    integral = np.zeros((n, 3))
    integral[1:] = np.cumsum(0.5 * (f0[1:] + f0[:-1]) * np.diff(t_s)[:, None], axis=0)
    w = np.einsum("kij,kj->ki", R, v_b) - integral
    tt = t_s[ok] - t_s[ok].mean()
    slope = (tt[:, None] * (w[ok] - w[ok].mean(axis=0))).sum(axis=0) / (tt @ tt)
    return np.asarray(-slope, dtype=float)


def _leg_speed(v: F64) -> float:
    """Motion in a window of base velocities v (M, 3), m/s: max(|mean v|, |mean of the second
    half − mean of the first half|); 0 with fewer than 2 samples."""
    if len(v) < 2:
        return 0.0
    h = len(v) // 2
    change = v[h:].mean(axis=0) - v[:h].mean(axis=0)
    return float(max(np.linalg.norm(v.mean(axis=0)), np.linalg.norm(change)))


def robust_initial_attitude(
    t_s: F64, omega: F64, f_b: F64, v_b: F64, ok: NDArray[np.bool_]
) -> tuple[F64, str | None]:
    """Initial R_wb (3, 3), yaw 0, over a window (M samples, arguments as in
    :func:`gravity_in_motion`), and a warning when the robot moves in it.

    At rest (leg speed < MOVING_SPEED, gyro < MOVING_RATE): the mean accelerometer. The leg
    speed is the larger of the window's mean leg velocity and its change between the window's
    halves (both means, so that the samples' white noise, ~0.015 m/s per leg, does not count as
    motion; their peak-to-peak spread did, on a standing robot).
    Moving with at least 3 leg samples: :func:`gravity_in_motion`. Moving without legs: the mean
    accelerometer, with a warning that roll and pitch start off by the mean acceleration.
    """
    rate = float(np.linalg.norm(omega, axis=1).max())
    spread = _leg_speed(v_b[ok])
    if spread < MOVING_SPEED and rate < MOVING_RATE:
        return level_from_specific_force(f_b.mean(axis=0)), None
    span = f"{t_s[-1] - t_s[0]:.2f} s"
    if ok.sum() < 3 or np.ptp(t_s[ok]) <= 0:
        return level_from_specific_force(f_b.mean(axis=0)), (
            f"log starts in motion without stance legs: initial roll/pitch from the mean "
            f"accelerometer over {span} (off by the mean acceleration; the NLO converges)"
        )
    return level_from_specific_force(gravity_in_motion(t_s, omega, f_b, v_b, ok)), (
        f"log starts in motion (leg speed {spread:.2f} m/s, rate up to {rate:.2f} "
        f"rad/s): initial roll/pitch from the accelerometer minus the leg velocity's change over "
        f"{span}"
    )


@njit(cache=True)
def _unit(v):
    return v / math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


@njit(cache=True)
def nlo_innovation(R, f_b, m_b, m_n, use_m=True, f_n=None):
    """J (3, 3) = Σ_i (v_i^n − R v_i^b)(v_i^b)^T over pairs {v1, v3, v4} (docs/frontend.md §5.3).

    f_b, m_b: (3,) measured in the base (any length); m_n: (3,) world reference of m.
    v1 = unit(f), v3 = unit(v1 × v2), v4 = unit(v1 × (v1 × v2)) in each frame; when f and m are
    parallel, or without a real pseudo-magnetometer (use_m False), only the v1 pair is used.
    """
    v1b = _unit(f_b)
    if f_n is None:
        v1n = np.zeros(3)
        v1n[2] = 1.0
    else:
        v1n = _unit(f_n)
    J = np.zeros((3, 3))
    add_outer3(J, v1n - mv3(R, v1b), v1b)
    c_b = cross(v1b, _unit(m_b))
    c_n = cross(v1n, _unit(m_n))
    if use_m and math.sqrt(dot3(c_b, c_b)) > 1e-6 and math.sqrt(dot3(c_n, c_n)) > 1e-6:
        v3b = _unit(c_b)
        v3n = _unit(c_n)
        v4b = _unit(cross(v1b, v3b))
        v4n = _unit(cross(v1n, v3n))
        add_outer3(J, v3n - mv3(R, v3b), v3b)
        add_outer3(J, v4n - mv3(R, v4b), v4b)
    return J


@njit(cache=True)
def nlo_step(R, b, omega, f_b, m_b, m_n, dt, k_p, k_i, b_max, use_m=True, f_n=None, s_max=2.0):
    """One NLO step; returns (R_new (3, 3) on SO(3), b_new (3,) saturated to ±b_max per axis).

    R: (3, 3) R_wb; b: (3,) gyro bias, rad/s; omega: (3,) gyro in base over the step, rad/s;
    f_b, m_b: (3,) base-frame measurements; m_n: (3,) world reference of m; dt: s.
    use_m: m_b is a real measurement (the camera). A self-referenced m_b (camera off) holds no
    heading information, and its v3, v4 pairs built with the measured f would turn gait
    accelerations into heading and yaw-bias errors, so only the gravity pair is used then.
    R̂⁻ = R̂ Exp((ω − b̂) dt); R̂ ← proj_SO3(R̂⁻ + dt k_P J), b̂ ← sat(b̂ − dt k_P k_I σ), with J and
    σ = vex(P_a(R̂⁻^T J)) evaluated at R̂⁻ (docs/frontend.md §5.4, measurement-synchronous);
    dt k_P is capped at 1 so that a long step (an IMU gap) cannot overshoot.
    s_max: the bias is only updated while |σ| ≤ s_max (σ ≈ sin of the attitude error for the
    gravity pair), so a large transient does not wind the bias up (2: always updated).
    """
    # Propagate first, then correct with this step's measurements (both taken at the new stamp),
    # so an exact rotation is tracked without a one-step lag.
    R_pred = mm3(R, exp_so3((omega - b) * dt))
    J = nlo_innovation(R_pred, f_b, m_b, m_n, use_m, f_n)
    A = mtm3(R_pred, J)
    sigma = np.empty(3)
    sigma[0] = 0.5 * (A[2, 1] - A[1, 2])
    sigma[1] = 0.5 * (A[0, 2] - A[2, 0])
    sigma[2] = 0.5 * (A[1, 0] - A[0, 1])
    # The Euler step's gain dt k_P is capped at 1 (the whole innovation): after an IMU gap a
    # larger gain would overshoot the correction instead of converging.
    g = min(dt * k_p, 1.0)
    R_new = project_so3(R_pred + g * J)
    gain_i = g * k_i if dot3(sigma, sigma) <= s_max * s_max else 0.0
    b_new = b - gain_i * sigma
    for i in range(3):
        # Saturate on both sides.
        b_new[i] = min(max(b_new[i], -b_max), b_max)
    return R_new, b_new


@njit(cache=True)
def _scalar_update(x, P, h0, h1, h2, y, r):
    """One scalar Kalman update of the 6-state (x, P), in place, for the measurement
    y = h·δθ + noise (variance r) with h = (h0, h1, h2) acting on the attitude part."""
    ph = np.empty(6)
    for a in range(6):
        ph[a] = P[a, 0] * h0 + P[a, 1] * h1 + P[a, 2] * h2  # P h^T
    s = ph[0] * h0 + ph[1] * h1 + ph[2] * h2 + r
    innov = y - (x[0] * h0 + x[1] * h1 + x[2] * h2)
    for a in range(6):
        x[a] += ph[a] / s * innov
    for a in range(6):
        ka = ph[a] / s
        for c in range(6):
            P[a, c] -= ka * ph[c]


@njit(cache=True)
def _scalar_updates(x, P, H3, y, r):
    """Sequential scalar Kalman updates of the 6-state (x, P) with rows H3 (3, 3) on δθ.

    y: (3,) innovation z − h(x̄) at x = 0 (the linear model's offset); r: per-row variance.
    With a diagonal R this equals the batch update. x (6,), P (6, 6) are updated in place.
    """
    for i in range(3):
        _scalar_update(x, P, H3[i, 0], H3[i, 1], H3[i, 2], y[i], r)


@njit(cache=True)
def _heading_update(x, P, R_bar, m_b, m_n, r):
    """Scalar update with the heading of the pseudo-magnetometer (yaw only).

    φ(R) = angle about world z from the horizontal part of m_n to that of R m_b; at the truth
    φ = 0 (variance r, rad²). Using only the heading keeps the pseudo-north out of roll and
    pitch, which come from the accelerometer alone (the NLO's v3, v4 pairs do the same).
    Linearized at R̄ with R = R̄ Exp(δθ): φ ≈ φ(R̄) + H δθ, H = −(n^T S(m_w) R̄)/|m_w,xy|,
    n = unit(e_z × m_w,xy).
    """
    m_w = mv3(R_bar, m_b)
    hx, hy = m_w[0], m_w[1]
    hn = math.sqrt(hx * hx + hy * hy)
    nn = math.sqrt(m_n[0] * m_n[0] + m_n[1] * m_n[1])
    if hn < 1e-6 or nn < 1e-6:
        return  # pseudo-north vertical: no heading
    phi = math.atan2(m_n[0] * hy - m_n[1] * hx, m_n[0] * hx + m_n[1] * hy)
    n_dir = np.zeros(3)
    n_dir[0] = -hy / hn
    n_dir[1] = hx / hn
    # d(m_w) = (R̄ δθ) × m_w = −S(m_w) R̄ δθ; dφ = n · d(m_w) / |m_w,xy|
    h = -mtv3(mm3(skew(m_w), R_bar), n_dir) / hn
    _scalar_update(x, P, h[0], h[1], h[2], -phi, r)


@njit(cache=True)
def xkf_step(
    q_hat,
    b_hat,
    P,
    R_bar0,
    b_bar0,
    R_bar1,
    q_bar1,
    b_bar1,
    omega,
    dt,
    z_f,
    z_m,
    m_n,
    use_m,
    r_f,
    r_m,
    q_att,
    q_bias,
    use_f=True,
    f_n=None,
):
    """One XKF step from the NLO estimate x̄0 = (R_bar0, b_bar0) to x̄1 = (R_bar1, q_bar1, b_bar1).

    q_hat (4,), b_hat (3,), P (6, 6): the XKF state and covariance of (δθ [base], δb).
    omega: (3,) gyro in base over the step, rad/s; dt: s.
    z_f, z_m: (3,) unit vectors measured in the base; m_n: (3,) unit world reference of z_m;
    use_m: apply the pseudo-magnetometer as a heading (yaw-only) measurement; r_f: variance
    per axis of z_f; r_m: heading variance, rad²; use_f: apply z_f (false where the step has no
    accelerometer sample).
    q_att (rad²/s), q_bias (rad²/s³): process noise densities, discretized as Q dt.
    Prediction: f(x̄0) + F(x̄0)(x̂ − x̄0); measurement: h(x̄1) + H(x̄1)(x̂ − x̄1).
    Returns (q_hat (4,), b_hat (3,), P (6, 6)).
    """
    u = omega - b_bar0
    R_hat = quat_to_rot(q_hat)
    dth = log_so3(mtm3(R_bar0, R_hat))
    db = b_hat - b_bar0
    A = exp_so3(-u * dt)
    # Φ = [[A, −dt I], [0, I]]: δθ⁺ = A δθ − dt δb, δb⁺ = δb (first order in dt for the bias).
    dth_pred = mv3(A, dth) - dt * db
    R_pred = mm3(mm3(R_bar0, exp_so3(u * dt)), exp_so3(dth_pred))
    Ptt, Ptb, Pbb = P[:3, :3].copy(), P[:3, 3:].copy(), P[3:, 3:].copy()
    APtb = mm3(A, Ptb)
    Ptt_new = mmt3(mm3(A, Ptt), A) - dt * (APtb + APtb.T) + (dt * dt) * Pbb
    Ptb_new = APtb - dt * Pbb
    P = np.empty((6, 6))
    for i in range(3):
        for j in range(3):
            P[i, j] = Ptt_new[i, j]
            P[i, 3 + j] = Ptb_new[i, j]
            P[3 + i, j] = Ptb_new[j, i]
            P[3 + i, 3 + j] = Pbb[i, j]
    for i in range(3):
        P[i, i] += q_att * dt
        P[3 + i, 3 + i] += q_bias * dt
    # Re-express the prediction as an error about the new linearization point x̄1.
    x = np.empty(6)
    x[:3] = log_so3(mtm3(R_bar1, R_pred))
    x[3:] = b_hat - b_bar1
    if f_n is None:
        ez = np.zeros(3)
        ez[2] = 1.0
    else:
        ez = _unit(f_n)
    hf = mtv3(R_bar1, ez)
    if use_f:
        _scalar_updates(x, P, skew(hf), z_f - hf, r_f)
    if use_m:
        _heading_update(x, P, R_bar1, z_m, m_n, r_m)
    P = 0.5 * (P + P.T)
    q_new = quat_mul(q_bar1, quat_exp(x[:3]))
    if q_new[0] * q_hat[0] + dot3(q_new[1:], q_hat[1:]) < 0.0:
        q_new = -q_new  # sign continuity with the previous step
    return q_new, b_bar1 + x[3:], P


@njit(cache=True)
def quat_continuous(R, q_prev):
    """Quaternion of R (3, 3) with the sign closest to q_prev (4,)."""
    q = rot_to_quat(R)
    if q[0] * q_prev[0] + dot3(q[1:], q_prev[1:]) < 0.0:
        q = -q
    return q
