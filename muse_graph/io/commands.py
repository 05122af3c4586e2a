"""The ``inspect`` and ``convert`` commands (registered on the app in :mod:`muse_graph.cli`)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer
from pydantic import ValidationError
from rich.console import Console
from rich.markup import escape
from rich.table import Table

from muse_graph.config import TopicMap
from muse_graph.errors import ConfigError, DataError
from muse_graph.io.registry import FORMATS, guess_output_format, read_recording, save_recording
from muse_graph.io.sanity import sanity_lines
from muse_graph.io.summary import summarize
from muse_graph.paths import ensure_parent

TOPIC_HELP = (
    "Bag topic of a stream, STREAM=/topic (repeatable). Streams: "
    + ", ".join(TopicMap.model_fields)
    + ". A topic given here must exist in the bag."
)


def parse_topics(items: list[str] | None) -> TopicMap:
    """A TopicMap from ``stream=/topic`` items; the named streams count as explicit."""
    values: dict[str, str] = {}
    for item in items or []:
        key, sep, topic = item.partition("=")
        if not sep or not key.strip() or not topic.strip():
            raise ConfigError(f"--topic expects STREAM=/topic, got {item!r}")
        values[key.strip()] = topic.strip()
    try:
        return TopicMap.model_validate(values)
    except ValidationError as err:
        bad = [str(e["loc"][0]) for e in err.errors() if e["loc"]]
        raise ConfigError(
            f"unknown --topic stream {bad}; allowed: {', '.join(TopicMap.model_fields)}"
        ) from None


def _num(x: float, fmt: str) -> str:
    return "-" if math.isnan(x) else format(x, fmt)


def _console() -> Console:
    # Off a terminal (pipes, logs, tests) rich would wrap at 80 columns; keep rows on one line.
    probe = Console()
    return probe if probe.is_terminal else Console(width=160)


def inspect_cmd(
    path: Annotated[Path, typer.Argument(help="Recording: .bag, ROS 2 bag dir, .mcap, CSV folder")],
    format: Annotated[
        str, typer.Option("--format", help="auto, ros1, ros2 or csv (auto guesses from the path)")
    ] = "auto",
    topic: Annotated[list[str] | None, typer.Option("--topic", help=TOPIC_HELP)] = None,
) -> None:
    """Print each stream's source, sample count, rate, duration and gaps; absent streams too."""
    loaded = read_recording(path, format, parse_topics(topic))
    rec = loaded.recording
    m = rec.meta
    console = _console()
    console.print(
        f"[bold]{path}[/bold] ({loaded.format}): sequence {m.sequence!r}, "
        f"robot {m.robot or 'unset'}, "
        f"legs {', '.join(m.legs) or '-'}, duration {rec.duration_s:.3f} s"
    )
    table = Table(show_header=True, header_style="bold")
    for col, just in (
        ("stream", "left"),
        ("topic / file", "left"),
        ("count", "right"),
        ("rate Hz", "right"),
        ("jitter ms", "right"),
        ("duration s", "right"),
        ("max gap s", "right"),
        ("gaps >2x", "right"),
        ("fields", "left"),
    ):
        table.add_column(col, justify=just)  # type: ignore[arg-type]
    for s in summarize(loaded):
        if not s.present:
            table.add_row(s.name, s.source, "absent", "", "", "", "", "", "", style="dim")
            continue
        table.add_row(
            s.name,
            s.source,
            str(s.count),
            _num(s.rate_hz, ".2f"),
            _num(s.jitter_ms, ".3f"),
            _num(s.duration_s, ".3f"),
            _num(s.max_gap_s, ".4f"),
            str(s.n_gaps),
            s.fields,
        )
    console.print(table)
    for line in sanity_lines(rec):
        console.print(escape(line), highlight=False)
    for note in loaded.notes:
        console.print(f"note: {escape(note)}", highlight=False)


def convert_cmd(
    inp: Annotated[Path, typer.Argument(metavar="IN", help="Recording to read (any format)")],
    out: Annotated[Path, typer.Argument(metavar="OUT", help="New path to write (must not exist)")],
    format: Annotated[
        str | None,
        typer.Option("--format", help=f"{', '.join(FORMATS)}; default: ros1 for *.bag"),
    ] = None,
    storage: Annotated[
        str, typer.Option("--storage", help="ROS 2 storage: mcap or sqlite3")
    ] = "mcap",
    in_format: Annotated[
        str, typer.Option("--in-format", help="format of IN: auto, ros1, ros2 or csv")
    ] = "auto",
    topic: Annotated[
        list[str] | None, typer.Option("--topic", help="Topic map of IN. " + TOPIC_HELP)
    ] = None,
) -> None:
    """Convert a recording between ROS 1, ROS 2 (mcap/sqlite3) and CSV, written atomically."""
    if out.exists() or out.is_symlink():
        raise DataError(f"{out} already exists; refusing to overwrite it")
    if format is None and out.suffix != ".bag":
        raise DataError(
            f"cannot guess the output format of {out} from its name; pass --format "
            f"{'|'.join(FORMATS)}"
        )
    fmt = format or guess_output_format(out)
    loaded = read_recording(inp, in_format, parse_topics(topic))
    save_recording(loaded.recording, ensure_parent(out), fmt, storage)
    for note in loaded.notes:  # e.g. which topics were found by type
        typer.echo(f"note: {note}", err=True)
    typer.echo(f"wrote {out} ({fmt}{', ' + storage if fmt == 'ros2' else ''})")
