"""The ``muse-graph`` command line. It only wires library parts together.

Every user-caused error (:class:`~muse_graph.errors.MuseGraphError`) becomes one line on stderr
and exit code 2, never a traceback.
"""

from __future__ import annotations

import sys

import typer

from muse_graph import __version__
from muse_graph.errors import MuseGraphError

app = typer.Typer(
    name="muse-graph",
    help="Legged-robot state estimation: MUSE filter and GTSAM smoother on recorded data.",
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
)


def _version(value: bool) -> None:
    if value:
        typer.echo(f"muse-graph {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    version: bool = typer.Option(
        False, "--version", callback=_version, is_eager=True, help="Print the version and exit."
    ),
) -> None:
    """muse-graph: run, evaluate and compare legged-robot state estimators."""


# Commands register themselves below; each lives in the module that owns its feature.

from muse_graph.metrics.cli import eval_cmd  # noqa: E402

app.command("eval")(eval_cmd)

from muse_graph.tum_figures import plot_cmd  # noqa: E402

app.command("plot")(plot_cmd)

from muse_graph.io.commands import convert_cmd, inspect_cmd  # noqa: E402

app.command("inspect")(inspect_cmd)
app.command("convert")(convert_cmd)

from muse_graph.run.cli import compare_cmd, run_cmd  # noqa: E402

app.command("run")(run_cmd)
app.command("compare")(compare_cmd)

from muse_graph.simulate.cli import simulate_cmd  # noqa: E402

app.command("simulate")(simulate_cmd)

from muse_graph.doctor.cli import doctor_cmd  # noqa: E402

app.command("doctor")(doctor_cmd)

from muse_graph.sweep.cli import sweep_cmd  # noqa: E402

app.command("sweep")(sweep_cmd)


def main() -> None:
    """Console entry point: run the app, turning user errors into one line and exit 2."""
    try:
        app()
    except MuseGraphError as exc:
        typer.echo(f"error: {exc}", err=True)
        sys.exit(2)


if __name__ == "__main__":
    main()
