"""The compiled per-step filter loop: NLO + XKF attitude, slip test, leg fusion and the [p, v] KF.

Everything that does not depend on the filter state is computed beforehand by the pipeline and
passed in as arrays at the filter's step rate (N steps, L legs), grouped in named tuples
(:class:`FilterParams`, :class:`SensorInputs`, :class:`CameraInputs`, :class:`KernelOutputs`),
which numba compiles to plain structs; the filter state is described by :class:`Attitude`,
:class:`Fusion`, :class:`Legs` and :class:`Anchor`. One step is these compiled step functions in
this order: :func:`attitude_step`, :func:`predict_step` with :func:`attitude_error_predict`,
:func:`legs_step` (leg odometry and the slip test), :func:`leg_update` and :func:`camera_step`,
then the acceleration aiding of the next step's attitude.
Outputs are written into preallocated arrays.
"""

from __future__ import annotations

from typing import NamedTuple, TypeVar

import numpy as np
from numba import njit
from numpy.typing import NDArray

from muse_graph.frontend._so3 import (
    cross,
    dot3,
    exp_so3,
    mm3,
    mmt3,
    mtv3,
    mv3,
    quat_to_rot,
    rot_to_quat,
)
from muse_graph.frontend._timer import monotonic_ns
from muse_graph.frontend.attitude import nlo_step, quat_continuous, xkf_step
from muse_graph.frontend.fusion import (
    consider_update,
    kf_predict,
    kf_update,
    kf_update_camera_position,
    transition_propagate,
)
from muse_graph.frontend.leg_odometry import fuse_legs
from muse_graph.frontend.rolling import rolling_velocity
from muse_graph.frontend.slip import debounce_step, foot_chi2_horizontal, foot_speed_horizontal

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]


class FilterParams(NamedTuple):
    """Scalar settings of the kernel (from ``FrontendConfig``; SI units, variances squared)."""

    gravity: float  # |g|, m/s²; g_w = (0, 0, -gravity)
    # attitude (NLO + XKF)
    k_p: float  # NLO gain, 1/s
    k_i: float  # NLO bias gain, 1/s
    b_max: float  # NLO bias bound per axis, rad/s
    bias_gate: float  # NLO bias updated only while |σ| ≤ this (sin of the gate angle)
    q_att: float  # XKF attitude process density, rad²/s
    q_bias: float  # XKF bias process density, rad²/s³
    p0_att: float  # initial attitude variance, rad²
    p0_bias: float  # initial bias variance, rad²/s²
    r_acc: float  # accelerometer direction variance per axis
    r_mag_camera: float  # heading variance of a fresh camera sample, rad²
    r_mag_self: float  # heading variance of a held or self-referenced pseudo-magnetometer, rad²
    reset_cos: float  # XKF reset to the NLO when |q̄·q̂| (cos of half their angle) is below
    gap_gyro_std: float  # rotation-rate error across an unbridged gap, rad/√s
    aid_mode: int  # gravity reference: AID_CONSTANT, AID_LEG_OBSERVER or AID_KF
    aid_timeout_s: float  # AID_KF: quasi-static fallback after this long without a velocity, s
    aid_min_dt: float  # AID_KF: the velocity difference spans at least this long, s
    obs_kv: float  # leg observer velocity gain, 1/s
    obs_kg: float  # leg observer gravity gain, 1/s²
    # [p, v] KF
    acc_density: float  # white-acceleration density, m/s²/√Hz
    cam_vel_var: float  # camera velocity variance per axis, m²/s²
    cam_pos_var: float  # camera position white-noise variance per axis, m²
    leg_drift_q: float  # position random walk per squared speed (legs' slow error), s
    tilt_offset_var: float  # attitude error a: the IMU's unobservable tilt, rad² per base axis
    yaw_drift_q: float  # attitude error a: gyro-only heading random walk, rad²/s
    p0_pos: float  # initial position variance, m²
    p0_vel: float  # initial velocity variance, m²/s²
    gap_s: float  # a step longer than this is an IMU gap, s
    gap_acc_std: float  # acceleration density inside an IMU gap, m/s²/√Hz
    use_cam_vel: bool  # camera velocity updates
    use_cam_pos: bool  # camera position (consider) updates
    # slip
    slip_on: bool  # kinematic slip test
    v_slip: float  # foot speed entering slip, m/s
    v_slip_leave: float  # foot speed leaving slip, m/s (capped at v_slip)
    n_debounce: int  # samples above v_slip before a leg is flagged (for the estimate)
    n_report: int  # samples a leg is suspect or flagged before its slip is reported (output)
    slip_gain: float  # leg covariance factor when only slipping legs remain (inflate: any slip)
    slip_inflate: bool  # keep slipping legs in the average, inflate R1 (the paper); else drop
    slip_chi2: bool  # χ² gate on the foot velocity's Mahalanobis norm instead of v_slip
    chi2_enter: float  # χ²(2) value entering slip (before debouncing)
    chi2_leave: float  # χ²(2) value leaving slip (capped at chi2_enter)


