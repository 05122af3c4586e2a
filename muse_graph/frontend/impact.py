"""The slip gate's touchdown profile (issue 18), calibrated on the log's first gait cycles.

A real leg's kinematic foot velocity is not at rest for a while after touchdown: the impact
compresses what the encoders do not see (gearbox, belts, rubber feet), and a lagging force
sensor keeps a lifting foot in stance. The χ² gate's statistic d² (:mod:`slip`) then has a
median far above the χ²(2) median 2 ln 2 early in the stance, which the joint noise at rest
cannot explain. The profile measures it: over the stance samples of the gait window after the
rest, binned by the time since the leg's touchdown (``BIN_S``), each bin's scale is its median
d² over 2 ln 2, at least 1. A bin is measured only where at least half of the window's stances
reach it (its sample count at least half the first bin's, and ``MIN_SAMPLES``): the last
bins of the longest stances hold only their lift-offs. Other bins, and any time beyond the
last, keep 1. The leg's gate covariance is multiplied by the scale of its sample's bin,
so the gate keeps its stated false-alarm rate over the whole stance, in any unit and at any
rate. The median ignores the slips of the window as long as they are a minority of a bin.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]

BIN_S = 0.01  # s, the profile's resolution in time since touchdown
MIN_SAMPLES = 20  # stance samples a bin needs to be measured
CHI2_2_MEDIAN = 2.0 * math.log(2.0)  # median of χ²(2)


def time_since_touchdown(t: I64, contact: BoolA) -> F64:
    """(N, L) s since each leg's current stance began (NaN in swing). t: (N,) ns; contact:
    (N, L). A stance running from the first sample counts from it."""
    n, n_legs = contact.shape
    out = np.full((n, n_legs), np.nan)
    ts = (np.asarray(t, dtype=np.int64) - int(t[0])).astype(np.float64) * 1e-9
    for leg in range(n_legs):
        edges = np.diff(np.concatenate([[0], contact[:, leg].astype(np.int8), [0]]))
        for a, b in zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True):
            out[a:b, leg] = ts[a:b] - ts[a]
    return out


def touchdown_profile(stat: F64, tau: F64, window: BoolA) -> F64:
    """Scale (B,) per BIN_S bin of time since touchdown, ≥ 1, from the gate statistic d²
    stat (N, L) of the stance samples tau (N, L, s; NaN in swing) inside window (N,)."""
    sel = window[:, None] & np.isfinite(tau) & np.isfinite(stat)
    if not sel.any():
        return np.ones(0)
    k = (tau[sel] / BIN_S).astype(np.int64)
    d2 = stat[sel]
    scale = np.ones(int(k.max()) + 1)
    need = max(MIN_SAMPLES, 0.5 * int(np.sum(k == 0)))
    for b in range(scale.size):
        v = d2[k == b]
        if v.size >= need:
            scale[b] = max(1.0, float(np.median(v)) / CHI2_2_MEDIAN)
    last = np.flatnonzero(scale > 1.0)
    return scale[: last[-1] + 1] if last.size else np.ones(0)


def scale_at(profile: F64, tau: F64) -> F64:
    """(N, L) the profile's scale at each sample's time since touchdown (1 in swing and
    beyond the profile)."""
    out = np.ones(tau.shape)
    ok = np.isfinite(tau)
    k = np.full(tau.shape, -1, dtype=np.int64)
    k[ok] = (tau[ok] / BIN_S).astype(np.int64)
    inside = ok & (k < profile.size)
    out[inside] = profile[k[inside]]
    return out
