"""Sensor models: ideal values from the exact state, then noise, bias and drift when enabled.

Every function takes the true quantities and a numpy Generator (None = ideal sensor).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy.interpolate import make_interp_spline

from muse_graph.geometry import quat_multiply, rot_to_quat, rotvec_to_rot
from muse_graph.simulate.config import CameraSimConfig, ImuSimConfig
from muse_graph.simulate.trajectory import BaseState, BaseTrajectory

F64 = NDArray[np.float64]
G_W = np.array([0.0, 0.0, -9.81])


def _rows(M: F64, v: F64) -> F64:
    """M (N, 3, 3) applied to rows of v (N, 3)."""
    return np.einsum("nij,nj->ni", M, v)


def _rows_t(M: F64, v: F64) -> F64:
    """M^T (N, 3, 3) applied to rows of v (N, 3)."""
    return np.einsum("nji,nj->ni", M, v)


def ideal_imu(st: BaseState, R_b_imu: F64, r_b: F64) -> tuple[F64, F64]:
    """Exact specific force and angular rate (N, 3) in the IMU frame, m/s² and rad/s.

    The IMU sits at r_b (3,) in the base with orientation R_b_imu (3, 3):
    a_imu,w = a + R_wb (ω̇ × r + ω × (ω × r)), f = R_w,imu^T (a_imu,w − g_w), gyro = R_b,imu^T ω_b.
    """
    r = np.broadcast_to(r_b, st.w_b.shape)
    lever_b = np.cross(st.dw_b, r) + np.cross(st.w_b, np.cross(st.w_b, r))
    a_imu_w = st.a + _rows(st.R, lever_b)
    f_b = _rows_t(st.R, a_imu_w - G_W)
    return f_b @ R_b_imu, st.w_b @ R_b_imu


def white(rng: np.random.Generator | None, shape: tuple[int, ...], std: float) -> F64:
    """Gaussian white noise of ``std`` (zeros for an ideal sensor)."""
    if rng is None or std == 0:
        return np.zeros(shape)
    return rng.normal(0.0, std, shape)


def _random_direction(rng: np.random.Generator) -> F64:
    v = rng.normal(size=3)
    return np.asarray(v / np.linalg.norm(v), dtype=float)


def imu_errors(
    rng: np.random.Generator | None, n: int, cfg: ImuSimConfig
) -> tuple[F64, F64, F64, F64]:
    """Accelerometer and gyro errors: (white_acc, bias_acc, white_gyro, bias_gyro), each (N, 3).

    Discrete white noise std = density · √rate; biases start at a random direction with the
    configured norm and walk with std = rw · √dt per sample.
    """
    dt = 1.0 / cfg.imu_rate
    if rng is None:
        z = np.zeros((n, 3))
        return z, z.copy(), z.copy(), z.copy()
    wa = white(rng, (n, 3), cfg.acc_noise_density * np.sqrt(cfg.imu_rate))
    wg = white(rng, (n, 3), cfg.gyro_noise_density * np.sqrt(cfg.imu_rate))
    ba0 = _random_direction(rng) * cfg.acc_bias_init
    bg0 = _random_direction(rng) * cfg.gyro_bias_init
    steps_a = white(rng, (n, 3), cfg.acc_bias_rw * np.sqrt(dt))
    steps_g = white(rng, (n, 3), cfg.gyro_bias_rw * np.sqrt(dt))
    steps_a[0] = steps_g[0] = 0.0
    ba = ba0 + np.cumsum(steps_a, axis=0)
    bg = bg0 + np.cumsum(steps_g, axis=0)
    if cfg.acc_bias_zero:
        ba[:] = 0.0
    if cfg.gyro_bias_zero:
        bg[:] = 0.0
    return wa, ba, wg, bg


def perturb_pose(
    rng: np.random.Generator | None, p: F64, q: F64, pos_std: float, rot_std: float
) -> tuple[F64, F64]:
    """Positions (N, 3) plus white noise, quaternions (N, 4) times Exp(white rotation noise)."""
    if rng is None:
        return p, q
    dp = white(rng, p.shape, pos_std)
    dq = rot_to_quat(rotvec_to_rot(white(rng, p.shape, rot_std)))
    return p + dp, quat_multiply(q, dq)


def _rot_z(psi: F64) -> F64:
    c, s = np.cos(psi), np.sin(psi)
    Rz = np.zeros((psi.size, 3, 3))
    Rz[:, 0, 0], Rz[:, 0, 1], Rz[:, 1, 0], Rz[:, 1, 1], Rz[:, 2, 2] = c, -s, s, c, 1.0
    return Rz


class CameraDrift:
    """T265-like drift of the camera's world pose, smooth so its derivative is exact.

    The reported camera position is p̃ = p + e(t) and its attitude R̃ = Rz(ψ(t)) R, where
    - ψ(t) drifts at ``camera_yaw_drift_rate`` (one random sign per recording);
    - e(t) integrates (Rz(ψ) − I) v_c, i.e. each step is walked in the drifted heading, plus a
      position drift growing at ``camera_drift_fraction`` of the horizontal speed in a slowly
      wandering horizontal direction, plus ``camera_vertical_drift`` times the climb rate with
      one random sign per recording.
    e and ψ are degree-5 splines; the reported twist is their exact derivative with the truth's.
    """

    def __init__(
        self,
        traj: BaseTrajectory,
        t_knots: F64,
        cfg: CameraSimConfig,
        rng: np.random.Generator | None,
        p_bc: F64,
    ) -> None:
        n = t_knots.size
        if rng is None:
            e = np.zeros((n, 3))
            psi = np.zeros(n)
        else:
            dt = np.diff(t_knots, prepend=t_knots[0])
            st = traj.state(t_knots)
            v_c = st.v + _rows(st.R, np.cross(st.w_b, np.broadcast_to(p_bc, st.w_b.shape)))
            speed_xy = np.linalg.norm(st.v[:, :2], axis=1)
            # direction angle: a random walk of ~1 rad per correlation time
            walk = rng.normal(0.0, 1.0, n) * np.sqrt(dt / cfg.camera_drift_correlation_time)
            ang = rng.uniform(-np.pi, np.pi) + np.cumsum(walk)
            sign_z = 1.0 if rng.random() < 0.5 else -1.0
            sign_yaw = 1.0 if rng.random() < 0.5 else -1.0
            psi = sign_yaw * cfg.camera_yaw_drift_rate * np.clip(t_knots, 0.0, None)
            rate = np.column_stack(
                [
                    cfg.camera_drift_fraction * speed_xy * np.cos(ang),
                    cfg.camera_drift_fraction * speed_xy * np.sin(ang),
                    sign_z * cfg.camera_vertical_drift * traj.climb_rate(t_knots),
                ]
            )
            rate += _rows(_rot_z(psi), v_c) - v_c
            e = np.zeros((n, 3))
            e[1:] = np.cumsum(0.5 * (rate[1:] + rate[:-1]) * dt[1:, None], axis=0)
        self._spl = make_interp_spline(t_knots, np.column_stack([e, psi]), k=5)
        self._d1 = self._spl.derivative(1)

    def apply(
        self, t: F64, p_wc: F64, R_wc: F64, v_wc: F64, w_wc: F64
    ) -> tuple[F64, F64, F64, F64]:
        """Drifted camera pose and twist in the world: (p̃ (N,3), R̃ (N,3,3), ṽ (N,3), ω̃ (N,3)).

        Inputs are the true camera position, rotation, world velocity and world angular rate.
        The drift is taken as zero at the first sample time so the anchor stays exact.
        """
        y = self._spl(t) - self._spl(t[:1])
        dy = self._d1(t)
        Rz = _rot_z(y[:, 3])
        z = np.array([0.0, 0.0, 1.0])
        p = p_wc + y[:, :3]
        R = Rz @ R_wc
        v = v_wc + dy[:, :3]
        w = _rows(Rz, w_wc) + dy[:, 3:4] * z
        return p, R, v, w
