"""Analytic recordings for back-end tests: constant body rate and constant world acceleration.

Truth: R_wb(t) = R0 Exp(ω_b t), p(t) = p0 + v0 t + ½ a_w t², v(t) = v0 + a_w t. The IMU (rotated
180° about y in the base, as in the simulator) reads f_imu = R_b_imuᵀ R_wbᵀ (a_w − g_w) and
ω_imu = R_b_imuᵀ ω_b. Optional constant biases are added in the IMU frame.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from muse_graph.geometry import matrix_to_pose7, pose_to_matrix, rot_to_quat, rotvec_to_rot
from muse_graph.recording import (
    CameraStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.track import FrontendTrack

G_W = np.array([0.0, 0.0, -9.81])
R_B_IMU = np.diag([-1.0, 1.0, -1.0])  # 180° about y


@dataclass
class Motion:
    omega_b: np.ndarray
    acc_w: np.ndarray
    v0: np.ndarray
    p0: np.ndarray
    R0: np.ndarray

    def state(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """R (N, 3, 3), p (N, 3), v (N, 3) at times t (N,) s."""
        R = self.R0 @ rotvec_to_rot(t[:, None] * self.omega_b)
        p = self.p0 + t[:, None] * self.v0 + 0.5 * t[:, None] ** 2 * self.acc_w
        v = self.v0 + t[:, None] * self.acc_w
        return R, p, v


DEFAULT_MOTION = Motion(
    omega_b=np.array([0.1, -0.2, 0.3]),
    acc_w=np.array([0.2, -0.1, 0.05]),
    v0=np.zeros(3),
    p0=np.array([1.0, 2.0, 0.5]),
    R0=rotvec_to_rot(np.array([0.05, -0.03, 0.4])),
)


def leg_track(t_ns: np.ndarray, R: np.ndarray, v: np.ndarray, sigma: float = 0.02) -> FrontendTrack:
    """A legs-only front-end track built from the truth: every sample has the exact base-frame
    velocity R_wbᵀ v_w with covariance sigma² I, all four legs in stance, no slip."""
    n = t_ns.size
    return FrontendTrack(
        t_ns=t_ns,
        legs=("FL", "FR", "RL", "RR"),
        contact=np.ones((n, 4), dtype=bool),
        slip=np.zeros((n, 4), dtype=bool),
        leg_velocity_b=np.einsum("nji,nj->ni", R, v),
        leg_velocity_cov_b=np.tile(np.eye(3) * sigma**2, (n, 1, 1)),
    )


def analytic_recording(
    duration: float = 4.0,
    rate: float = 250.0,
    motion: Motion = DEFAULT_MOTION,
    acc_bias: np.ndarray | None = None,
    gyro_bias: np.ndarray | None = None,
    camera_rate: float | None = 30.0,
    T_b_c: np.ndarray | None = None,
    drop: tuple[float, float] | None = None,
) -> tuple[Recording, FrontendTrack]:
    """A Recording (IMU, empty joints, ground truth at the IMU rate, optional camera) and the
    matching exact leg input. ``drop`` removes IMU samples with t in [t0, t1) s (a gap)."""
    n = round(duration * rate) + 1
    t_ns = np.arange(n, dtype=np.int64) * round(1e9 / rate) + 1_000_000_000
    t = (t_ns - t_ns[0]) * 1e-9
    R, p, v = motion.state(t)
    f_b = np.einsum("nji,j->ni", R, motion.acc_w - G_W)
    acc = f_b @ R_B_IMU  # f_imu = R_b_imuᵀ f_b, row-wise
    gyro = np.tile(motion.omega_b @ R_B_IMU, (n, 1))
    if acc_bias is not None:
        acc = acc + acc_bias
    if gyro_bias is not None:
        gyro = gyro + gyro_bias
    keep = np.ones(n, dtype=bool)
    if drop is not None:
        keep = (t < drop[0]) | (t >= drop[1])
    T_b_imu = np.eye(4)
    T_b_imu[:3, :3] = R_B_IMU
    if T_b_c is None:
        T_b_c = pose_to_matrix(
            np.array([0.3, 0.0, 0.1]), rot_to_quat(rotvec_to_rot([0.1, 0.2, -0.3]))
        )
    meta = Meta(sequence="analytic", legs={}, T_b_imu=T_b_imu, T_b_c=T_b_c)
    cam = None
    if camera_rate:
        tc_ns = t_ns[0] + np.arange(int(duration * camera_rate) + 1, dtype=np.int64) * round(
            1e9 / camera_rate
        )
        tc = (tc_ns - t_ns[0]) * 1e-9
        Rc, pc, _vc = motion.state(tc)
        T_wb = np.tile(np.eye(4), (tc.size, 1, 1))
        T_wb[:, :3, :3] = Rc
        T_wb[:, :3, 3] = pc
        # An odometry frame o that is not the world: T_oc = T_ow T_wb T_bc.
        T_o_w = pose_to_matrix(
            np.array([-0.5, 0.2, 0.1]), rot_to_quat(rotvec_to_rot([0.0, 0.0, 1.0]))
        )
        T_oc = T_o_w @ T_wb @ T_b_c
        pose7 = np.stack([matrix_to_pose7(T) for T in T_oc])
        cam = CameraStream(
            t_ns=tc_ns,
            position=pose7[:, :3],
            quat=pose7[:, 3:],
            lin_vel=np.zeros((tc.size, 3)),
            ang_vel=np.zeros((tc.size, 3)),
        )
    rec = Recording(
        meta=meta,
        imu=ImuStream(t_ns=t_ns[keep], acc=acc[keep], gyro=gyro[keep]),
        joints=JointStream(t_ns=t_ns[keep], names=(), q=np.zeros((int(keep.sum()), 0))),
        camera=cam,
        groundtruth=GroundTruthStream(t_ns=t_ns, position=p, quat=rot_to_quat(R), velocity=v),
    )
    return rec, leg_track(t_ns, R, v)
