"""IMU intervals with samples missing: integrated across on interpolated samples, with the
noise that the interpolation misses measured on the log itself.

A driver stall (20-200 ms on the iCub and in the simulated clock pattern) leaves one long
interval between two IMU samples. GTSAM holds the first sample over it with the sensor's white
noise, which makes the IMU factor confidently wrong (a trot's acceleration changes by several
m/s² within 50 ms); bridging it with weak priors instead throws the IMU away. Here an interval
longer than GAP_PERIODS median periods is integrated in median-period substeps on samples
interpolated linearly between its two ends, with extra white noise whose density makes the
integrated error match what a linear interpolation over the same length misses on the log's
gap-free stretches within LOCAL_WINDOW_S of the gap (a trot misses more than a stand). Gaps
longer than ``backend.imu.gap_s`` are still bridged (:mod:`muse_graph.backend.gaps`).

Joint samples missing: the front end interpolates the joints across a joint gap, so its leg
velocity there is made up; :func:`without_joint_gaps` leaves those samples out of the leg
factors.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import gtsam
import numpy as np
from numpy.typing import NDArray

from muse_graph.backend.imu import BaseImu
from muse_graph.sanitize import GAP_PERIODS
from muse_graph.track import FrontendTrack

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]

LOCAL_WINDOW_S = 1.0  # s: the interpolation error is measured within this of the gap
MAX_WINDOWS = 4000  # windows measured per gap at most (evenly spread)


@dataclass(frozen=True, eq=False)
class ImuFill:
    """How the IMU's missing samples are filled.

    step_ns: substep length, the median sample period, ns. missing: (N−1,) bool, intervals
    longer than ``GAP_PERIODS`` median periods. acc_var, gyro_var: (N−1,) extra white-noise
    densities² on those intervals, (m/s²)²/Hz and (rad/s)²/Hz (0 elsewhere).
    """

    step_ns: int
    missing: BoolA
    acc_var: F64
    gyro_var: F64

    @property
    def missing_s(self) -> float:
        """The interval length above which samples are missing, s."""
        return GAP_PERIODS * self.step_ns * 1e-9

    def substeps(self, imu: BaseImu, j: int) -> tuple[F64, F64, float]:
        """Interval j's samples: acc (n, 3), gyro (n, 3) and the substep dt, s. One sample
        (the zero-order hold) on a complete interval; on a missing one n median-period
        substeps, each the linear interpolation of the two ends at its midpoint."""
        dt = float(imu.t_ns[j + 1] - imu.t_ns[j]) * 1e-9
        if not self.missing[j]:
            return imu.acc[j : j + 1], imu.gyro[j : j + 1], dt
        n = max(1, round(dt / (self.step_ns * 1e-9)))
        s = ((np.arange(n) + 0.5) / n)[:, None]
        acc = (1 - s) * imu.acc[j] + s * imu.acc[j + 1]
        gyro = (1 - s) * imu.gyro[j] + s * imu.gyro[j + 1]
        return acc, gyro, dt / n


def interpolation_error(t_ns: I64, x: F64, starts: NDArray[np.intp], n: int) -> float:
    """RMS per axis of ∫ (x − x_lin) dt over the windows [t[i], t[i + n]] for i in ``starts``,
    x_lin the line between the window's ends; x: (N, 3) samples (unit·s). Zero-order hold
    integration, as GTSAM's."""
    t = t_ns.astype(np.float64) * 1e-9
    T = t[starts + n] - t[starts]
    err = np.zeros((starts.size, 3))
    for m in range(n):
        s = ((t[starts + m] - t[starts]) / T)[:, None]
        lin = (1 - s) * x[starts] + s * x[starts + n]
        err += (x[starts + m] - lin) * (t[starts + m + 1] - t[starts + m])[:, None]
    return float(np.sqrt(np.mean(err**2)))


def _windows(
    clean_before: NDArray[np.intp], t_ns: I64, j: int, n: int, window_ns: int | None
) -> NDArray[np.intp]:
    """Starts i of the gap-free windows of n intervals (within ``window_ns`` of interval j's
    start, or anywhere for None), at most MAX_WINDOWS evenly spread. ``clean_before``: (N,)
    number of missing intervals before each sample."""
    N = t_ns.size
    if window_ns is None:
        lo, hi = 0, N - n
    else:
        lo, hi = np.searchsorted(t_ns, [t_ns[j] - window_ns, t_ns[j] + window_ns])
        hi = min(int(hi), N - n)
    i = np.arange(int(lo), max(int(lo), hi))
    i = i[clean_before[i + n] == clean_before[i]]
    if i.size > MAX_WINDOWS:
        i = i[np.linspace(0, i.size - 1, MAX_WINDOWS).astype(np.intp)]
    return i


