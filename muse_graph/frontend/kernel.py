"""The compiled per-step filter loop: NLO + XKF attitude, slip test, leg fusion and the [p, v] KF.

Everything that does not depend on the filter state is computed beforehand by the pipeline and
passed in as arrays at the IMU rate (N samples, L legs). Scalar settings travel in ``params``
(indices below). Outputs are written into preallocated arrays.
"""

from __future__ import annotations

import numpy as np
from numba import njit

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
from muse_graph.frontend.fusion import kf_predict, kf_update, kf_update_camera_position
from muse_graph.frontend.leg_odometry import fuse_legs
from muse_graph.frontend.slip import debounce_step, foot_speed_horizontal

# Indices into ``params``.
K_P, K_I, B_MAX = 0, 1, 2
Q_ATT, Q_BIAS, P0_ATT, P0_BIAS = 3, 4, 5, 6
R_ACC, R_MAG_CAM, R_MAG_SELF, RESET_THR = 7, 8, 9, 10
ACC_DENSITY, CAM_VEL_VAR, CAM_POS_VAR, P0_POS, P0_VEL = 11, 12, 13, 14, 15
SLIP_ON, V_SLIP, N_DEBOUNCE, SLIP_GAIN = 16, 17, 18, 19
USE_CAM_VEL, USE_CAM_POS, GRAVITY, V_SLIP_LEAVE = 20, 21, 22, 23
GAP_S, GAP_ACC_STD, GAP_GYRO_STD = 24, 25, 26
AID_ON, AID_TIMEOUT = 27, 28
N_PARAMS = 29


