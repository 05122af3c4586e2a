"""A hand-built, exactly known recording for pipeline tests: the robot stands with every foot
fixed on the ground while its base sways (translation and rotation, smooth sinusoids).

Independent of muse_graph.simulate: joint angles come from the robot's IK for the fixed world
feet, joint velocities from central differences of those IK solutions, the IMU from the
analytic motion (rotated into a 180°-about-y IMU frame), the camera from the true pose through a
T_b_c with a lever arm, expressed in an odometry frame o that is offset from the world.
At t = 0 the base is at the origin with yaw 0, so the filter's world equals the true world.
"""

from __future__ import annotations

import numpy as np

from muse_graph.geometry import quat_to_rot, rot_to_quat, rotvec_to_rot
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.robot import RobotModel

G = 9.81
AMP_P = np.array([0.05, 0.04, 0.03])  # m
FREQ_P = np.array([0.5, 0.7, 0.9])  # Hz
AMP_R = np.array([0.05, 0.04, 0.10])  # rad (roll, pitch, yaw angles of a rotation vector)
FREQ_R = np.array([0.4, 0.6, 0.3])  # Hz
T_B_IMU = np.diag([-1.0, 1.0, -1.0, 1.0])  # 180° about y, no translation
T_B_C = np.eye(4)
T_B_C[:3, :3] = rotvec_to_rot(np.array([0.0, 0.3, 0.1]))
T_B_C[:3, 3] = [0.3, 0.02, 0.05]
T_W_O = np.eye(4)  # camera odometry frame in the world (unknown to the filter)
T_W_O[:3, :3] = rotvec_to_rot(np.array([0.0, 0.0, 0.7]))
T_W_O[:3, 3] = [1.0, -2.0, 0.3]


