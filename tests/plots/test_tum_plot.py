"""``muse-graph plot TUM... [--ref GT.tum]`` and ``eval --plot DIR`` (issue 20 item 9), on TUM
files written here: a circle as the reference, and estimates that are the circle in another
frame (30° yaw, shifted) with a known 5-cm sinusoidal error on one axis."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import pytest

from muse_graph.metrics.trajectory import Trajectory
from muse_graph.plots import paper_style
from muse_graph.tum_figures import align_all, build_tum_figures
from tests.faults.helpers import run_cli

T0 = 1_700_000_000.0  # absolute TUM stamps
AMP = 0.05  # m, the injected error along world x


def _write(path: Path, t: np.ndarray, p: np.ndarray, yaw: np.ndarray) -> Path:
    q = np.column_stack([np.zeros_like(yaw), np.zeros_like(yaw), np.sin(yaw / 2), np.cos(yaw / 2)])
    path.parent.mkdir(parents=True, exist_ok=True)
    np.savetxt(path, np.column_stack([t, p, q]), fmt="%.9f")
    return path


def _circle(n: int = 1000) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    t = T0 + np.arange(n) * 0.01
    a = np.linspace(0.0, 2 * np.pi, n)
    p = np.column_stack([2 * np.cos(a), 2 * np.sin(a), 0.3 + 0.05 * np.sin(3 * a)])
    return t, p, a + np.pi / 2


def _files(tmp: Path) -> tuple[Path, Path]:
    t, p, yaw = _circle()
    ref = _write(tmp / "gt.tum", t, p, yaw)
    bad = p.copy()
    bad[:, 0] += AMP * np.sin(2 * np.pi * (t - T0) / 2.5)  # 4 periods over 10 s: not absorbed
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    R = np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])
    moved = bad @ R.T + np.array([5.0, -1.0, 0.2])  # the estimate's own world frame
    est = _write(tmp / "est.tum", t, moved, yaw + np.pi / 6)
    return ref, est


def _cli(args: list[str], capsys: Any) -> tuple[int, str, str]:
    r = run_cli(args, capsys)
    return r.code, r.out, r.err


def test_plot_with_a_reference_writes_three_figures(tmp_path: Path, capsys: Any) -> None:
    ref, est = _files(tmp_path)
    out = tmp_path / "figs" / "deep"  # parents are created
    code, stdout, err = _cli(["plot", str(est), "--ref", str(ref), "--out", str(out)], capsys)
    assert code == 0, err
    for stem in ("topdown", "xyz", "error_time"):
        for ext in ("png", "pdf"):
            f = out / f"{stem}.{ext}"
            assert f.is_file() and f.stat().st_size > 1000, f"{f} missing or empty"
    assert "wrote" in stdout


def test_the_figures_show_the_estimate_in_the_reference_frame(tmp_path: Path) -> None:
    ref_p, est_p = _files(tmp_path)
    ref = Trajectory.from_tum(ref_p)
    aligned = align_all(ref, {"est": Trajectory.from_tum(est_p)})
    with paper_style():
        figs = build_tum_figures(ref, aligned)
    assert set(figs) == {"topdown", "xyz", "error_time"}
    top = figs["topdown"].axes[0]
    (gt_line, est_line) = top.lines[:2]
    gx, gy = gt_line.get_data()
    ex, ey = est_line.get_data()
    # After the se3 alignment the estimate lies on the circle up to the injected error.
    dist = np.hypot(np.asarray(ex) - np.asarray(gx), np.asarray(ey) - np.asarray(gy))
    assert dist.max() < AMP * 1.3, f"aligned path is {dist.max():.3f} m off the reference"
    err_x = np.asarray(figs["error_time"].axes[0].lines[0].get_ydata())
    assert abs(np.abs(err_x).max() - AMP) < 0.015, f"x error peak {np.abs(err_x).max():.3f} m"
    err_y = np.asarray(figs["error_time"].axes[1].lines[0].get_ydata())
    assert np.abs(err_y).max() < 0.02, "the error was put on x only"
    t = np.asarray(figs["error_time"].axes[0].lines[0].get_xdata())
    assert t[0] == pytest.approx(0.0, abs=1e-6) and t[-1] == pytest.approx(9.99, abs=1e-6)


def test_plot_without_a_reference_and_repeated_stems(tmp_path: Path, capsys: Any) -> None:
    t, p, yaw = _circle(300)
    a = _write(tmp_path / "runA" / "trajectories" / "filter.tum", t, p, yaw)
    b = _write(tmp_path / "runB" / "trajectories" / "filter.tum", t, p + 0.1, yaw)
    out = tmp_path / "noref"
    code, stdout, err = _cli(
        ["plot", str(a), str(b), "--out", str(out), "--formats", "png"], capsys
    )
    assert code == 0, err
    assert sorted(f.name for f in out.iterdir()) == ["topdown.png", "xyz.png"]
    assert "no --ref" in stdout
    from muse_graph.tum_figures import unique_names

    assert unique_names([a, b]) == ["runA/filter", "runB/filter"]


def test_bad_input_is_one_line_exit_2(tmp_path: Path, capsys: Any) -> None:
    ref, est = _files(tmp_path)
    code, _, err = _cli(["plot", str(est), "--formats", "svg", "--out", str(tmp_path)], capsys)
    assert code == 2 and err.startswith("error: --formats") and err.count("\n") == 1, err
    far = _write(tmp_path / "far.tum", *(_circle(10)[0] + 1e6, *_circle(10)[1:]))
    code, _, err = _cli(["plot", str(far), "--ref", str(ref), "--out", str(tmp_path / "x")], capsys)
    assert code == 2 and "far" in err and err.count("\n") == 1, err


def test_eval_plot_writes_the_pair_figures(tmp_path: Path, capsys: Any) -> None:
    ref, est = _files(tmp_path)
    out = tmp_path / "eval_figs"
    code, stdout, err = _cli(["eval", str(ref), str(est), "--plot", str(out)], capsys)
    assert code == 0, err
    assert (out / "error_time.png").is_file() and (out / "topdown.pdf").is_file()
    assert "ate_trans_m" in stdout, "the metrics table is still printed"
