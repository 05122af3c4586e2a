"""Medians with 95 % bootstrap intervals, for the claims of BENCHMARKS.md (issue 15).

Every claim is a median over the report seeds with a percentile-bootstrap interval: resample
the n per-seed values with replacement ``N_BOOT`` = 10 000 times (numpy's default_rng, fixed
``SEED`` = 0, so a table is reproducible), take each resample's median, and report the 2.5 %
and 97.5 % quantiles of those medians. A ratio ("ours / peer", "filter / camera") is formed per
seed first and then summarised the same way, never as a ratio of two medians.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

N_BOOT = 10_000
SEED = 0
LEVEL = 0.95


@dataclass(frozen=True)
class Summary:
    """median and its bootstrap interval [lo, hi], same unit as the values; n values."""

    median: float
    lo: float
    hi: float
    n: int

    def format(self, scale: float = 1.0, digits: int = 3, unit: str = "") -> str:
        """``median [lo, hi] unit`` with every number multiplied by ``scale``."""
        f = f"{{:.{digits}f}}"
        u = f" {unit}" if unit else ""
        m, lo, hi = (f.format(v * scale) for v in (self.median, self.lo, self.hi))
        return f"{m} [{lo}, {hi}]{u} (n={self.n})"


def median_ci(
    values: ArrayLike, n_boot: int = N_BOOT, level: float = LEVEL, seed: int = SEED
) -> Summary:
    """The median of ``values`` (n,) with a ``level`` percentile-bootstrap interval.

    Raises ValueError for an empty or non-finite input (leave a failed seed out explicitly).
    """
    x = np.asarray(values, dtype=np.float64).ravel()
    if x.size == 0:
        raise ValueError("median_ci: no values")
    if not np.isfinite(x).all():
        raise ValueError(f"median_ci: non-finite value at index {int(np.argmin(np.isfinite(x)))}")
    if not 0 < level < 1:
        raise ValueError(f"median_ci: level must lie in (0, 1), got {level}")
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, x.size, size=(n_boot, x.size))
    medians = np.median(x[idx], axis=1)
    a = (1.0 - level) / 2.0
    lo, hi = np.quantile(medians, [a, 1.0 - a])
    return Summary(float(np.median(x)), float(lo), float(hi), int(x.size))


def per_seed_ratios(
    numerator: Mapping[int, float], denominator: Mapping[int, float]
) -> dict[int, float]:
    """numerator[s] / denominator[s] for every seed s; both must hold the same seeds."""
    if set(numerator) != set(denominator):
        missing = sorted(set(numerator) ^ set(denominator))
        raise ValueError(f"per_seed_ratios: seeds {missing} are in only one of the two")
    return {s: float(numerator[s]) / float(denominator[s]) for s in sorted(numerator)}


def ratio_ci(
    numerator: Mapping[int, float],
    denominator: Mapping[int, float],
    n_boot: int = N_BOOT,
    level: float = LEVEL,
    seed: int = SEED,
) -> Summary:
    """Median and bootstrap interval of the per-seed ratios numerator[s] / denominator[s]."""
    r = per_seed_ratios(numerator, denominator)
    return median_ci(list(r.values()), n_boot, level, seed)