class SensorInputs(NamedTuple):
    """Per-step inputs, all C-contiguous float64 or bool (N steps, L legs, base frame b).

    dt: (N,) s since the previous step (dt[0] unused); imu_ok: (N,) the step has an IMU sample
    (false: a step inside an IMU gap, at a joint stamp, with omega from the camera or
    interpolated and no accelerometer); q_att_extra: (N,) added attitude process density of the
    step, rad²/s; omega, f_b: (N, 3) gyro (rad/s) and specific force (m/s²) in base; p_feet:
    (N, L, 3) feet in base, m; v_legs_pre: (N, L, 3) −(J q̇ + ω_meas × p), m/s; cov_legs:
    (N, L, 3, 3) its covariance, m²/s²; cov_gate: (N, L, 3, 3) the legs' measurement
    covariance for the χ² slip test (joint noise, ω × p and the gate's model term, without the
    fusion's floor), m²/s²; contact, cone: (N, L) stance and friction-cone violation; R0: (3, 3)
    initial R_wb; w_feet: (N, L, 3) foot-frame angular rates ω_meas + J_ω q̇ in base, rad/s;
    foot_radius: (L,) foot-sphere radii, m (0: no rolling term).
    """

    dt: F64
    imu_ok: BoolA
    q_att_extra: F64
    omega: F64
    f_b: F64
    p_feet: F64
    v_legs_pre: F64
    cov_legs: F64
    cov_gate: F64
    contact: BoolA
    cone: BoolA
    R0: F64
    w_feet: F64
    foot_radius: F64


class CameraInputs(NamedTuple):
    """The camera mapped to the base and associated with steps (N,), frame o its odometry frame.

    ok: (N,) a fresh camera sample maps to this step; p, v: (N, 3) base position (m) and velocity
    (m/s) in o, extrapolated to the step; R: (N, 3, 3) R_ob; mag_b: (N, 3) pseudo-magnetometer
    R_ob^T x_o in base, valid where mag_ok (N,) (the latest sample is recent enough);
    pos_drift_var: (N, 3) camera position drift variance per world axis, m² (grows with the
    path since the anchor; a consider state, not white noise).
    """

    ok: BoolA
    p: F64
    R: F64
    v: F64
    mag_b: F64
    mag_ok: BoolA
    pos_drift_var: F64


class KernelOutputs(NamedTuple):
    """Preallocated outputs, one row per step (world frame w unless noted).

    p, v: (N, 3) m, m/s; q: (N, 4) wxyz R_wb (XKF); b: (N, 3) XKF gyro bias in base, rad/s;
    cov_p, cov_v: (N, 3, 3) m², m²/s²; cov_att: (N, 3, 3) attitude error in base, rad²; slip:
    (N, L) bool; leg_v, leg_cov: (N, 3), (N, 3, 3) fused leg velocity in base and its
    covariance; step: (N,) compute time of the step, s; nlo_q, nlo_b: (N, 4), (N, 3) the NLO;
    reset: (N,) the XKF was reset to the NLO at this step; slip_stat: (N, L) the slip test's
    statistic (the χ² gate's d², or the foot speed in m/s), NaN where the leg is not tested.
    """

    p: F64
    q: F64
    v: F64
    b: F64
    cov_p: F64
    cov_v: F64
    cov_att: F64
    slip: BoolA
    leg_v: F64
    leg_cov: F64
    step: F64
    nlo_q: F64
    nlo_b: F64
    reset: BoolA
    slip_stat: F64


AID_CONSTANT = 0  # f_b against (0, 0, g)
AID_LEG_OBSERVER = 1  # gravity in the base from the leg-velocity translational observer
AID_KF = 2  # world specific force from the fusion KF (loop through the XKF)


class Attitude(NamedTuple):
    """NLO estimate (R_bar (3, 3), q_bar (4,), b_bar (3,)) and XKF estimate (q_hat (4,), b_hat
    (3,), P_att (6, 6) over [δθ_b, δb]); the initial state (each step returns new arrays)."""

    R_bar: F64
    q_bar: F64
    b_bar: F64
    q_hat: F64
    b_hat: F64
    P_att: F64


