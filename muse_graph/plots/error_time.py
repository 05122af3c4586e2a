"""Position error against time with the estimator's own ±3σ band."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from numpy.typing import NDArray

from muse_graph.plots.style import style_of

F64 = NDArray[np.float64]


def plot_error_vs_time(
    axes: Sequence[Axes],
    t_s: F64,
    error: F64,
    sigma: F64 | None = None,
    name: str = "estimate",
    index: int = 0,
) -> None:
    """Per axis x, y, z: the error line and, when ``sigma`` is given, a shaded ±3σ band.

    axes: three Axes (x, y, z). t_s: (N,) s. error: (N, 3) estimate minus ground truth, world
    frame, m. sigma: (N, 3) standard deviations of the reported position covariance, m. Can be
    called once per estimator on the same axes; each call adds one line (and one band) per axis.
    """
    if len(axes) != 3:
        raise ValueError(f"plot_error_vs_time needs 3 axes (x, y, z), got {len(axes)}")
    t = np.asarray(t_s)
    err = np.asarray(error)
    st = style_of(name, index)
    for k, (ax, comp) in enumerate(zip(axes, "xyz", strict=True)):
        ax.plot(t, err[:, k], color=st["color"], linestyle="-", label=st["label"])
        if sigma is not None:
            s3 = 3.0 * np.asarray(sigma)[:, k]
            ax.fill_between(
                t, -s3, s3, color=st["color"], alpha=0.2, linewidth=0, label=f"±3σ {st['label']}"
            )
        ax.set_ylabel(f"e_{comp} [m]")
        ax.grid(True)
    axes[-1].set_xlabel("time [s]")
