"""Figure functions: each takes an Axes or a Figure, draws into it and never calls plt.show().

- :func:`plot_xyz_with_tables`: the paper's Fig. 2 (x, y, z vs time, ATE/RPE tables beside).
- :func:`plot_topdown`: x-y paths.
- :func:`plot_error_vs_time`: position error with ±3σ bands from the reported covariance.
- :func:`plot_contact_timeline`: contact and slip per leg, ground-truth slip shaded.
- :func:`plot_metric_bars`: one metric across groups (scenarios, runs) and estimators.
"""

from muse_graph.plots.bars import plot_metric_bars
from muse_graph.plots.contacts import plot_contact_timeline, true_runs
from muse_graph.plots.error_time import plot_error_vs_time
from muse_graph.plots.fig2 import MetricTable, draw_table, plot_xyz_with_tables
from muse_graph.plots.style import (
    COLUMN_WIDTH_IN,
    DOUBLE_WIDTH_IN,
    label_of,
    new_figure,
    paper_style,
    save_figure,
    style_of,
    trajectory_style,
)
from muse_graph.plots.topdown import plot_topdown

__all__ = [
    "COLUMN_WIDTH_IN",
    "DOUBLE_WIDTH_IN",
    "MetricTable",
    "draw_table",
    "label_of",
    "new_figure",
    "paper_style",
    "plot_contact_timeline",
    "plot_error_vs_time",
    "plot_metric_bars",
    "plot_topdown",
    "plot_xyz_with_tables",
    "save_figure",
    "style_of",
    "trajectory_style",
    "true_runs",
]
