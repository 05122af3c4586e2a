"""A 2x1 sweep with local processes and with a Dask LocalCluster: same tables, real run folders."""

from __future__ import annotations

import csv
import hashlib
import json
import os
from pathlib import Path
from typing import Any

import pytest
import yaml
from sweep_helpers import ACC_KEY, without_runtime, write_sweep

from muse_graph.config import load_config
from muse_graph.run.experiment import run_experiment
from muse_graph.sweep.driver import SweepResult, read_log, run_sweep

VALUES = [0.03, 0.5]


@pytest.fixture(scope="module")
def local_sweep(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Any]:
    d = tmp_path_factory.mktemp("sweep")
    spec = write_sweep(d, VALUES)
    return {"spec": spec, "local": run_sweep(spec, out=d / "local", workers=2, progress=False)}


@pytest.fixture(scope="module")
def sweeps(local_sweep: dict[str, Any]) -> dict[str, Any]:
    """The local sweep and the same sweep on a Dask LocalCluster (distributed is a test extra)."""
    pytest.importorskip("distributed")
    spec = local_sweep["spec"]
    dask = run_sweep(
        spec,
        out=spec.parent / "dask",
        dask_local=True,
        workers=1,
        dask_processes=False,
        progress=False,
    )
    return {**local_sweep, "dask": dask}


def test_both_executors_ran_every_run(sweeps: dict[str, Any]) -> None:
    local, dask = sweeps["local"], sweeps["dask"]
    assert "local process" in local.executor and "Dask LocalCluster" in dask.executor, (
        local.executor,
        dask.executor,
    )
    for res in (local, dask):
        assert sorted(res.executed) == sorted(res.plan.runs()), (
            f"{res.executor}: every run must execute once, got {res.outcomes}"
        )
        assert not res.failed, res.failed
    # local runs happen in worker processes, Dask threads (processes=False) in this one
    local_pids = {o.worker.split(":")[1] for o in local.outcomes}
    dask_pids = {o.worker.split(":")[1] for o in dask.outcomes}
    assert str(os.getpid()) not in local_pids, "local runs must execute in other processes"
    assert dask_pids == {str(os.getpid())}, f"LocalCluster(processes=False) pids: {dask_pids}"


def test_local_and_dask_tables_are_identical_without_runtimes(sweeps: dict[str, Any]) -> None:
    local: SweepResult = sweeps["local"]
    dask: SweepResult = sweeps["dask"]
    for name in ("runs.csv", "table.csv"):
        a = without_runtime((local.out_dir / name).read_text())
        b = without_runtime((dask.out_dir / name).read_text())
        assert len(a) == 3, f"{name}: header + 2 rows expected, got {a}"
        assert a == b, f"{name} differs between local processes and Dask:\n{a}\n{b}"
    md = (local.out_dir / "table.md").read_text()
    assert "acc_noise_density" in md and "filter" in md, md
    for fmt in ("png", "pdf"):
        fig = local.out_dir / f"figure.{fmt}"
        assert fig.stat().st_size > 1000, f"{fig} missing or empty"


def test_runs_are_ordinary_run_folders_named_by_config_hash(local_sweep: dict[str, Any]) -> None:
    local: SweepResult = local_sweep["local"]
    seen = []
    for p in local.plan.points:
        run = local.out_dir / "runs" / p.run_id
        for f in ("config.yaml", "metrics.json", "metrics.csv", "trajectories/filter.tum"):
            assert (run / f).is_file(), f"{run} lacks {f}"
        text = json.dumps(p.config, sort_keys=True, separators=(",", ":"))
        assert p.run_id == hashlib.sha256(text.encode()).hexdigest()[:12], "folder != hash"
        resolved = yaml.safe_load((run / "config.yaml").read_text())
        seen.append(resolved["frontend"]["fusion"]["acc_noise_density"])
        assert resolved["dataset"]["simulate"]["duration"] == 5.0, resolved["dataset"]
    assert sorted(seen) == VALUES, f"each run's config.yaml must hold its grid value: {seen}"


def test_sweep_row_equals_a_direct_run_and_the_value_matters(
    local_sweep: dict[str, Any], tmp_path: Path
) -> None:
    local: SweepResult = local_sweep["local"]
    with (local.out_dir / "runs.csv").open() as fh:
        rows = {float(r[ACC_KEY]): r for r in csv.DictReader(fh)}
    ates = {v: float(rows[v]["ate_trans_rmse_m"]) for v in VALUES}
    assert ates[VALUES[0]] != ates[VALUES[1]], (
        f"the swept process noise must change the filter's ATE, got {ates}"
    )
    overrides = [
        "dataset.simulate.scenario=flat_trot",
        "dataset.simulate.duration=5.0",
        "estimators=[filter]",
        "outputs.figures=false",
        f"{ACC_KEY}={VALUES[1]}",
    ]
    direct = run_experiment(
        load_config(None, overrides), out=tmp_path / "direct", quiet=True
    ).metrics["estimators"]["filter"]
    assert direct["ate_trans_rmse_m"] == pytest.approx(ates[VALUES[1]], rel=1e-12), (
        "a sweep run must give what `muse-graph run --set` gives for the same config"
    )


def test_rerun_skips_finished_runs(sweeps: dict[str, Any]) -> None:
    local: SweepResult = sweeps["local"]
    metrics = {rid: local.out_dir / "runs" / rid / "metrics.json" for rid in local.plan.runs()}
    before = {rid: p.stat().st_mtime_ns for rid, p in metrics.items()}
    n_log = len(read_log(local.out_dir))
    again = run_sweep(sweeps["spec"], out=local.out_dir, workers=2, progress=False)
    assert again.outcomes == [] and sorted(again.finished_before) == sorted(before), (
        f"a rerun of a finished sweep must run nothing, ran {again.outcomes}"
    )
    assert again.executor == "", "no executor should even start when nothing is left"
    after = {rid: p.stat().st_mtime_ns for rid, p in metrics.items()}
    assert after == before, "finished run folders must not be rewritten"
    new = read_log(local.out_dir)[n_log:]
    # issue 20: the invocation that ran nothing is on record, with no run lines
    assert [(e["event"], e["executed"]) for e in new] == [("sweep", 0)], new
    assert (
        without_runtime((local.out_dir / "table.csv").read_text())[1:]
        == without_runtime((sweeps["dask"].out_dir / "table.csv").read_text())[1:]
    ), "the rebuilt table must hold the same rows"
