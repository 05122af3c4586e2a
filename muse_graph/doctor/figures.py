"""The doctor's figure: per-leg histograms of the foot force with the suggested thresholds."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from muse_graph.config import ContactConfig
from muse_graph.doctor.forces import LegLevels
from muse_graph.plots import new_figure, paper_style, save_figure

F64 = NDArray[np.float64]


def force_histograms(
    out: Path, x: F64, levels: list[LegLevels], contact: ContactConfig, unit: str
) -> list[Path]:
    """``forces.png/pdf`` in ``out``: one panel per leg, the force samples x (N, L) as a
    histogram, the suggested f_enter/f_leave (dashed) and the config's (dotted)."""
    n = len(levels)
    with paper_style():
        fig = new_figure(height_in=1.0 + 0.9 * n)
        axes = fig.subplots(n, 1, squeeze=False)[:, 0]
        for i, (ax, lv) in enumerate(zip(axes, levels, strict=True)):
            ax.hist(x[:, i], bins=120, color="tab:blue", alpha=0.8)
            ax.set_yscale("log")
            ax.axvline(lv.f_enter, color="tab:green", linestyle="--", label="suggested f_enter")
            ax.axvline(lv.f_leave, color="tab:red", linestyle="--", label="suggested f_leave")
            ax.axvline(contact.f_enter, color="tab:green", linestyle=":", label="config f_enter")
            ax.axvline(contact.f_leave, color="tab:red", linestyle=":", label="config f_leave")
            ax.set_ylabel(f"{lv.leg}\nsamples")
            ax.grid(True)
        axes[-1].set_xlabel(f"foot force [{unit}]")
        axes[0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.02), ncol=2, frameon=False)
        return save_figure(fig, Path(out) / "forces")
