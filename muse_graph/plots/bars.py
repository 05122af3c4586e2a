"""Grouped bars of one metric: groups (e.g. scenarios or runs) by estimator."""

from __future__ import annotations

import math
from collections.abc import Mapping

import numpy as np
from matplotlib.axes import Axes

from muse_graph.plots.style import style_of


def plot_metric_bars(
    ax: Axes, values: Mapping[str, Mapping[str, float | None]], ylabel: str
) -> list[str]:
    """One group of bars per outer key, one bar per estimator inside it (same colour everywhere).

    values: group name -> estimator name -> metric value; a missing, None or NaN value draws no
    bar. Estimators keep their first-seen order. Returns the estimator names in legend order.
    """
    names: list[str] = []
    for per in values.values():
        names.extend(n for n in per if n not in names)
    groups = list(values)
    width = 0.8 / max(len(names), 1)
    x = np.arange(len(groups), dtype=float)
    for j, name in enumerate(names):
        xs, hs = [], []
        for g, group in enumerate(groups):
            v = values[group].get(name)
            if v is not None and math.isfinite(v):
                xs.append(x[g] - 0.4 + width * (j + 0.5))
                hs.append(v)
        st = style_of(name, j)
        ax.bar(xs, hs, width=width * 0.95, color=st["color"], label=st["label"])
    ax.set_xticks(x, groups)
    ax.set_ylabel(ylabel)
    ax.grid(True, axis="y")
    ax.set_axisbelow(True)
    root = ax.get_figure(root=True)
    width_in = float(root.get_figwidth()) if root is not None else 3.5
    if names:  # above the axes: inside, it would hide the tallest bars
        per_row = max(1, int(width_in / 1.6))  # ~1.6 in per legend entry
        ax.legend(
            loc="lower left",
            bbox_to_anchor=(0.0, 1.01),
            ncol=min(len(names), per_row),
            frameon=False,
        )
    # ~0.055 in per character at 6.5 pt: rotate only when a name is wider than its slot.
    slot_in = 0.85 * width_in / max(len(groups), 1)
    if max((len(g) for g in groups), default=0) * 0.055 > 0.9 * slot_in:
        ax.tick_params(axis="x", labelrotation=25)
        for label in ax.get_xticklabels():
            label.set_horizontalalignment("right")
    return names
