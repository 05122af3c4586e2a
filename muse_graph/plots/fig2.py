"""The paper's Fig. 2 layout: x, y and z against time per estimator, metric tables beside."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from muse_graph.plots.style import label_of, trajectory_style

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class MetricTable:
    """A small table drawn beside the curves: one row per estimator name.

    title: heading, e.g. "ATE". columns: column headings with units, e.g. ("trans [m]",).
    rows: estimator name -> one value per column (None or NaN prints as "-").
    """

    title: str
    columns: Sequence[str]
    rows: Mapping[str, Sequence[float | None]]


def _fmt(v: float | None) -> str:
    if v is None or not math.isfinite(v):
        return "-"
    return f"{v:.3f}" if abs(v) < 100 else f"{v:.0f}"


def draw_table(ax: Axes, table: MetricTable) -> None:
    """Draw ``table`` into ``ax`` (whose frame is hidden), estimator labels as row headings."""
    ax.set_axis_off()
    ax.set_title(table.title, loc="left")
    if not table.rows:
        ax.text(0.5, 0.5, "no metrics", ha="center", va="center", transform=ax.transAxes)
        return
    cells = [[_fmt(v) for v in vals] for vals in table.rows.values()]
    tab = ax.table(
        cellText=cells,
        rowLabels=[label_of(n) for n in table.rows],
        colLabels=list(table.columns),
        loc="upper right",
        cellLoc="right",
        edges="horizontal",
    )
    tab.auto_set_font_size(False)
    tab.set_fontsize(6.0)
    tab.scale(1.0, 1.25)


def plot_xyz_with_tables(
    fig: Figure,
    series: Mapping[str, tuple[F64, F64]],
    tables: Sequence[MetricTable] = (),
    t0_s: float | None = None,
) -> dict[str, Axes]:
    """Fill ``fig`` with x/y/z-versus-time panels (left) and ``tables`` stacked on the right.

    series: estimator name -> (t_s (N,) s, positions (N, 3) m in the world frame); one line per
    series in each panel, legend above the x panel. t0_s: time shown as 0 (default: the earliest
    sample of any series). Returns the axes by name: "x", "y", "z", and "table0", "table1", ...
    """
    starts = [float(t[0]) for t, _ in series.values() if len(t)]
    t0 = t0_s if t0_s is not None else (min(starts) if starts else 0.0)
    n_tab = len(tables)
    gs = fig.add_gridspec(3, 2 if n_tab else 1, width_ratios=[2.3, 1.0] if n_tab else None)
    axes: dict[str, Axes] = {}
    first: Axes | None = None
    for row, comp in enumerate("xyz"):
        ax = fig.add_subplot(gs[row, 0], sharex=first)
        first = first or ax
        for i, (name, (t, p)) in enumerate(series.items()):
            ax.plot(np.asarray(t) - t0, np.asarray(p)[:, row], **trajectory_style(name, i, len(t)))
        ax.set_ylabel(f"{comp} [m]")
        ax.grid(True)
        if row < 2:
            ax.tick_params(labelbottom=False)
        axes[comp] = ax
    axes["z"].set_xlabel("time [s]")
    if series:
        axes["x"].legend(loc="lower left", bbox_to_anchor=(0.0, 1.02), ncol=3, frameon=False)
    if n_tab:
        sub = gs[:, 1].subgridspec(n_tab, 1)
        for k, table in enumerate(tables):
            ax = fig.add_subplot(sub[k, 0])
            draw_table(ax, table)
            axes[f"table{k}"] = ax
    return axes
