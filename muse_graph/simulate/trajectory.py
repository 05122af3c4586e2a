"""The base trajectory: a degree-5 interpolating B-spline of position and ZYX Euler angles.

The spline *is* the ground truth, so velocity, acceleration, angular velocity and angular
acceleration are its exact analytic derivatives, and every sensor derived from them is
consistent to rounding. R_wb = Rz(yaw) Ry(pitch) Rx(roll); the body rates follow from the
Euler-rate matrix of that sequence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.interpolate import BSpline, make_interp_spline
from scipy.ndimage import gaussian_filter1d

from muse_graph.simulate.config import GaitConfig, MotionConfig
from muse_graph.simulate.smooth import smoothstep
from muse_graph.simulate.terrain import Terrain

F64 = NDArray[np.float64]

KNOT_RATE = 100.0  # Hz of the spline's data points: fine for 4 Hz bobbing, cheap for 10 min
MARGIN = 1.0  # s of trajectory before t = 0 and after the end (finite-difference stencils)


def euler_to_rot(rpy: ArrayLike) -> F64:
    """R_wb (..., 3, 3) of ZYX Euler angles (..., 3) = (roll, pitch, yaw), rad."""
    e = np.asarray(rpy, dtype=float)
    cr, sr = np.cos(e[..., 0]), np.sin(e[..., 0])
    cp, sp = np.cos(e[..., 1]), np.sin(e[..., 1])
    cy, sy = np.cos(e[..., 2]), np.sin(e[..., 2])
    R = np.empty((*e.shape[:-1], 3, 3))
    R[..., 0, 0] = cy * cp
    R[..., 0, 1] = cy * sp * sr - sy * cr
    R[..., 0, 2] = cy * sp * cr + sy * sr
    R[..., 1, 0] = sy * cp
    R[..., 1, 1] = sy * sp * sr + cy * cr
    R[..., 1, 2] = sy * sp * cr - cy * sr
    R[..., 2, 0] = -sp
    R[..., 2, 1] = cp * sr
    R[..., 2, 2] = cp * cr
    return R


def body_rates(rpy: F64, drpy: F64, ddrpy: F64) -> tuple[F64, F64]:
    """Body angular velocity and acceleration (N, 3) in the base frame, rad/s and rad/s².

    omega_b = E(roll, pitch) d(rpy)/dt for the ZYX sequence, and its time derivative.
    """
    r, p = rpy[:, 0], rpy[:, 1]
    dr, dp, dy = drpy[:, 0], drpy[:, 1], drpy[:, 2]
    ddr, ddp, ddy = ddrpy[:, 0], ddrpy[:, 1], ddrpy[:, 2]
    cr, sr, cp, sp = np.cos(r), np.sin(r), np.cos(p), np.sin(p)
    w = np.column_stack(
        [
            dr - dy * sp,
            dp * cr + dy * sr * cp,
            -dp * sr + dy * cr * cp,
        ]
    )
    dw = np.column_stack(
        [
            ddr - ddy * sp - dy * dp * cp,
            ddp * cr - dp * dr * sr + ddy * sr * cp + dy * dr * cr * cp - dy * dp * sr * sp,
            -ddp * sr - dp * dr * cr + ddy * cr * cp - dy * dr * sr * cp - dy * dp * cr * sp,
        ]
    )
    return w, dw


@dataclass(frozen=True)
class BaseState:
    """Exact base state at times t (N,) s.

    p, v, a: (N, 3) position, velocity, acceleration of the base origin in the world, SI.
    rpy: (N, 3) ZYX Euler angles, rad. R: (N, 3, 3) R_wb. w_b, dw_b: (N, 3) angular velocity
    and acceleration of the base, expressed in the base frame.
    """

    t: F64
    p: F64
    v: F64
    a: F64
    rpy: F64
    R: F64
    w_b: F64
    dw_b: F64


class BaseTrajectory:
    """The spline trajectory. ``state(t)`` evaluates it; ``climb_rate(t)`` is |dz/dt| of the
    terrain-following height alone (without gait bobbing), m/s, used by the camera drift."""

    def __init__(self, t_knots: F64, pos: F64, rpy: F64, z_terrain: F64) -> None:
        self._spl: BSpline = make_interp_spline(t_knots, np.column_stack([pos, rpy]), k=5)
        self._d1 = self._spl.derivative(1)
        self._d2 = self._spl.derivative(2)
        self._zt = make_interp_spline(t_knots, z_terrain, k=5).derivative(1)

    def state(self, t: ArrayLike) -> BaseState:
        """Base state at times t (N,) s."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        y0, y1, y2 = self._spl(tt), self._d1(tt), self._d2(tt)
        rpy = y0[:, 3:]
        w, dw = body_rates(rpy, y1[:, 3:], y2[:, 3:])
        return BaseState(
            t=tt,
            p=y0[:, :3],
            v=y1[:, :3],
            a=y2[:, :3],
            rpy=rpy,
            R=euler_to_rot(rpy),
            w_b=w,
            dw_b=dw,
        )

    def climb_rate(self, t: ArrayLike) -> F64:
        """|d z_terrain / dt| (N,) m/s: how fast the base climbs or descends with the terrain."""
        return np.abs(np.asarray(self._zt(np.asarray(t, dtype=float)), dtype=float))


