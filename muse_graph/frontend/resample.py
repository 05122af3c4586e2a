"""Association of streams at other rates with the filter's steps (all stamps int64 ns)."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]


def interp_columns(t_src: I64, x: F64, t_dst: I64) -> F64:
    """Linear interpolation of x (M, ...) sampled at t_src onto t_dst (N,), held at the ends."""
    xs = np.asarray(x, dtype=float)
    flat = xs.reshape(xs.shape[0], -1)
    ts = (t_src - t_dst[0]).astype(np.float64)
    td = (t_dst - t_dst[0]).astype(np.float64)
    out = np.empty((td.size, flat.shape[1]))
    for c in range(flat.shape[1]):
        out[:, c] = np.interp(td, ts, flat[:, c])
    return out.reshape(td.size, *xs.shape[1:])


def previous_sample(t_src: I64, t_dst: I64) -> NDArray[np.intp]:
    """Index (N,) of the latest t_src at or before each t_dst (0 before the first sample)."""
    return np.maximum(np.searchsorted(t_src, t_dst, side="right") - 1, 0)


def covered_by(t_src: I64, t_dst: I64, max_gap_ns: int) -> BoolA:
    """(N,) True where t_dst lies on a sample of t_src (M,) or between two samples at most
    ``max_gap_ns`` apart; False before, after and inside longer gaps of the source stream."""
    m = t_src.size
    if m == 0:
        return np.zeros(t_dst.size, bool)
    j = np.searchsorted(t_src, t_dst, side="right")  # t_src[j-1] <= t < t_src[j]
    jj = np.clip(j, 1, max(m - 1, 1))
    inside = (j >= 1) & (j < m) & (t_src[jj] - t_src[jj - 1] <= max_gap_ns)
    on_sample = (j >= 1) & (t_src[np.clip(j - 1, 0, m - 1)] == t_dst)
    return np.asarray(inside | on_sample)
