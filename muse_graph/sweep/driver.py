"""Run a sweep: plan, skip finished runs, execute the rest, aggregate (docs/interfaces.md §4).

The sweep folder (default ``results/sweeps/<name>``, not time-stamped so that a rerun finds its
runs) holds:

- ``runs/<run_id>/``: one ordinary ``muse-graph run`` results folder per distinct config;
- ``sweep.yaml`` (the sweep file as given) and ``plan.json`` (every point: run id, recording,
  seed, swept values and the config that is run);
- ``log.jsonl``: one line per sweep invocation (``event: sweep``) and per run it executed
  (``event: run``: status, wall time, worker), so what each invocation did stays on record;
- ``runs.csv``, ``table.csv``, ``table.md`` and ``figure.png`` / ``figure.pdf``
  (see :mod:`muse_graph.sweep.aggregate` and :mod:`muse_graph.sweep.figure`).

A run is finished when its folder holds metrics.json; a rerun executes only the others. Tables
and the figure are rebuilt from every finished run of the current plan, also after failures.
"""

from __future__ import annotations

import concurrent.futures as cf
import json
import os
import time
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rich.console import Console
from rich.progress import (
    BarColumn,
    MofNCompleteColumn,
    Progress,
    TextColumn,
    TimeElapsedColumn,
    TimeRemainingColumn,
)

from muse_graph.sweep.aggregate import collect_rows, summarize, write_tables
from muse_graph.sweep.executors import open_executor
from muse_graph.sweep.figure import line_keys, write_sweep_figure
from muse_graph.sweep.plan import SweepPlan, canonical_json, plan_sweep
from muse_graph.sweep.runner import RunOutcome, execute_run, is_finished
from muse_graph.sweep.spec import SweepSpec, load_sweep

LOG_FILE = "log.jsonl"


@dataclass
class SweepResult:
    """What :func:`run_sweep` did.

    out_dir: the sweep folder. outcomes: this invocation's runs (done, failed, or skipped when a
    concurrent sweep finished them first). finished_before: run ids already finished at the
    start. rows / summary: the tables' rows (see aggregate). files: tables and figures written.
    executor: description of the executor used ("" when nothing had to run).
    """

    out_dir: Path
    plan: SweepPlan
    outcomes: list[RunOutcome] = field(default_factory=list)
    finished_before: list[str] = field(default_factory=list)
    rows: list[dict[str, Any]] = field(default_factory=list)
    summary: list[dict[str, Any]] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)
    executor: str = ""
    wall_s: float = 0.0

    @property
    def failed(self) -> list[RunOutcome]:
        """Outcomes of runs that failed in this invocation."""
        return [o for o in self.outcomes if o.status == "failed"]

    @property
    def executed(self) -> list[str]:
        """Run ids that this invocation ran to completion."""
        return [o.run_id for o in self.outcomes if o.status == "done"]


def default_sweep_dir(name: str) -> Path:
    """``results/sweeps/<name>`` relative to the working directory."""
    return Path("results") / "sweeps" / name


