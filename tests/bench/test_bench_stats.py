"""benchmarks/stats.py: medians with percentile-bootstrap intervals, per-seed ratios."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from benchmarks.stats import N_BOOT, median_ci, per_seed_ratios, ratio_ci

finite = st.floats(min_value=-1e6, max_value=1e6, allow_nan=False, allow_infinity=False)


def test_constant_input_gives_an_exact_degenerate_interval() -> None:
    s = median_ci([0.0123] * 12)
    assert (s.median, s.lo, s.hi, s.n) == (0.0123, 0.0123, 0.0123, 12), s
    assert s.format(1e3, 1, "mm") == "12.3 [12.3, 12.3] mm (n=12)"


@settings(max_examples=60, deadline=None)
@given(st.lists(finite, min_size=1, max_size=25))
def test_the_interval_contains_the_median(values: list[float]) -> None:
    # The bootstrap median is symmetric in rank about the sample median, so at least half of
    # the resampled medians lie on each side: the 2.5 % and 97.5 % quantiles bracket it.
    s = median_ci(values, n_boot=2000)
    assert s.lo <= s.median <= s.hi, s
    assert s.median == float(np.median(values))


def test_the_interval_shrinks_like_one_over_sqrt_n() -> None:
    # For normal data the sample median's sd is sqrt(pi/2) sigma / sqrt(n) (asymptotically),
    # so the 95 % interval is about 2 * 1.96 * 1.2533 / sqrt(n) wide.
    rng = np.random.default_rng(3)
    widths = {}
    for n in (10, 1000):
        s = median_ci(rng.normal(size=n))
        widths[n] = s.hi - s.lo
    expected = 2 * 1.96 * np.sqrt(np.pi / 2) / np.sqrt(1000)
    assert abs(widths[1000] / expected - 1) < 0.25, f"width {widths[1000]:.4f} vs {expected:.4f}"
    assert widths[1000] < widths[10] / 5, f"widths {widths} do not shrink with n"


def test_coverage_is_close_to_95_percent() -> None:
    # 300 samples of n = 21 from N(0, 1): the interval should cover the true median 0 in about
    # 95 % of them (the percentile bootstrap of a median is slightly conservative or liberal
    # at small n; 0.88-0.99 allows for that and for 300 trials' binomial spread of ±2.5 %).
    rng = np.random.default_rng(11)
    hits = 0
    for k in range(300):
        s = median_ci(rng.normal(size=21), n_boot=1000, seed=k)
        hits += s.lo <= 0.0 <= s.hi
    assert 0.88 <= hits / 300 <= 0.99, f"coverage {hits / 300:.3f}"


def test_fixed_seed_is_reproducible_and_resamples_are_stated() -> None:
    x = np.random.default_rng(5).exponential(size=15)
    assert median_ci(x) == median_ci(x), "same seed, same interval"
    assert N_BOOT == 10_000


def test_ratios_are_formed_per_seed_then_summarised() -> None:
    ours = {1000: 2.0, 1001: 4.0, 1002: 6.0}
    base = {1000: 1.0, 1001: 2.0, 1002: 3.0}
    s = ratio_ci(ours, base)
    assert (s.median, s.lo, s.hi) == (2.0, 2.0, 2.0), "every seed's ratio is exactly 2"
    # Per seed, not a ratio of medians: medians 1 and 1 would give 1; per-seed ratios give 4.
    ours2 = {0: 1.0, 1: 1.0, 2: 8.0}
    base2 = {0: 1.0, 1: 0.25, 2: 2.0}
    assert per_seed_ratios(ours2, base2) == {0: 1.0, 1: 4.0, 2: 4.0}
    assert ratio_ci(ours2, base2).median == 4.0
    with pytest.raises(ValueError, match=r"seeds \[3\]"):
        ratio_ci({0: 1.0, 3: 1.0}, {0: 1.0})


def test_bad_input_is_an_error() -> None:
    with pytest.raises(ValueError, match="no values"):
        median_ci([])
    with pytest.raises(ValueError, match="non-finite value at index 1"):
        median_ci([1.0, float("nan")])
