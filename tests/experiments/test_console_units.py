"""Issue 20 items 2 and 4: console tables keep their units (rich markup escaped), and every
file option writes into a folder that does not exist yet."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from muse_graph.cli import main
from muse_graph.run.results import metrics_document, write_metrics

ROOT = Path(__file__).resolve().parents[2]
EXE = str(ROOT / ".venv" / "bin" / "muse-graph")
sys.path.insert(0, str(ROOT / "tests" / "sweep"))
from sweep_helpers import write_sweep  # noqa: E402

UNITS = ("ATE [m]", "ATE [deg]", "ATE z [m]", "RPE 1m [m]", "runtime [s]")


def _header_line(text: str) -> str:
    """The first table line that holds a column heading (rich prints headers before rows)."""
    return next(line for line in text.splitlines() if "ATE" in line)


def test_run_table_header_shows_units(tmp_path: Path) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text(
        "dataset:\n  simulate: {scenario: flat_trot, duration: 2.0, cache: false}\n"
        "estimators: [filter]\noutputs: {figures: false, progress: false}\n"
    )
    res = subprocess.run(
        [EXE, "run", str(cfg), "--out", str(tmp_path / "new" / "deep" / "r")],
        capture_output=True, text=True, timeout=300, cwd=tmp_path,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert (tmp_path / "new" / "deep" / "r" / "metrics.json").is_file(), "--out parents made"
    head = _header_line(res.stdout)
    for unit in UNITS:
        assert unit in head, f"heading {unit!r} lost its unit in the run table: {head!r}"


def _fake_run(folder: Path) -> Path:
    folder.mkdir(parents=True)
    values = {"filter": {"ate_trans_rmse_m": 0.1}}
    write_metrics(folder, metrics_document("s", 10.0, {}, [], values))
    return folder


def test_compare_header_and_outputs_into_missing_folders(tmp_path: Path) -> None:
    run = _fake_run(tmp_path / "a[1]")
    md, cs = tmp_path / "cmp" / "t.md", tmp_path / "deep" / "er" / "t.csv"
    res = subprocess.run(
        [EXE, "compare", str(run), "--markdown", str(md), "--csv", str(cs)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0 and "Traceback" not in res.stderr, res.stderr
    head = _header_line(res.stdout)
    assert "ATE [m]" in head and "ATE [deg]" in head, f"compare header lost units: {head!r}"
    assert "a[1]" in res.stdout, "a run label with brackets is printed as given"
    assert md.read_text().startswith("| run | estimator | ATE [m] |"), "markdown written"
    assert cs.read_text().startswith("run,sequence,estimator"), "CSV written"
    (tmp_path / "file").write_text("x")
    bad = subprocess.run(
        [EXE, "compare", str(run), "--markdown", str(tmp_path / "file" / "t.md")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert bad.returncode == 2 and len(bad.stderr.strip().splitlines()) == 1, bad.stderr
    assert "cannot create folder" in bad.stderr, bad.stderr


def test_convert_and_simulate_into_missing_folders(tmp_path: Path) -> None:
    out = tmp_path / "new" / "sim"
    res = subprocess.run(
        [EXE, "simulate", "static", "--duration", "1", "--format", "csv", "--out", str(out)],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    assert (out / "imu.csv").is_file(), "simulate created the missing parent folder"
    conv = tmp_path / "other" / "x.bag"
    res = subprocess.run([EXE, "convert", str(out), str(conv)], capture_output=True, text=True)
    assert res.returncode == 0, res.stderr
    assert conv.stat().st_size > 1000, "convert created the missing parent folder"


def test_sweep_table_units_and_log_of_a_no_op_rerun(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write_sweep(tmp_path, [0.03], duration=2.0)
    out = tmp_path / "out"
    for _ in range(2):
        monkeypatch.setattr(sys, "argv", ["muse-graph", "sweep", str(spec), "--out", str(out)])
        with pytest.raises(SystemExit) as exc:
            main()
        assert not exc.value.code, capsys.readouterr().err
    text = capsys.readouterr().out
    head = _header_line(text)
    assert "ATE [m]" in head and "RPE 1m [m]" in head, f"sweep table header lost units: {head!r}"
    from muse_graph.sweep.driver import read_log

    sessions = [e for e in read_log(out) if e["event"] == "sweep"]
    assert len(sessions) == 2, f"both invocations must be logged, got {sessions}"
    assert (sessions[0]["executed"], sessions[1]["executed"]) == (1, 0), sessions
    assert sessions[1]["finished_before"] == 1, "the rerun found the finished run"