class Fusion(NamedTuple):
    """The [p, v] KF's arrays, updated in place (u_prev is replaced every step).

    x: (6,) [p_w, v_w]; P: (6, 6); C: (6, 3) cov([p, v], camera drift e); Pee, cam_pos_cov:
    (3, 3) drift and white-noise covariance of a camera position; cam_vel_cov: (3, 3); u_prev:
    (3,) world acceleration input at the previous step; a_w: (3,) world acceleration of the
    KF velocity over the last step (aiding), m/s²; v_prev: (3,) velocity after the last step.
    D, Ca, Paa: the attitude error a = [δ_x, δ_y, ψ] (base tilt offset, world yaw error, rad)
    that the KF does not model: D (6, 6) cov of the state error it causes, Ca (6, 3) that
    error's covariance with a, Paa (3, 3) cov(a); the reported covariance is P + D (§7.6).
    K: (6, 3) scratch for the gain.
    """

    x: F64
    P: F64
    C: F64
    Pee: F64
    cam_pos_cov: F64
    cam_vel_cov: F64
    u_prev: F64
    a_w: F64
    v_prev: F64
    D: F64
    Ca: F64
    Paa: F64
    K: F64


class Legs(NamedTuple):
    """Per-leg slip debouncer state and scratch, (L,) or (L, 3), updated in place: counters
    (samples above the entry threshold), kin_slip (flagged by the kinematic test), age
    (samples suspect or flagged, for the report), flag (this step's slip for the estimate),
    use, v_legs."""

    counters: NDArray[np.int64]
    kin_slip: BoolA
    age: NDArray[np.int64]
    flag: BoolA
    use: BoolA
    v_legs: F64


class Anchor(NamedTuple):
    """The camera odometry frame o in the filter's world, updated in place: step (1,), the first
    camera step (−1 before), R_wo (3, 3), p_wo (3,), and the pseudo-magnetometer's world
    reference m_n (3,)."""

    step: NDArray[np.int64]
    R_wo: F64
    p_wo: F64
    m_n: F64


# The step functions take plain arrays, not the named tuples, and are inlined into run_filter:
# reading an array field of a tuple, or passing an array into a compiled call, costs an atomic
# reference-count pair that the compiler does not remove, which made the loop 20-40 % slower
# (9 µs instead of 6.6 µs per step on rocks). run_filter unpacks the tuples once, before the loop.


@njit(cache=True)
def _reset_att_cov(P_att, par):
    P_att[:, :] = 0.0
    for i in range(3):
        P_att[i, i] = par.p0_att
        P_att[3 + i, 3 + i] = par.p0_bias


@njit(cache=True, inline="always")
def attitude_step(
    par, h, w_mid, f_b, imu_ok, q_extra, m_b, cam_mag, fresh, m_n, f_ref,
    R_bar, q_bar, b_bar, q_hat0, b_hat0, P_att0,
):  # fmt: skip
    """NLO then XKF over one step; returns the new state (R_bar, q_bar, b_bar, q_hat, b_hat,
    P_att), as in :class:`Attitude`.

    par: :class:`FilterParams`; h: the step, s; w_mid: (3,) mean gyro over the step, rad/s;
    f_b: (3,) specific force; imu_ok: the step has an accelerometer sample; q_extra: added
    attitude process density, rad²/s; m_b: (3,) pseudo-magnetometer in base (the camera's, or
    self-referenced R̄^T m_n without it); cam_mag: m_b is the camera's; fresh: a new camera
    sample; m_n: (3,) its world reference; f_ref: (3,) world specific force, the gravity
    reference of f_b (f_b: the accelerometer, or minus the leg observer's gravity); R_bar ...
    P_att0: the state before the step. The XKF is reset to the NLO when they differ by more
    than ``reset_angle_deg``; the last value returned says whether it was.
    """
    if imu_ok:
        R_new, b_new = nlo_step(
            R_bar,
            b_bar,
            w_mid,
            f_b,
            m_b,
            m_n,
            h,
            par.k_p,
            par.k_i,
            par.b_max,
            cam_mag,
            f_ref,
            par.bias_gate,
        )
    else:  # no accelerometer: propagate only
        R_new, b_new = mm3(R_bar, exp_so3((w_mid - b_bar) * h)), b_bar.copy()
    q_new = quat_continuous(R_new, q_bar)
    z_f = f_b / np.sqrt(dot3(f_b, f_b))
    z_m = m_b / np.sqrt(dot3(m_b, m_b))
    r_m = par.r_mag_camera if fresh else par.r_mag_self
    q_att = par.q_att + q_extra
    if h > par.gap_s:  # the rotation across an unbridged gap is unknown
        q_att += par.gap_gyro_std**2
    q_hat, b_hat, P_att = xkf_step(
        q_hat0, b_hat0, P_att0, R_bar, b_bar, R_new, q_new, b_new, w_mid, h,
        z_f, z_m, m_n, True, par.r_acc, r_m, q_att, par.q_bias, imu_ok, f_ref,
    )  # fmt: skip
    reset = abs(q_new[0] * q_hat[0] + dot3(q_new[1:], q_hat[1:])) < par.reset_cos
    if reset:
        q_hat = q_new.copy()
        b_hat = b_new.copy()
        _reset_att_cov(P_att, par)
    return R_new, q_new, b_new, q_hat, b_hat, P_att, reset


