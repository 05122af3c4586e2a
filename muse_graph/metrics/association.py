"""Time association of a reference and an estimate, with evo 1.38.1's nearest-stamp rule.

evo (``sync.associate_trajectories``) walks the trajectory with fewer poses (the estimate when
both have the same count) and, for each of its stamps, takes the nearest stamp of the other
within ``max_diff``; on a tie the earlier stamp wins. A pose of the longer trajectory may be
used twice. ``offset`` is added to the estimate's stamps for matching only; every returned pose
keeps its own stamp. Stamps are compared as evo compares them: float seconds equal to what
parsing our TUM files gives (``t_ns / 1e9``, correctly rounded), with the offset applied to the
longer trajectory's stamps. Two stamps that tie exactly in ns (200 Hz against 250 Hz) may
therefore break either way, by float rounding, exactly as in ``evo_ape``.
"""

from __future__ import annotations

from typing import Literal

import numpy as np
from numpy.typing import NDArray

from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.trajectory import Trajectory

I64 = NDArray[np.int64]
F64 = NDArray[np.float64]
Method = Literal["nearest", "interpolate"]

MIN_PAIRS = 3  # fewer associated poses cannot support an alignment or a meaningful statistic


def seconds(t_ns: I64) -> F64:
    """Float seconds (N,) of int64 ns stamps, equal to parsing their exact decimal TUM text."""
    return np.asarray(t_ns, dtype=np.int64) / 1e9


def match_nearest(
    short_s: F64, long_s: F64, max_diff: float
) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
    """Indices (i_short, i_long) pairing each short stamp with the nearest long stamp.

    short_s (M,), long_s (K,) sorted float seconds. A pair needs |Δt| <= max_diff s; a tie goes
    to the earlier long stamp. Short stamps without a partner are dropped. The float operations
    are evo 1.38.1's ``matching_time_indices``, vectorized, so ties round the same way.
    """
    if long_s.size == 0 or short_s.size == 0:
        empty = np.zeros(0, dtype=np.intp)
        return empty, empty
    idx = np.minimum(np.searchsorted(long_s, short_s, side="right"), long_s.size - 1)
    diff_ub = long_s[idx] - short_s
    diff_lb = np.where(idx > 0, short_s - long_s[np.maximum(idx - 1, 0)], np.inf)
    in_range = (short_s >= long_s[0] - max_diff) & (short_s <= long_s[-1] + max_diff)
    take_ub = (diff_ub <= max_diff) & (diff_ub < diff_lb)
    take_lb = ~take_ub & (diff_lb <= max_diff) & (diff_lb <= diff_ub)
    ok = in_range & (take_ub | take_lb)
    i_long = np.where(take_ub, idx, idx - 1)[ok]
    return np.flatnonzero(ok), i_long.astype(np.intp)


def associate(
    ref: Trajectory,
    est: Trajectory,
    *,
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
    min_pairs: int = MIN_PAIRS,
) -> tuple[Trajectory, Trajectory]:
    """Associated copies (ref', est') of equal length M: pose k of one matches pose k of the other.

    max_diff: largest allowed stamp difference, s. offset: added to the estimate's stamps, s.
    method: ``"nearest"`` pairs existing poses as evo does; ``"interpolate"`` keeps the estimate
    poses that have a reference stamp within max_diff (same rule) and evaluates the reference
    exactly at their stamps (linear position, slerp rotation; clamped to the reference's ends).
    Raises MetricsError when fewer than ``min_pairs`` poses associate, saying why.
    """
    if max_diff < 0:
        raise MetricsError(f"max_diff must be >= 0 s, got {max_diff}")
    ref_s, est_s = seconds(ref.t_ns), seconds(est.t_ns)
    if method == "interpolate":
        i_est, _ = match_nearest(est_s + offset, ref_s, max_diff)
        _check(ref, est, i_est.size, max_diff, offset, min_pairs)
        t_ref = np.clip(est.t_ns[i_est] + round(offset * 1e9), ref.t_ns[0], ref.t_ns[-1])
        ref_i = ref.interpolate(t_ref) if len(ref) > 1 else ref.take(np.zeros_like(i_est))
        return ref_i, est.take(i_est)
    if method != "nearest":
        raise MetricsError(f"association method must be 'nearest' or 'interpolate', got {method!r}")
    # evo walks the shorter trajectory and shifts the longer one's stamps by ±offset.
    if len(est) > len(ref):
        i_ref, i_est = match_nearest(ref_s, est_s + offset, max_diff)
    else:
        i_est, i_ref = match_nearest(est_s, ref_s - offset, max_diff)
    _check(ref, est, i_est.size, max_diff, offset, min_pairs)
    return ref.take(i_ref), est.take(i_est)


def _check(
    ref: Trajectory, est: Trajectory, n: int, max_diff: float, offset: float, min_pairs: int
) -> None:
    if n >= min_pairs:
        return
    spans = (
        f"reference{_label(ref)} spans [{ref.t_ns[0] * 1e-9:.6f}, {ref.t_ns[-1] * 1e-9:.6f}] s, "
        f"estimate{_label(est)} spans [{est.t_ns[0] * 1e-9:.6f}, {est.t_ns[-1] * 1e-9:.6f}] s "
        f"(offset {offset} s)"
    )
    if n == 0:
        raise MetricsError(f"no time overlap within max_diff={max_diff} s: {spans}")
    raise MetricsError(
        f"only {n} poses associate within max_diff={max_diff} s, need at least {min_pairs}: {spans}"
    )


def _label(t: Trajectory) -> str:
    return f" {t.name!r}" if t.name else ""
