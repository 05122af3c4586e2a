"""Hand-built recordings with exact IMU readings: a quadruped whose four feet stay planted
while its base stands still or sways (translation and rotation) over them.

The base motion is analytic; the IMU (180 deg about y from the base, as in the simulator) reads
exactly f_imu = R_w,imu^T (a - g_w) and omega_imu. The body angular velocity is taken by central
differences of the analytic attitude at h = 1e-5 s (error ~1e-10 rad/s). Foot positions in the
base follow from the planted feet: p_b = R_wb^T (f_w - p_wb).
"""

from __future__ import annotations

import numpy as np

from muse_graph.geometry import pose_to_matrix, rot_to_quat, rot_to_rotvec, rotvec_to_rot
from muse_graph.recording import (
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)

LEGS = ("FL", "FR", "RL", "RR")
FEET_W = np.array([[0.24, 0.13, 0.0], [0.24, -0.13, 0.0], [-0.24, 0.13, 0.0], [-0.24, -0.13, 0.0]])
G = 9.81
R_B_IMU = rotvec_to_rot(np.array([0.0, np.pi, 0.0]))  # IMU upside down (180 deg about y)


def _attitude(t: np.ndarray, rot_amp: float) -> np.ndarray:
    """R_wb (N, 3, 3): a rotation vector oscillating on all three axes."""
    phi = rot_amp * np.stack(
        [np.sin(2.1 * t), 0.7 * np.sin(1.3 * t + 0.4), 0.5 * np.sin(0.9 * t)], -1
    )
    return rotvec_to_rot(phi)


def _position(t: np.ndarray, amp: float) -> tuple[np.ndarray, np.ndarray]:
    """Base position (N, 3) and acceleration (N, 3) in world: sinusoids about (0, 0, 0.4)."""
    w = np.array([1.7, 1.1, 2.3])
    a = amp * np.array([1.0, 0.8, 0.4])
    p = np.array([0.0, 0.0, 0.4]) + a * np.sin(w * t[:, None])
    acc = -a * w**2 * np.sin(w * t[:, None])
    return p, acc


def planted_recording(
    duration: float = 10.0,
    rate: float = 400.0,
    amp: float = 0.0,
    rot_amp: float = 0.0,
    lever: tuple[float, float, float] = (0.0, 0.0, 0.0),
) -> tuple[Recording, np.ndarray]:
    """(Recording, feet_b (N, 4, 3)): base swaying by ``amp`` m / ``rot_amp`` rad (0: still).

    ``lever`` is the IMU position in the base (m); its specific force then includes the
    lever-arm terms, computed exactly from the IMU point's own world motion.
    """
    n = round(duration * rate) + 1
    t_ns = np.arange(n, dtype=np.int64) * round(1e9 / rate) + 1_000_000_000
    t = (t_ns - t_ns[0]) * 1e-9
    r = np.asarray(lever, dtype=float)
    h = 1e-5
    R = _attitude(t, rot_amp)
    R_m, R_p = _attitude(t - h, rot_amp), _attitude(t + h, rot_amp)
    omega_b = rot_to_rotvec(np.swapaxes(R_m, -1, -2) @ R_p) / (2 * h)
    p, a_b = _position(t, amp)
    # IMU point p + R r: its acceleration by a second central difference of the analytic motion.
    hh = 1e-4

    def imu_point(tt: np.ndarray) -> np.ndarray:
        return _position(tt, amp)[0] + _attitude(tt, rot_amp) @ r

    a_imu = (imu_point(t + hh) - 2 * imu_point(t) + imu_point(t - hh)) / hh**2 if r.any() else a_b
    R_wi = R @ R_B_IMU
    f_imu = np.einsum("nji,nj->ni", R_wi, a_imu - np.array([0.0, 0.0, -G]))
    gyro = omega_b @ R_B_IMU  # omega_imu = R_b_imu^T omega_b
    # Velocity of the base origin in world, analytic derivative of _position.
    w = np.array([1.7, 1.1, 2.3])
    v = amp * np.array([1.0, 0.8, 0.4]) * w * np.cos(w * t[:, None])
    feet_b = np.einsum("nji,nlj->nli", R, FEET_W[None] - p[:, None, :])
    meta = Meta(
        sequence="planted",
        robot="aliengo",
        legs={leg: f"{leg}_foot" for leg in LEGS},
        T_b_imu=pose_to_matrix(r, rot_to_quat(R_B_IMU)),
        T_b_c=np.eye(4),
        extra={
            "imu_noise": {
                "acc_noise_density": 0.0,
                "gyro_noise_density": 0.0,
                "acc_bias_rw": 0.0,
                "gyro_bias_rw": 0.0,
            }
        },
    )
    force = np.zeros((n, 4, 3))
    force[..., 2] = 12.0 * G / 4  # weight shared by four feet (for the default contact test)
    rec = Recording(
        meta=meta,
        imu=ImuStream(t_ns=t_ns, acc=f_imu, gyro=gyro),
        joints=JointStream(t_ns=t_ns, names=("j",), q=np.zeros((n, 1))),
        feet=FeetStream(t_ns=t_ns, legs=LEGS, force=force),
        groundtruth=GroundTruthStream(t_ns=t_ns, position=p, quat=rot_to_quat(R), velocity=v),
    )
    return rec, feet_b