@njit(cache=True, inline="always")
def observer_predict(par, k, dt, omega, f_b, imu_ok, b_bar, obs_v, obs_g, obs_ok):
    """Leg observer prediction into step k ≥ 1 in the base frame, with ω = ω_meas − b̄ (the
    NLO's bias b_bar (3,), rad/s): v̇ = f_b − ω × v + g and ġ = −ω × g (gravity is constant in
    the world). No attitude estimate enters. obs_v (3,) base velocity in base, m/s, obs_g (3,)
    gravity R_wb^T g_w in base, m/s², obs_ok (1,) v initialised: updated in place. Returns −g
    (3,), m/s², the base vector the NLO compares with −g_w."""
    h = dt[k]
    w = 0.5 * (omega[k - 1] + omega[k]) - b_bar
    if imu_ok[k] and imu_ok[k - 1] and h <= par.gap_s:
        f_mid = 0.5 * (f_b[k - 1] + f_b[k])
        obs_v[:] = obs_v + h * (f_mid - cross(w, obs_v) + obs_g)
    else:
        obs_ok[0] = False  # no accelerometer: the velocity restarts at the next leg sample
    obs_g[:] = mv3(exp_so3(-w * h), obs_g)
    return -obs_g


@njit(cache=True, inline="always")
def observer_correct(par, h, v_leg, obs_v, obs_g, obs_ok):
    """Leg observer correction with the fused leg velocity v_leg (3,) in base, m/s, over a
    step of h s (the first sample initialises v). Error dynamics in the rotating frame:
    ė_v = e_g − k_v e_v, ė_g = −k_g e_v, exponentially stable for k_v, k_g > 0."""
    if not obs_ok[0]:
        obs_v[:] = v_leg
        obs_ok[0] = True
        return
    e = v_leg - obs_v
    obs_v[:] = obs_v + (h * par.obs_kv) * e
    obs_g[:] = obs_g + (h * par.obs_kg) * e


@njit(cache=True, inline="always")
def predict_step(par, k, dt, f_b, R_hat, g_w, with_imu, x, P, C, u_prev):
    """KF prediction into step k with u = R̂ f_b[k] + g_w (dt (N,), f_b (N, 3)); with_imu: IMU
    samples at both ends and no gap, else (k ≥ 1) an unknown acceleration of density
    ``gap_acc_std``; plus the position random walk ``leg_drift_q`` |v|² of the legs' slow
    error. x, P, C: as in :class:`Fusion`, updated in place; u_prev: (3,) u of the previous
    step. Returns u. The attitude-error part is :func:`attitude_error_predict`."""
    u = mv3(R_hat, f_b[k]) + g_w
    if with_imu:
        kf_predict(x, P, u_prev, u, dt[k], par.acc_density, C)
    elif k > 0:
        zero3 = np.zeros(3)
        kf_predict(x, P, zero3, zero3, dt[k], par.gap_acc_std, C)
    if k > 0 and par.leg_drift_q > 0.0:
        # the legs' slowly varying relative velocity error, which no velocity update reveals,
        # integrates into the position: a random walk of density leg_drift_q |v|² (m²/s)
        q = par.leg_drift_q * dot3(x[3:6], x[3:6]) * dt[k]
        for i in range(3):
            P[i, i] += q
    return u


@njit(cache=True, inline="always")
def attitude_error_predict(par, h, gyro_yaw, D, Ca, Paa):
    """The attitude error's covariance part over a step of h s (D, Ca, Paa as in
    :class:`Fusion`, in place): carried by Φ, and with gyro_yaw (no camera heading) the yaw
    error walks with density ``yaw_drift_q``."""
    if par.tilt_offset_var <= 0.0 and par.yaw_drift_q <= 0.0:
        return  # a = 0: D stays 0
    transition_propagate(D, Ca, h)
    if gyro_yaw:
        Paa[2, 2] += par.yaw_drift_q * h


