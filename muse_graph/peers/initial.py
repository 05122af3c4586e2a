"""Initial base state of a peer: gravity alignment at rest (default), or the first ground-truth
pose when asked for explicitly."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import level_attitude, quat_slerp, quat_to_rot
from muse_graph.recording import Recording
from muse_graph.rest import find_rest

F64 = NDArray[np.float64]

GT_MAX_GAP_NS = 50_000_000  # use ground truth only if it starts within 50 ms of the IMU


@dataclass(frozen=True)
class InitialState:
    """Base state at the first IMU sample.

    R_wb (3, 3) base to world; p_w (3,) base origin in world, m; v_w (3,) base velocity in
    world, m/s. source: "groundtruth" or "gravity". note: a sentence for the result's warnings.
    """

    R_wb: F64
    p_w: F64
    v_w: F64
    source: str
    note: str


def initial_state(
    rec: Recording, R_b_imu: F64, window_s: float = 0.2, *, groundtruth: bool = False
) -> InitialState:
    """With ``groundtruth`` (an explicit, labelled option), the ground-truth pose (and
    velocity) at the first IMU time when ground truth covers it.

    Otherwise (the default, like our estimators) align with gravity
    (:func:`muse_graph.geometry.level_attitude`): the mean specific force over the first
    ``window_s`` seconds, rotated into the base with R_b_imu (3, 3), gives roll and pitch (the
    robot is assumed at rest); yaw, position and velocity start at zero.
    """
    t0 = int(rec.imu.t_ns[0])
    gt = rec.groundtruth
    covered = gt is not None and len(gt) >= 2 and gt.t_ns[0] - GT_MAX_GAP_NS <= t0 <= gt.t_ns[-1]
    if groundtruth and gt is not None and covered:
        tc = min(max(t0, int(gt.t_ns[0])), int(gt.t_ns[-1]))
        hi = int(np.clip(np.searchsorted(gt.t_ns, tc, side="right"), 1, len(gt) - 1))
        lo = hi - 1
        s = (tc - gt.t_ns[lo]) / float(gt.t_ns[hi] - gt.t_ns[lo])
        q = quat_slerp(gt.quat[lo], gt.quat[hi], s)
        p = (1 - s) * gt.position[lo] + s * gt.position[hi]
        if gt.velocity is not None:
            v = (1 - s) * gt.velocity[lo] + s * gt.velocity[hi]
            vnote = "ground-truth velocity"
        else:
            v = (gt.position[hi] - gt.position[lo]) / ((gt.t_ns[hi] - gt.t_ns[lo]) * 1e-9)
            vnote = "velocity from ground-truth positions"
        return InitialState(
            quat_to_rot(q),
            np.asarray(p, float),
            np.asarray(v, float),
            "groundtruth",
            f"initialised from the first ground-truth pose ({vnote})",
        )
    R = level_attitude(rec.imu.t_ns, rec.imu.acc @ R_b_imu.T, window_s)
    return InitialState(
        R,
        np.zeros(3),
        np.zeros(3),
        "gravity",
        "initialised from the log: gravity alignment at rest (yaw, position and velocity zero)",
    )


def rest_bias(
    rec: Recording, init: InitialState, R_b_imu: F64, window_s: float
) -> tuple[F64, F64] | None:
    """Constant IMU biases (acc (3,) m/s², gyro (3,) rad/s, IMU frame) from an initial standstill.

    The log must start with at least ``window_s`` s at rest (:func:`muse_graph.rest.find_rest`,
    from the IMU alone). Over its first ``window_s`` s: gyro bias = mean rate; accelerometer
    bias = mean specific force minus gravity seen in the IMU at the initial attitude,
    R_w,imu^T (0, 0, g). Returns None when the log does not start at rest or ``window_s`` is 0.
    """
    if window_s <= 0:
        return None
    imu = rec.imu
    g = rec.meta.gravity
    rest = find_rest(
        imu.t_ns,
        imu.acc,
        imu.gyro,
        min_s=window_s,
        max_s=window_s,
        gravity=g,
    )
    if rest is None:
        return None
    R_wi = init.R_wb @ R_b_imu
    return rest.acc_mean - R_wi.T @ np.array([0.0, 0.0, g]), rest.gyro_mean