def _write_atomic(path: Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    tmp.write_text(text)
    tmp.replace(path)


def _write_plan(out: Path, plan: SweepPlan, sweep_text: str | None) -> None:
    if sweep_text is not None:
        _write_atomic(out / "sweep.yaml", sweep_text)
    points = [
        {
            "run_id": p.run_id,
            "recording": p.recording,
            "seed": p.seed,
            "params": p.params,
            "config": p.config,
        }
        for p in plan.points
    ]
    doc = {"name": plan.name, "swept": plan.swept, "points": points}
    _write_atomic(out / "plan.json", json.dumps(doc, indent=1) + "\n")


def _log(out: Path, entry: dict[str, Any]) -> None:
    with (out / LOG_FILE).open("a") as fh:
        fh.write(canonical_json(entry) + "\n")


def read_log(sweep_dir: Path) -> list[dict[str, Any]]:
    """The entries of a sweep folder's ``log.jsonl``, oldest first."""
    path = Path(sweep_dir) / LOG_FILE
    if not path.exists():
        return []
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


@contextmanager
def _progress(enabled: bool, total: int, done: int, name: str) -> Iterator[Any]:
    """A rich bar over the sweep's runs on stderr; yields ``advance(outcome)``."""
    if not enabled:
        yield lambda _o: None
        return
    with Progress(
        TextColumn("[bold]{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TextColumn("{task.fields[note]}"),
        TimeElapsedColumn(),
        TimeRemainingColumn(),
        console=Console(stderr=True),
    ) as bar:
        task = bar.add_task(f"sweep {name}", total=total, completed=done, note="")
        failed = [0]

        def advance(o: RunOutcome) -> None:
            failed[0] += o.status == "failed"
            bar.update(task, advance=1, note=f"[red]{failed[0]} failed" if failed[0] else "")

        yield advance


def run_sweep(
    sweep: Path | SweepSpec,
    *,
    sweep_dir: Path | None = None,
    out: Path | None = None,
    workers: int = 1,
    scheduler: str | None = None,
    dask_local: bool = False,
    dask_processes: bool = True,
    progress: bool = True,
    dry_run: bool = False,
) -> SweepResult:
    """Run every unfinished run of a sweep and write its tables and figure.

    sweep: a sweep YAML path, or a spec (then ``sweep_dir`` is the folder its relative paths
    refer to; default the working directory). out: the sweep folder (default
    ``results/sweeps/<name>``). workers: local processes, or LocalCluster workers with
    ``dask_local``. scheduler: a Dask scheduler address. dry_run: plan and report, run nothing,
    write nothing. Failed runs are reported in the result (``failed``), not raised.
    """
    t0 = time.perf_counter()
    sweep_text: str | None = None
    if isinstance(sweep, SweepSpec):
        spec, base_dir = sweep, Path(sweep_dir) if sweep_dir is not None else Path.cwd()
    else:
        spec, base_dir = load_sweep(Path(sweep))
        sweep_text = Path(sweep).read_text()
    plan = plan_sweep(spec, base_dir)
    out = Path(out) if out is not None else default_sweep_dir(plan.name)
    runs = plan.runs()
    finished = [rid for rid, p in runs.items() if is_finished(p.run_dir(out))]
    result = SweepResult(out, plan, finished_before=finished)
    todo = [p for rid, p in runs.items() if rid not in set(finished)]
    if dry_run:
        return result
    (out / "runs").mkdir(parents=True, exist_ok=True)
    _write_plan(out, plan, sweep_text)
    session = f"{time.strftime('%Y%m%d-%H%M%S')}-{os.getpid()}"
    entry = {
        "event": "sweep",
        "session": session,
        "time": time.time(),
        "planned": len(runs),
        "finished_before": len(finished),
    }
    if not todo:
        # An invocation that ran nothing is on record too (so a rerun's log says it was a no-op).
        _log(out, {**entry, "executor": None, "executed": 0})
    else:
        with open_executor(workers, scheduler, dask_local, dask_processes) as ex:
            result.executor = ex.description
            _log(out, {**entry, "executor": ex.description, "executed": len(todo)})
            futures = {
                ex.executor.submit(execute_run, p.run_id, p.config, str(p.run_dir(out))): p
                for p in todo
            }
            with _progress(progress, len(runs), len(finished), plan.name) as advance:
                for fut in cf.as_completed(futures):
                    outcome = _outcome(fut, futures[fut].run_id)
                    _log(out, {"event": "run", "session": session, **outcome.to_json()})
                    result.outcomes.append(outcome)
                    advance(outcome)
    _aggregate(result, spec)
    result.wall_s = time.perf_counter() - t0
    return result


def _outcome(fut: cf.Future[RunOutcome], run_id: str) -> RunOutcome:
    """The future's outcome; a worker that died (or a lost Dask task) becomes a failed run."""
    try:
        return fut.result()
    except Exception as exc:
        now = time.time()
        return RunOutcome(run_id, "failed", 0.0, now, now, "?", f"{type(exc).__name__}: {exc}")


def _aggregate(result: SweepResult, spec: SweepSpec) -> None:
    plan, out = result.plan, result.out_dir
    result.rows = collect_rows(plan.points, out, spec.metrics, spec.estimators)
    result.summary = summarize(result.rows, plan.swept, spec.metrics)
    result.files = write_tables(
        out, result.rows, result.summary, plan.swept, spec.metrics, title=plan.name
    )
    if result.summary:
        x = spec.x_key()
        tied = spec.tied_keys(x) if x is not None else []
        fig = spec.figure
        result.files += write_sweep_figure(
            out / "figure",
            result.summary,
            spec.metrics,
            x,
            spec.label_keys(line_keys(plan.swept, x, tied)),
            fig.band,
            fig.log_x,
            fig.formats,
            fig.dpi,
        )
