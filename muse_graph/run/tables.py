"""Terminal (rich), markdown and CSV tables of metrics.json values."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Mapping, Sequence
from typing import Any

from rich.console import Console
from rich.markup import escape
from rich.table import Table

# (metrics.json key, column heading, format)
COLUMNS: tuple[tuple[str, str, str], ...] = (
    ("ate_trans_rmse_m", "ATE [m]", ".3f"),
    ("ate_rot_rmse_deg", "ATE [deg]", ".2f"),
    ("ate_z_rmse_m", "ATE z [m]", ".3f"),
    ("rpe_trans_rmse_m", "RPE 1m [m]", ".3f"),
    ("rpe_rot_rmse_deg", "RPE 1m [deg]", ".2f"),
    ("rpe1s_trans_rmse_m", "RPE 1s [m]", ".3f"),
    ("drift_pct", "drift [%]", ".2f"),
    ("vel_rmse_mps", "vel [m/s]", ".3f"),
    ("nees_mean", "NEES", ".2f"),
    ("runtime_s", "runtime [s]", ".2f"),
    ("realtime_factor", "x realtime", ".0f"),
)


def table_console() -> Console:
    """A console for tables: the terminal's width, or 200 columns when output is piped."""
    probe = Console()
    return probe if probe.is_terminal else Console(width=200)


def fmt(value: Any, spec: str) -> str:
    """A table cell: '-' for a missing or non-finite value."""
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "-"
    return format(value, spec)


def metrics_table(doc: Mapping[str, Any], title: str | None = None) -> Table:
    """A rich table of one run's metrics.json: one row per estimator."""
    table = Table(title=title)
    table.add_column("estimator")
    for _, head, _ in COLUMNS:
        # escape: rich would read "[m]" as a markup tag and drop the unit
        table.add_column(escape(head), justify="right")
    for name, values in doc["estimators"].items():
        table.add_row(name, *(fmt(values.get(k), f) for k, _, f in COLUMNS))
    return table


def rows_of_runs(docs: Sequence[tuple[str, Mapping[str, Any]]]) -> list[dict[str, Any]]:
    """Flatten (run label, metrics.json) pairs into rows {run, sequence, estimator, key: value}."""
    rows = []
    for label, doc in docs:
        for name, values in doc["estimators"].items():
            row: dict[str, Any] = {"run": label, "sequence": doc.get("sequence"), "estimator": name}
            row.update(values)
            rows.append(row)
    return rows


def rich_rows_table(rows: Sequence[Mapping[str, Any]], title: str | None = None) -> Table:
    """A rich table of flattened rows (see :func:`rows_of_runs`)."""
    table = Table(title=title)
    for head in ("run", "estimator"):
        table.add_column(head)
    for _, head, _ in COLUMNS:
        # escape: rich would read "[m]" as a markup tag and drop the unit
        table.add_column(escape(head), justify="right")
    for r in rows:
        table.add_row(
            str(r["run"]), str(r["estimator"]), *(fmt(r.get(k), f) for k, _, f in COLUMNS)
        )
    return table


def markdown_table(rows: Sequence[Mapping[str, Any]]) -> str:
    """GitHub markdown table of flattened rows, the same columns as the terminal table."""
    heads = ["run", "estimator", *(h for _, h, _ in COLUMNS)]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    for r in rows:
        cells = [str(r["run"]), str(r["estimator"]), *(fmt(r.get(k), f) for k, _, f in COLUMNS)]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def csv_table(rows: Sequence[Mapping[str, Any]], keys: Sequence[str]) -> str:
    """CSV of flattened rows with full-precision values (empty cell = not computed)."""
    buf = io.StringIO()
    w = csv.writer(buf)
    cols = ["run", "sequence", "estimator", *keys]
    w.writerow(cols)
    for r in rows:
        w.writerow(["" if r.get(c) is None else r.get(c) for c in cols])
    return buf.getvalue()
