"""Figure functions draw what they are given: lines, points, bands, bars and legend entries."""

from __future__ import annotations

import struct
from pathlib import Path

import matplotlib
import numpy as np
import pytest
from matplotlib.collections import PolyCollection
from matplotlib.table import Table

from muse_graph.plots import (
    COLUMN_WIDTH_IN,
    MetricTable,
    label_of,
    new_figure,
    paper_style,
    plot_contact_timeline,
    plot_error_vs_time,
    plot_metric_bars,
    plot_topdown,
    plot_xyz_with_tables,
    save_figure,
    true_runs,
)

matplotlib.use("Agg")


def _circle(n: int, radius: float, z: float) -> tuple[np.ndarray, np.ndarray]:
    t = np.linspace(0.0, 10.0, n)
    p = np.stack([radius * np.cos(t / 3), radius * np.sin(t / 3), np.full(n, z)], axis=1)
    return t, p


def _legend_texts(ax: object) -> list[str]:
    leg = ax.get_legend()  # type: ignore[attr-defined]
    assert leg is not None, "axes has no legend"
    return [t.get_text() for t in leg.get_texts()]


def test_fig2_has_one_line_per_series_in_each_panel_and_tables() -> None:
    series = {
        "groundtruth": _circle(200, 2.0, 0.4),
        "camera": _circle(150, 2.1, 0.45),
        "filter": _circle(180, 1.9, 0.38),
    }
    tables = [
        MetricTable(
            "ATE", ("trans [m]", "rot [deg]"), {"camera": [0.12345, 2.0], "filter": [0.5, None]}
        ),
        MetricTable("RPE (1 m)", ("trans [m]",), {"camera": [0.01], "filter": [float("nan")]}),
    ]
    with paper_style():
        fig = new_figure(7.16, 3.0)
        axes = plot_xyz_with_tables(fig, series, tables)
    for comp, col in zip("xyz", range(3), strict=True):
        lines = axes[comp].get_lines()
        assert len(lines) == 3, f"{comp} panel must hold one line per series, got {len(lines)}"
        for line, (t, p) in zip(lines, series.values(), strict=True):
            assert len(line.get_xdata()) == len(t), f"{comp}: line has all {len(t)} samples"
            np.testing.assert_allclose(line.get_ydata(), p[:, col], err_msg=f"{comp} values drawn")
    assert _legend_texts(axes["x"]) == [label_of(n) for n in series], "legend names each series"
    assert axes["z"].get_xlabel() == "time [s]", "time axis labelled on the bottom panel"
    np.testing.assert_allclose(axes["x"].get_lines()[0].get_xdata()[0], 0.0, err_msg="t from 0")
    tab0 = next(c for c in axes["table0"].get_children() if isinstance(c, Table))
    texts = {c.get_text().get_text() for c in tab0.get_celld().values()}
    assert {"0.123", "2.000", "0.500", "-", "trans [m]", "camera (T265)"} <= texts, texts
    tab1 = next(c for c in axes["table1"].get_children() if isinstance(c, Table))
    texts1 = {c.get_text().get_text() for c in tab1.get_celld().values()}
    assert {"0.010", "-"} <= texts1, f"NaN prints as '-': {texts1}"


def test_topdown_draws_every_point_and_a_start_marker() -> None:
    _, p_gt = _circle(120, 3.0, 0.0)
    _, p_f = _circle(90, 2.8, 0.0)
    fig = new_figure()
    ax = fig.add_subplot()
    plot_topdown(ax, {"groundtruth": p_gt, "filter": p_f})
    lines = ax.get_lines()
    assert len(lines) == 3, f"two paths plus one start marker, got {len(lines)} lines"
    assert [len(ln.get_xdata()) for ln in lines] == [120, 90, 1], "points per line"
    np.testing.assert_allclose(lines[1].get_ydata(), p_f[:, 1], err_msg="y of the filter path")
    np.testing.assert_allclose(
        [lines[2].get_xdata()[0], lines[2].get_ydata()[0]], p_gt[0, :2], err_msg="start marker"
    )
    assert _legend_texts(ax) == ["ground truth", "MUSE filter", "start"], "legend entries"
    assert ax.get_aspect() == 1.0, "top-down view keeps x and y at the same scale"


