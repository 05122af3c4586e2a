"""Figures of arbitrary TUM trajectories: ``muse-graph plot TUM... [--ref GT.tum] [--out DIR]``
and ``muse-graph eval REF EST --plot DIR``.

The same three views as a run folder, in the same style (:mod:`muse_graph.plots`):
``topdown`` (x-y paths), ``xyz`` (x, y, z against time, with an ATE table when there is a
reference) and ``error_time`` (position error per axis against time; needs a reference). With a
reference every estimate is first mapped into its frame by the ATE's alignment (``--align``,
se3 by default, as the run figures do); without one each path is drawn in its own frame. Time 0
is the earliest stamp of any file (TUM stamps are absolute seconds).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Annotated

import numpy as np
import typer
from matplotlib.figure import Figure
from numpy.typing import NDArray

from muse_graph.errors import DataError
from muse_graph.metrics.alignment import ALIGN_METHODS
from muse_graph.metrics.ate import AteResult, ate
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.trajectory import Trajectory
from muse_graph.plots import (
    DOUBLE_WIDTH_IN,
    MetricTable,
    new_figure,
    paper_style,
    plot_error_vs_time,
    plot_topdown,
    plot_xyz_with_tables,
    save_figure,
)

F64 = NDArray[np.float64]
REF = "groundtruth"  # the reference is drawn in the ground truth's style (black, first)
FIGURE_FORMATS = ("png", "pdf")


@dataclass(frozen=True)
class Aligned:
    """One estimate for the figures: the whole trajectory in the reference's frame and, with a
    reference, its ATE against it (associated poses, same alignment)."""

    trajectory: Trajectory
    ate: AteResult | None


def unique_names(paths: Sequence[Path]) -> list[str]:
    """Legend names of TUM files: the stem, or ``parent/stem`` where stems repeat (run folders
    all hold ``filter.tum``)."""
    stems = [p.stem for p in paths]
    out = []
    for p, s in zip(paths, stems, strict=True):
        out.append(f"{p.parent.parent.name or p.parent.name}/{s}" if stems.count(s) > 1 else s)
    if len(set(out)) != len(out):
        out = [str(p) for p in paths]
    return out


def align_all(
    ref: Trajectory | None,
    estimates: Mapping[str, Trajectory],
    align: str = "se3",
    max_diff: float = 0.01,
    offset: float = 0.0,
) -> dict[str, Aligned]:
    """Each estimate mapped into ``ref``'s frame by its ATE alignment (unchanged without ref).

    Raises MetricsError when an estimate shares no stamps with the reference (within max_diff s).
    """
    out: dict[str, Aligned] = {}
    for name, est in estimates.items():
        if ref is None:
            out[name] = Aligned(est, None)
            continue
        try:
            a = ate(ref, est, align=align, max_diff=max_diff, offset=offset)
        except MetricsError as exc:
            raise MetricsError(f"{name}: {exc}") from None
        out[name] = Aligned(a.alignment.apply(est), a)
    return out


def _seconds(t_ns: NDArray[np.int64], t0_ns: int) -> F64:
    return (np.asarray(t_ns) - t0_ns).astype(np.float64) * 1e-9


def build_tum_figures(ref: Trajectory | None, aligned: Mapping[str, Aligned]) -> dict[str, Figure]:
    """The figures by file stem (call inside :func:`paper_style`): topdown, xyz, and with a
    reference error_time. Positions m, times s from the earliest stamp."""
    trajs = ({REF: ref} if ref is not None else {}) | {n: a.trajectory for n, a in aligned.items()}
    t0 = min(int(t.t_ns[0]) for t in trajs.values())
    figs: dict[str, Figure] = {}
    fig = new_figure(height_in=3.0)
    plot_topdown(fig.add_subplot(), {n: t.positions for n, t in trajs.items()})
    figs["topdown"] = fig

    series = {n: (_seconds(t.t_ns, t0), t.positions) for n, t in trajs.items()}
    tables: list[MetricTable] = []
    if ref is not None:
        rows = {
            n: [a.ate.stats["rmse"], a.ate.rot_stats["rmse"]]
            for n, a in aligned.items()
            if a.ate is not None
        }
        method = next((a.ate.alignment.method for a in aligned.values() if a.ate), "se3")
        tables.append(MetricTable(f"ATE ({method})", ("[m]", "[deg]"), rows))
    fig = new_figure(DOUBLE_WIDTH_IN if tables else DOUBLE_WIDTH_IN * 0.7, 3.2)
    plot_xyz_with_tables(fig, series, tables, t0_s=0.0)
    figs["xyz"] = fig

    if ref is not None:
        fig = new_figure(height_in=3.0)
        axes = fig.subplots(3, 1, sharex=True)
        for i, (name, a) in enumerate(aligned.items()):
            assert a.ate is not None
            err = a.ate.est.positions - a.ate.ref.positions
            t_s = _seconds(a.ate.t_ns, t0)
            plot_error_vs_time(axes, t_s, err, None, name=name, index=i + 1)
        axes[0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.02), ncol=3, frameon=False)
        figs["error_time"] = fig
    return figs


def make_tum_figures(
    out: Path,
    ref: Trajectory | None,
    aligned: Mapping[str, Aligned],
    formats: Sequence[str] = FIGURE_FORMATS,
    dpi: int = 200,
) -> list[Path]:
    """Build and save the figures into folder ``out`` (created); returns the written paths."""
    try:
        Path(out).mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise DataError(f"cannot create output folder {out}: {exc.strerror}") from None
    paths: list[Path] = []
    with paper_style():
        for stem, fig in build_tum_figures(ref, aligned).items():
            paths += save_figure(fig, Path(out) / stem, formats, dpi)
    return paths


def parse_formats(text: str) -> list[str]:
    """``png,pdf`` -> ["png", "pdf"]; anything else is a DataError."""
    got = [f.strip() for f in text.split(",") if f.strip()]
    bad = [f for f in got if f not in FIGURE_FORMATS]
    if not got or bad:
        raise DataError(f"--formats takes png and/or pdf, comma-separated; got {text!r}")
    return got


def plot_cmd(
    tum: Annotated[list[Path], typer.Argument(help="Trajectories (TUM: t x y z qx qy qz qw).")],
    ref: Annotated[
        Path | None, typer.Option("--ref", help="Reference (TUM): align to it and plot errors.")
    ] = None,
    out: Annotated[Path, typer.Option("--out", help="Folder for the figures.")] = Path("plots"),
    align: Annotated[
        str, typer.Option(help="Alignment to --ref: none|se3|sim3|posyaw|origin.")
    ] = "se3",
    max_diff: Annotated[
        float, typer.Option(help="Largest stamp difference for association, s.")
    ] = 0.01,
    formats: Annotated[str, typer.Option(help="Figure formats, comma-separated.")] = "png,pdf",
) -> None:
    """Top-down, x/y/z-over-time and (with --ref) error-over-time figures of TUM files."""
    fmts = parse_formats(formats)
    if align not in ALIGN_METHODS:
        raise MetricsError(f"--align must be one of {'|'.join(ALIGN_METHODS)}, got {align!r}")
    names = unique_names(tum)
    estimates = {n: Trajectory.from_tum(p, name=n) for n, p in zip(names, tum, strict=True)}
    reference = Trajectory.from_tum(ref) if ref is not None else None
    aligned = align_all(reference, estimates, align, max_diff)
    for p in make_tum_figures(out, reference, aligned, fmts):
        typer.echo(f"wrote {p}")
    if reference is None:
        typer.echo("note: no --ref: paths drawn in their own frames, no error figure")
