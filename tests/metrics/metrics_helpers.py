"""Trajectories for the metrics tests, and thin wrappers over evo 1.38.1's Python API."""

from __future__ import annotations

import copy

import numpy as np
from evo.core import metrics as em
from evo.core import sync
from evo.core.trajectory import PoseTrajectory3D

from muse_graph.geometry import quat_multiply, quat_normalize, rot_to_quat, rotvec_to_rot
from muse_graph.metrics import Trajectory


def random_trajectory(rng: np.random.Generator, n: int, t0: float = 1.0e3) -> Trajectory:
    """Random walk: jittered ~100 Hz stamps, 5 cm position steps, 3° random rotation steps."""
    t = t0 + np.cumsum(rng.uniform(0.008, 0.012, n))
    p = np.cumsum(rng.normal(0.0, 0.05, (n, 3)), axis=0)
    steps = rot_to_quat(rotvec_to_rot(rng.normal(0.0, np.deg2rad(3.0), (n, 3))))
    q = np.empty((n, 4))
    q[0] = quat_normalize(rng.normal(size=4))
    for k in range(1, n):
        q[k] = quat_multiply(q[k - 1], steps[k])
    return Trajectory.from_seconds(t, p, quat_normalize(q), name="random")


def smooth_trajectory(n: int = 2000, dt: float = 0.01, t0: float = 50.0) -> Trajectory:
    """A base walking a 3 m circle at 0.5 m/s with 2 cm bounce, heading along its path, small
    roll/pitch sway; analytic world velocities."""
    t = t0 + dt * np.arange(n)
    s = t - t0
    w = 0.5 / 3.0
    p = np.stack([3 * np.cos(w * s), 3 * np.sin(w * s), 0.4 + 0.02 * np.sin(2 * np.pi * 2 * s)], 1)
    v = np.stack(
        [
            -3 * w * np.sin(w * s),
            3 * w * np.cos(w * s),
            0.02 * 2 * np.pi * 2 * np.cos(2 * np.pi * 2 * s),
        ],
        1,
    )
    yaw = w * s + np.pi / 2
    roll = np.deg2rad(2.0) * np.sin(2 * np.pi * 1.0 * s)
    pitch = np.deg2rad(1.5) * np.cos(2 * np.pi * 1.0 * s)
    R = (
        rotvec_to_rot(np.stack([0 * s, 0 * s, yaw], 1))
        @ rotvec_to_rot(np.stack([0 * s, pitch, 0 * s], 1))
        @ rotvec_to_rot(np.stack([roll, 0 * s, 0 * s], 1))
    )
    return Trajectory.from_seconds(t, p, rot_to_quat(R), velocities=v, name="smooth")


def noisy_copy(
    traj: Trajectory,
    rng: np.random.Generator,
    sigma_p: float = 0.02,
    sigma_rot_deg: float = 1.0,
    drift: float = 0.01,
    keep: float = 0.8,
) -> Trajectory:
    """A plausible estimate: a random subset of poses, stamps jittered ±3 ms, a slow position
    drift (m/s along a random direction), white position and rotation noise."""
    idx = np.sort(rng.choice(len(traj), int(keep * len(traj)), replace=False))
    t = traj.t_ns[idx] + rng.integers(-3_000_000, 3_000_000, idx.size)
    order = np.argsort(t)
    idx, t = idx[order], t[order]
    _, first = np.unique(t, return_index=True)
    idx, t = idx[first], t[first]
    secs = (t - t[0]) * 1e-9
    d = rng.normal(size=3)
    p = traj.positions[idx] + drift * secs[:, None] * d / np.linalg.norm(d)
    p = p + rng.normal(0.0, sigma_p, p.shape)
    dq = rot_to_quat(rotvec_to_rot(rng.normal(0.0, np.deg2rad(sigma_rot_deg), (idx.size, 3))))
    return Trajectory(t, p, quat_multiply(traj.quats[idx], dq), name="noisy")


def to_evo(traj: Trajectory) -> PoseTrajectory3D:
    """The same poses as an evo trajectory (stamps in float seconds)."""
    return PoseTrajectory3D(traj.positions.copy(), traj.quats.copy(), traj.t_ns / 1e9)


def evo_associated_aligned(
    ref: Trajectory, est: Trajectory, align: str, max_diff: float = 0.01, offset: float = 0.0
) -> tuple[PoseTrajectory3D, PoseTrajectory3D]:
    """evo's nearest-time association, then its Umeyama alignment (se3 / sim3) of the estimate."""
    r, e = sync.associate_trajectories(to_evo(ref), to_evo(est), max_diff=max_diff, offset_2=offset)
    e = copy.deepcopy(e)
    if align in ("se3", "sim3"):
        e.align(r, correct_scale=align == "sim3")
    elif align != "none":
        raise ValueError(align)
    return r, e


def evo_ape(r: PoseTrajectory3D, e: PoseTrajectory3D) -> tuple[np.ndarray, np.ndarray]:
    """evo APE error arrays: translation (m) and rotation angle (deg)."""
    out = []
    for rel in (em.PoseRelation.translation_part, em.PoseRelation.rotation_angle_deg):
        m = em.APE(rel)
        m.process_data((r, e))
        out.append(m.error)
    return out[0], out[1]


def evo_rpe(
    r: PoseTrajectory3D, e: PoseTrajectory3D, delta: float, unit: str, all_pairs: bool
) -> tuple[np.ndarray, np.ndarray, list[int]]:
    """evo RPE error arrays (translation m, angle deg) and its pair end indices."""
    u = {"f": em.Unit.frames, "m": em.Unit.meters}[unit]
    out = []
    ids: list[int] = []
    for rel in (em.PoseRelation.translation_part, em.PoseRelation.rotation_angle_deg):
        m = em.RPE(rel, delta, u, all_pairs=all_pairs)
        m.process_data((r, e))
        out.append(m.error)
        ids = m.delta_ids
    return out[0], out[1], ids