@njit(cache=True, inline="always")
def legs_step(
    par, k, v_pre, p_feet, w_feet, radius, contact, cone, cov_legs, cov_gate, R_hat, b_hat,
    counters, kin_slip, age, flag, use, v_legs, x, P, C, slip, leg_v, leg_cov, slip_stat,
):  # fmt: skip
    """Leg odometry of step k with the slip test on the predicted velocity (the KF update is
    :func:`leg_update`); writes ``slip`` (N, L), ``leg_v`` (N, 3), ``leg_cov`` (N, 3, 3) and
    returns the number of legs used; ``slip_stat`` (N, L) gets the test's statistic. v_pre ...
    cov_legs: as in :class:`SensorInputs` (w_feet, radius: its w_feet, foot_radius); counters
    ... v_legs: the debouncers and scratch, as in :class:`Legs`; x, P, C: as in :class:`Fusion`.

    Drop mode: a leg whose foot speed is above v_slip but not yet debounced is a suspect:
    flagged only after n_debounce samples, but left out of the average already when clean legs
    remain, so a starting slide does not pull the velocity the test itself relies on. Inflate
    mode (the paper): every stance leg is averaged, R1 × slip_gain while any of them slips.

    The estimate acts on a slip after n_debounce samples; ``slip`` reports it only once the
    leg has been suspect or flagged for n_report samples (``report_s``), and then back to its
    first sample above the gate: a touchdown or lift-off transient is left out of the average
    without being called a slip.

    Each leg's velocity adds the rolling foot's term (ω_f,b − b̂) × (r R̂ᵀ e_z): the sphere's
    contact point, not its centre (the FK foot point), is at rest (docs/frontend.md §3.5).
    """
    v_pred = x[3:6].copy()
    n_b = R_hat[2, :].copy()  # the world up in the base, R̂ᵀ e_z
    test = par.slip_on and k > 0
    v_enter, v_leave, n_deb = par.v_slip, min(par.v_slip_leave, par.v_slip), par.n_debounce
    if par.slip_chi2:  # the statistic is the Mahalanobis norm √d², the thresholds alike
        v_enter = np.sqrt(par.chi2_enter)
        v_leave = np.sqrt(min(par.chi2_leave, par.chi2_enter))
    P_vv = P[3:6, 3:6].copy()  # the predicted base-velocity covariance
    any_good = False  # a stance leg without slip
    any_clean = False  # ... whose debouncer is also clear
    any_stance = False
    for leg in range(counters.shape[0]):
        v_legs[leg] = v_pre[k, leg] + cross(b_hat, p_feet[k, leg])
        if radius[leg] > 0.0:
            v_legs[leg] += rolling_velocity(w_feet[k, leg] - b_hat, radius[leg], n_b)
        stance = contact[k, leg]
        s = False
        if test and stance:
            if par.slip_chi2:
                d2 = foot_chi2_horizontal(v_pred, P_vv, R_hat, v_legs[leg], cov_gate[k, leg])
                speed = np.sqrt(d2)
                slip_stat[k, leg] = d2
            else:
                speed = foot_speed_horizontal(v_pred, R_hat, v_legs[leg])
                slip_stat[k, leg] = speed
            counters[leg], kin_slip[leg] = debounce_step(
                counters[leg], kin_slip[leg], speed, True, v_enter, v_leave, n_deb
            )
            s = kin_slip[leg] or cone[k, leg]
            age[leg] = age[leg] + 1 if (counters[leg] > 0 or kin_slip[leg]) else 0
        else:
            counters[leg] = 0
            kin_slip[leg] = False
            age[leg] = 0
        flag[leg] = s
        # reported: a cone violation at once, a kinematic slip once it has lasted n_report
        # samples, then from its first sample above the gate (the slip began there)
        slip[k, leg] = s and (cone[k, leg] or age[leg] >= par.n_report)
        if kin_slip[leg] and age[leg] == par.n_report:
            for j in range(max(0, k - age[leg] + 1), k):
                slip[j, leg] = True
        any_stance = any_stance or stance
        any_good = any_good or (stance and not s)
        any_clean = any_clean or (stance and not s and counters[leg] == 0)
    any_slip = False
    for leg in range(use.shape[0]):
        any_slip = any_slip or (contact[k, leg] and flag[leg])
        if par.slip_inflate:
            use[leg] = contact[k, leg]
        elif any_clean:
            use[leg] = contact[k, leg] and not flag[leg] and counters[leg] == 0
        elif any_good:
            use[leg] = contact[k, leg] and not flag[leg]
        else:
            use[leg] = contact[k, leg]
    gain = 1.0
    if (par.slip_inflate and any_slip) or (any_stance and not any_good):
        gain = par.slip_gain  # slipping legs in the average: keep them, trust them less
    v_b, cov_b, n_s = fuse_legs(v_legs, cov_legs[k], use)
    cov_b *= gain
    leg_v[k] = v_b
    leg_cov[k] = cov_b
    return n_s


