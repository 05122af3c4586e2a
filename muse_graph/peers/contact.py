"""Contact decisions and contact-event schedules for the peer estimators.

The peers must see the same stance decisions as our filter, so the benchmark passes the
filter's (N, L) contact flags. When none are given, :func:`muse_graph.peers.inputs.default_contact`
applies the docs/frontend.md §2 default (force threshold with hysteresis, the filter's
:func:`muse_graph.frontend.contact.hysteresis` starting in swing) to the recording's forces.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]


def contact_events(t_ns: I64, contact: BoolA, period_s: float) -> tuple[BoolA, BoolA]:
    """Which samples carry a contact event, and which feet touch down there.

    t_ns (N,) sample times, ns; contact (N, L) stance flags; period_s: the longest gap between
    two events, s (0: an event at every sample). An event is also placed at the first sample and
    at every sample where any foot's flag changes, so touchdowns and lift-offs are never late.

    Returns ``is_event`` (N,) and ``touchdown`` (N, L): stance at this sample but not at the
    previous one (every stance foot at sample 0).
    """
    c = np.asarray(contact, dtype=bool)
    t = np.asarray(t_ns, dtype=np.int64)
    n = t.size
    if c.shape[0] != n:
        raise ValueError(f"contact has {c.shape[0]} rows for {n} samples")
    if period_s < 0:
        raise ValueError(f"period_s must be >= 0, got {period_s}")
    touchdown = c.copy()
    touchdown[1:] &= ~c[:-1]
    changed = np.zeros(n, dtype=bool)
    if n:
        changed[0] = True
        changed[1:] = (c[1:] != c[:-1]).any(axis=1)
    if period_s == 0:
        return np.ones(n, dtype=bool), touchdown
    period_ns = round(period_s * 1e9)
    # Half a sample of slack so a period that is a multiple of dt lands on every k-th sample.
    slack = int(np.median(np.diff(t)) // 2) if n > 1 else 0
    is_event = changed.copy()
    last = int(t[0]) if n else 0
    for i in range(1, n):
        if is_event[i] or t[i] - last >= period_ns - slack:
            is_event[i] = True
            last = int(t[i])
    return is_event, touchdown
