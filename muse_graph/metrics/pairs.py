"""Index pairs (i, j) for the RPE: delta in frames, metres of travelled path, or seconds.

Consecutive pairs follow evo 1.38.1's ``filters``: frames step by delta from index 0; metres
start at index 0, accumulate step lengths from zero and close a pair at the first pose whose
accumulated path reaches delta, then restart from there. Seconds work the same way with elapsed
time (ours; evo has no time unit). ``all_pairs`` starts a pair at every pose: frames pair i with
i+delta; metres and seconds pair i with the later pose whose path (time) from i is nearest to
delta, kept when within ``tol`` of it (evo's rule, ties to the earlier pose).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.metrics.errors import MetricsError

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
IntA = NDArray[np.intp]
Pairs = tuple[IntA, IntA]

_WINDOW = 8  # poses checked past the cumulative-sum guess when refining a path pair exactly


def pairs_by_frames(n: int, delta: int, all_pairs: bool = False) -> Pairs:
    """Pairs delta poses apart among n poses."""
    if all_pairs:
        i = np.arange(max(n - delta, 0), dtype=np.intp)
        return i, i + delta
    ids = np.arange(0, n, delta, dtype=np.intp)
    return ids[:-1], ids[1:]


def accumulated_distances(positions: F64) -> F64:
    """Path length from the first pose to each pose (N,), m: [0, d_1, d_1 + d_2, ...]."""
    steps = np.linalg.norm(positions[:-1] - positions[1:], axis=1)
    return np.concatenate([[0.0], np.cumsum(steps)])


def pairs_by_path(positions: F64, delta: float, tol: float, all_pairs: bool = False) -> Pairs:
    """Pairs delta metres of travelled path apart, positions (N, 3) m."""
    n = positions.shape[0]
    if n < 2:
        return np.zeros(0, np.intp), np.zeros(0, np.intp)
    dist = accumulated_distances(positions)
    if all_pairs:
        i = np.arange(n - 1, dtype=np.intp)
        return _nearest_after(i, dist, delta, tol)
    steps = np.linalg.norm(positions[1:] - positions[:-1], axis=1)
    starts = [0]
    start = 0
    # One iteration per pair; the work inside is vectorized over that pair's poses. The running
    # sum restarts from zero at every pair as in evo, so the sum is redone locally (np.cumsum
    # adds sequentially, like evo's loop) instead of differencing the global cumulative sum.
    while start < n - 1:
        guess = int(np.searchsorted(dist, dist[start] + delta, side="left"))
        end = min(max(guess + _WINDOW, start + 1), n - 1)
        while True:
            local = np.cumsum(steps[start:end])
            hit = np.flatnonzero(local >= delta)
            if hit.size or end == n - 1:
                break
            end = min(n - 1, start + 2 * (end - start))
        if not hit.size:
            break
        start = start + int(hit[0]) + 1
        starts.append(start)
    ids = np.asarray(starts, dtype=np.intp)
    return ids[:-1], ids[1:]


def pairs_by_time(t_ns: I64, delta: float, tol: float, all_pairs: bool = False) -> Pairs:
    """Pairs delta seconds apart (stamps t_ns (N,) int64); tol in seconds for all_pairs."""
    n = t_ns.size
    d_ns = round(delta * 1e9)
    if all_pairs:
        i = np.arange(n - 1, dtype=np.intp)
        return _nearest_after(i, t_ns, d_ns, round(tol * 1e9))
    nxt = np.maximum(np.searchsorted(t_ns, t_ns + d_ns, side="left"), np.arange(n) + 1)
    starts = [0]
    k = 0
    while (k := int(nxt[k])) < n:  # one iteration per pair
        starts.append(k)
    ids = np.asarray(starts, dtype=np.intp)
    return ids[:-1], ids[1:]


def _nearest_after(
    i: IntA, key: NDArray[np.float64] | I64, delta: float | int, tol: float | int
) -> Pairs:
    """For each start i, the first j > i minimizing |(key[j] − key[i]) − delta|, if <= tol.

    key (N,) is non-decreasing, so the minimum sits where (key[j] − key[i]) − delta changes
    sign: a few candidates around the searchsorted guess cover it; a run of equal keys
    resolves to its first index, as np.argmin does in evo.
    """
    n = key.size
    guess = np.searchsorted(key, key[i] + delta, side="left")
    cand = guess[:, None] + np.arange(-2, 2)[None, :]
    valid = (cand > i[:, None]) & (cand < n)
    cand = np.clip(cand, 0, n - 1)
    err = np.abs((key[cand] - key[i][:, None]) - delta)
    err = np.where(valid, err, np.inf)
    best = cand[np.arange(i.size), np.argmin(err, axis=1)]
    best_err = err[np.arange(i.size), np.argmin(err, axis=1)]
    best = np.maximum(np.searchsorted(key, key[best], side="left"), i + 1)
    keep = best_err <= tol
    return i[keep], best[keep].astype(np.intp)


def rpe_pairs(
    positions: F64,
    t_ns: I64,
    delta: float,
    unit: str,
    rel_tol: float = 0.1,
    all_pairs: bool = False,
) -> Pairs:
    """Pairs for delta in unit ``f`` (frames), ``m`` (metres) or ``s`` (seconds).

    rel_tol: all_pairs tolerance as a fraction of delta (evo's ``rel_delta_tol``).
    Raises MetricsError for a bad delta or when no pair fits.
    """
    if not np.isfinite(delta) or delta <= 0:
        raise MetricsError(f"RPE delta must be a positive number, got {delta}")
    if unit == "f":
        if float(delta) != int(delta):
            raise MetricsError(f"RPE delta in frames must be an integer, got {delta}")
        i, j = pairs_by_frames(positions.shape[0], int(delta), all_pairs)
    elif unit == "m":
        i, j = pairs_by_path(positions, float(delta), rel_tol * float(delta), all_pairs)
    elif unit == "s":
        i, j = pairs_by_time(t_ns, float(delta), rel_tol * float(delta), all_pairs)
    else:
        raise MetricsError(f"RPE delta unit must be 'f', 'm' or 's', got {unit!r}")
    if i.size == 0:
        raise MetricsError(
            f"RPE delta = {delta} ({unit}) gives no pose pair among {positions.shape[0]} poses; "
            "use a smaller delta"
        )
    return i, j