@njit(cache=True, inline="always")
def leg_update(par, k, v_b, cov_b, R_hat, x, P, C, D, Ca, Paa, K):
    """KF velocity update z1 = R̂ v_b with the fused leg velocity v_b (3,) in base and its
    covariance cov_b (3, 3) (at step 0 it sets the velocity). z1 is also off by the attitude
    error a, which the gain does not model but the reported covariance does: the tilt offset δ
    rotates v_b in the base, R̂ (δ × v_b) = −R̂ S(v_b) δ, and the yaw error ψ turns z1 about
    world z, ψ e_z × z1 (docs/frontend.md §7.6). x ... K: as in :class:`Fusion`, in place."""
    z = mv3(R_hat, v_b)
    if k == 0:
        x[3:6] = z
        return
    kf_update(x, P, z, mmt3(mm3(R_hat, cov_b), R_hat), 3, C, K)
    if par.tilt_offset_var <= 0.0 and par.yaw_drift_q <= 0.0:
        return  # a = 0: D stays 0
    Ha = np.zeros((3, 3))  # columns: δ_x, δ_y (−R̂ S(v_b) e_x, e_y), ψ (e_z × z1)
    for i in range(3):
        Ha[i, 0] = R_hat[i, 2] * v_b[1] - R_hat[i, 1] * v_b[2]
        Ha[i, 1] = R_hat[i, 0] * v_b[2] - R_hat[i, 2] * v_b[0]
    Ha[0, 2], Ha[1, 2] = -z[1], z[0]
    consider_update(D, Ca, K, 3, Ha, Paa)


@njit(cache=True, inline="always")
def camera_step(
    par, k, cam_R, cam_p, cam_v, drift, R_hat, x, P, C, Pee, cam_pos_cov, cam_vel_cov,
    step, R_wo, p_wo, m_n, D, Ca, Paa, K,
):  # fmt: skip
    """Camera velocity and position updates of a step k with a camera sample; the odometry
    frame o is anchored to the filter's pose at the first camera step.

    cam_R ... drift: as in :class:`CameraInputs`; x ... cam_vel_cov and D ... K: as in
    :class:`Fusion`; step ... m_n: as in :class:`Anchor`, updated in place.
    """
    if step[0] < 0:
        step[0] = k
        R_wo[:, :] = mmt3(R_hat, cam_R[k])
        p_wo[:] = x[0:3] - mv3(R_wo, cam_p[k])
        x_o = np.zeros(3)
        x_o[0] = 1.0
        m_n[:] = mv3(R_wo, x_o)
    zero3 = np.zeros((3, 3))  # the camera does not see the attitude error
    att_err = par.tilt_offset_var > 0.0 or par.yaw_drift_q > 0.0  # else D stays 0
    if par.use_cam_vel:
        kf_update(x, P, mv3(R_wo, cam_v[k]), cam_vel_cov, 3, C, K)
        if att_err:
            consider_update(D, Ca, K, 3, zero3, Paa)
    if par.use_cam_pos and step[0] < k:
        for i in range(3):
            cam_pos_cov[i, i] = par.cam_pos_var
            Pee[i, i] = drift[k, i]
        z = mv3(R_wo, cam_p[k]) + p_wo
        kf_update_camera_position(x, P, C, Pee, z, cam_pos_cov, K)
        if att_err:
            consider_update(D, Ca, K, 0, zero3, Paa)


