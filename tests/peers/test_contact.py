"""Force hysteresis and the contact-event schedule fed to the GTSAM peers."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from muse_graph.frontend.contact import hysteresis
from muse_graph.peers import contact_events


def test_hysteresis_enters_above_high_and_leaves_below_low() -> None:
    f = np.array([0, 20, 31, 25, 16, 14, 20, 29, 31, 40.0])[:, None]
    got = hysteresis(f, 30.0, 15.0, initial=False)[:, 0]
    want = np.array([0, 0, 1, 1, 1, 0, 0, 0, 1, 1], dtype=bool)
    assert np.array_equal(got, want), f"stance flags {got.astype(int)} != {want.astype(int)}"


@settings(max_examples=60, deadline=None)
@given(
    arrays(np.float64, st.tuples(st.integers(1, 60), st.integers(1, 4)), elements=st.floats(0, 60))
)
def test_hysteresis_switches_only_on_threshold_crossings(f: np.ndarray) -> None:
    c = hysteresis(f, 30.0, 15.0, initial=False)
    prev = np.vstack([np.zeros((1, f.shape[1]), bool), c[:-1]])
    assert np.all(f[c & ~prev] > 30.0), "entered stance at a force not above 30 N"
    assert np.all(f[~c & prev] < 15.0), "left stance at a force not below 15 N"
    assert np.all(c[f > 30.0]) and not np.any(c[f < 15.0]), "decisive sample ignored"


def test_events_at_changes_and_at_most_one_period_apart() -> None:
    t = np.arange(100, dtype=np.int64) * 4_000_000  # 250 Hz
    c = np.zeros((100, 2), bool)
    c[10:40, 0] = True
    c[25:90, 1] = True
    ev, td = contact_events(t, c, 0.1)
    for i in (0, 10, 25, 40, 90):
        assert ev[i], f"no event at sample {i} where a flag changes"
    gaps = np.diff(t[ev]) * 1e-9
    assert gaps.max() <= 0.1 + 1e-9, f"events {gaps.max():.3f} s apart, period is 0.1 s"
    assert np.array_equal(np.flatnonzero(td[:, 0]), [10]) and np.array_equal(
        np.flatnonzero(td[:, 1]), [25]
    ), "touchdown must be flagged exactly where a foot enters stance"
    ev0, _ = contact_events(t, c, 0.0)
    assert ev0.all(), "period 0 must give an event at every sample"