def imu_fill(imu: BaseImu, fallback_acc_std: float, fallback_gyro_std: float) -> ImuFill:
    """The fill of ``imu``'s missing intervals (see the module docstring). Where the log has no
    gap-free window as long as a gap, neither near it nor anywhere, the gap gets the fallback
    densities (m/s²/√Hz, rad/s/√Hz)."""
    d = np.diff(imu.t_ns)
    step = int(np.median(d)) if d.size else 1
    missing = d > GAP_PERIODS * step
    acc_var = np.zeros(d.size)
    gyro_var = np.zeros(d.size)
    before = np.concatenate([[0], np.cumsum(missing)])
    for j in np.flatnonzero(missing).tolist():
        n = max(1, round(d[j] / step))
        L = d[j] * 1e-9
        for window in (round(LOCAL_WINDOW_S * 1e9), None):
            starts = _windows(before, imu.t_ns, j, n, window)
            if starts.size:
                acc_var[j] = interpolation_error(imu.t_ns, imu.acc, starts, n) ** 2 / L
                gyro_var[j] = interpolation_error(imu.t_ns, imu.gyro, starts, n) ** 2 / L
                break
        else:
            acc_var[j], gyro_var[j] = fallback_acc_std**2, fallback_gyro_std**2
    return ImuFill(step, missing, acc_var, gyro_var)


def preintegrate_filled(
    params: gtsam.PreintegrationCombinedParams,
    imu: BaseImu,
    i0: int,
    i1: int,
    bias: gtsam.imuBias.ConstantBias,
    fill: ImuFill,
    white: tuple[float, float] | None = None,
) -> gtsam.PreintegratedCombinedMeasurements:
    """Preintegrate samples i0 .. i1−1 (as :func:`~muse_graph.backend.imu.preintegrate`), the
    missing intervals on their filled substeps with their extra noise. ``white``: the white
    noise densities (acc m/s²/√Hz, gyro rad/s/√Hz) of this stretch instead of ``params``'
    (:mod:`~muse_graph.backend.motion_noise`). A preintegration with a missing interval or its
    own ``white`` gets its own copy of ``params`` (the noise is changed on it)."""
    eye = np.eye(3)
    if not fill.missing[i0:i1].any() and white is None:
        p = params
    else:
        p = gtsam.PreintegrationCombinedParams(params.n_gravity)
        p.deserialize(params.serialize())
        if white is not None:
            p.setAccelerometerCovariance(white[0] ** 2 * eye)
            p.setGyroscopeCovariance(white[1] ** 2 * eye)
    # copies: the getters return views of the matrices that the setters overwrite
    acc_cov = np.array(p.getAccelerometerCovariance())
    gyro_cov = np.array(p.getGyroscopeCovariance())
    pim = gtsam.PreintegratedCombinedMeasurements(p, bias)
    for j in range(i0, i1):
        acc, gyro, dt = fill.substeps(imu, j)
        if fill.missing[j]:
            p.setAccelerometerCovariance(acc_cov + fill.acc_var[j] * eye)
            p.setGyroscopeCovariance(gyro_cov + fill.gyro_var[j] * eye)
        for a, w in zip(acc, gyro, strict=True):
            pim.integrateMeasurement(a, w, dt)
        if fill.missing[j]:
            p.setAccelerometerCovariance(acc_cov)
            p.setGyroscopeCovariance(gyro_cov)
    return pim


def fill_note(imu: BaseImu, fill: ImuFill, gap_s: float) -> str | None:
    """A one-line summary of the filled intervals shorter than ``gap_s`` (None: there are
    none)."""
    d = np.diff(imu.t_ns) * 1e-9
    j = np.flatnonzero(fill.missing & (d <= gap_s))
    if not j.size:
        return None
    k = int(j[np.argmax(d[j])])
    sv = np.sqrt(fill.acc_var[k] * d[k])
    at = (imu.t_ns[k] - imu.t_ns[0]) * 1e-9
    return (
        f"IMU: {j.size} interval(s) with samples missing (longer than {fill.missing_s:.4f} s, "
        f"up to backend.imu.gap_s), longest {d[k]:.3f} s at t={at:.3f} s: integrated on "
        f"interpolated samples with the interpolation error measured on the log ({sv:.3f} m/s "
        "over the longest)"
    )


def in_gaps(t_src: I64, t: I64) -> BoolA:
    """(M,) True where a time of t (M,) ns lies strictly inside an interval of the sorted
    stamps t_src (N,) longer than GAP_PERIODS median periods."""
    d = np.diff(t_src)
    if d.size == 0:
        return np.zeros(t.size, dtype=bool)
    gap = d > GAP_PERIODS * float(np.median(d))
    j = np.searchsorted(t_src, t, side="right") - 1  # t_src[j] <= t < t_src[j + 1]
    inside = (j >= 0) & (j < d.size)
    jj = np.clip(j, 0, d.size - 1)
    return np.asarray(inside & gap[jj] & (t > t_src[jj]))


def without_joint_gaps(track: FrontendTrack, joints_t_ns: I64) -> tuple[FrontendTrack, int]:
    """``track`` with its leg velocity NaN (no leg factor sample) inside the joint stream's
    gaps (:func:`in_gaps`), and how many samples that cleared."""
    bad = in_gaps(np.asarray(joints_t_ns, dtype=np.int64), track.t_ns)
    if not bad.any():
        return track, 0
    v = np.array(track.leg_velocity_b, dtype=float)
    v[bad] = np.nan
    return replace(track, leg_velocity_b=v), int(bad.sum())
