"""The ``sweep`` command. It only parses options, calls :func:`run_sweep` and prints the table."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from muse_graph.sweep.errors import SweepError


def sweep_cmd(
    sweep: Annotated[Path, typer.Argument(help="Sweep YAML (see configs/sweeps/).")],
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Sweep folder (default results/sweeps/<name>)."),
    ] = None,
    workers: Annotated[
        int, typer.Option("--workers", help="Local processes (or --dask-local workers).")
    ] = 1,
    scheduler: Annotated[
        str | None,
        typer.Option("--scheduler", help="Run on a Dask scheduler, e.g. tcp://HOST:8786."),
    ] = None,
    dask_local: Annotated[
        bool, typer.Option("--dask-local", help="Run on a Dask LocalCluster on loopback.")
    ] = False,
    dry_run: Annotated[
        bool, typer.Option("--dry-run", help="List the runs and which are finished; run nothing.")
    ] = False,
    quiet: Annotated[bool, typer.Option("--quiet", help="No progress bar, no table.")] = False,
) -> None:
    """Run a parameter grid over recordings and seeds; finished runs are skipped (resumable)."""
    from rich.markup import escape
    from rich.table import Table

    from muse_graph.run.tables import table_console
    from muse_graph.sweep.aggregate import short_names, summary_cells, value_text
    from muse_graph.sweep.driver import run_sweep

    res = run_sweep(
        sweep,
        out=out,
        workers=workers,
        scheduler=scheduler,
        dask_local=dask_local,
        progress=not quiet,
        dry_run=dry_run,
    )
    console = table_console()
    runs = res.plan.runs()
    if dry_run:
        table = Table(title=f"sweep {res.plan.name}: {len(runs)} runs -> {res.out_dir}")
        names = short_names(res.plan.swept)
        for head in ("run_id", "recording", "seed", *names.values(), "status"):
            table.add_column(escape(head))
        done = set(res.finished_before)
        for rid, p in runs.items():
            cells = [value_text(p.params.get(k)) for k in res.plan.swept]
            status = "finished" if rid in done else "to run"
            table.add_row(rid, p.recording, str(p.seed), *cells, status)
        console.print(table)
        return
    if not quiet:
        heads, body = summary_cells(res.summary, res.plan.swept, res.plan.spec.metrics)
        table = Table(title=f"sweep {res.plan.name}")
        first_metric = len(heads) - len(res.plan.spec.metrics)
        for i, head in enumerate(heads):
            table.add_column(escape(head), justify="right" if i >= first_metric else "left")
        for cells in body:
            table.add_row(*cells)
        console.print(table)
        ran = len(res.executed)
        console.print(
            f"{ran} run(s) executed, {len(res.finished_before)} already finished, "
            f"{len(res.failed)} failed in {res.wall_s:.1f} s"
            + (f" on {res.executor}" if res.executor else "")
        )
        console.print(f"sweep written to [bold]{res.out_dir}[/bold]")
    if res.failed:
        first = res.failed[0]
        raise SweepError(
            f"{len(res.failed)} of {len(runs)} runs failed (see {res.out_dir / 'log.jsonl'}); "
            f"run {first.run_id}: {first.error}"
        )