@njit(cache=True)
def run_filter(
    dt,
    imu_ok,
    q_att_extra,
    omega,
    f_b,
    mag_b,
    mag_ok,
    mag_fresh,
    cam_ok,
    cam_p,
    cam_R,
    cam_v,
    cam_pos_drift_var,
    p_feet,
    v_legs_pre,
    cov_legs,
    contact,
    cone,
    R0,
    params,
    out_p,
    out_q,
    out_v,
    out_b,
    out_cov_p,
    out_cov_v,
    out_cov_att,
    out_slip,
    out_leg_v,
    out_leg_cov,
    out_step,
    out_nlo_q,
    out_nlo_b,
):
    """Run the filter over all N samples; fills the ``out_*`` arrays. Returns the anchor index.

    dt: (N,) s since the previous sample (dt[0] unused); imu_ok: (N,) the step has an IMU sample
    (false: a step inside an IMU gap, at a joint stamp, with omega from the camera or
    interpolated and no accelerometer); q_att_extra: (N,) added attitude process density of the
    step, rad²/s; omega, f_b: (N, 3) gyro and specific force in base; mag_b: (N, 3) camera
    pseudo-magnetometer R_ob^T x_o in base, valid where mag_ok (N,), fresh camera sample where
    mag_fresh; cam_ok: (N,) a camera sample maps to this
    step; cam_p, cam_v: (N, 3) base position and velocity in the camera odometry frame o;
    cam_R: (N, 3, 3) R_ob; cam_pos_drift_var: (N, 3) camera position drift variance of the
    step per world axis, m² (grows with the path since the anchor; a consider state, not R3);
    p_feet: (N, L, 3) feet in base; v_legs_pre: (N, L, 3)
    −(J q̇ + ω_meas × p); cov_legs: (N, L, 3, 3); contact, cone: (N, L) bool; R0: (3, 3) initial
    R_wb. The anchor index is the first camera step (−1 without camera).
    """
    n = dt.shape[0]
    n_legs = contact.shape[1]
    g_w = np.zeros(3)
    g_w[2] = -params[GRAVITY]
    x_o = np.zeros(3)
    x_o[0] = 1.0
    k_p, k_i, b_max = params[K_P], params[K_I], params[B_MAX]
    slip_on = params[SLIP_ON] > 0.5
    n_deb = int(params[N_DEBOUNCE])
    v_enter, v_leave = params[V_SLIP], min(params[V_SLIP_LEAVE], params[V_SLIP])
    cam_vel_cov = params[CAM_VEL_VAR] * np.eye(3)
    cam_pos_cov = np.zeros((3, 3))
    C = np.zeros((6, 3))  # cov([p, v], camera drift e)
    Pee = np.zeros((3, 3))  # cov(e): the drift variance since the anchor

    R_bar = R0.copy()
    q_bar = rot_to_quat(R_bar)
    b_bar = np.zeros(3)
    q_hat = q_bar.copy()
    b_hat = np.zeros(3)
    P_att = np.zeros((6, 6))
    for i in range(3):
        P_att[i, i] = params[P0_ATT]
        P_att[3 + i, 3 + i] = params[P0_BIAS]
    x = np.zeros(6)
    P = np.zeros((6, 6))
    for i in range(3):
        P[i, i] = params[P0_POS]
        P[3 + i, 3 + i] = params[P0_VEL]
    m_n = x_o.copy()
    anchor = -1
    R_wo = np.eye(3)
    p_wo = np.zeros(3)
    counters = np.zeros(n_legs, dtype=np.int64)
    kin_slip = np.zeros(n_legs, dtype=np.bool_)
    use = np.zeros(n_legs, dtype=np.bool_)
    v_legs = np.empty((n_legs, 3))
    u_prev = mv3(R_bar, f_b[0]) + g_w
    zero3 = np.zeros(3)
    aid_on = params[AID_ON] > 0.5
    a_w = np.zeros(3)  # world acceleration of the KF velocity over the last step, m/s²
    v_prev = np.zeros(3)
    unaided_s = 1e9

    for k in range(n):
        t_start = monotonic_ns()
        # The step has IMU samples at both ends and no gap between them.
        with_imu = k > 0 and imu_ok[k] and imu_ok[k - 1] and dt[k] <= params[GAP_S]
        if k > 0:
            h = dt[k]
            w_mid = 0.5 * (omega[k - 1] + omega[k])
            cam_mag = anchor >= 0 and mag_ok[k]
            m_b = mag_b[k] if cam_mag else mtv3(R_bar, m_n)  # self-reference without camera
            f_ref = a_w - g_w  # world specific force: the attitude's gravity reference
            if imu_ok[k]:
                R_new, b_new = nlo_step(
                    R_bar, b_bar, w_mid, f_b[k], m_b, m_n, h, k_p, k_i, b_max, cam_mag, f_ref
                )
            else:  # no accelerometer: propagate only
                R_new, b_new = mm3(R_bar, exp_so3((w_mid - b_bar) * h)), b_bar.copy()
            q_new = quat_continuous(R_new, q_bar)
            fresh = cam_mag and mag_fresh[k]
            z_f = f_b[k] / np.sqrt(dot3(f_b[k], f_b[k]))
            z_m = m_b / np.sqrt(dot3(m_b, m_b))
            r_m = params[R_MAG_CAM] if fresh else params[R_MAG_SELF]
            q_att = params[Q_ATT] + q_att_extra[k]
            if h > params[GAP_S]:  # the rotation across an unbridged gap is unknown
                q_att += params[GAP_GYRO_STD] ** 2
            q_hat, b_hat, P_att = xkf_step(
                q_hat, b_hat, P_att, R_bar, b_bar, R_new, q_new, b_new, w_mid, h,
                z_f, z_m, m_n, True, params[R_ACC], r_m, q_att, params[Q_BIAS], imu_ok[k], f_ref,
            )  # fmt: skip
            R_bar, q_bar, b_bar = R_new, q_new, b_new
            if q_bar[0] * q_hat[0] + dot3(q_bar[1:], q_hat[1:]) < params[RESET_THR]:
                q_hat = q_bar.copy()
                b_hat = b_bar.copy()
                P_att[:, :] = 0.0
                for i in range(3):
                    P_att[i, i] = params[P0_ATT]
                    P_att[3 + i, 3 + i] = params[P0_BIAS]
        R_hat = quat_to_rot(q_hat)
        u = mv3(R_hat, f_b[k]) + g_w
        if with_imu:
            kf_predict(x, P, u_prev, u, dt[k], params[ACC_DENSITY], C)
        elif k > 0:
            # IMU samples missing: the acceleration is unknown (zero mean, larger density).
            kf_predict(x, P, zero3, zero3, dt[k], params[GAP_ACC_STD], C)
        u_prev = u
        v_pred = x[3:6].copy()

        # Leg odometry with the slip test on the predicted velocity. A leg whose foot speed is
        # above v_slip but not yet debounced is a suspect: flagged only after n_debounce
        # samples, but left out of the average already when clean legs remain, so a starting
        # slide does not pull the velocity the test itself relies on.
        any_good = False
        any_clean = False
        any_stance = False
        for leg in range(n_legs):
            v_legs[leg] = v_legs_pre[k, leg] + cross(b_hat, p_feet[k, leg])
            s = False
            if slip_on and contact[k, leg] and k > 0:
                speed = foot_speed_horizontal(v_pred, R_hat, v_legs[leg])
                counters[leg], kin_slip[leg] = debounce_step(
                    counters[leg], kin_slip[leg], speed, True, v_enter, v_leave, n_deb
                )
                s = kin_slip[leg] or cone[k, leg]
            else:
                counters[leg] = 0
                kin_slip[leg] = False
            out_slip[k, leg] = s
            any_stance = any_stance or contact[k, leg]
            any_good = any_good or (contact[k, leg] and not s)
            any_clean = any_clean or (contact[k, leg] and not s and counters[leg] == 0)
        gain = 1.0
        for leg in range(n_legs):
            if any_clean:
                use[leg] = contact[k, leg] and not out_slip[k, leg] and counters[leg] == 0
            elif any_good:
                use[leg] = contact[k, leg] and not out_slip[k, leg]
            else:
                use[leg] = contact[k, leg]
        if any_stance and not any_good:
            gain = params[SLIP_GAIN]  # only slipping legs remain: keep them, trust them less
        v_b, cov_b, n_s = fuse_legs(v_legs, cov_legs[k], use)
        cov_b *= gain
        out_leg_v[k] = v_b
        out_leg_cov[k] = cov_b
        if n_s > 0:
            if k == 0:
                x[3:6] = mv3(R_hat, v_b)
            else:
                kf_update(x, P, mv3(R_hat, v_b), mmt3(mm3(R_hat, cov_b), R_hat), 3, C)

        # Camera: anchored to the filter's pose at its first sample.
        if cam_ok[k]:
            if anchor < 0:
                anchor = k
                R_wo = mmt3(R_hat, cam_R[k])
                p_wo = x[0:3] - mv3(R_wo, cam_p[k])
                m_n = mv3(R_wo, x_o)
            if params[USE_CAM_VEL] > 0.5:
                kf_update(x, P, mv3(R_wo, cam_v[k]), cam_vel_cov, 3, C)
            if params[USE_CAM_POS] > 0.5 and anchor < k:
                for i in range(3):
                    cam_pos_cov[i, i] = params[CAM_POS_VAR]
                    Pee[i, i] = cam_pos_drift_var[k, i]
                kf_update_camera_position(x, P, C, Pee, mv3(R_wo, cam_p[k]) + p_wo, cam_pos_cov)

        # Acceleration aiding (Grip et al. 2015): the velocity-corrected KF's acceleration makes
        # the gravity reference of the next attitude step a world specific force. Without a
        # velocity measurement for aiding_timeout_s it falls back to quasi-static (a = 0).
        aided = n_s > 0 or (cam_ok[k] and params[USE_CAM_VEL] > 0.5)
        unaided_s = 0.0 if aided else unaided_s + dt[k]
        if aid_on and k > 0 and dt[k] > 0.0 and with_imu and unaided_s <= params[AID_TIMEOUT]:
            for i in range(3):
                a_w[i] = (x[3 + i] - v_prev[i]) / dt[k]
        else:
            a_w[:] = 0.0
        v_prev[:] = x[3:6]

        out_p[k] = x[0:3]
        out_v[k] = x[3:6]
        out_q[k] = q_hat
        out_b[k] = b_hat
        out_cov_p[k] = P[0:3, 0:3]
        out_cov_v[k] = P[3:6, 3:6]
        out_cov_att[k] = P_att[0:3, 0:3]
        out_nlo_q[k] = q_bar
        out_nlo_b[k] = b_bar
        out_step[k] = (monotonic_ns() - t_start) * 1e-9
    return anchor
