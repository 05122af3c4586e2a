"""The IMU's white noise in motion, measured on the log around each keyframe interval.

The white-noise density the graph gets is the rest's (the front end's calibration) or the
datasheet's. In motion a legged robot's IMU reads more than that: each touchdown rings the
trunk at tens of Hz (the simulator's nominal realism: 3 m/s² peaks at 30-60 Hz), which the
preintegration cannot tell from the base's motion. With the rest's density the IMU factors are
then confidently wrong; iSAM2 and batch spread the tension over the whole run, but the fixed-lag
smoother freezes it into its marginal at each keyframe's linearization point and its tilt and
accelerometer bias walk off together (dev seed 1, flat trot 10 s nominal: tilt RMS 4.3° against
isam2's 0.6°; 0.9° with the vibration off).

The density is measured the way a rest calibration measures it, from second differences of
evenly spaced samples: for white noise of per-sample std σ, Var(x[n+1] − 2x[n] + x[n−1]) = 6σ²
and the density is σ·√dt. A trot's own acceleration changes little within 8 ms at 250 Hz
(model realism: 1.8 mm/s²/√Hz in motion, as at rest), so in motion this measures what the
samples carry beyond the smooth motion. Each keyframe interval gets the RMS over its samples and
MOTION_WINDOW_S either side, never less than the configured density.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.backend.imu import BaseImu

F64 = NDArray[np.float64]

MOTION_WINDOW_S = 0.5  # s either side of a keyframe interval: about two trot cycles
EVEN_TOL = 0.2  # a sample's two intervals within this fraction of the median period


def _second_difference_energy(imu: BaseImu) -> tuple[F64, F64, F64]:
    """Per sample (N,): ‖x[n+1] − 2x[n] + x[n−1]‖² / 3 of acc and gyro (the per-axis mean
    square), and 1 where the two intervals around sample n and the one on either side of them
    are even (0 elsewhere, also at the ends); (m/s²)² and (rad/s)². The outer two keep out the
    first regular sample after a burst, whose late-stamped neighbour holds an older value (the
    real iCub log: its density read 10x the rest's in the stretch of stalls)."""
    n = imu.t_ns.size
    ea, eg, ok = np.zeros(n), np.zeros(n), np.zeros(n)
    if n < 3:
        return ea, eg, ok
    d = np.diff(imu.t_ns).astype(np.float64)
    med = float(np.median(d))
    even = np.concatenate([[False], np.abs(d - med) <= EVEN_TOL * med, [False]])
    good = even[:-3] & even[1:-2] & even[2:-1] & even[3:]  # d[n-2], d[n-1], d[n], d[n+1]
    d2a = imu.acc[2:] - 2 * imu.acc[1:-1] + imu.acc[:-2]
    d2g = imu.gyro[2:] - 2 * imu.gyro[1:-1] + imu.gyro[:-2]
    ea[1:-1] = np.where(good, np.mean(d2a**2, axis=1), 0.0)
    eg[1:-1] = np.where(good, np.mean(d2g**2, axis=1), 0.0)
    ok[1:-1] = good
    return ea, eg, ok


def motion_densities(
    imu: BaseImu, kf: NDArray[np.intp], acc_floor: float, gyro_floor: float
) -> F64:
    """(K−1, 2) white-noise densities [acc m/s²/√Hz, gyro rad/s/√Hz] for the preintegration
    from keyframe k to k+1 (IMU sample indices ``kf`` (K,)): the second-difference density
    over the interval's samples and MOTION_WINDOW_S either side, floored at ``acc_floor`` and
    ``gyro_floor`` (the floor alone where no even sample is near)."""
    k = np.asarray(kf, dtype=np.intp)
    out = np.empty((max(k.size - 1, 0), 2))
    out[:, 0], out[:, 1] = acc_floor, gyro_floor
    if k.size < 2 or imu.t_ns.size < 3:
        return out
    ea, eg, ok = _second_difference_energy(imu)
    cum = [np.concatenate([[0.0], np.cumsum(x)]) for x in (ea, eg, ok)]
    w = round(MOTION_WINDOW_S * 1e9)
    lo = np.searchsorted(imu.t_ns, imu.t_ns[k[:-1]] - w, side="left")
    hi = np.searchsorted(imu.t_ns, imu.t_ns[k[1:]] + w, side="right")
    count = cum[2][hi] - cum[2][lo]
    dt = float(np.median(np.diff(imu.t_ns))) * 1e-9
    has = count > 0
    for col, (c, floor) in enumerate(((cum[0], acc_floor), (cum[1], gyro_floor))):
        ms = np.where(has, (c[hi] - c[lo]) / np.maximum(count, 1), 0.0)
        out[:, col] = np.maximum(floor, np.sqrt(ms / 6.0 * dt))
    return out
