"""Weak factors across an IMU gap, from the legs' displacement or constant velocity."""

from __future__ import annotations

import gtsam
import numpy as np
from gtsam.symbol_shorthand import B, V, X
from numpy.typing import NDArray

from muse_graph.track import FrontendTrack

F64 = NDArray[np.float64]


def bridge_gap(
    g: gtsam.NonlinearFactorGraph,
    k: int,
    prev: gtsam.NavState,
    dt: float,
    noise: dict[str, float],
    leg_motion: F64 | None = None,
    front_rotation: gtsam.Rot3 | None = None,
) -> gtsam.NavState:
    """Weak factors across an IMU gap of dt seconds: the bias random walk over dt; for the
    rotation ``front_rotation`` (the front end's turn through the gap) with 0.02 + 0.1·dt rad,
    else none with 0.5 rad; for the translation either constant velocity (1 m/s² of
    unmodelled acceleration) or ``leg_motion`` (3,), the displacement in the previous
    keyframe's base frame that the legs measured through the gap, with 1 mm + 3 mm/s (the
    legs' displacement over a 1-s gap of a simulated trot is within 1.5 mm). Returns keyframe
    k's initial state."""
    v = prev.velocity()
    if leg_motion is None:
        Z = gtsam.Pose3(gtsam.Rot3(), prev.pose().rotation().unrotate(v * dt))
        sig_t = 0.1 + 0.5 * dt * dt + 0.5 * dt
    else:
        Z = gtsam.Pose3(gtsam.Rot3(), np.asarray(leg_motion, dtype=float))
        sig_t = 0.001 + 0.003 * dt
    sig_r = 0.5
    if front_rotation is not None:
        # The front end turns through the gap on the camera's rate, or holds its attitude.
        Z = gtsam.Pose3(front_rotation, Z.translation())
        sig_r = 0.02 + 0.1 * dt
    sig_pose = np.array([sig_r] * 3 + [sig_t] * 3)
    g.push_back(
        gtsam.BetweenFactorPose3(X(k - 1), X(k), Z, gtsam.noiseModel.Diagonal.Sigmas(sig_pose))
    )
    g.push_back(
        gtsam.BetweenFactorVector(
            V(k - 1), V(k), np.zeros(3), gtsam.noiseModel.Isotropic.Sigma(3, 0.1 + 1.0 * dt)
        )
    )
    sb = np.array([noise["acc_bias_rw"]] * 3 + [noise["gyro_bias_rw"]] * 3) * np.sqrt(dt)
    g.push_back(
        gtsam.BetweenFactorConstantBias(
            B(k - 1),
            B(k),
            gtsam.imuBias.ConstantBias(),
            gtsam.noiseModel.Diagonal.Sigmas(sb + 1e-6),
        )
    )
    pose = prev.pose().compose(Z)
    return gtsam.NavState(pose.rotation(), pose.translation(), v)


def front_turn(R_wb_0: F64, R_wb_1: F64) -> gtsam.Rot3:
    """The front end's rotation from base at t0 to base at t1, from its attitudes (3, 3)."""
    return gtsam.Rot3(R_wb_0.T @ R_wb_1)


def leg_motion(track: FrontendTrack | None, t0: int, t1: int) -> F64 | None:
    """Displacement (3,) m from t0 to t1 (ns) in the base frame at t0, integrated from the front
    end's fused leg velocity and attitude; None where the track has no attitude or the legs do
    not cover the span."""
    if track is None or track.R_wb is None:
        return None
    i = np.flatnonzero((track.t_ns >= t0) & (track.t_ns <= t1))
    if i.size < 2:
        return None
    v_b = track.leg_velocity_b[i]
    if not np.isfinite(v_b).all():
        return None
    R = track.R_wb[i]
    v_0 = np.einsum("ij,njk,nk->ni", R[0].T, R, v_b)  # in the base frame at t0
    dt = np.diff(track.t_ns[i]) * 1e-9
    return np.asarray((0.5 * (v_0[1:] + v_0[:-1]) * dt[:, None]).sum(axis=0))
