"""Contact and slip timeline: one row per leg, ground-truth slip shaded behind."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.patches import Patch
from numpy.typing import NDArray

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]


def true_runs(t_s: F64, mask: BoolA) -> list[tuple[float, float]]:
    """(start, width) in seconds of each run of consecutive True samples.

    A run covers its samples from the first one's time to the next sample's time (the last run
    of the log ends at the last sample), so a single True sample still has a visible width.
    """
    t = np.asarray(t_s, dtype=float)
    m = np.asarray(mask, dtype=bool)
    if m.size == 0:
        return []
    edges = np.diff(np.concatenate([[0], m.astype(np.int8), [0]]))
    starts = np.flatnonzero(edges == 1)
    stops = np.flatnonzero(edges == -1)  # index after the run's last sample
    t_end = np.append(t, t[-1])
    return [(float(t[a]), float(t_end[b] - t[a])) for a, b in zip(starts, stops, strict=True)]


CONTACT_COLOR = "tab:blue"
SLIP_COLOR = "tab:red"
GT_SLIP_COLOR = "0.55"
GT_CONTACT_COLOR = "black"


def plot_contact_timeline(
    ax: Axes,
    t_s: F64,
    legs: Sequence[str],
    contact: BoolA,
    slip: BoolA | None = None,
    gt_slip: BoolA | None = None,
    gt_contact: BoolA | None = None,
) -> list[str]:
    """Per leg (first leg on top): estimated contact bars, detected slip bars inside them,
    ground-truth slip shaded across the row, and a thin ground-truth contact strip on top.

    t_s: (N,) s. contact, slip, gt_slip, gt_contact: (N, L) bool, legs in ``legs`` order.
    Each leg adds one bar collection per given mask. Returns the legend labels in order.
    """
    t = np.asarray(t_s, dtype=float)
    n_legs = len(legs)
    handles: list[Patch] = []
    for i in range(n_legs):
        y = n_legs - 1 - i
        if gt_slip is not None:
            ax.broken_barh(
                true_runs(t, gt_slip[:, i]), (y - 0.45, 0.9), color=GT_SLIP_COLOR, alpha=0.4, lw=0
            )
        ax.broken_barh(true_runs(t, contact[:, i]), (y - 0.3, 0.6), color=CONTACT_COLOR, lw=0)
        if slip is not None:
            ax.broken_barh(true_runs(t, slip[:, i]), (y - 0.15, 0.3), color=SLIP_COLOR, lw=0)
        if gt_contact is not None:
            ax.broken_barh(
                true_runs(t, gt_contact[:, i]), (y + 0.33, 0.08), color=GT_CONTACT_COLOR, lw=0
            )
    handles.append(Patch(color=CONTACT_COLOR, label="contact (estimated)"))
    if slip is not None:
        handles.append(Patch(color=SLIP_COLOR, label="slip (detected)"))
    if gt_slip is not None:
        handles.append(Patch(color=GT_SLIP_COLOR, alpha=0.4, label="slip (ground truth)"))
    if gt_contact is not None:
        handles.append(Patch(color=GT_CONTACT_COLOR, label="contact (ground truth)"))
    ax.set_yticks(range(n_legs), list(reversed(list(legs))))
    ax.set_ylim(-0.6, n_legs - 0.4)
    if t.size:
        ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time [s]")
    ax.legend(
        handles=handles,
        loc="lower left",
        bbox_to_anchor=(0.0, 1.01),
        ncol=2,  # four entries in one row overflow a column-width figure
        frameon=False,
        handlelength=1.2,
    )
    return [str(h.get_label()) for h in handles]
