"""Seed statistics, table text and the figure's drawn data, on hand-made rows."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from matplotlib.figure import Figure

from muse_graph.sweep.aggregate import short_names, summarize, table_csv, table_markdown
from muse_graph.sweep.figure import line_keys, plot_sweep

KEY = "frontend.slip.v_slip"


def row(v_slip: float, seed: int, est: str, ate: float | None) -> dict[str, Any]:
    return {
        "run_id": f"r{v_slip}-{seed}",
        "recording": "flat_trot",
        "seed": seed,
        "params": {KEY: v_slip},
        "estimator": est,
        "ate_trans_rmse_m": ate,
    }


def test_summary_statistics_over_seeds() -> None:
    rows = [
        row(0.1, 0, "filter", 1.0),
        row(0.1, 1, "filter", 2.0),
        row(0.1, 2, "filter", 4.0),
        row(0.2, 0, "filter", 3.0),
        row(0.2, 1, "filter", None),
    ]
    s = summarize(rows, [KEY], ["ate_trans_rmse_m"])
    assert [r["params"][KEY] for r in s] == [0.1, 0.2], "one group per swept value, in order"
    a, b = s
    # mean 7/3; sample variance ((4/3)^2 + (1/3)^2 + (5/3)^2) / 2 = 7/3
    assert math.isclose(a["ate_trans_rmse_m_mean"], 7 / 3, rel_tol=1e-12), a
    assert math.isclose(a["ate_trans_rmse_m_std"], math.sqrt(7 / 3), rel_tol=1e-12), a
    assert (a["ate_trans_rmse_m_min"], a["ate_trans_rmse_m_max"], a["n"]) == (1.0, 4.0, 3), a
    assert a["seeds"] == [0, 1, 2], a["seeds"]
    # a run without the metric counts in n but not in the statistics; one value has no std
    assert b["n"] == 2 and b["ate_trans_rmse_m_mean"] == 3.0 and b["ate_trans_rmse_m_std"] is None


def test_estimators_and_recordings_are_separate_groups() -> None:
    rows = [
        row(0.1, 0, "filter", 1.0),
        row(0.1, 0, "isam2", 0.5),
        {**row(0.1, 0, "filter", 9.0), "recording": "stairs_crawl"},
    ]
    s = summarize(rows, [KEY], ["ate_trans_rmse_m"])
    got = [(r["recording"], r["estimator"], r["ate_trans_rmse_m_mean"]) for r in s]
    assert got == [
        ("flat_trot", "filter", 1.0),
        ("flat_trot", "isam2", 0.5),
        ("stairs_crawl", "filter", 9.0),
    ], got


def test_markdown_and_csv_text() -> None:
    rows = [row(0.1, 0, "filter", 0.010), row(0.1, 1, "filter", 0.012), row(0.2, 0, "filter", 0.5)]
    s = summarize(rows, [KEY], ["ate_trans_rmse_m"])
    md = table_markdown(s, [KEY], ["ate_trans_rmse_m"], title="t")
    lines = md.splitlines()
    assert lines[2] == "| recording | v_slip | estimator | n | ATE [m] |", lines[2]
    # 0.011 ± stdev(0.010, 0.012) = 0.0014142..., ATE printed with 3 decimals like run tables
    assert lines[4] == "| flat_trot | 0.1 | filter | 2 | 0.011 ± 0.001 |", lines[4]
    assert lines[5] == "| flat_trot | 0.2 | filter | 1 | 0.500 |", "n = 1: the mean alone"
    csv_lines = table_csv(s, [KEY], ["ate_trans_rmse_m"]).splitlines()
    head = csv_lines[0].split(",")
    assert head[:4] == ["recording", KEY, "estimator", "n"], head
    first = dict(zip(head, csv_lines[1].split(","), strict=True))
    assert math.isclose(float(first["ate_trans_rmse_m_std"]), math.sqrt(2e-6), rel_tol=1e-9)
    second = dict(zip(head, csv_lines[2].split(","), strict=True))
    assert second["ate_trans_rmse_m_std"] == "", "no std for a single seed: empty cell"


def test_short_names_keep_colliding_keys_apart() -> None:
    names = short_names(
        ["frontend.camera", "backend.camera.mode", "a.b.mode", "backend.keyframe_period"]
    )
    assert names == {
        "frontend.camera": "camera",
        "backend.camera.mode": "camera.mode",
        "a.b.mode": "b.mode",
        "backend.keyframe_period": "keyframe_period",
    }, names


def test_figure_draws_means_and_seed_band() -> None:
    rows = [row(v, s, "filter", v * 10 + s) for v in (0.1, 0.2, 0.4) for s in (0, 1)]
    s = summarize(rows, [KEY], ["ate_trans_rmse_m"])
    fig = Figure()
    (ax,) = plot_sweep(fig, s, ["ate_trans_rmse_m"], KEY, [], band="minmax", log_x=True)
    (line,) = ax.get_lines()
    np.testing.assert_allclose(line.get_xdata(), [0.1, 0.2, 0.4], err_msg="x = swept values")
    np.testing.assert_allclose(line.get_ydata(), [1.5, 2.5, 4.5], err_msg="y = seed means")
    (band,) = ax.collections
    ys = band.get_paths()[0].vertices[:, 1]
    assert math.isclose(ys.min(), 1.0) and math.isclose(ys.max(), 5.0), (
        f"min-max band must span the seeds' values 1..5, got {ys.min()}..{ys.max()}"
    )
    assert ax.get_xscale() == "log", "log_x asked for a log axis"


def test_lines_split_by_other_keys_but_not_tied_ones() -> None:
    swept = ["a.x", "b.y", "c.z"]
    assert line_keys(swept, "a.x") == ["b.y", "c.z"]
    assert line_keys(swept, "b.y", tied=["b.y", "c.z"]) == ["a.x"], "tied keys move with x"
    rows = [
        {**row(v, 0, "filter", v), "params": {KEY: v, "frontend.camera": cam}}
        for v in (0.1, 0.2)
        for cam in (True, False)
    ]
    s = summarize(rows, [KEY, "frontend.camera"], ["ate_trans_rmse_m"])
    fig = Figure()
    (ax,) = plot_sweep(fig, s, ["ate_trans_rmse_m"], KEY, ["frontend.camera"])
    labels = sorted(str(line.get_label()) for line in ax.get_lines())
    assert labels == ["MUSE filter, camera=false", "MUSE filter, camera=true"], labels


def test_a_failed_estimator_of_a_partial_run_is_counted_and_said() -> None:
    rows = [
        row(0.1, 0, "isam2", 0.010),
        {**row(0.1, 1, "isam2", None), "failed": True},  # isam2 failed in seed 1's partial run
    ]
    s = summarize(rows, [KEY], ["ate_trans_rmse_m"])
    assert s[0]["n"] == 2 and s[0]["failed"] == 1, s[0]
    assert s[0]["ate_trans_rmse_m_mean"] == 0.010, "the failed run has no metric to average"
    md = table_markdown(s, [KEY], ["ate_trans_rmse_m"]).splitlines()
    assert md[2] == "| flat_trot | 0.1 | isam2 | 2 (1 failed) | 0.010 |", md[2]
    csv_lines = table_csv(s, [KEY], ["ate_trans_rmse_m"]).splitlines()
    last = dict(zip(csv_lines[0].split(","), csv_lines[1].split(","), strict=True))
    assert last["failed"] == "1", last


def test_figure_x_label_has_the_unit_and_one_seed_draws_no_band() -> None:
    # v_slip's config description ends in "m/s": the axis must say so
    one_seed = summarize([row(v, 0, "filter", v) for v in (0.1, 0.2)], [KEY], ["ate_trans_rmse_m"])
    fig = Figure()
    (ax,) = plot_sweep(fig, one_seed, ["ate_trans_rmse_m"], KEY, [])
    assert ax.get_xlabel() == "v_slip [m/s]", f"x label with unit expected: {ax.get_xlabel()!r}"
    assert not ax.collections, "one seed has no spread: no band may be drawn"
    assert "std" not in ax.get_title(), f"no '± std' with one seed: {ax.get_title()!r}"
    rows = [row(v, s, "filter", v + s) for v in (0.1, 0.2) for s in (0, 1)]
    two = summarize(rows, [KEY], ["ate_trans_rmse_m"])
    fig2 = Figure()
    (ax2,) = plot_sweep(fig2, two, ["ate_trans_rmse_m"], KEY, [])
    assert "± 1 std" in ax2.get_title() and len(ax2.collections) == 1, ax2.get_title()
