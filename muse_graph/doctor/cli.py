"""``muse-graph doctor PATH [--config C] [--plots DIR]``: check a new robot's log before any
estimator runs. Prints one row per check (pass / warn / fail) and a suggested config snippet;
exits 2 when a check fails."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from muse_graph.config import load_config
from muse_graph.doctor.report import STATUS_STYLE, Report
from muse_graph.doctor.run import examine, prepare


def render(report: Report, console: Console) -> None:
    """The table of checks, then the suggested config (units stay visible: no markup)."""
    table = Table(show_header=True, header_style="bold", show_lines=False)
    table.add_column("check", no_wrap=True)
    table.add_column("status", no_wrap=True)
    table.add_column("detail")
    for c in report.checks:
        table.add_row(escape(c.name), f"[{STATUS_STYLE[c.status]}]{c.status}[/]", escape(c.detail))
    console.print(table)
    snippet = report.snippet()
    if snippet:
        console.print("suggested config:")
        console.print(escape(snippet), highlight=False)
    for f in report.figures:
        console.print(f"wrote {escape(str(f))}")


def doctor_cmd(
    path: Annotated[Path, typer.Argument(help="Recording: .bag, ROS 2 bag, .mcap, CSV folder")],
    config: Annotated[
        Path | None, typer.Option("--config", help="Run config (robot, topics, thresholds).")
    ] = None,
    plots: Annotated[
        Path | None, typer.Option("--plots", help="Folder for the force histograms.")
    ] = None,
    overrides: Annotated[
        list[str] | None, typer.Option("--set", help="key.path=value config override.")
    ] = None,
) -> None:
    """Check a log before any estimator runs: timing, rest, units, extrinsic, joints, forces,
    leg odometry and the slip gate. Exit 0 when nothing fails, 2 when something does."""
    cfg = load_config(config, list(overrides or []))
    di = prepare(cfg, path, config.parent if config is not None else None)
    report = examine(di, plots)
    probe = Console()
    render(report, probe if probe.is_terminal else Console(width=200))
    if report.failed:
        raise typer.Exit(2)
