"""The ``camera_smoothed`` baseline: a centred moving average of the camera pose. NON-CAUSAL.

Each output sample i averages the camera samples j with |t_j − t_i| ≤ h_i, where

    h_i = min(W / 2, t_i − t_0, t_{N−1} − t_i)      (W = window length, all in int64 ns),

so the window stays centred on t_i and shrinks symmetrically at both ends: the first and the
last sample are the raw ones, and a pose that moves at constant velocity on a uniform clock is
reproduced exactly (a one-sided, truncated window would lag it by up to W/4 · v at the ends).
It uses up to W/2 of future samples, so it is an offline (smoothing) baseline, not causal.

Positions and the twist (in c) are averaged arithmetically. Rotations are averaged on SO(3)
with the chordal L2 mean: R̄ = argmin_R Σ_j ‖R − R_j‖_F² = the projection of M = Σ_j R_j onto
SO(3), M = U S Vᵀ → R̄ = U diag(1, 1, det(U Vᵀ)) Vᵀ (Hartley, Trumpf, Dai and Li, "Rotation
Averaging", IJCV 2013). The smoothed camera stream (c in o) is then mapped to the base exactly like
the raw ``camera`` baseline, :meth:`Trajectory.from_camera`.
"""

from __future__ import annotations

import dataclasses

import numpy as np
from numpy.typing import ArrayLike, NDArray

from muse_graph.geometry import quat_to_rot, rot_to_quat
from muse_graph.metrics import MetricsError, Trajectory
from muse_graph.recording import CameraStream, Recording

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
IntA = NDArray[np.intp]


def chordal_mean(R: ArrayLike) -> F64:
    """The chordal L2 mean of rotations: SVD projection of their sum onto SO(3).

    R: (..., K, 3, 3) rotation matrices; returns (..., 3, 3). For rotations spread less than
    90° about their mean the sum has full rank and the projection is unique.
    """
    M = np.asarray(R, dtype=np.float64).sum(axis=-3)
    return project_to_so3(M)


def project_to_so3(M: ArrayLike) -> F64:
    """The rotation nearest to M in the Frobenius norm, (..., 3, 3) -> (..., 3, 3)."""
    U, _, Vt = np.linalg.svd(np.asarray(M, dtype=np.float64))
    d = np.sign(np.linalg.det(U @ Vt))
    d = np.where(d == 0, 1.0, d)  # rank-deficient sum: any sign is a valid projection
    return (U * np.stack([np.ones_like(d), np.ones_like(d), d], axis=-1)[..., None, :]) @ Vt


def window_bounds(t_ns: ArrayLike, window_s: float) -> tuple[IntA, IntA]:
    """First and last index (inclusive) of each sample's centred, end-shrunk window.

    t_ns: (N,) strictly increasing stamps, ns. window_s: full window length W, s (> 0).
    Returns (lo, hi), each (N,) int: sample i averages samples lo[i] … hi[i].
    """
    if not window_s > 0:
        raise MetricsError(f"camera_smoothed: the window must be > 0 s, got {window_s}")
    t = np.asarray(t_ns, dtype=np.int64)
    half = np.int64(round(window_s * 1e9)) // 2
    h = np.minimum(np.minimum(half, t - t[0]), t[-1] - t)
    lo = np.searchsorted(t, t - h, side="left")
    hi = np.searchsorted(t, t + h, side="right") - 1
    return lo.astype(np.intp), hi.astype(np.intp)


def _window_sum(x: F64, lo: IntA, hi: IntA) -> F64:
    """Σ_{j=lo_i}^{hi_i} x_j for every i, x (N, ...). Summed offset by offset (no cumulative
    sums), so a window of one sample returns that sample exactly."""
    n = len(x)
    idx = np.arange(n)
    out = np.zeros_like(x)
    for k in range(int((lo - idx).min()), int((hi - idx).max()) + 1):
        j = idx + k
        m = (j >= lo) & (j <= hi)
        out[m] += x[j[m]]
    return out


def smooth_camera(cam: CameraStream, window_s: float) -> CameraStream:
    """The camera stream under the centred moving average (module docstring); same stamps.

    position (N, 3) m and the twist (N, 3) in c are window means; quat (N, 4) wxyz R_oc is
    the chordal mean of the window's rotations. pose_var is kept as logged.
    """
    if len(cam) == 0:
        raise MetricsError("camera_smoothed: the camera stream is empty")
    lo, hi = window_bounds(cam.t_ns, window_s)
    count = (hi - lo + 1).astype(np.float64)[:, None]

    def mean(x: F64) -> F64:
        return _window_sum(x, lo, hi) / count

    R = project_to_so3(_window_sum(quat_to_rot(cam.quat), lo, hi))
    q = rot_to_quat(R)
    q = np.where((np.sum(q * cam.quat, axis=1) < 0)[:, None], -q, q)  # keep the logged sign
    return dataclasses.replace(
        cam,
        position=mean(cam.position),
        quat=q,
        lin_vel=mean(cam.lin_vel),
        ang_vel=mean(cam.ang_vel),
    )


def camera_smoothed_trajectory(
    rec: Recording, window_s: float = 0.2, T_b_c: ArrayLike | None = None
) -> Trajectory:
    """The base trajectory of the ``camera_smoothed`` baseline (non-causal), name
    "camera_smoothed": :func:`smooth_camera` then :meth:`Trajectory.from_camera` (same anchor as
    ``camera``: identity at the first camera stamp, where the shrunk window is the raw sample;
    never the ground truth).

    window_s: full window length W, s. T_b_c: (4, 4) camera pose in the base, default
    ``rec.meta.T_b_c``.
    """
    if rec.camera is None or len(rec.camera) == 0:
        raise MetricsError(f"recording {rec.meta.sequence!r} has no camera stream")
    smoothed = rec.replace(camera=smooth_camera(rec.camera, window_s))
    traj = Trajectory.from_camera(smoothed, T_b_c=T_b_c, anchor="identity")
    return traj.with_name("camera_smoothed")
