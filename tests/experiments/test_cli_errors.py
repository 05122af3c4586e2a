"""`muse-graph run` on bad input: one line on stderr, exit 2, no traceback, no output folder."""

from __future__ import annotations

import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
EXE = str(ROOT / ".venv" / "bin" / "muse-graph")

SIM = "dataset:\n  simulate: {scenario: flat_trot, duration: 2.0}\n"


def _run(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([EXE, *args], capture_output=True, text=True, timeout=120, cwd=cwd)


@pytest.mark.parametrize(
    ("config_text", "extra", "message"),
    [
        (SIM + "frontend:\n  slipp: {}\n", [], r"unknown config key 'frontend.slipp'"),
        (SIM + "estimators: [filter, kalman]\n", [], "unknown estimator ['kalman']"),
        (SIM, ["--set", "evaluation.max_dif=0.02"], "unknown config key 'evaluation.max_dif'"),
        ("dataset:\n  path: no/such/recording\n", [], "recording not found: no/such/recording"),
        (SIM + "outputs:\n  formats: [svg]\n", [], "bad config value at 'outputs.formats.0'"),
        ("- just\n- a list\n", [], "must be a mapping"),
        ("dataset: {path: [a,\n", [], "is not valid YAML: line 2, column 1"),
    ],
)
def test_bad_config_is_one_line_exit_2_and_leaves_nothing(
    tmp_path: Path, config_text: str, extra: list[str], message: str
) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text(config_text)
    out = tmp_path / "results" / "run"
    res = _run("run", str(cfg), "--out", str(out), *extra, cwd=tmp_path)
    assert res.returncode == 2, f"exit code {res.returncode}, stderr: {res.stderr}"
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1, f"one line on stderr, got: {res.stderr!r}"
    assert message in lines[0], f"message should say {message!r}: {lines[0]!r}"
    assert "Traceback" not in res.stderr + res.stdout, "no traceback for user errors"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"], "nothing written at all"


def test_missing_config_file(tmp_path: Path) -> None:
    res = _run("run", "nope.yaml", "--out", "r", cwd=tmp_path)
    assert res.returncode == 2 and res.stderr.strip() == "error: config file not found: nope.yaml"
    assert list(tmp_path.iterdir()) == [], "no output folder"


def test_existing_out_is_refused_without_force(tmp_path: Path) -> None:
    cfg = tmp_path / "c.yaml"
    cfg.write_text(SIM)
    out = tmp_path / "run"
    out.mkdir()
    (out / "keep.txt").write_text("keep")
    res = _run("run", str(cfg), "--out", str(out), cwd=tmp_path)
    assert res.returncode == 2, res.stderr
    assert "exists; pass --force" in res.stderr and "Traceback" not in res.stderr, res.stderr
    assert [p.name for p in out.iterdir()] == ["keep.txt"], "existing folder untouched"