def base_position(t: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """p, v, a (N, 3) of the base in the world; p(0) = 0."""
    w = 2 * np.pi * FREQ_P
    s = np.sin(w * t[:, None])
    c = np.cos(w * t[:, None])
    return AMP_P * s, AMP_P * w * c, -AMP_P * w**2 * s


def base_rotation(t: np.ndarray) -> np.ndarray:
    """R_wb (N, 3, 3) = Exp(φ(t)) with φ(0) = 0, smooth."""
    phi = AMP_R * np.sin(2 * np.pi * FREQ_R * t[:, None])
    return rotvec_to_rot(phi)


def body_rate(t: np.ndarray, h: float = 1e-6) -> np.ndarray:
    """ω_b (N, 3) from R^T Ṙ by central differences of the exact rotation (error ~1e-10)."""
    Rp, Rm, R = base_rotation(t + h), base_rotation(t - h), base_rotation(t)
    W = np.einsum("nji,njk->nik", R, (Rp - Rm) / (2 * h))
    return (
        np.stack([W[:, 2, 1] - W[:, 1, 2], W[:, 0, 2] - W[:, 2, 0], W[:, 1, 0] - W[:, 0, 1]], 1) / 2
    )


def _joint_q(robot: RobotModel, t: np.ndarray, feet_w: np.ndarray, q0: np.ndarray) -> np.ndarray:
    p, _, _ = base_position(t)
    R = base_rotation(t)
    q = np.array(np.broadcast_to(q0, (t.size, q0.shape[-1])))
    for k, leg in enumerate(robot.legs):
        target = np.einsum("nji,nj->ni", R, feet_w[k] - p)
        q = robot.leg_ik_batch(leg, target, q)
    return q


def standing_recording(
    robot: RobotModel,
    duration: float = 10.0,
    imu_rate: float = 250.0,
    joint_rate: float = 250.0,
    joint_offset_s: float = 0.0013,
    camera_rate: float = 200.0,
    with_camera: bool = True,
    normal_force_only: bool = False,
    with_dq: bool = True,
) -> Recording:
    """The swaying-stance recording (noise-free). Joints are revolute (nq == nv) here."""
    t_imu = np.arange(0.0, duration, 1.0 / imu_rate)
    # Feet where they stand in the neutral stance: under the hips, 0.4 m below the base.
    q0 = robot.neutral()
    stance = []
    for leg in robot.legs:
        p_hip = robot.foot_position(leg, q0)
        stance.append([p_hip[0], p_hip[1], -0.4])
    feet_w = np.array(stance)  # base at the origin, R = I at t = 0
    q_init = _joint_q(robot, np.array([0.0]), feet_w, q0)[0]

    t_j = np.arange(joint_offset_s, duration, 1.0 / joint_rate)
    h = 1e-5
    q_j = _joint_q(robot, t_j, feet_w, q_init)
    dq_j = (_joint_q(robot, t_j + h, feet_w, q_j) - _joint_q(robot, t_j - h, feet_w, q_j)) / (2 * h)
    names = robot.joint_names
    jm = robot.joint_map(names)
    joints = JointStream(
        t_ns=np.round(t_j * 1e9).astype(np.int64),
        names=names,
        q=jm.from_q(q_j),
        dq=jm.from_v(dq_j) if with_dq else None,
    )

    p, v, a = base_position(t_imu)
    R = base_rotation(t_imu)
    w_b = body_rate(t_imu)
    R_bi = T_B_IMU[:3, :3]
    f_b = np.einsum("nji,nj->ni", R, a - np.array([0.0, 0.0, -G]))
    imu = ImuStream(
        t_ns=np.round(t_imu * 1e9).astype(np.int64), acc=f_b @ R_bi, gyro=w_b @ R_bi
    )  # v_imu = R_bi^T v_b, i.e. v_b @ R_bi for row vectors
    gt = GroundTruthStream(t_ns=imu.t_ns.copy(), position=p, quat=rot_to_quat(R), velocity=v)
    n_legs = len(robot.legs)
    fz = np.full((t_imu.size, n_legs), 100.0)
    if normal_force_only:
        feet = FeetStream(t_ns=imu.t_ns.copy(), legs=robot.legs, normal_force=fz)
    else:
        force = np.zeros((t_imu.size, n_legs, 3))
        force[..., 2] = fz
        feet = FeetStream(t_ns=imu.t_ns.copy(), legs=robot.legs, force=force)

    camera = None
    if with_camera:
        t_c = np.arange(0.0007, duration, 1.0 / camera_rate)
        pc, vc, _ = base_position(t_c)
        Rc = base_rotation(t_c)
        wc = body_rate(t_c)
        R_oc = T_W_O[:3, :3].T @ Rc @ T_B_C[:3, :3]
        p_wc = pc + Rc @ T_B_C[:3, 3]
        p_oc = (p_wc - T_W_O[:3, 3]) @ T_W_O[:3, :3]
        v_wc = vc + np.cross(np.einsum("nij,nj->ni", Rc, wc), Rc @ T_B_C[:3, 3])
        R_wc = Rc @ T_B_C[:3, :3]
        camera = CameraStream(
            t_ns=np.round(t_c * 1e9).astype(np.int64),
            position=p_oc,
            quat=rot_to_quat(R_oc),
            lin_vel=np.einsum("nji,nj->ni", R_wc, v_wc),
            ang_vel=wc @ T_B_C[:3, :3],
        )
    meta = Meta(
        sequence="standing_sway",
        robot=robot.name,
        legs={leg: f"{leg}_foot" for leg in robot.legs},
        T_b_imu=T_B_IMU.copy(),
        T_b_c=T_B_C.copy(),
    )
    return Recording(meta=meta, imu=imu, joints=joints, feet=feet, camera=camera, groundtruth=gt)


def rotation_error_deg(q_est: np.ndarray, q_true: np.ndarray) -> np.ndarray:
    """Angle (N,) in degrees between two wxyz quaternion arrays."""
    R = np.einsum("nji,njk->nik", quat_to_rot(q_est), quat_to_rot(q_true))
    c = np.clip((np.trace(R, axis1=1, axis2=2) - 1) / 2, -1, 1)
    return np.degrees(np.arccos(c))
