"""The sweep command: a bad sweep file (or option) is one line on stderr and exit code 2."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest
from sweep_helpers import write_sweep

from muse_graph.cli import main


def run_cli(args: list[str], monkeypatch: pytest.MonkeyPatch) -> int:
    monkeypatch.setattr(sys, "argv", ["muse-graph", *args])
    with pytest.raises(SystemExit) as exc:
        main()
    return int(exc.value.code or 0)


@pytest.mark.parametrize(
    ("text", "needle"),
    [
        ("grd: {frontend.slip.v_slip: [0.1]}\n", "unknown sweep key 'grd'"),
        ("recordings: [{simulate: {scenario: flat_trot, sed: 1}}]\n", "recordings[0].simulate.sed"),
        (
            "grid: {frontend.slip.vslip: [0.1]}\nrecordings: [{simulate: {duration: 4}}]\n",
            "frontend.slip.vslip",
        ),
        ("metrics: [ate]\n", "unknown metric"),
        ("grid: {frontend.slip.v_slip: [0.1, }\n", "not valid YAML"),
        ("- a\n- b\n", "mapping at the top level"),
    ],
)
def test_bad_sweep_file_is_one_line_and_exit_2(
    tmp_path: Path,
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    text: str,
    needle: str,
) -> None:
    bad = tmp_path / "bad.yaml"
    bad.write_text(text)
    code = run_cli(["sweep", str(bad), "--out", str(tmp_path / "out")], monkeypatch)
    err = capsys.readouterr().err
    assert code == 2, f"bad sweep file must exit 2, got {code}: {err}"
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), f"one error line expected: {err!r}"
    assert needle in lines[0], f"the message must say {needle!r}: {lines[0]}"
    assert "Traceback" not in err
    assert not (tmp_path / "out").exists(), "a rejected sweep must write nothing"


def test_missing_file_and_bad_options(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run_cli(["sweep", str(tmp_path / "nope.yaml")], monkeypatch) == 2
    assert "sweep file not found" in capsys.readouterr().err
    spec = write_sweep(tmp_path, [0.1])
    out = ["--out", str(tmp_path / "out")]
    assert run_cli(["sweep", str(spec), *out, "--workers", "0"], monkeypatch) == 2
    assert "--workers must be at least 1" in capsys.readouterr().err
    args = ["sweep", str(spec), *out, "--dask-local", "--scheduler", "tcp://127.0.0.1:1"]
    assert run_cli(args, monkeypatch) == 2
    assert "not both" in capsys.readouterr().err


def test_missing_dask_gives_the_install_hint(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write_sweep(tmp_path, [0.1])
    monkeypatch.setitem(sys.modules, "distributed", None)  # import distributed -> ImportError
    args = ["sweep", str(spec), "--out", str(tmp_path / "out"), "--dask-local"]
    assert run_cli(args, monkeypatch) == 2
    err = capsys.readouterr().err
    assert "pip install muse-graph[dask]" in err and len(err.strip().splitlines()) == 1, err


def test_dry_run_lists_runs_and_writes_nothing(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    spec = write_sweep(tmp_path, [0.1, 0.2, 0.4])
    out = tmp_path / "out"
    assert run_cli(["sweep", str(spec), "--out", str(out), "--dry-run"], monkeypatch) == 0
    text = capsys.readouterr().out
    assert "3 runs" in text and text.count("to run") == 3, text
    assert not out.exists(), "--dry-run must not create the sweep folder"
