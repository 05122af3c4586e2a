"""Sensor clocks (issue 16, item 3): which true samples a driver delivers, and their stamps.

A sensor samples the world on its own regular grid of true instants t_k. Its driver delivers
sample k with the stamp t_k + offset + jitter, and sometimes drops one, delivers one twice
(same values, a stamp 0.1-0.5 ms later), stalls for 20-100 ms (a gap), or releases a stale
burst: ~6 samples within 1.5 ms repeating the last value (85 % of them right after a gap, the
pattern of the real iCub log). Values are never re-evaluated at the stamp: a delivery is an
index into the true samples plus a stamp, so a stream's values stay exactly the model's.
"""

from __future__ import annotations

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from numpy.typing import NDArray

F64 = NDArray[np.float64]
Idx = NDArray[np.intp]

GAP_RANGE = (0.020, 0.100)  # s: length of a driver stall
BURST_SAMPLES = 6
BURST_SPAN = 1.5e-3  # s: a burst's stamps all fall within this
BURST_AFTER_GAP = 0.85  # fraction of bursts right after a gap (iCub log)
MIN_STEP_NS = 1000  # stamps stay strictly increasing by at least this


@dataclass(frozen=True)
class Delivery:
    """What a driver delivered: ``idx`` (M,) into the true samples, stamps ``t_ns`` (M,)."""

    idx: Idx
    t_ns: NDArray[np.int64]


def _gap_mask(t: F64, starts: F64, lengths: F64) -> NDArray[np.bool_]:
    lost = np.zeros(t.size, dtype=bool)
    for a, n in zip(starts, lengths, strict=True):
        lost |= (t >= a) & (t < a + n)
    return lost


def deliver(
    rng: np.random.Generator,
    t: F64,
    keep: NDArray[np.bool_],
    offset_s: float,
    r: SimpleNamespace,
) -> Delivery:
    """Delivered samples of one stream with true sample times t (N,) s.

    keep (N,): samples the sensor produced at all (e.g. the camera's tracking). offset_s: the
    clock's constant offset plus latency, s. r: resolved realism values (clock_* keys).
    Stamps are relative to the recording start, ns, strictly increasing.
    """
    n = t.size
    duration = float(t[-1] - t[0]) if n else 0.0
    keep = keep & (rng.random(n) >= r.clock_drop_probability)
    n_gap = rng.poisson(r.clock_gap_rate * duration)
    n_burst = rng.poisson(r.clock_burst_rate * duration)
    after_gap = rng.random(n_burst) < BURST_AFTER_GAP
    burst_t = rng.uniform(t[0], t[-1], n_burst) if n else np.zeros(0)
    # a burst right after a gap: the gap ends where the burst is
    gl_b = rng.uniform(*GAP_RANGE, n_burst)
    starts = np.concatenate(
        [rng.uniform(t[0], t[-1], n_gap) if n else [], (burst_t - gl_b)[after_gap]]
    )
    lengths = np.concatenate([rng.uniform(*GAP_RANGE, n_gap), gl_b[after_gap]])
    keep &= ~_gap_mask(t, starts, lengths)
    # while it flushes a burst the driver delivers nothing fresh
    keep &= ~_gap_mask(t, burst_t, np.full(n_burst, BURST_SPAN + 1e-3))
    idx = np.flatnonzero(keep)
    stamps = t[idx] + offset_s + rng.normal(0.0, 1.0, idx.size) * r.clock_jitter
    dup = rng.random(idx.size) < r.clock_duplicate_probability
    extra_idx = [idx[dup]]
    extra_t = [stamps[dup] + rng.uniform(1e-4, 5e-4, int(dup.sum()))]
    for tb in burst_t:
        # stale: the last delivered sample before the burst, repeated
        k = int(np.searchsorted(t[idx], tb, side="left")) - 1
        if k < 0:
            continue
        m = max(1, BURST_SAMPLES + int(rng.integers(-1, 2)))
        extra_idx.append(np.full(m, idx[k]))
        extra_t.append(tb + offset_s + np.sort(rng.uniform(0.0, BURST_SPAN, m)))
    all_idx = np.concatenate([idx, *extra_idx]).astype(np.intp)
    all_t = np.concatenate([stamps, *extra_t])
    order = np.argsort(all_t, kind="stable")
    t_ns = np.round(all_t[order] * 1e9).astype(np.int64)
    # strictly increasing: push any stamp that does not follow its predecessor by MIN_STEP_NS
    steps = np.arange(t_ns.size, dtype=np.int64) * MIN_STEP_NS
    t_ns = np.maximum.accumulate(t_ns - steps) + steps
    return Delivery(idx=all_idx[order], t_ns=t_ns)


def ideal(t_ns: NDArray[np.int64], keep: NDArray[np.bool_]) -> Delivery:
    """The delivery of a perfect clock: every kept sample at its true time."""
    idx = np.flatnonzero(keep).astype(np.intp)
    return Delivery(idx=idx, t_ns=t_ns[idx])


def clock_active(r: SimpleNamespace) -> bool:
    """True when any clock effect is on (else the perfect clock keeps today's stamps)."""
    keys = (
        "clock_jitter",
        "clock_offset",
        "camera_latency",
        "clock_drop_probability",
        "clock_duplicate_probability",
        "clock_gap_rate",
        "clock_burst_rate",
    )
    return any(getattr(r, k) > 0 for k in keys)


__all__ = ["BURST_SAMPLES", "BURST_SPAN", "Delivery", "clock_active", "deliver", "ideal"]