@njit(cache=True)
def _initial_state(par, sens, g_w):
    """Attitude, KF and leg state before the first step."""
    R_bar = sens.R0.copy()
    q_bar = rot_to_quat(R_bar)
    P_att = np.zeros((6, 6))
    _reset_att_cov(P_att, par)
    att = Attitude(R_bar, q_bar, np.zeros(3), q_bar.copy(), np.zeros(3), P_att)
    P = np.zeros((6, 6))
    for i in range(3):
        P[i, i] = par.p0_pos
        P[3 + i, 3 + i] = par.p0_vel
    Paa = np.zeros((3, 3))  # the tilt offset is there from the start, the yaw error is not
    Paa[0, 0] = par.tilt_offset_var
    Paa[1, 1] = par.tilt_offset_var
    kf = Fusion(
        np.zeros(6), P, np.zeros((6, 3)), np.zeros((3, 3)), np.zeros((3, 3)),
        par.cam_vel_var * np.eye(3), mv3(R_bar, sens.f_b[0]) + g_w, np.zeros(3), np.zeros(3),
        np.zeros((6, 6)), np.zeros((6, 3)), Paa, np.zeros((6, 3)),
    )  # fmt: skip
    n_legs = sens.contact.shape[1]
    legs = Legs(
        np.zeros(n_legs, dtype=np.int64),
        np.zeros(n_legs, dtype=np.bool_),
        np.zeros(n_legs, dtype=np.int64),
        np.zeros(n_legs, dtype=np.bool_),
        np.zeros(n_legs, dtype=np.bool_),
        np.empty((n_legs, 3)),
    )
    x_o = np.zeros(3)
    x_o[0] = 1.0
    anc = Anchor(np.full(1, -1, dtype=np.int64), np.eye(3), np.zeros(3), x_o)
    return att, kf, legs, anc


@njit(cache=True)
def run_filter(par, sens, cam, out):
    """Run the filter over all N steps; fills ``out``. Returns the anchor step (the first camera
    step, −1 without camera).

    par: :class:`FilterParams`; sens: :class:`SensorInputs`; cam: :class:`CameraInputs`; out:
    :class:`KernelOutputs`.
    """
    n = sens.dt.shape[0]
    g_w = np.zeros(3)
    g_w[2] = -par.gravity
    att, kf, legs, anc = _initial_state(par, sens, g_w)
    # The leg observer's state; its gravity starts from the first accelerometer sample, not
    # from R0: it is an estimator of its own, and a wrong initial attitude must not enter it.
    obs_v = np.zeros(3)
    obs_g = -sens.f_b[0] if sens.imu_ok[0] else mtv3(att.R_bar, g_w)
    obs_ok = np.zeros(1, dtype=np.bool_)
    # Every field is unpacked once, here (see the note above attitude_step); the state arrays
    # are updated in place.
    dt, imu_ok, omega, f_b, q_extra = sens.dt, sens.imu_ok, sens.omega, sens.f_b, sens.q_att_extra
    v_pre, p_feet, contact, cone = sens.v_legs_pre, sens.p_feet, sens.contact, sens.cone
    cov_legs, cov_gate = sens.cov_legs, sens.cov_gate
    w_feet, radius = sens.w_feet, sens.foot_radius
    cam_ok, cam_R, cam_p, cam_v, drift = cam.ok, cam.R, cam.p, cam.v, cam.pos_drift_var
    mag_b, mag_ok = cam.mag_b, cam.mag_ok
    R_bar, q_bar, b_bar, q_hat, b_hat, P_att = att
    x, P, C, Pee, cam_pos_cov, cam_vel_cov, u_prev, a_w, v_prev, D, Ca, Paa, K_s = kf
    counters, kin_slip, age, flag, use, v_legs = legs
    anchor, R_wo, p_wo, m_n = anc
    out_p, out_q, out_v, out_b, out_cov_p, out_cov_v, out_cov_att = (
        out.p, out.q, out.v, out.b, out.cov_p, out.cov_v, out.cov_att
    )  # fmt: skip
    slip, leg_v, leg_cov, step_s = out.slip, out.leg_v, out.leg_cov, out.step
    out_nlo_q, out_nlo_b, out_reset, slip_stat = out.nlo_q, out.nlo_b, out.reset, out.slip_stat
    unaided_s = 1e9
    aid_elapsed = 0.0  # s since v_prev
    for k in range(n):
        t_start = monotonic_ns()
        # The step has IMU samples at both ends and no gap between them.
        with_imu = k > 0 and imu_ok[k] and imu_ok[k - 1] and dt[k] <= par.gap_s
        reset = False
        cam_mag = anchor[0] >= 0 and mag_ok[k]
        if k > 0:
            m_b = mag_b[k] if cam_mag else mtv3(R_bar, m_n)  # self-reference without camera
            f_att = f_b[k]
            if par.aid_mode == AID_LEG_OBSERVER:
                f_att = observer_predict(
                    par, k, dt, omega, f_b, imu_ok, b_bar, obs_v, obs_g, obs_ok
                )
            R_bar, q_bar, b_bar, q_hat, b_hat, P_att, reset = attitude_step(
                par, dt[k], 0.5 * (omega[k - 1] + omega[k]), f_att, imu_ok[k], q_extra[k], m_b,
                cam_mag, cam_mag and cam_ok[k], m_n, a_w - g_w,  # f_ref: the world specific force
                R_bar, q_bar, b_bar, q_hat, b_hat, P_att,
            )  # fmt: skip
        R_hat = quat_to_rot(q_hat)
        u_prev = predict_step(par, k, dt, f_b, R_hat, g_w, with_imu, x, P, C, u_prev)
        if k > 0:
            attitude_error_predict(par, dt[k], not cam_mag, D, Ca, Paa)
        n_s = legs_step(
            par, k, v_pre, p_feet, w_feet, radius, contact, cone, cov_legs, cov_gate, R_hat, b_hat,
            counters, kin_slip, age, flag, use, v_legs, x, P, C, slip, leg_v, leg_cov, slip_stat,
        )  # fmt: skip
        if n_s > 0:
            leg_update(par, k, leg_v[k], leg_cov[k], R_hat, x, P, C, D, Ca, Paa, K_s)
        if par.aid_mode == AID_LEG_OBSERVER and n_s > 0:
            observer_correct(par, dt[k], leg_v[k], obs_v, obs_g, obs_ok)
        if cam_ok[k]:
            camera_step(
                par, k, cam_R, cam_p, cam_v, drift, R_hat, x, P, C, Pee, cam_pos_cov,
                cam_vel_cov, anchor, R_wo, p_wo, m_n, D, Ca, Paa, K_s,
            )  # fmt: skip
        # gravity_reference kf_acceleration only: the velocity-corrected KF's acceleration makes
        # the gravity reference of the next attitude step a world specific force. Without a
        # velocity measurement for aid_timeout_s it falls back to quasi-static (a = 0). The
        # difference spans at least aid_min_dt: on bursts of stamps microseconds apart (the real
        # iCub) a one-step difference divides the velocity noise by ~0 and tilts the attitude.
        aided = n_s > 0 or (cam_ok[k] and par.use_cam_vel)
        unaided_s = 0.0 if aided else unaided_s + dt[k]
        fresh = unaided_s <= par.aid_timeout_s
        if par.aid_mode == AID_KF and k > 0 and dt[k] > 0.0 and with_imu and fresh:
            aid_elapsed += dt[k]
            if aid_elapsed >= par.aid_min_dt:
                for i in range(3):
                    a_w[i] = (x[3 + i] - v_prev[i]) / aid_elapsed
                v_prev[:] = x[3:6]
                aid_elapsed = 0.0
        else:
            a_w[:] = 0.0
            v_prev[:] = x[3:6]
            aid_elapsed = 0.0
        out_p[k] = x[0:3]
        out_v[k] = x[3:6]
        out_q[k] = q_hat
        out_b[k] = b_hat
        out_cov_p[k] = P[0:3, 0:3] + D[0:3, 0:3]
        out_cov_v[k] = P[3:6, 3:6] + D[3:6, 3:6]
        out_cov_att[k] = P_att[0:3, 0:3]
        out_nlo_q[k] = q_bar
        out_nlo_b[k] = b_bar
        out_reset[k] = reset
        step_s[k] = (monotonic_ns() - t_start) * 1e-9
    return anchor[0]


