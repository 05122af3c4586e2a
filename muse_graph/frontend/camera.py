"""The camera's odometry as kernel inputs: base pose and velocity in the odometry frame o, each
sample applied at the first filter step at or after it (extrapolated to that step with its own
twist), the pseudo-magnetometer, and the camera position's drift variance."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.frontend.kernel import CameraInputs
from muse_graph.geometry import camera_to_base, rotvec_to_rot
from muse_graph.recording import CameraStream

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

Gaps = list[tuple[float, float]]


def no_camera(n: int) -> CameraInputs:
    """Kernel camera inputs for n steps without any camera sample."""
    return CameraInputs(
        ok=np.zeros(n, bool),
        p=np.zeros((n, 3)),
        R=np.tile(np.eye(3), (n, 1, 1)),
        v=np.zeros((n, 3)),
        mag_b=np.tile([1.0, 0.0, 0.0], (n, 1)),
        mag_ok=np.zeros(n, bool),
        pos_drift_var=np.zeros((n, 3)),
    )


def camera_path_length(t_ns: I64, speed: F64) -> F64:
    """Distances (M, C) m travelled since the first sample, trapezoidal ∫ speed dt of the
    speeds (M, C) m/s (from the twist, not from position differences, whose white noise
    would add up)."""
    dt = np.diff(t_ns).astype(np.float64) * 1e-9
    steps = 0.5 * (speed[1:] + speed[:-1]) * dt[:, None]
    return np.concatenate([np.zeros((1, speed.shape[1])), np.cumsum(steps, axis=0)])


def camera_gaps(t_cam: I64, t_steps: I64, gap_s: float) -> Gaps:
    """Camera dropouts longer than gap_s inside the steps' span: (start, end) pairs, s since the
    first step (t_cam (M,), t_steps (N,) ns)."""
    t0 = t_steps[0]
    inside = t_cam[(t_cam >= t0) & (t_cam <= t_steps[-1])]
    edges = np.concatenate([[t0], inside, [t_steps[-1]]])
    big = np.flatnonzero(np.diff(edges) * 1e-9 > gap_s)
    return [((edges[i] - t0) * 1e-9, (edges[i + 1] - t0) * 1e-9) for i in big]


def map_camera(
    cam: CameraStream,
    T_b_c: F64,
    t_imu: I64,
    timeout_s: float,
    gap_s: float,
    R_wb0: F64 | None = None,
    drift_per_m: float = 0.0,
    climb_drift_per_m: float = 0.0,
) -> tuple[CameraInputs, Gaps]:
    """Camera odometry (pose of c in o, twist of c in c) as base pose and velocity in o at the
    steps t_imu (N,) ns, and the camera dropouts longer than gap_s (see :func:`camera_gaps`).

    T_b_c: (4, 4) camera in base, mapped by :func:`muse_graph.geometry.camera_to_base`. Each
    sample is extrapolated to the step it is applied at (p + v Δt, R Exp(ω_b Δt)); a sample
    older than timeout_s no longer feeds the pseudo-magnetometer.

    Position drift (the camera's error model): std ``drift_per_m`` per metre walked
    horizontally since the anchor (the first sample used), on world x and y, and
    ``climb_drift_per_m`` per metre climbed or descended, on world z. Horizontal and vertical
    are taken in the world the kernel anchors to, R_wo ≈ R_wb0 R_ob(anchor)^T (R_wb0: (3, 3)
    initial attitude; identity when None).
    """
    R_ob, p_ob, v_ob = camera_to_base(T_b_c, cam.quat, cam.position, cam.lin_vel, cam.ang_vel)
    w_b = cam.ang_vel @ T_b_c[:3, :3].T
    j = np.searchsorted(cam.t_ns, t_imu, side="right") - 1
    has = j >= 0
    jj = np.maximum(j, 0)
    age = (t_imu - cam.t_ns[jj]).astype(np.float64) * 1e-9
    prev = np.concatenate([[t_imu[0] - int(timeout_s * 1e9) - 1], t_imu[:-1]])
    ok = has & (cam.t_ns[jj] > prev)
    age = np.where(has, age, 0.0)
    R = R_ob[jj] @ rotvec_to_rot(w_b[jj] * age[:, None])
    p = p_ob[jj] + v_ob[jj] * age[:, None]
    mag_ok = has & (age <= timeout_s)
    mag_b = R[:, 0, :]  # R_ob^T x_o = first row of R_ob
    first = int(jj[np.argmax(ok)]) if ok.any() else 0
    R_wo = (np.eye(3) if R_wb0 is None else R_wb0) @ R_ob[first].T
    v_w = v_ob @ R_wo.T
    speed = np.stack([np.hypot(v_w[:, 0], v_w[:, 1]), np.abs(v_w[:, 2])], axis=1)
    path = camera_path_length(cam.t_ns, speed)
    s = np.maximum(path[jj] - path[first], 0.0) + speed[jj] * age[:, None]  # (N, 2)
    h_var = (drift_per_m * s[:, 0]) ** 2
    pos_drift_var = np.stack([h_var, h_var, (climb_drift_per_m * s[:, 1]) ** 2], axis=1)
    inputs = CameraInputs(ok, p, R, v_ob[jj], mag_b, mag_ok, pos_drift_var)
    return inputs, camera_gaps(cam.t_ns, t_imu, gap_s)
