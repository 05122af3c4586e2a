"""`muse-graph compare`: one table across run folders, markdown/CSV export, bar chart."""

from __future__ import annotations

import csv
import io
import subprocess
from pathlib import Path

import pytest

from muse_graph.errors import ConfigError
from muse_graph.run.compare import load_comparison, write_bar_chart
from muse_graph.run.results import metrics_document, write_metrics

ROOT = Path(__file__).resolve().parents[2]


def _fake_run(folder: Path, seq: str, values: dict[str, dict[str, float]]) -> Path:
    folder.mkdir(parents=True)
    write_metrics(folder, metrics_document(seq, 10.0, {}, [], values))
    return folder


@pytest.fixture
def runs(tmp_path: Path) -> list[Path]:
    return [
        _fake_run(
            tmp_path / "flat",
            "flat_trot",
            {"filter": {"ate_trans_rmse_m": 0.123456789}, "isam2": {"ate_trans_rmse_m": 0.05}},
        ),
        _fake_run(
            tmp_path / "stairs",
            "stairs_crawl",
            {"filter": {"ate_trans_rmse_m": 0.3}, "batch": {"ate_trans_rmse_m": 0.2}},
        ),
    ]


def test_rows_exports_and_bars(runs: list[Path], tmp_path: Path) -> None:
    comp = load_comparison(runs)
    assert [(r["run"], r["estimator"]) for r in comp.rows] == [
        ("flat", "filter"),
        ("flat", "isam2"),
        ("stairs", "filter"),
        ("stairs", "batch"),
    ], "one row per run and estimator, in order"
    md = comp.markdown().splitlines()
    assert len(md) == 2 + 4 and md[2].startswith("| flat | filter | 0.123 |"), md[2]
    rows = list(csv.DictReader(io.StringIO(comp.csv())))
    assert float(rows[0]["ate_trans_rmse_m"]) == 0.123456789, "CSV keeps full precision"
    assert rows[3]["sequence"] == "stairs_crawl" and rows[3]["rpe_trans_rmse_m"] == ""
    paths = write_bar_chart(comp, tmp_path / "bars")
    assert [p.name for p in paths] == ["bars.png", "bars.pdf"], "bar chart in both formats"
    with pytest.raises(ConfigError, match="unknown metric"):
        write_bar_chart(comp, tmp_path / "x", key="ate")
    with pytest.raises(ConfigError, match="not a run folder"):
        load_comparison([tmp_path])


def test_compare_cli(runs: list[Path], tmp_path: Path) -> None:
    exe = str(ROOT / ".venv" / "bin" / "muse-graph")
    md, cs = tmp_path / "t.md", tmp_path / "t.csv"
    res = subprocess.run(
        [exe, "compare", *map(str, runs), "--markdown", str(md), "--csv", str(cs),
         "--plot", str(tmp_path / "cmp")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert "stairs" in res.stdout and "0.123" in res.stdout, "table printed"
    assert md.read_text().count("\n") == 6 and cs.exists(), "markdown and CSV written"
    assert (tmp_path / "cmp.png").stat().st_size > 1000, "bar chart PNG written"
    bad = subprocess.run([exe, "compare", str(tmp_path / "nope")], capture_output=True, text=True)
    assert bad.returncode == 2 and "run folder not found" in bad.stderr, bad.stderr