def test_error_vs_time_bands_span_three_sigma() -> None:
    t = np.linspace(0.0, 5.0, 50)
    err = np.stack([np.sin(t), 0.5 * np.cos(t), 0.1 * t], axis=1)
    sigma = np.stack([0.1 + 0.01 * t, np.full(50, 0.2), np.full(50, 0.05)], axis=1)
    fig = new_figure()
    axes = fig.subplots(3, 1, sharex=True)
    plot_error_vs_time(axes, t, err, sigma, name="filter")
    plot_error_vs_time(axes, t, err * 0.5, None, name="isam2", index=1)
    for k, ax in enumerate(axes):
        lines = ax.get_lines()
        assert len(lines) == 2, f"axis {k}: one error line per estimator, got {len(lines)}"
        np.testing.assert_allclose(lines[0].get_ydata(), err[:, k], err_msg=f"axis {k} error")
        bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
        assert len(bands) == 1, f"axis {k}: only the estimator with sigma gets a band"
        ys = bands[0].get_paths()[0].vertices[:, 1]
        assert ys.max() == pytest.approx(3 * sigma[:, k].max(), rel=1e-12), "band top is +3σ"
        assert ys.min() == pytest.approx(-3 * sigma[:, k].max(), rel=1e-12), "band bottom is -3σ"
    _handles, labels = axes[0].get_legend_handles_labels()
    assert labels == ["MUSE filter", "±3σ MUSE filter", "iSAM2"], f"artist labels {labels}"
    with pytest.raises(ValueError, match="3 axes"):
        plot_error_vs_time(axes[:2], t, err)


def test_true_runs_by_construction() -> None:
    t = np.arange(10, dtype=float) * 0.5
    m = np.array([0, 1, 1, 0, 0, 1, 0, 1, 1, 1], dtype=bool)
    assert true_runs(t, m) == [(0.5, 1.0), (2.5, 0.5), (3.5, 1.0)], "runs and widths in seconds"
    assert true_runs(t, np.zeros(10, bool)) == [], "no runs when never true"


def test_contact_timeline_rows_runs_and_legend() -> None:
    t = np.linspace(0.0, 4.0, 401)
    legs = ("FL", "FR", "RL", "RR")
    phase = np.array([0.0, 0.5, 0.5, 0.0])
    contact = np.sin(2 * np.pi * (t[:, None] + phase[None, :])) > 0  # 4 stance runs per leg
    slip = np.zeros_like(contact)
    slip[100:110, 1] = True  # one detected slip on FR
    gt_slip = np.zeros_like(contact)
    gt_slip[98:115, 1] = True
    gt_slip[300:305, 3] = True
    fig = new_figure()
    ax = fig.add_subplot()
    labels = plot_contact_timeline(ax, t, legs, contact, slip, gt_slip)
    assert labels == ["contact (estimated)", "slip (detected)", "slip (ground truth)"], labels
    assert _legend_texts(ax) == labels, "legend shows the three layers"
    colls = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(colls) == 3 * len(legs), f"3 bar layers per leg, got {len(colls)} collections"
    for i in range(len(legs)):
        gt_c, con_c, slip_c = colls[3 * i : 3 * i + 3]
        want = len(true_runs(t, contact[:, i]))
        assert len(con_c.get_paths()) == want, f"{legs[i]}: {want} stance bars"
        assert len(slip_c.get_paths()) == int(slip[:, i].any()), f"{legs[i]}: slip bars"
        assert len(gt_c.get_paths()) == int(gt_slip[:, i].any()), f"{legs[i]}: shaded gt slip"
    ticks = [tl.get_text() for tl in ax.get_yticklabels()]
    assert ticks == ["RR", "RL", "FR", "FL"], f"rows labelled by leg name, FL on top: {ticks}"


def test_metric_bars_one_bar_per_finite_value() -> None:
    values = {
        "flat_trot": {"filter": 0.2, "isam2": 0.1, "batch": 0.09},
        "stairs": {"filter": 0.4, "isam2": None, "batch": 0.2},
        "rocks": {"filter": float("nan"), "isam2": 0.3},
    }
    fig = new_figure()
    ax = fig.add_subplot()
    names = plot_metric_bars(ax, values, "ATE [m]")
    assert names == ["filter", "isam2", "batch"], "estimators in first-seen order"
    heights = sorted(round(p.get_height(), 6) for p in ax.patches)
    assert heights == [0.09, 0.1, 0.2, 0.2, 0.3, 0.4], f"one bar per finite value: {heights}"
    assert [t.get_text() for t in ax.get_xticklabels()] == list(values), "group labels"
    assert _legend_texts(ax) == ["MUSE filter", "iSAM2", "batch LM"], "legend entries"


def _png_size(path: Path) -> tuple[int, int]:
    with path.open("rb") as fh:
        head = fh.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n", f"{path} is not a PNG"
    w, h = struct.unpack(">II", head[16:24])
    return int(w), int(h)


def test_save_figure_writes_png_and_pdf_at_column_width(tmp_path: Path) -> None:
    with paper_style():
        fig = new_figure()
        ax = fig.add_subplot()
        plot_topdown(ax, {"groundtruth": _circle(50, 1.0, 0.0)[1]})
        paths = save_figure(fig, tmp_path / "figures" / "topdown", ("png", "pdf"), dpi=150)
    assert [p.suffix for p in paths] == [".png", ".pdf"], "both formats written"
    assert paths[1].read_bytes()[:5] == b"%PDF-", "PDF header"
    w, _ = _png_size(paths[0])
    # bbox="tight" trims margins, so the image is at most the column width, and not much less.
    assert 0.75 * COLUMN_WIDTH_IN * 150 <= w <= 1.02 * COLUMN_WIDTH_IN * 150, f"PNG width {w}px"
