"""Paper style: column-width figure sizes, fonts readable when printed, one colour per estimator.

Figures are made with :func:`new_figure` (no pyplot, so nothing global and nothing shown) and
saved with :func:`save_figure` as PNG and/or PDF.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import matplotlib
from matplotlib.figure import Figure

COLUMN_WIDTH_IN = 3.5  # one column of a two-column IEEE/RAL paper, inches
DOUBLE_WIDTH_IN = 7.16  # full text width, inches

# Font sizes of 7-8 pt stay legible when the figure is printed at column width.
PAPER_RC: dict[str, Any] = {
    "font.size": 7.0,
    "axes.titlesize": 7.5,
    "axes.labelsize": 7.0,
    "xtick.labelsize": 6.5,
    "ytick.labelsize": 6.5,
    "legend.fontsize": 6.5,
    "lines.linewidth": 0.9,
    "axes.linewidth": 0.6,
    "grid.linewidth": 0.4,
    "grid.alpha": 0.5,
    "pdf.fonttype": 42,  # embed TrueType so the PDF text stays editable and searchable
    "savefig.bbox": "tight",
    "savefig.pad_inches": 0.02,
}

# name -> (legend label, colour, line style). Unknown names fall back to the colour cycle.
ESTIMATOR_STYLE: dict[str, tuple[str, str, str]] = {
    "groundtruth": ("ground truth", "black", "-"),
    "camera": ("camera (T265)", "tab:orange", "-"),
    "camera_smoothed": ("camera, smoothed", "tab:orange", ":"),
    "filter": ("MUSE filter", "tab:blue", "-"),
    "isam2": ("iSAM2", "tab:green", "--"),
    "isam2_online": ("iSAM2 online", "tab:olive", ":"),
    "batch": ("batch LM", "tab:red", "--"),
    "fixed_lag": ("fixed-lag", "tab:purple", "-."),
}


def label_of(name: str) -> str:
    """Legend label of an estimator name (the name itself when it has no style)."""
    return ESTIMATOR_STYLE.get(name, (name, "", ""))[0]


def style_of(name: str, index: int = 0) -> dict[str, Any]:
    """Line keyword arguments (label, color, linestyle) for an estimator name."""
    if name in ESTIMATOR_STYLE:
        label, color, ls = ESTIMATOR_STYLE[name]
        return {"label": label, "color": color, "linestyle": ls}
    cycle = matplotlib.rcParams["axes.prop_cycle"].by_key()["color"]
    return {"label": name, "color": cycle[index % len(cycle)], "linestyle": "-"}


@contextlib.contextmanager
def paper_style() -> Iterator[None]:
    """Context in which figures are created, drawn and saved with :data:`PAPER_RC`."""
    with matplotlib.rc_context(PAPER_RC):  # type: ignore[arg-type]
        yield


def new_figure(width_in: float = COLUMN_WIDTH_IN, height_in: float = 2.4) -> Figure:
    """A pyplot-free Figure of the given size in inches (use inside :func:`paper_style`)."""
    return Figure(figsize=(width_in, height_in), layout="constrained")


def save_figure(
    fig: Figure, stem: Path, formats: Sequence[str] = ("png", "pdf"), dpi: int = 200
) -> list[Path]:
    """Save ``fig`` as ``stem.<fmt>`` for each format; returns the written paths."""
    stem = Path(stem)
    stem.parent.mkdir(parents=True, exist_ok=True)
    paths = []
    for fmt in formats:
        path = stem.with_suffix(f".{fmt}")
        fig.savefig(path, format=fmt, dpi=dpi)
        paths.append(path)
    return paths
