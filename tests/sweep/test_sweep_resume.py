"""Kill a sweep midway (SIGKILL to its whole process group), rerun it: only the missing runs run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

from sweep_helpers import without_runtime, write_sweep

from muse_graph.sweep.driver import read_log, run_sweep

VALUES = [0.03, 0.06, 0.12, 0.25, 0.5]


def finished_runs(out: Path) -> dict[str, int]:
    """run id -> metrics.json mtime (ns) of every finished run folder."""
    runs = out / "runs"
    if not runs.is_dir():
        return {}
    return {
        d.name: (d / "metrics.json").stat().st_mtime_ns
        for d in runs.iterdir()
        if not d.name.startswith(".") and (d / "metrics.json").is_file()
    }


def test_killed_sweep_resumes_with_only_the_missing_runs(tmp_path: Path) -> None:
    spec = write_sweep(tmp_path, VALUES, duration=6.0)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "muse_graph.cli", "sweep", str(spec), "--out", str(out)]
    proc = subprocess.Popen(
        [*cmd, "--workers", "1", "--quiet"],
        start_new_session=True,  # its own process group: the kill reaches the pool workers too
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
    )
    try:
        deadline = time.monotonic() + 180
        while not finished_runs(out):
            assert proc.poll() is None, f"sweep ended before any run: {proc.stderr.read()!r}"
            assert time.monotonic() < deadline, "no run finished within 180 s"
            time.sleep(0.05)
    finally:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait(30)
    killed_at = finished_runs(out)
    plan_ids = set(run_sweep(spec, out=out, dry_run=True).plan.runs())
    assert 1 <= len(killed_at) < len(plan_ids), (
        f"the kill must land midway: {len(killed_at)} of {len(plan_ids)} runs finished"
    )
    # whatever the kill interrupted left no run folder that looks finished
    visible = {d.name for d in (out / "runs").iterdir() if not d.name.startswith(".")}
    assert visible == set(killed_at), f"half-written run folders: {visible - set(killed_at)}"

    res = run_sweep(spec, out=out, workers=1, progress=False)

    missing = plan_ids - set(killed_at)
    assert set(res.finished_before) == set(killed_at), "the rerun must see the finished runs"
    assert sorted(res.executed) == sorted(missing), (
        f"the rerun must execute exactly the {len(missing)} missing runs, ran {res.executed}"
    )
    after = finished_runs(out)
    assert set(after) == plan_ids, "every run must be finished after the rerun"
    assert all(after[r] == t for r, t in killed_at.items()), "finished runs must not run again"
    sessions = [e for e in read_log(out) if e["event"] == "sweep"]
    assert len(sessions) == 2, f"one log entry per invocation expected, got {sessions}"
    last = sessions[-1]["session"]
    ran_last = {e["run_id"] for e in read_log(out) if e["event"] == "run" and e["session"] == last}
    assert ran_last == missing, f"the log's second session ran {ran_last}, expected {missing}"
    table = without_runtime((out / "table.csv").read_text())
    assert len(table) == 1 + len(VALUES), f"the table must hold every grid value: {table}"