def heading_and_speed(t: F64, motion: MotionConfig, stand_time: float) -> tuple[F64, F64]:
    """Yaw (N,) rad and forward speed (N,) m/s at times t (N,): smooth ramps and turns."""
    speed = motion.speed * smoothstep((t - stand_time) / motion.ramp_time)
    yaw = np.zeros_like(t)
    for t0, dyaw, dur in motion.turns:
        yaw += dyaw * smoothstep((t - t0) / dur)
    return yaw, speed


def build_trajectory(
    motion: MotionConfig,
    gait: GaitConfig,
    terrain: Terrain,
    feet_xy_b: F64,
    duration: float,
) -> BaseTrajectory:
    """Base trajectory over [-MARGIN, duration + MARGIN] s.

    feet_xy_b: (L, 2) nominal foot positions in the base frame (under the hips), m. The base
    height and attitude follow the terrain under those points, smoothed in time.
    """
    fine_rate = 1000.0
    tf = np.arange(-MARGIN, duration + MARGIN + 1e-9, 1.0 / fine_rate)
    yaw_f, speed_f = heading_and_speed(tf, motion, gait.stand_time)
    vel = speed_f[:, None] * np.column_stack([np.cos(yaw_f), np.sin(yaw_f)])
    xy_f = np.zeros_like(vel)
    xy_f[1:] = np.cumsum(0.5 * (vel[1:] + vel[:-1]), axis=0) / fine_rate
    step = round(fine_rate / KNOT_RATE)
    t = tf[::step]
    xy = xy_f[::step]
    yaw = yaw_f[::step]
    speed = speed_f[::step]

    # terrain under the nominal feet (heading frame only, to avoid a loop through the attitude)
    c, s = np.cos(yaw), np.sin(yaw)
    fx = xy[:, None, 0] + c[:, None] * feet_xy_b[None, :, 0] - s[:, None] * feet_xy_b[None, :, 1]
    fy = xy[:, None, 1] + s[:, None] * feet_xy_b[None, :, 0] + c[:, None] * feet_xy_b[None, :, 1]
    window = 0.3 if not terrain.stair_edges.size else float(np.min(np.diff(terrain.stair_edges)))
    h = terrain.mean_height(np.stack([fx, fy], axis=-1), window)  # (M, L)
    front, left = feet_xy_b[:, 0] > 0, feet_xy_b[:, 1] > 0
    lx = feet_xy_b[front, 0].mean() - feet_xy_b[~front, 0].mean()
    ly = feet_xy_b[left, 1].mean() - feet_xy_b[~left, 1].mean()
    z_t = h.mean(axis=1)
    pitch_t = -np.arctan2(h[:, front].mean(axis=1) - h[:, ~front].mean(axis=1), lx)
    roll_t = np.arctan2(h[:, left].mean(axis=1) - h[:, ~left].mean(axis=1), ly)
    sigma = motion.terrain_smoothing * KNOT_RATE
    z_t = gaussian_filter1d(z_t, sigma, mode="nearest")
    pitch_t = motion.attitude_gain * gaussian_filter1d(pitch_t, sigma, mode="nearest")
    roll_t = motion.attitude_gain * gaussian_filter1d(roll_t, sigma, mode="nearest")

    # gait-induced oscillations, scaled by how fast the robot walks
    env = speed / motion.speed if motion.speed > 0 and gait.gait != "stand" else np.zeros_like(t)
    steps = 2.0 if gait.gait == "trot" else 4.0
    ph = 2 * np.pi * (t - gait.stand_time) / gait.cycle_time
    z_osc = motion.bob_amplitude * env * np.sin(steps * ph)
    roll_osc = motion.roll_amplitude * env * np.sin(ph)
    pitch_osc = motion.pitch_amplitude * env * np.sin(steps * ph + 0.5 * np.pi)
    sway = motion.sway_amplitude * env * np.sin(ph)
    pos = np.column_stack(
        [xy[:, 0] - s * sway, xy[:, 1] + c * sway, z_t + motion.base_height + z_osc]
    )
    rpy = np.column_stack([roll_t + roll_osc, pitch_t + pitch_osc, yaw])
    return BaseTrajectory(t, pos, rpy, z_t)
