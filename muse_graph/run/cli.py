"""The ``run`` and ``compare`` commands. They only parse options and call the library."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from muse_graph.errors import ConfigError

PARTIAL_EXIT_CODE = 3  # some estimators failed, the others' results are written


def run_cmd(
    config: Annotated[
        Path | None, typer.Argument(help="YAML run config (see --help-config).")
    ] = None,
    data: Annotated[
        Path | None,
        typer.Option("--data", help="Recording to use instead of the config's dataset."),
    ] = None,
    out: Annotated[
        Path | None,
        typer.Option("--out", help="Run folder to write (default results/<config stem>_<time>)."),
    ] = None,
    overrides: Annotated[
        list[str] | None,
        typer.Option("--set", help="Override a key: --set frontend.slip.v_slip=0.2 (YAML scalar)."),
    ] = None,
    force: Annotated[bool, typer.Option("--force", help="Replace an existing --out.")] = False,
    quiet: Annotated[
        bool, typer.Option("--quiet", help="No progress bars, no table; warnings still print.")
    ] = False,
    help_config: Annotated[
        bool, typer.Option("--help-config", help="Print every config key with its default.")
    ] = False,
) -> None:
    """Run the configured estimators on a recording and write a results folder (exit 3 when
    some estimators failed and the others' results were written)."""
    if help_config:
        from muse_graph.config_docs import config_reference

        typer.echo(config_reference())
        raise typer.Exit()
    if config is None:
        raise ConfigError("run needs a CONFIG file (or --help-config)")
    from muse_graph.run.experiment import run_experiment

    result = run_experiment(
        config, data=data, out=out, overrides=overrides or [], force=force, quiet=quiet
    )
    if quiet:  # --quiet hides progress and tables, not problems
        from rich.console import Console
        from rich.markup import escape

        err = Console(stderr=True, soft_wrap=True, highlight=False)
        for w in result.warnings:
            err.print("[yellow]warning:[/yellow]", escape(w))
    if result.failures:
        # A partial run: the others' results are written, each failure is one line, exit 3.
        for name, reason in result.failures.items():
            typer.echo(f"error: {name}: {reason}", err=True)
        raise typer.Exit(PARTIAL_EXIT_CODE)


def compare_cmd(
    dirs: Annotated[list[Path], typer.Argument(help="Run folders (each holds a metrics.json).")],
    markdown: Annotated[
        Path | None, typer.Option("--markdown", help="Write the table as markdown.")
    ] = None,
    csv: Annotated[
        Path | None, typer.Option("--csv", help="Write the table as CSV (full precision).")
    ] = None,
    plot: Annotated[
        Path | None, typer.Option("--plot", help="Write a bar chart to PLOT.png and PLOT.pdf.")
    ] = None,
    metric: Annotated[
        str, typer.Option("--metric", help="metrics.json key shown by the bar chart.")
    ] = "ate_trans_rmse_m",
) -> None:
    """One table of every estimator across several run folders."""
    from muse_graph.paths import ensure_parent
    from muse_graph.run.compare import has_values, load_comparison, write_bar_chart
    from muse_graph.run.tables import rich_rows_table, table_console

    comp = load_comparison(dirs)
    table_console().print(rich_rows_table(comp.rows))
    if markdown is not None:
        ensure_parent(markdown).write_text(comp.markdown())
    if csv is not None:
        ensure_parent(csv).write_text(comp.csv())
    if plot is not None:
        if not has_values(comp, metric):
            typer.echo(
                f"note: no run has {metric} (no ground truth?): no bar chart written", err=True
            )
            return
        for p in write_bar_chart(comp, plot.with_suffix("") if plot.suffix else plot, metric):
            typer.echo(f"wrote {p}")
