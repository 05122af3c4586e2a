"""Make ``data/standing_still/``: 5 s of an Aliengo standing still, as a CSV folder (< 1 MB).

    .venv/bin/python data/make_standing_still.py [--out DIR] [--force]

Deterministic (fixed seed). The base stays at the world origin with identity attitude; every
sensor reads the true static value plus white noise, rounded to a sensor-like resolution (which
also keeps the files small):

- IMU (250 Hz), T_b_imu = 180 deg about y: specific force R_b,imu^T R_wb^T (-g_w), so it reads
  about (0, 0, -9.81) m/s²; white noise at the issue-3 densities, no bias.
- Joints (250 Hz): hip 0, thigh 0.8, calf -1.5 rad on every leg; dq = 0; torques
  tau = g(q) - sum_l J_l^T f_l (f: ground on foot, docs/conventions.md §7) from the model.
- Feet (250 Hz): vertical forces carrying m g (m the Aliengo's total mass) that also balance
  the moments about the centre of mass: the minimum-norm static split, within 5 % of m g / 4
  (the standing pose puts the feet 1.8 cm behind the hips); contact labels true.
- Camera (200 Hz): identity pose in its odometry frame, zero twist, with noise.
- Ground truth (250 Hz): identity pose, zero velocity, exact.
"""

from __future__ import annotations

import argparse
import shutil
from pathlib import Path

import numpy as np
import pinocchio as pin

from muse_graph.geometry import quat_multiply, quat_to_rot, rot_to_quat, rotvec_to_rot
from muse_graph.io import save_recording
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)
from muse_graph.robot import RobotModel, load_robot

SEED = 20240611
T0_NS = 1_700_000_000_000_000_000  # an epoch-like origin, so stamps exercise int64 exactness
DURATION_S = 5.0
RATE_HZ = 250
CAMERA_HZ = 200
G = 9.81

LEGS = {"FL": "FL_foot", "FR": "FR_foot", "RL": "RL_foot", "RR": "RR_foot"}
POSE = {"hip": 0.0, "thigh": 0.8, "calf": -1.5}  # rad
MASS_KG = 11.644 + 4 * (1.993 + 0.639 + 0.207 + 0.06)  # trunk + 4 x (hip, thigh, calf, foot)

# Noise (issue 3's defaults): white-noise densities and per-sample standard deviations.
ACC_DENSITY = 1.7e-3  # m/s²/sqrt(Hz)
GYRO_DENSITY = 2.4e-4  # rad/s/sqrt(Hz)
Q_STD = 1e-3  # rad
DQ_STD = 0.05  # rad/s
FORCE_STD = 5.0  # N, per component
CAM_POS_STD = 0.005  # m
CAM_ROT_STD = np.deg2rad(0.2)  # rad, per axis
CAM_LIN_STD = 0.01  # m/s
CAM_ANG_STD = 0.01  # rad/s

T_B_IMU = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0]  # 180 deg about y, no lever arm
T_B_C = [0.33, 0.0, 0.05, 1.0, 0.0, 0.0, 0.0]  # camera on the head, axes as the base