_BOOL_FIELDS = frozenset({"imu_ok", "contact", "cone", "ok", "mag_ok", "slip"})
_Inputs = TypeVar("_Inputs", SensorInputs, CameraInputs)


def contiguous(inputs: _Inputs) -> _Inputs:
    """The same inputs as C-contiguous float64 (bool for flags) arrays, the compiled layout."""
    return type(inputs)._make(
        np.ascontiguousarray(v, dtype=np.bool_ if f in _BOOL_FIELDS else np.float64)
        for f, v in zip(inputs._fields, inputs, strict=True)
    )


def run_kernel(par: FilterParams, sens: SensorInputs, cam: CameraInputs) -> KernelOutputs:
    """Allocate the outputs for N steps and L legs and run the compiled loop over them."""
    n, n_legs = sens.contact.shape
    out = KernelOutputs(
        p=np.zeros((n, 3)),
        q=np.zeros((n, 4)),
        v=np.zeros((n, 3)),
        b=np.zeros((n, 3)),
        cov_p=np.zeros((n, 3, 3)),
        cov_v=np.zeros((n, 3, 3)),
        cov_att=np.zeros((n, 3, 3)),
        slip=np.zeros((n, n_legs), dtype=np.bool_),
        leg_v=np.zeros((n, 3)),
        leg_cov=np.zeros((n, 3, 3)),
        step=np.zeros(n),
        nlo_q=np.zeros((n, 4)),
        nlo_b=np.zeros((n, 3)),
        reset=np.zeros(n, dtype=np.bool_),
        slip_stat=np.full((n, n_legs), np.nan),
    )
    run_filter(par, sens, cam, out)
    return out
