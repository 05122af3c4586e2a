"""Keyframe selection on IMU sample times."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

I64 = NDArray[np.int64]
IntA = NDArray[np.intp]
BoolA = NDArray[np.bool_]


def imu_gaps(t_ns: I64, gap_s: float) -> IntA:
    """Indices j (M,) where the interval t[j] -> t[j+1] is longer than ``gap_s`` seconds."""
    return np.flatnonzero(np.diff(t_ns) > round(gap_s * 1e9))


def select_keyframes(
    t_ns: I64,
    period_s: float,
    contact: BoolA | None = None,
    gap_s: float | None = None,
    min_spacing_frac: float = 0.3,
) -> IntA:
    """Indices (K,) of the IMU samples that become keyframes, strictly increasing, first = 0.

    Periodic keyframes take the sample nearest to t0 + m·period_s. With ``contact`` (N, L) bool,
    samples where any leg's contact flag changes are added. With ``gap_s``, both samples around
    every IMU gap longer than gap_s are keyframes (the gap is bridged, not integrated). Optional
    keyframes closer than ``min_spacing_frac``·period to a kept one are dropped.
    """
    t = np.asarray(t_ns, dtype=np.int64)
    if t.size < 2:
        raise ValueError("need at least 2 IMU samples for keyframes")
    period_ns = round(period_s * 1e9)
    targets = np.arange(t[0], t[-1] + 1, period_ns, dtype=np.int64)
    hi = np.clip(np.searchsorted(t, targets), 1, t.size - 1)
    nearest = np.where(targets - t[hi - 1] <= t[hi] - targets, hi - 1, hi)
    periodic = np.unique(nearest)
    forced = np.zeros(0, dtype=np.intp)
    if gap_s is not None:
        g = imu_gaps(t, gap_s)
        forced = np.unique(np.concatenate([g, g + 1]))
    extra = np.zeros(0, dtype=np.intp)
    if contact is not None:
        c = np.asarray(contact, dtype=bool).reshape(t.size, -1)
        extra = np.flatnonzero(np.any(c[1:] != c[:-1], axis=1)) + 1
    # Periodic and gap keyframes are kept; each extra one only when far enough from all others.
    base = np.unique(np.concatenate([[0], periodic, forced])).astype(np.intp)
    if extra.size == 0:
        return base
    min_ns = min_spacing_frac * period_ns
    kept = list(base)
    for i in extra:
        j = np.searchsorted(base, i)
        near = [base[m] for m in (j - 1, j) if 0 <= m < base.size]
        if all(abs(int(t[i]) - int(t[n])) >= min_ns for n in near):
            kept.append(int(i))
    out = np.unique(np.asarray(kept, dtype=np.intp))
    # Drop extras that crowd each other (two touch-downs a few samples apart).
    keep = [out[0]]
    for i in out[1:]:
        if t[i] - t[keep[-1]] >= min_ns or i in base:
            keep.append(i)
    return np.asarray(keep, dtype=np.intp)
