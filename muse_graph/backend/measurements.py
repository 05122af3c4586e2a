"""Per-keyframe measurements: averaged stance-leg base velocity and interpolated camera pose."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import pose_to_matrix, quat_slerp
from muse_graph.recording import CameraStream
from muse_graph.track import FrontendTrack, nearest_index

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class LegMeasurements:
    """Leg velocity per keyframe. v_b: (K, 3) m/s base frame (NaN: no stance sample in the
    window); cov_b: (K, 3, 3) (m/s)² of the average; slipping: (K,) any slip in the window;
    n: (K,) samples averaged; r1_factor: (3, 3) the calibration F applied to each sample's R1 =
    L Lᵀ as L F Lᵀ (identity: R1 as the front end gave it, see :func:`scatter_factor`)."""

    v_b: F64
    cov_b: F64
    slipping: BoolA
    n: NDArray[np.intp]
    r1_factor: F64 = field(default_factory=lambda: np.eye(3))


@dataclass(frozen=True, eq=False)
class VelocityTransport:
    """What moves a base-velocity sample to another time with the IMU.

    t_ns: (N,) sample times, ns. R_wb: (N, 3, 3) attitude (base -> world) at those times.
    A_w: (N, 3) world velocity gained since the first sample, Σ_{j<n} (R_j f_j + g_w) dt_j
    (zero-order hold, as GTSAM integrates), m/s. segment: (N,) index of the gap-free stretch each
    sample is in (no transport across an IMU gap).
    """

    t_ns: I64
    R_wb: F64
    A_w: F64
    segment: NDArray[np.intp]


def velocity_transport(
    t_ns: I64, acc_b: F64, R_wb: F64, gravity: float, gap_s: float
) -> VelocityTransport:
    """Build a :class:`VelocityTransport` from base-frame specific force ``acc_b`` (N, 3) m/s²
    and attitudes ``R_wb`` (N, 3, 3) at IMU times ``t_ns`` (N,); g_w = (0, 0, −gravity)."""
    dt = np.diff(t_ns).astype(np.float64) * 1e-9
    a_w = np.einsum("nij,nj->ni", R_wb[:-1], acc_b[:-1]) + np.array([0.0, 0.0, -gravity])
    A = np.zeros((t_ns.size, 3))
    A[1:] = np.cumsum(a_w * dt[:, None], axis=0)
    seg = np.zeros(t_ns.size, dtype=np.intp)
    seg[1:] = np.cumsum(dt > gap_s)
    return VelocityTransport(np.asarray(t_ns, dtype=np.int64), R_wb, A, seg)


def _windows(t_kf_ns: I64, window_s: float | None) -> tuple[I64, I64]:
    """[lo, hi) time bounds (K,) of each keyframe's averaging window, ns. None: the cells of the
    keyframes (from the midpoint to the previous keyframe to the midpoint to the next; the ends
    extend by the same half spacing), so every sample belongs to exactly one keyframe."""
    t = np.asarray(t_kf_ns, dtype=np.int64)
    if window_s is not None:
        half = round(0.5 * window_s * 1e9)
        return t - half, t + half
    if t.size == 1:
        return t.copy(), t + 1
    mid = t[:-1] + (t[1:] - t[:-1]) // 2
    lo = np.concatenate([[t[0] - (mid[0] - t[0])], mid])
    hi = np.concatenate([mid, [t[-1] + (t[-1] - mid[-1])]])
    return lo, hi


def correlation_gain(m: int, dt_s: float, tau_s: float) -> float:
    """Variance inflation of the mean of m samples dt_s apart whose errors are correlated as
    exp(−|Δt|/tau_s) (AR(1), ρ = exp(−dt/τ)): for m ≫ 1 the mean's variance is
    (σ²/m)(1 + ρ)/(1 − ρ) instead of σ²/m, i.e. an effective sample count m (1 − ρ)/(1 + ρ).
    Capped at m (fully correlated samples are worth one); 1 for tau_s = 0 (white)."""
    if tau_s <= 0 or m <= 1 or dt_s <= 0:
        return 1.0
    rho = float(np.exp(-dt_s / tau_s))
    return float(min((1 + rho) / (1 - rho), m))


def leg_velocity_at(
    leg: FrontendTrack,
    t_kf_ns: I64,
    window_s: float | None,
    slip_mode: Literal["inflated", "drop"] = "inflated",
    transport: VelocityTransport | None = None,
    calibrate: bool = False,
    corr_time_s: float = 0.0,
) -> LegMeasurements:
    """Average the front end's fused leg velocity over each keyframe's window [t_k − w/2,
    t_k + w/2) (``window_s`` = w), or over the keyframe's cell when ``window_s`` is None.

    With ``transport`` every sample is first moved to t_k with the IMU (v_w(t_k) = R_i v_b,i +
    A_w(t_k) − A_w(t_i), then v_b = R_kᵀ v_w(t_k)), so a window as long as the keyframe spacing
    uses every sample without averaging the gait's velocity changes in; only relative attitudes
    over the window enter, and gravity's share cancels to first order in a symmetric window.
    Without it the samples are averaged as they are (fine for windows of a few samples).
    The samples' noise is white (measured: lag-1 correlation < 0.02 on the simulated trots), so
    the average's covariance is mean(R1, rotated to t_k)/n. With ``slip_mode="drop"`` samples
    where a stance leg slips are left out. With ``calibrate`` (needs ``transport``) each R1 is
    first rescaled by the factor :func:`scatter_factor` finds in the samples' own spread.
    ``corr_time_s`` > 0 models errors correlated over that time (foot roll, compliance, link
    lengths, dq filtering: what the within-cell scatter cannot see), inflating each average's
    covariance by :func:`correlation_gain`.
    """
    t = leg.t_ns
    lo_t, hi_t = _windows(t_kf_ns, window_s)
    lo = np.searchsorted(t, lo_t, side="left")
    hi = np.searchsorted(t, hi_t, side="left")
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
    if transport is None:
        for k in range(K):
            sl = slice(int(lo[k]), int(hi[k]))
            ok = ok_all[sl]
            slipping[k] = bool(slip_any[sl].any())
            n[k] = m = int(ok.sum())
            if m:
                v[k] = v_all[sl][ok].mean(axis=0)
                cov[k] = c_all[sl][ok].mean(axis=0) / m
                cov[k] *= correlation_gain(m, _spacing(t[sl][ok]), corr_time_s)
        return LegMeasurements(v, cov, slipping, n)

    j_all = nearest_index(transport.t_ns, t)
    j_kf = nearest_index(transport.t_ns, np.asarray(t_kf_ns, dtype=np.int64))
    # World velocity at the first sample implied by each sample, v_w,i − A_w(t_i).
    w_all = np.einsum("nij,nj->ni", transport.R_wb[j_all], np.where(ok_all[:, None], v_all, 0))
    w_all -= transport.A_w[j_all]
    # R1 = L Lᵀ per usable sample (identity elsewhere, never read).
    L_all = np.tile(np.eye(3), (t.size, 1, 1))
    L_all[ok_all] = np.linalg.cholesky(c_all[ok_all])
    cells: list[tuple[NDArray[np.intp], F64, F64]] = []  # (samples, v in frame k, R_ki)
    for k in range(K):
        sl = slice(int(lo[k]), int(hi[k]))
        slipping[k] = bool(slip_any[sl].any())
        idx = np.arange(sl.start, sl.stop)
        idx = idx[ok_all[sl] & (transport.segment[j_all[sl]] == transport.segment[j_kf[k]])]
        Rk_t = transport.R_wb[j_kf[k]].T
        R_ki = Rk_t @ transport.R_wb[j_all[idx]]  # (m, 3, 3) sample frame -> frame at t_k
        v_k = (w_all[idx] + transport.A_w[j_kf[k]]) @ Rk_t.T
        cells.append((idx, v_k, R_ki))
    F = np.eye(3)
    if calibrate:
        F = scatter_factor(cells, L_all, slip_any)
    for k, (idx, v_k, R_ki) in enumerate(cells):
        n[k] = m = idx.size
        if not m:
            continue
        v[k] = v_k.mean(axis=0)
        A = R_ki @ L_all[idx]
        cov[k] = np.einsum("nij,jl,nkl->ik", A, F, A) / (m * m)
        cov[k] *= correlation_gain(m, _spacing(t[idx]), corr_time_s)
    return LegMeasurements(v, cov, slipping, n, F)


def _spacing(t_ns: I64) -> float:
    """Mean spacing of sorted sample times (m,) ns, in s (0 for fewer than two)."""
    return float(t_ns[-1] - t_ns[0]) * 1e-9 / (t_ns.size - 1) if t_ns.size > 1 else 0.0


MIN_CELL_SAMPLES = 5  # fewer samples give too noisy a spread to calibrate with


def scatter_factor(cells: list[tuple[NDArray[np.intp], F64, F64]], L_all: F64, slip: BoolA) -> F64:
    """Calibration F (3, 3) of the front end's per-sample R1 = L Lᵀ from the samples' spread.

    cells: per keyframe (sample indices (m,), the samples moved to t_k in frame k (m, 3) m/s,
    rotations sample frame -> frame k (m, 3, 3)); L_all: (N, 3, 3) Cholesky factors of R1;
    slip: (N,) samples where a stance leg slips. The transported samples of one cell share one
    true velocity, so their deviations from the cell mean are the white noise R1 describes.
    Whitened by L_i⁻¹ (in each sample's frame) they have covariance F (I when R1 is right):
    F = Σ w wᵀ · m/(m − 1) / Σ m over the cells without slips with at least MIN_CELL_SAMPLES
    samples, leaving out cells whose spread exceeds 4x the median (slips the flags missed).
    It corrects the R1's level and axes (the front end adds a per-leg model-error floor that
    the simulated legs do not have) and keeps its per-sample shape and slip inflation. Returns
    the identity when no cell qualifies.
    """
    per_cell: list[F64] = []
    counts: list[int] = []
    for idx, v_k, R_ki in cells:
        m = idx.size
        if m < MIN_CELL_SAMPLES or slip[idx].any():
            continue
        r = np.einsum("nji,nj->ni", R_ki, v_k - v_k.mean(axis=0))  # back to each sample frame
        w = np.linalg.solve(L_all[idx], r[..., None])[..., 0]
        per_cell.append(w.T @ w / (m - 1))
        counts.append(m)
    if not per_cell:
        return np.eye(3)
    S = np.asarray(per_cell)
    tr = np.trace(S, axis1=1, axis2=2)
    keep = tr <= 4.0 * np.median(tr)
    wts = np.asarray(counts, dtype=float)[keep]
    return np.asarray(np.einsum("c,cij->ij", wts, S[keep]) / wts.sum())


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
