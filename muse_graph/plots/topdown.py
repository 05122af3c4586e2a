"""Top-down (x-y) view of trajectories in the world frame."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import NDArray

from muse_graph.plots.style import trajectory_style

F64 = NDArray[np.float64]


def plot_topdown(ax: Axes, series: Mapping[str, F64]) -> None:
    """Draw each trajectory's x-y path, equal axis scales, and one start marker.

    series: estimator name -> positions (N, 3) m, world frame; one line per series. The start
    marker sits on the first series' first position (all estimates start near it).
    """
    for i, (name, p) in enumerate(series.items()):
        p = np.asarray(p)
        ax.plot(p[:, 0], p[:, 1], **trajectory_style(name, i, len(p)))
    if series:
        p0 = np.asarray(next(iter(series.values())))[0]
        ax.plot([p0[0]], [p0[1]], "o", color="black", markersize=3.5, label="start", zorder=3.5)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True)
    if series:
        ax.legend(loc="best", frameon=False)
