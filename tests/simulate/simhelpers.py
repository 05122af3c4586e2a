"""Shared pieces of the simulator tests: durations, kinematics of a recording, the truth.

Everything here recomputes from the recorded streams with the robot model, independently of the
simulator's internals (no access to its splines or plans).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cache

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import quat_to_rot
from muse_graph.recording import Recording
from muse_graph.robot import RobotModel, load_robot

F64 = NDArray[np.float64]
G_W = np.array([0.0, 0.0, -9.81])

DUR = 20.0  # s: every walking recording of these tests (generated once per session)


@cache
def robot() -> RobotModel:
    return load_robot("aliengo")


@dataclass(frozen=True)
class Kin:
    """Leg kinematics of a recording's joints at its encoder samples.

    p (N, L, 3) feet in the base, J (N, L, 3, nv), v (N, nv) joint rates, R (N, 3, 3) R_wb and
    pos (N, 3), vel (N, 3) of the ground truth at the same times (the streams share a clock
    at 250 Hz by default; checked).
    """

    p: F64
    J: F64
    v: F64
    q: F64
    R: F64
    pos: F64
    vel: F64
    w_b: F64


def kinematics(rec: Recording) -> Kin:
    """Recompute feet positions/Jacobians from recorded q with the robot model."""
    assert rec.groundtruth is not None and rec.groundtruth.velocity is not None
    assert np.array_equal(rec.joints.t_ns, rec.groundtruth.t_ns), "joints and truth share times"
    assert np.array_equal(rec.joints.t_ns, rec.imu.t_ns), "joints and IMU share times"
    rob = robot()
    jm = rob.joint_map(rec.joints.names)
    q = jm.to_q(rec.joints.q)
    assert rec.joints.dq is not None
    v = jm.to_v(rec.joints.dq)
    p, J = rob.leg_kinematics(q)
    T = np.asarray(rec.meta.T_b_imu)
    w_b = rec.imu.gyro @ T[:3, :3].T
    return Kin(
        p=p,
        J=J,
        v=v,
        q=q,
        R=quat_to_rot(rec.groundtruth.quat),
        pos=rec.groundtruth.position,
        vel=rec.groundtruth.velocity,
        w_b=w_b,
    )


def feet_world(k: Kin) -> F64:
    """Feet positions (N, L, 3) in the world from the truth pose and forward kinematics."""
    return k.pos[:, None, :] + np.einsum("nij,nlj->nli", k.R, k.p)


def runs(mask: NDArray[np.bool_]) -> list[NDArray[np.intp]]:
    """Index runs (consecutive samples) where a 1-D mask is True."""
    idx = np.flatnonzero(mask)
    if not idx.size:
        return []
    return [r for r in np.split(idx, np.flatnonzero(np.diff(idx) > 1) + 1) if r.size]
