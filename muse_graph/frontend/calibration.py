"""Calibration on the log itself (issue 18): noise, gyro bias, joint-velocity source and per-leg
contact thresholds, measured on a rest found in the first seconds and on the gait after it.

- **Rest**: :func:`muse_graph.rest.find_rest` on the IMU and the joint angles, searched over the
  first ``calibration.search_s`` seconds. Over it the gyro mean is the gyro bias, the IMU and
  joint spreads are their white noise, and each leg's median force is its stance level.
- **Swing**: a swing foot is lifted above the others. A leg swings in the ``gait_window_s``
  after the rest when its foot rises more than ``swing_height_m`` above the lowest foot (along
  the mean specific force, i.e. up) beyond its rest clearance; its swing level is then the
  2nd percentile of its force there. Thresholds sit between the levels (``enter_fraction``,
  ``leave_fraction``), so they follow any affine force unit (newtons, raw counts with an
  offset). A log where no leg swings keeps every foot in stance.
- **Slip-gate model term**: two legs in stance at once measure the same base velocity; the
  robust spread of their difference in the gait window is each leg's kinematic model error.
- **Joint velocity**: the recorded dq and the low-passed finite difference of q are compared by
  their noise at rest, floored by their quantisation (a still encoder reads no noise), and the
  quieter one is used per leg, with its noise in the leg covariance.

Without a rest everything falls back to the configured values, with a warning.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from muse_graph.config import FrontendConfig
from muse_graph.frontend.contact import hysteresis
from muse_graph.rest import Rest, find_rest
from muse_graph.track import TrackCalibration

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]

SWING_PERCENTILE = 2.0  # the swing level: low enough to be in the air, robust to a spike


@dataclass(frozen=True)
class Calibration:
    """What the front end measured on the log; the fields hold the values it runs with.

    rest_s: (start, end) of the rest, s from the first step, or None. gyro_bias (3,): rad/s in
    base (zeros without rest), subtracted from the gyro before the filter. gyro_std, acc_std
    (3,): white noise per sample at rest, rad/s and m/s² (None without rest). dq_source: per
    leg, "recording" or "finite_difference". dq_std: per leg (n_l,) joint-velocity noise of the
    chosen source, rad/s. f_enter, f_leave (L,): per-leg contact thresholds in the log's force
    unit (None: the configured scalars). stance_force, swing_force (L,): the levels they come
    from. all_stance: no leg swings, every foot is kept in stance. leg_model_std: m/s, the
    kinematic error of one leg's velocity measured between simultaneous stance legs;
    gate_model_std: m/s, the model term the χ² slip gate uses (the larger of that and
    slip.gate_model_std). gyro_density, acc_density (3,): the white-noise densities those
    spreads give, rad/s/√Hz and m/s²/√Hz (σ √Δt, floored by quantisation; None without rest),
    handed to the smoother (:meth:`track_calibration`). touchdown_scale (B,): the χ² gate's
    covariance factor per 0.01 s since touchdown (:mod:`muse_graph.frontend.impact`; empty:
    none above 1, None: not measured). notes: warnings to report.
    """

    legs: tuple[str, ...]
    rest_s: tuple[float, float] | None
    gyro_bias: F64
    gyro_std: F64 | None
    acc_std: F64 | None
    q_std: list[F64]
    dq_source: tuple[str, ...]
    dq_std: list[F64]
    stance_force: F64 | None = None
    swing_force: F64 | None = None
    f_enter: F64 | None = None
    f_leave: F64 | None = None
    all_stance: bool = False
    leg_model_std: float | None = None
    gate_model_std: float | None = None
    gyro_density: F64 | None = None
    acc_density: F64 | None = None
    touchdown_scale: F64 | None = None
    notes: list[str] = field(default_factory=list)

    def track_calibration(self) -> TrackCalibration | None:
        """The values the smoother takes through the track (None without a rest)."""
        if self.rest_s is None or self.gyro_density is None or self.acc_density is None:
            return None
        return TrackCalibration(
            rest_s=self.rest_s,
            gyro_bias=self.gyro_bias,
            gyro_noise_density=self.gyro_density,
            acc_noise_density=self.acc_density,
            joint_position_std=tuple(self.q_std),
            joint_velocity_std=tuple(self.dq_std),
        )

    def settings(self) -> dict[str, Any]:
        """The calibrated values as plain numbers for metrics.json and config.yaml."""

        def r(x: Any) -> Any:
            if x is None:
                return None
            return [round(float(v), 6) if np.isfinite(v) else None for v in np.ravel(x)]

        per_leg = lambda x: None if x is None else dict(zip(self.legs, r(x), strict=True))  # noqa: E731
        return {
            "rest_s": None if self.rest_s is None else [round(v, 3) for v in self.rest_s],
            "gyro_bias_rad_s": r(self.gyro_bias),
            "gyro_std_rad_s": r(self.gyro_std),
            "acc_std_m_s2": r(self.acc_std),
            "gyro_noise_density_rad_s_rthz": r(self.gyro_density),
            "acc_noise_density_m_s2_rthz": r(self.acc_density),
            "joint_position_std_rad": {g: r(s) for g, s in zip(self.legs, self.q_std, strict=True)},
            "dq_source": dict(zip(self.legs, self.dq_source, strict=True)),
            "joint_velocity_std_rad_s": {
                g: r(s) for g, s in zip(self.legs, self.dq_std, strict=True)
            },
            "stance_force": per_leg(self.stance_force),
            "swing_force": per_leg(self.swing_force),
            "f_enter": per_leg(self.f_enter),
            "f_leave": per_leg(self.f_leave),
            "all_stance": self.all_stance,
            "leg_model_std_m_s": None
            if self.leg_model_std is None
            else round(self.leg_model_std, 6),
            "slip_gate_model_std_m_s": None
            if self.gate_model_std is None
            else round(self.gate_model_std, 6),
            "slip_gate_touchdown_scale": None
            if self.touchdown_scale is None
            else [round(float(v), 3) for v in self.touchdown_scale],
        }


def find_calibration_rest(t: I64, f_b: F64, omega: F64, q: F64, cfg: FrontendConfig) -> Rest | None:
    """The rest the calibration uses (the single detector, searched over the first seconds)."""
    c = cfg.calibration
    if not c.enabled:
        return None
    return find_rest(t, f_b, omega, q=q, min_s=c.min_rest_s, search_s=c.search_s)


def resolution_std(x: F64) -> F64:
    """Per-column quantisation noise Δ/√12 of a sampled signal (N, C), Δ its smallest nonzero
    step (0 for a column that never changes)."""
    d = np.abs(np.diff(x, axis=0))
    d = np.where(d > 1e-12, d, np.inf)
    step = d.min(axis=0) if d.shape[0] else np.full(x.shape[1], np.inf)
    return np.where(np.isfinite(step), step / math.sqrt(12.0), 0.0)


def joint_noise(
    t: I64, q: F64, dq_rec: F64 | None, dq_fd: F64, rest: Rest, cutoff_hz: float
) -> tuple[F64, F64 | None, F64]:
    """Per joint (C,): σ_q, σ of the recorded dq (None without it) and σ of the finite
    difference, rad and rad/s, at rest, each floored by its quantisation.

    The finite difference of white position noise σ_q at step h has σ_q √2 / h; the low-pass
    keeps 2 f_c h of its power (white noise, brick-wall approximation).
    """
    sl = slice(rest.start, rest.stop)
    h = float(np.median(np.diff(t[sl]))) * 1e-9
    sq = np.maximum(q[sl].std(axis=0), resolution_std(q))
    keep = min(1.0, 2.0 * cutoff_hz * h)
    s_fd = np.maximum(dq_fd[sl].std(axis=0), sq * math.sqrt(2.0 * keep) / h)
    s_rec = None
    if dq_rec is not None:
        s_rec = np.maximum(dq_rec[sl].std(axis=0), resolution_std(dq_rec))
    return sq, s_rec, s_fd


def choose_dq(
    J_rest: F64, cols: list[list[int]], s_rec: F64 | None, s_fd: F64, forced: str
) -> tuple[tuple[str, ...], list[F64]]:
    """Per leg, the joint-velocity source with the smaller foot-velocity noise
    tr(J diag(σ²) Jᵀ) at the rest configuration, and its σ (n_l,) per leg.

    J_rest: (L, 3, n_l) each leg's Jacobian over its own joints; cols: each leg's joint
    columns; forced: "auto", or "recording" / "finite_difference" for every leg.
    """
    src: list[str] = []
    std: list[F64] = []
    for leg, c in enumerate(cols):
        fd = s_fd[c]
        if s_rec is None or forced == "finite_difference":
            src.append("finite_difference")
            std.append(fd)
            continue
        rec = s_rec[c]
        Jl = J_rest[leg]
        use_rec = forced == "recording" or np.sum(Jl**2 * rec**2) <= np.sum(Jl**2 * fd**2)
        src.append("recording" if use_rec else "finite_difference")
        std.append(rec if use_rec else fd)
    return tuple(src), std


def swinging_legs(
    p_feet: F64, f_b: F64, window: slice, rest: slice, height: float, n_mean: int
) -> NDArray[np.bool_]:
    """(L,) True for the legs whose foot rises more than ``height`` (m) above the lowest foot,
    beyond its clearance at rest, in at least 5 % of the samples of ``window``.

    p_feet: (N, L, 3) feet in base, m; f_b: (N, 3) specific force in base, whose mean over
    n_mean samples (about 0.2 s) gives the up direction (a gait's accelerations average out).
    A standing robot's sway tilts its base but keeps its feet level; a swing foot is lifted.
    """
    n_legs = p_feet.shape[1]
    if n_legs < 2 or p_feet[window].shape[0] == 0:
        return np.zeros(n_legs, dtype=bool)
    up = _moving_mean(f_b, n_mean)
    up /= np.linalg.norm(up, axis=1, keepdims=True)
    h = np.einsum("nli,ni->nl", p_feet, up)  # foot height along up (negative: below the base)
    clear = h - h.min(axis=1, keepdims=True)
    lift = clear[window] - clear[rest].mean(axis=0)
    return np.asarray(np.percentile(lift, 95.0, axis=0) > height)


def _moving_mean(x: F64, w: int) -> F64:
    """Centred moving mean of (N, 3) over w samples (edges: the available samples)."""
    c = np.cumsum(np.vstack([np.zeros((1, x.shape[1])), x]), axis=0)
    n = x.shape[0]
    lo = np.clip(np.arange(n) - w // 2, 0, n)
    hi = np.clip(np.arange(n) + w // 2 + 1, 0, n)
    return np.asarray((c[hi] - c[lo]) / (hi - lo)[:, None])


def contact_levels(
    t: I64, force: F64, p_feet: F64, f_b: F64, rest: Rest, cfg: FrontendConfig
) -> tuple[F64, F64 | None, F64 | None, F64 | None, bool]:
    """(stance, swing, f_enter, f_leave, all_stance) per leg (L,) from the rest and the gait
    after it. force: (N, L) the contact mode's force signal, any affine unit.

    None for swing and the thresholds when no leg swings: every foot stays in stance. A leg
    that swings neither in the gait window nor later in the log keeps f_enter = f_leave = −inf
    (always in stance).
    """
    c = cfg.calibration
    sl = slice(rest.start, rest.stop)
    stance = np.median(force[sl], axis=0)
    t1 = rest.t1_ns + round(c.gait_window_s * 1e9)
    win = slice(rest.stop, max(rest.stop + 1, int(np.searchsorted(t, t1, side="right"))))
    n_mean = max(1, round(0.2e9 / float(np.median(np.diff(t))))) if t.size > 1 else 1
    swings = swinging_legs(p_feet, f_b, win, sl, c.swing_height_m, n_mean)
    if not swings.any():
        return stance, None, None, None, True
    low = np.percentile(force[win], SWING_PERCENTILE, axis=0)
    late = slice(rest.stop, force.shape[0])
    if not swings.all():  # a leg quiet in the first cycles: look for its swing in the whole log
        later = swinging_legs(p_feet, f_b, late, sl, c.swing_height_m, n_mean)
        low = np.where(swings, low, np.percentile(force[late], SWING_PERCENTILE, axis=0))
        swings = swings | later
    span = stance - low
    f_enter = np.where(swings, low + c.enter_fraction * span, -np.inf)
    f_leave = np.where(swings, low + c.leave_fraction * span, -np.inf)
    return stance, np.where(swings, low, np.nan), f_enter, f_leave, False


def fallback(legs: tuple[str, ...], cols: list[list[int]], cfg: FrontendConfig, why: str,
             has_dq: bool) -> Calibration:  # fmt: skip
    """The configured values, used without a rest (with the warning ``why``)."""
    lo = cfg.leg_odometry
    src = "recording" if has_dq and lo.dq_source != "finite_difference" else "finite_difference"
    notes = [why] if why else []
    return Calibration(
        legs=legs,
        rest_s=None,
        gyro_bias=np.zeros(3),
        gyro_std=None,
        acc_std=None,
        q_std=[np.zeros(len(c)) for c in cols],
        dq_source=tuple(src for _ in legs),
        dq_std=[np.full(len(c), cfg.sensors.joints.velocity_std) for c in cols],
        notes=notes,
    )


def with_imu_densities(
    calib: Calibration, rest: Rest | None, t: I64, omega: F64, f_b: F64
) -> Calibration:
    """The calibration with the IMU white-noise densities of the rest: per axis (3,)
    σ √Δt, Δt the median step over the rest, σ the rest's spread floored by the quantisation
    Δ/√12 of the whole stream (a coarse, still sensor reads no noise). t (N,) ns; omega (N, 3)
    rad/s and f_b (N, 3) m/s² in base. Unchanged without a rest."""
    if rest is None or calib.rest_s is None or rest.stop - rest.start < 2:
        return calib
    h = float(np.median(np.diff(t[rest.start : rest.stop]))) * 1e-9
    gyro = np.maximum(np.asarray(calib.gyro_std, float), resolution_std(omega)) * math.sqrt(h)
    acc = np.maximum(np.asarray(calib.acc_std, float), resolution_std(f_b)) * math.sqrt(h)
    return dataclasses.replace(calib, gyro_density=gyro, acc_density=acc)


def leg_model_std(v_legs: F64, contact: NDArray[np.bool_], window: slice) -> float | None:
    """Kinematic model error of one leg's base velocity, m/s, from the legs themselves: two
    legs in stance at once measure the same base velocity, so their horizontal difference has
    σ √2 (robust σ: 1.4826 × the median absolute value, so slips and touchdowns do not count).

    v_legs: (N, L, 3) per-leg base velocities, m/s; contact: (N, L); window: the samples used.
    None when no two legs stand together in the window.
    """
    diffs = []
    n_legs = v_legs.shape[1]
    for i in range(n_legs):
        for j in range(i + 1, n_legs):
            both = contact[window, i] & contact[window, j]
            if both.any():
                dv = v_legs[window][both, i, :2] - v_legs[window][both, j, :2]
                diffs.append(dv.ravel())
    if not diffs:
        return None
    d = np.concatenate(diffs)
    return float(1.4826 * np.median(np.abs(d)) / math.sqrt(2.0))


def with_gate_model_std(
    calib: Calibration,
    rest: Rest | None,
    t: I64,
    v_legs: F64,
    contact: NDArray[np.bool_],
    cfg: FrontendConfig,
) -> Calibration:
    """The calibration with the χ² gate's model term: the larger of ``slip.gate_model_std``
    and :func:`leg_model_std` over the gait window after the rest (configured value without
    a rest). t: (N,) ns; v_legs: (N, L, 3) m/s in base; contact: (N, L)."""
    model_std = cfg.slip.gate_model_std
    measured = None
    if rest is not None and calib.rest_s is not None:
        t1 = rest.t1_ns + round(cfg.calibration.gait_window_s * 1e9)
        win = slice(rest.stop, max(rest.stop + 1, int(np.searchsorted(t, t1, side="right"))))
        measured = leg_model_std(v_legs, contact, win)
        if measured is not None:
            model_std = max(model_std, measured)
    return dataclasses.replace(calib, leg_model_std=measured, gate_model_std=model_std)


def calibrate(
    rest: Rest | None,
    t: I64,
    q_v: F64,
    v_rec: F64 | None,
    v_fd: F64,
    J: F64,
    cols: list[list[int]],
    legs: tuple[str, ...],
    cfg: FrontendConfig,
) -> Calibration:
    """Noise, bias and dq source from the rest (the configured values without one, warned).

    t: (N,) ns; q_v, v_rec, v_fd: (N, n) joint angles, recorded (None: not logged) and
    finite-difference velocities in the model's velocity order, rad, rad/s; J: (N, L, 3, n)
    foot Jacobians; cols: each leg's columns of n.
    """
    has_dq = v_rec is not None
    if not cfg.calibration.enabled:
        return fallback(legs, cols, cfg, "", has_dq)
    if rest is None:
        why = (
            f"calibration: no rest of {cfg.calibration.min_rest_s:g} s in the first "
            f"{cfg.calibration.search_s:g} s: configured noise, gyro bias 0 and contact "
            "thresholds used"
        )
        return fallback(legs, cols, cfg, why, has_dq)
    lo = cfg.leg_odometry
    sq, s_rec, s_fd = joint_noise(t, q_v, v_rec, v_fd, rest, lo.dq_cutoff_hz)
    mid = (rest.start + rest.stop) // 2
    if len({len(c) for c in cols}) == 1:
        J_rest = np.stack([J[mid, i][:, c] for i, c in enumerate(cols)])
        src, std = choose_dq(J_rest, cols, s_rec, s_fd, lo.dq_source)
    else:  # legs with different joint counts: the configured source and noise
        src = tuple("recording" if has_dq else "finite_difference" for _ in legs)
        std = [np.full(len(c), cfg.sensors.joints.velocity_std) for c in cols]
    return Calibration(
        legs=legs,
        rest_s=(float(rest.t0_ns - t[0]) * 1e-9, float(rest.t1_ns - t[0]) * 1e-9),
        gyro_bias=np.asarray(rest.gyro_mean, dtype=float),
        gyro_std=np.asarray(rest.gyro_std, dtype=float),
        acc_std=np.asarray(rest.acc_std, dtype=float),
        q_std=[sq[c] for c in cols],
        dq_source=src,
        dq_std=std,
        notes=[] if rest.stop > rest.start else ["calibration: empty rest"],
    )


def calibrated_contact(
    signal: F64,
    calib: Calibration,
    rest: Rest | None,
    t: I64,
    p_feet: F64,
    f_b: F64,
    cfg: FrontendConfig,
) -> tuple[NDArray[np.bool_], Calibration]:
    """Stance flags (N, L) from the contact mode's force signal (N, L, any affine unit) with
    per-leg thresholds from the rest and the gait after it, and the calibration with those
    levels filled in; the configured f_enter / f_leave without a rest. p_feet: (N, L, 3) feet
    in base, m; f_b: (N, 3) specific force in base, m/s²; t: (N,) ns."""
    c = cfg.contact
    if calib.rest_s is None or rest is None:
        return hysteresis(signal, c.f_enter, c.f_leave), calib
    stance, swing, f_enter, f_leave, all_stance = contact_levels(t, signal, p_feet, f_b, rest, cfg)
    notes = list(calib.notes)
    if all_stance:
        notes.append(
            f"calibration: no leg swings in the {cfg.calibration.gait_window_s:g} s after the "
            "rest: every foot is kept in stance"
        )
        contact = np.ones(signal.shape, dtype=bool)
    else:
        assert f_enter is not None and f_leave is not None
        contact = np.column_stack(
            [
                hysteresis(signal[:, [i]], float(f_enter[i]), float(f_leave[i]))[:, 0]
                for i in range(signal.shape[1])
            ]
        )
    new = dataclasses.replace(
        calib,
        stance_force=stance,
        swing_force=swing,
        f_enter=f_enter,
        f_leave=f_leave,
        all_stance=all_stance,
        notes=notes,
    )
    return contact, new


def select_dq(v_fd: F64, v_rec: F64 | None, cols: list[list[int]], sources: tuple[str, ...]) -> F64:
    """Joint velocities (N, n): each leg's columns from its chosen source (``sources`` per
    leg, "recording" or "finite_difference"); v_fd, v_rec: (N, n) rad/s."""
    v = np.array(v_fd)
    for leg, c in enumerate(cols):
        if sources[leg] == "recording" and v_rec is not None:
            v[:, c] = v_rec[:, c]
    return v
