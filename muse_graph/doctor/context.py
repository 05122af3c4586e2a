"""What several checks share: the recording, the robot, the rest, and the legs' kinematics on
the IMU clock (computed once, on first use)."""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

from muse_graph.config import Config
from muse_graph.doctor.rest_window import RestWindow, find_rest_window
from muse_graph.frontend.leg_odometry import finite_difference_velocity, leg_velocities
from muse_graph.frontend.resample import interp_columns
from muse_graph.recording import Recording

if TYPE_CHECKING:
    from muse_graph.robot import RobotModel

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]


@dataclass(frozen=True)
class Kinematics:
    """The legs on the IMU stamps inside the imu/joints overlap (M samples, L legs).

    idx (M,): IMU sample indices. t_s (M,): s from the first IMU sample. omega_b, f_b (M, 3):
    gyro (rad/s) and specific force (m/s²) rotated into the base by T_b_imu (no lever arm).
    p (M, L, 3): feet in base, m. v (M, L, 3): each leg's base velocity −(J q̇ + ω × p), m/s.
    """

    idx: NDArray[np.intp]
    t_s: F64
    omega_b: F64
    f_b: F64
    p: F64
    v: F64


@dataclass
class DoctorInput:
    """The recording under examination and its robot (None when it could not be loaded)."""

    rec: Recording
    cfg: Config
    robot: RobotModel | None = None
    robot_error: str | None = None
    notes: list[str] = field(default_factory=list)

    @cached_property
    def rest(self) -> RestWindow | None:
        return find_rest_window(self.rec)

    @property
    def R_bi(self) -> F64:
        """Rotation of the IMU frame into the base (3, 3), from the resolved T_b_imu."""
        return np.asarray(self.rec.meta.T_b_imu, dtype=float)[:3, :3]

    @cached_property
    def kin(self) -> Kinematics:
        """Leg kinematics on the IMU clock (needs the robot and matching joint names)."""
        assert self.robot is not None
        robot, imu, js = self.robot, self.rec.imu, self.rec.joints
        lo, hi = max(imu.t_ns[0], js.t_ns[0]), min(imu.t_ns[-1], js.t_ns[-1])
        idx = np.flatnonzero((imu.t_ns >= lo) & (imu.t_ns <= hi))
        t = imu.t_ns[idx]
        jmap = robot.joint_map(js.names, unknown="ignore")
        q = interp_columns(js.t_ns, js.q, t)
        lo_cfg = self.cfg.frontend.leg_odometry
        if js.dq is not None and lo_cfg.dq_source != "finite_difference":
            dq = interp_columns(js.t_ns, js.dq, t)
        else:
            fd = finite_difference_velocity(js.t_ns, js.q, lo_cfg.dq_cutoff_hz)
            dq = interp_columns(js.t_ns, fd, t)
        q_all, v_all = jmap.to_q(q), jmap.to_v(dq)
        p, J = robot.leg_kinematics(q_all)
        omega_b = imu.gyro[idx] @ self.R_bi.T
        f_b = imu.acc[idx] @ self.R_bi.T
        v = leg_velocities(p, J, v_all, omega_b)
        t_s = (t - imu.t_ns[0]).astype(np.float64) * 1e-9
        return Kinematics(idx, t_s, omega_b, f_b, np.asarray(p), v)
