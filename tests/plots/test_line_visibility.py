"""Issue 20 items 10-12: no estimate hides another in the trajectory figures (counted in the
rendered pixels), and runs without ground truth draw no empty panels."""

from __future__ import annotations

import subprocess
from pathlib import Path

import matplotlib
import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.colors import to_rgb
from matplotlib.figure import Figure

from muse_graph.metrics import Trajectory
from muse_graph.plots import new_figure, paper_style, plot_topdown, plot_xyz_with_tables
from muse_graph.run.figures import build_run_figures
from muse_graph.run.results import metrics_document, write_metrics

matplotlib.use("Agg")
ROOT = Path(__file__).resolve().parents[2]


def _pixels(fig: Figure, color: str, tol: float = 0.12) -> int:
    """Pixels of the rendered figure within ``tol`` (per channel, 0..1) of ``color``."""
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    rgb = np.asarray(canvas.buffer_rgba())[..., :3] / 255.0
    return int(np.all(np.abs(rgb - np.array(to_rgb(color))) < tol, axis=-1).sum())


def _path(n: int = 400) -> np.ndarray:
    s = np.linspace(0.0, 6.0, n)
    return np.stack([s, 0.5 * np.sin(s), np.zeros(n)], axis=1)


def _alone_and_together(names: list[str], colors: list[str]) -> tuple[list[int], list[int]]:
    """Pixels of each colour with each line drawn alone, and with all drawn on one path."""
    p = _path()
    alone, together = [], []
    with paper_style():
        for name, color in zip(names, colors, strict=True):
            fig = new_figure(3.5, 2.4)
            plot_topdown(fig.add_subplot(), {name: p})
            alone.append(_pixels(fig, color))
        fig = new_figure(3.5, 2.4)
        plot_topdown(fig.add_subplot(), dict.fromkeys(names, p))
        together = [_pixels(fig, c) for c in colors]
    return alone, together


def test_isam2_stays_visible_under_batch_on_the_same_path() -> None:
    alone, together = _alone_and_together(["isam2", "batch"], ["tab:green", "tab:red"])
    for name, a, t in zip(["isam2", "batch"], alone, together, strict=True):
        assert t > 0.3 * a, (
            f"{name}: only {t} of its {a} pixels stay visible when iSAM2 and batch coincide"
        )


def test_ground_truth_is_not_hidden_under_the_estimates() -> None:
    # the stairs figure: filter and smoothers close to the ground truth
    names = ["groundtruth", "filter", "isam2", "batch"]
    colors = ["black", "tab:blue", "tab:green", "tab:red"]
    alone, together = _alone_and_together(names, colors)
    gt_alone, gt_together = alone[0], together[0]
    assert gt_together > 0.5 * gt_alone, (
        f"ground truth: {gt_together} of {gt_alone} pixels visible on top of three estimates"
    )
    for name, a, t in zip(names[1:], alone[1:], together[1:], strict=True):
        assert t > 0.1 * a, f"{name}: {t} of {a} pixels visible with all four on one path"


def test_camera_and_filter_on_one_path_both_show() -> None:
    alone, together = _alone_and_together(["camera", "filter"], ["tab:orange", "tab:blue"])
    for name, a, t in zip(["camera", "filter"], alone, together, strict=True):
        assert t > 0.3 * a, f"{name}: {t} of {a} pixels visible when camera and filter coincide"


def test_xyz_panels_use_the_same_layers() -> None:
    t = np.linspace(0.0, 10.0, 400)
    p = _path()
    with paper_style():
        fig = new_figure(7.16, 3.2)
        axes = plot_xyz_with_tables(fig, {"isam2": (t, p), "batch": (t, p)})
        lines = axes["y"].get_lines()
        assert lines[1].get_zorder() > lines[0].get_zorder(), "batch drawn above iSAM2"
        assert lines[1].get_linewidth() < lines[0].get_linewidth(), "the upper line is thinner"
        assert lines[0].get_marker() != lines[1].get_marker(), "different markers"


def test_run_figures_without_ground_truth_have_no_metric_panels() -> None:
    p = _path(200)
    t_ns = np.arange(200, dtype=np.int64) * 10_000_000
    quats = np.tile([1.0, 0.0, 0.0, 0.0], (200, 1))
    trajs = {"filter": Trajectory(t_ns, p, quats), "isam2": Trajectory(t_ns, p + 0.01, quats)}
    metrics = {n: {"ate_trans_rmse_m": None, "runtime_s": 1.0} for n in trajs}
    with paper_style():
        figs = build_run_figures(trajs, metrics, 0)
    assert set(figs) == {"fig2_xyz", "topdown"}, f"only figures with content: {sorted(figs)}"
    axes = figs["fig2_xyz"].axes
    assert len(axes) == 3, f"x, y, z panels and no 'no metrics' tables: {len(axes)} axes"
    figs["fig2_xyz"].canvas.draw()  # type: ignore[no-untyped-call]
    right = max(ax.get_position().x1 for ax in axes)
    assert right > 0.85, f"the panels take the whole width without tables: right edge {right:.2f}"


def test_compare_plot_without_ground_truth_writes_no_empty_chart(tmp_path: Path) -> None:
    runs = []
    for name in ("a", "b"):
        d = tmp_path / name
        d.mkdir()
        write_metrics(d, metrics_document(name, 5.0, {}, [], {"filter": {"runtime_s": 1.0}}))
        runs.append(str(d))
    exe = str(ROOT / ".venv" / "bin" / "muse-graph")
    res = subprocess.run(
        [exe, "compare", *runs, "--plot", str(tmp_path / "cmp" / "bars")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    note = res.stderr.strip().splitlines()
    assert len(note) == 1 and "no run has ate_trans_rmse_m" in note[0], res.stderr
    assert not (tmp_path / "cmp").exists(), "no empty bar chart written"
