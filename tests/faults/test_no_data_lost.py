"""No data lost: results folders appear atomically, Ctrl-C leaves nothing half-written, and an
existing results folder is replaced only with --force."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

import muse_graph.run.experiment as experiment
from tests.faults.helpers import assert_completes, run_cli, write_config

ROOT = Path(__file__).resolve().parents[2]
EXE = str(ROOT / ".venv" / "bin" / "muse-graph")


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("no_data_lost")


@pytest.fixture(scope="module")
def data(sim: Callable[..., Any], save_csv: Callable[..., Path]) -> Path:
    return save_csv(sim("flat_trot", duration=8.0), "flat8")


def test_results_are_built_aside_and_appear_complete(
    data: Path, work: Path, capsys: Any, monkeypatch: pytest.MonkeyPatch
) -> None:
    out = work / "atomic"
    seen: list[tuple[Path, bool]] = []
    real = experiment.write_metrics

    def spy(folder: Path, doc: Any) -> None:
        seen.append((Path(folder), out.exists()))
        real(folder, doc)

    monkeypatch.setattr(experiment, "write_metrics", spy)
    cfg = write_config(work, ["filter"])
    assert_completes(
        run_cli(["run", str(cfg), "--data", str(data), "--out", str(out)], capsys), out
    )
    assert len(seen) == 1, "metrics written once"
    folder, existed = seen[0]
    assert not existed, "the results folder existed before its contents were complete"
    assert folder != out and folder.parent == out.parent, f"written in place: {folder}"
    assert folder.name.startswith(f".{out.name}.tmp-"), f"not a hidden sibling: {folder.name}"
    assert not folder.exists(), "the temporary folder was renamed, not left behind"


def test_ctrl_c_mid_write_leaves_nothing(data: Path, work: Path) -> None:
    # Figures on, so that writing takes long enough to be interrupted in the middle of it.
    cfg = write_config(work, ["filter"], outputs={"figures": True, "progress": False})
    out = work / "interrupted" / "run"
    env = {**os.environ, "PYTHONUNBUFFERED": "1"}
    proc = subprocess.Popen(
        [EXE, "run", str(cfg), "--data", str(data), "--out", str(out)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        env=env,
    )
    deadline = time.monotonic() + 120
    tmp: list[Path] = []
    while time.monotonic() < deadline and proc.poll() is None:
        parent = out.parent
        tmp = list(parent.glob(f".{out.name}.tmp-*")) if parent.exists() else []
        if tmp and any(tmp[0].rglob("*.tum")):  # trajectories written, figures under way
            proc.send_signal(signal.SIGINT)
            break
        assert not out.exists(), "the results folder appeared before the run was complete"
        time.sleep(0.005)
    _, err = proc.communicate(timeout=60)
    assert tmp, f"never saw the run writing (exit {proc.returncode}): {err}"
    # typer turns Ctrl-C into exit code 130 (128 + SIGINT) without a message.
    assert proc.returncode == 130, f"exit code {proc.returncode} after Ctrl-C; stderr: {err}"
    assert "Traceback" not in err, f"traceback after Ctrl-C: {err}"
    left = list(out.parent.iterdir()) if out.parent.exists() else []
    assert not left, f"half-written output left behind: {left}"


def test_existing_results_need_force(data: Path, work: Path, capsys: Any) -> None:
    cfg = write_config(work, ["filter"])
    out = work / "twice"
    args = ["run", str(cfg), "--data", str(data), "--out", str(out)]
    assert_completes(run_cli(args, capsys), out)
    before = (out / "metrics.json").read_bytes()
    (out / "notes.txt").write_text("mine")
    again = run_cli(args, capsys)
    assert again.code == 2, f"second run without --force exited {again.code}"
    assert again.err_lines == [f"error: output folder {out} exists; pass --force to replace it"]
    assert (out / "notes.txt").read_text() == "mine", "the existing folder was touched"
    assert (out / "metrics.json").read_bytes() == before, "metrics.json was rewritten"
    forced = run_cli([*args, "--force"], capsys)
    assert_completes(forced, out)
    assert not (out / "notes.txt").exists(), "--force replaces the whole folder"
    assert json.loads((out / "metrics.json").read_text())["estimators"], "new results written"
