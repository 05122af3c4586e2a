"""Per-keyframe measurements: averaged stance-leg base velocity and interpolated camera pose."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal, Protocol

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import pose_to_matrix, quat_slerp
from muse_graph.recording import CameraStream

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]


class LegOdometry(Protocol):
    """What the back end reads from the front end (``FilterResult`` provides it).

    t_ns (N,) int64; leg_velocity_b (N, 3) base-frame m/s, NaN without stance;
    leg_velocity_cov_b (N, 3, 3) (m/s)², slip-inflated; contact, slip (N, L) bool.
    """

    @property
    def t_ns(self) -> I64: ...
    @property
    def leg_velocity_b(self) -> F64: ...
    @property
    def leg_velocity_cov_b(self) -> F64: ...
    @property
    def contact(self) -> BoolA: ...
    @property
    def slip(self) -> BoolA: ...


@dataclass(frozen=True, eq=False)
class LegMeasurements:
    """Leg velocity per keyframe. v_b: (K, 3) m/s base frame (NaN: no stance sample in the
    window); cov_b: (K, 3, 3) (m/s)² of the average; slipping: (K,) any slip in the window;
    n: (K,) samples averaged."""

    v_b: F64
    cov_b: F64
    slipping: BoolA
    n: NDArray[np.intp]


def leg_velocity_at(
    leg: LegOdometry,
    t_kf_ns: I64,
    window_s: float,
    slip_mode: Literal["inflated", "drop"] = "inflated",
) -> LegMeasurements:
    """Average the front end's fused leg velocity over |t − t_k| ≤ window_s/2 per keyframe.

    The samples' noise is taken as white, so the average's covariance is mean(R1)/n. With
    ``slip_mode="drop"`` samples where a stance leg slips are left out.
    """
    t = np.asarray(leg.t_ns, dtype=np.int64)
    half = round(0.5 * window_s * 1e9)
    lo = np.searchsorted(t, t_kf_ns - half, side="left")
    hi = np.searchsorted(t, t_kf_ns + half, side="right")
    v_all = np.asarray(leg.leg_velocity_b, dtype=float)
    c_all = np.asarray(leg.leg_velocity_cov_b, dtype=float)
    slip_any = np.any(np.asarray(leg.slip) & np.asarray(leg.contact), axis=1)
    ok_all = np.isfinite(v_all).all(axis=1) & np.isfinite(c_all).all(axis=(1, 2))
    if slip_mode == "drop":
        ok_all &= ~slip_any
    K = t_kf_ns.size
    v = np.full((K, 3), np.nan)
    cov = np.full((K, 3, 3), np.nan)
    slipping = np.zeros(K, dtype=bool)
    n = np.zeros(K, dtype=np.intp)
    for k in range(K):
        sl = slice(int(lo[k]), int(hi[k]))
        ok = ok_all[sl]
        slipping[k] = bool(slip_any[sl].any())
        m = int(ok.sum())
        n[k] = m
        if m:
            v[k] = v_all[sl][ok].mean(axis=0)
            cov[k] = c_all[sl][ok].mean(axis=0) / m
    return LegMeasurements(v, cov, slipping, n)


@dataclass(frozen=True, eq=False)
class CameraMeasurements:
    """Camera pose per keyframe. T_oc: (K, 4, 4) camera in its odometry frame (identity where
    invalid); valid: (K,) bool; pose_var: (K, 6) (px, py, pz, rx, ry, rz) variances or None."""

    T_oc: F64
    valid: BoolA
    pose_var: F64 | None


def camera_at(cam: CameraStream, t_kf_ns: I64, max_gap_s: float) -> CameraMeasurements:
    """Interpolate the camera pose at keyframe times (linear position, slerp attitude). A
    keyframe gets no camera pose when it is outside the stream or its two bracketing samples
    are more than ``max_gap_s`` apart (a dropout)."""
    K = t_kf_ns.size
    T = np.tile(np.eye(4), (K, 1, 1))
    valid = np.zeros(K, dtype=bool)
    var = None if cam.pose_var is None else np.full((K, 6), np.nan)
    if len(cam) == 0:
        return CameraMeasurements(T, valid, var)
    t = cam.t_ns
    hi = np.searchsorted(t, t_kf_ns, side="left")
    exact = (hi < t.size) & (t[np.minimum(hi, t.size - 1)] == t_kf_ns)
    inside = (hi > 0) & (hi < t.size)
    lo = np.clip(hi - 1, 0, t.size - 1)
    hi_c = np.clip(hi, 0, t.size - 1)
    span_ok = (t[hi_c] - t[lo]) <= round(max_gap_s * 1e9)
    valid = exact | (inside & span_ok)
    lo = np.where(exact, hi_c, lo)
    denom = np.maximum(t[hi_c] - t[lo], 1).astype(np.float64)
    s = np.where(exact, 0.0, np.clip((t_kf_ns - t[lo]) / denom, 0.0, 1.0))
    pos = (1 - s)[:, None] * cam.position[lo] + s[:, None] * cam.position[hi_c]
    quat = quat_slerp(cam.quat[lo], cam.quat[hi_c], s)
    T[valid] = pose_to_matrix(pos, quat)[valid]
    if cam.pose_var is not None and var is not None:
        var = (1 - s)[:, None] * cam.pose_var[lo] + s[:, None] * cam.pose_var[hi_c]
    return CameraMeasurements(T, valid, var)