def _stamps(rate_hz: int) -> np.ndarray:
    n = round(DURATION_S * rate_hz)
    return T0_NS + np.arange(n, dtype=np.int64) * (1_000_000_000 // rate_hz)


def static_foot_forces(robot: RobotModel, q: np.ndarray, legs: list[str]) -> np.ndarray:
    """Vertical foot forces (L,) N, in ``legs`` order, holding the robot still: sum f = m g and
    zero moment about the centre of mass (minimum-norm solution of 3 equations in L unknowns)."""
    model = robot.model
    legs_com = pin.centerOfMass(model, model.createData(), q)  # fixed base: legs only
    legs_mass = sum(inertia.mass for inertia in model.inertias[1:])
    trunk = model.inertias[0]  # the base link's inertia sits on the universe joint
    com = (legs_mass * legs_com + trunk.mass * np.asarray(trunk.lever)) / robot.total_mass
    p = np.array([robot.foot_position(leg, q) for leg in legs])
    A = np.vstack([np.ones(len(p)), p[:, 0], p[:, 1]])
    weight = robot.total_mass * G
    return np.linalg.lstsq(A, weight * np.array([1.0, com[0], com[1]]), rcond=None)[0]


def make() -> Recording:
    """The standing-still recording (see the module docstring)."""
    rng = np.random.default_rng(SEED)
    t = _stamps(RATE_HZ)
    n = t.size
    meta = Meta.from_dict(
        {
            "sequence": "standing_still",
            "robot": "aliengo",
            "legs": dict(LEGS),
            "T_b_imu": T_B_IMU,
            "T_b_c": T_B_C,
            "gravity": G,
            # The generator's truth: under simulation:, which no estimator reads.
            "simulation": {
                "imu_noise": {
                    "acc_noise_density": ACC_DENSITY,
                    "gyro_noise_density": GYRO_DENSITY,
                    "acc_bias_rw": 0.0,
                    "gyro_bias_rw": 0.0,
                },
                "sensor_noise": {
                    "q_std_rad": Q_STD,
                    "dq_std_rad_s": DQ_STD,
                    "force_std_N": FORCE_STD,
                    "camera_pos_std_m": CAM_POS_STD,
                    "camera_rot_std_rad": float(CAM_ROT_STD),
                },
            },
        }
    )

    # IMU at rest: f_imu = R_w,imu^T (a - g_w) with a = 0, R_w,imu = R_wb R_b,imu = R_b,imu.
    R_b_imu = quat_to_rot(np.array(T_B_IMU[3:]))
    f_imu = R_b_imu.T @ np.array([0.0, 0.0, G])
    acc_std = ACC_DENSITY * np.sqrt(RATE_HZ)
    gyro_std = GYRO_DENSITY * np.sqrt(RATE_HZ)
    imu = ImuStream(
        t_ns=t,
        acc=np.round(f_imu + rng.normal(0.0, acc_std, (n, 3)), 5),
        gyro=np.round(rng.normal(0.0, gyro_std, (n, 3)), 6),
    )

    robot = load_robot("aliengo")
    names = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in POSE)
    q_true = np.array([POSE[name.split("_")[1]] for name in names])
    jm = robot.joint_map(names)
    q_model = jm.to_q(q_true[None, :])[0]
    if abs(robot.total_mass - MASS_KG) > 1e-9:
        raise SystemExit(f"aliengo model mass {robot.total_mass} kg, expected {MASS_KG} kg")
    f_feet = np.zeros((len(LEGS), 3))
    f_feet[:, 2] = static_foot_forces(robot, q_model, list(LEGS))
    tau_model = robot.rnea(q_model) - sum(
        robot.foot_jacobian(leg, q_model).T @ f_feet[k] for k, leg in enumerate(LEGS)
    )
    # model velocity order -> the log's joint order
    tau_true = np.array([tau_model[robot.joint_names.index(name)] for name in names])
    joints = JointStream(
        t_ns=t,
        names=names,
        q=np.round(q_true + rng.normal(0.0, Q_STD, (n, len(names))), 6),
        dq=np.round(rng.normal(0.0, DQ_STD, (n, len(names))), 4),
        tau=np.round(np.tile(tau_true, (n, 1)), 4),
    )

    L = len(LEGS)
    feet = FeetStream(
        t_ns=t,
        legs=tuple(LEGS),
        force=np.round(f_feet + rng.normal(0.0, FORCE_STD, (n, L, 3)), 3),
        contact=np.ones((n, L), dtype=bool),
        gt_contact=np.ones((n, L), dtype=bool),
        gt_slip=np.zeros((n, L), dtype=bool),
    )

    tc = _stamps(CAMERA_HZ)
    m = tc.size
    dq_cam = rot_to_quat(rotvec_to_rot(rng.normal(0.0, CAM_ROT_STD, (m, 3))))
    camera = CameraStream(
        t_ns=tc,
        position=np.round(rng.normal(0.0, CAM_POS_STD, (m, 3)), 6),
        # 1e-9 resolution keeps |q| = 1 to ~1e-9, well inside the Recording's 1e-6 check
        quat=np.round(quat_multiply(np.array([1.0, 0.0, 0.0, 0.0]), dq_cam), 9),
        lin_vel=np.round(rng.normal(0.0, CAM_LIN_STD, (m, 3)), 5),
        ang_vel=np.round(rng.normal(0.0, CAM_ANG_STD, (m, 3)), 5),
        pose_var=np.tile(np.round([CAM_POS_STD**2] * 3 + [CAM_ROT_STD**2] * 3, 10), (m, 1)),
    )

    groundtruth = GroundTruthStream(
        t_ns=t,
        position=np.zeros((n, 3)),
        quat=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        velocity=np.zeros((n, 3)),
    )
    return Recording(
        meta=meta, imu=imu, joints=joints, feet=feet, camera=camera, groundtruth=groundtruth
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "standing_still")
    parser.add_argument("--force", action="store_true", help="replace an existing --out")
    args = parser.parse_args()
    rec = make()
    if args.force and args.out.exists():
        shutil.rmtree(args.out)
    save_recording(rec, args.out, "csv")
    size = sum(p.stat().st_size for p in args.out.iterdir())
    print(f"wrote {args.out}: {size / 1e6:.3f} MB, {rec.duration_s:.3f} s")


if __name__ == "__main__":
    main()
