"""A sweep's tables: one row per run and estimator, and the seed spread per swept setting.

- ``runs.csv``: run_id, recording, seed, every swept key, estimator and the chosen metrics at
  full precision (one row per table point and estimator).
- ``table.csv`` / ``table.md``: grouped over seeds by (recording, swept values, estimator): n and,
  per metric, mean, sample std (n - 1 in the denominator; empty for n = 1), min and max.
  Null metrics (not computed) are left out of the statistics; n counts the runs that have one.
  An estimator that failed in a partial run (exit 3: the others' results are kept) is a row
  without metrics; the tables count it in ``failed`` (table.md: "n (k failed)").
"""

from __future__ import annotations

import csv
import io
import json
import math
import statistics
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from muse_graph.run.results import read_metrics
from muse_graph.run.tables import COLUMNS
from muse_graph.sweep.plan import RunPoint
from muse_graph.sweep.runner import is_finished

STATS = ("mean", "std", "min", "max")
RUNTIME_KEYS = ("runtime_s", "realtime_factor", "compile_s")


def value_text(value: Any) -> str:
    """A swept value as a table cell: YAML-like (true, 0.1, [0.1, 0.0, 0.0], text)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if value is None:
        return "null"
    if isinstance(value, int | float | str):
        return str(value)
    return json.dumps(value)


def collect_rows(
    points: Sequence[RunPoint],
    sweep_dir: Path,
    metrics: Sequence[str],
    estimators: Sequence[str] | None = None,
) -> list[dict[str, Any]]:
    """One row per (point, estimator) of every finished run: keys run_id, recording, seed,
    params (swept key -> value), estimator and each metric (None when not computed)."""
    rows: list[dict[str, Any]] = []
    docs: dict[str, dict[str, Any]] = {}
    for p in points:
        run_dir = p.run_dir(sweep_dir)
        if not is_finished(run_dir):
            continue
        if p.run_id not in docs:
            docs[p.run_id] = read_metrics(run_dir)
        for name, values in docs[p.run_id]["estimators"].items():
            if estimators is not None and name not in estimators:
                continue
            row: dict[str, Any] = {
                "run_id": p.run_id,
                "recording": p.recording,
                "seed": p.seed,
                "params": dict(p.params),
                "estimator": name,
            }
            row.update({m: values.get(m) for m in metrics})
            rows.append(row)
        for name in docs[p.run_id].get("failures") or {}:
            # A partial run's failed estimator: a row without metrics, counted as failed.
            if estimators is not None and name not in estimators:
                continue
            row = {
                "run_id": p.run_id,
                "recording": p.recording,
                "seed": p.seed,
                "params": dict(p.params),
                "estimator": name,
                "failed": True,
            }
            row.update(dict.fromkeys(metrics))
            rows.append(row)
    return rows


def _finite(v: Any) -> bool:
    return isinstance(v, int | float) and not isinstance(v, bool) and math.isfinite(v)


def summarize(
    rows: Sequence[Mapping[str, Any]], swept: Sequence[str], metrics: Sequence[str]
) -> list[dict[str, Any]]:
    """Rows grouped over seeds by (recording, swept values, estimator), first-seen order.

    Each summary row: recording, params, estimator, n (runs in the group), seeds, and for each
    metric ``<metric>_mean``, ``_std``, ``_min``, ``_max`` (None without values; std None for
    fewer than two).
    """
    groups: dict[tuple[str, ...], list[Mapping[str, Any]]] = {}
    for r in rows:
        key = (
            str(r["recording"]),
            *(value_text(r["params"].get(k)) for k in swept),
            str(r["estimator"]),
        )
        groups.setdefault(key, []).append(r)
    out: list[dict[str, Any]] = []
    for members in groups.values():
        first = members[0]
        s: dict[str, Any] = {
            "recording": first["recording"],
            "params": dict(first["params"]),
            "estimator": first["estimator"],
            "n": len(members),
            "failed": sum(bool(m.get("failed")) for m in members),
            "seeds": [m["seed"] for m in members if m["seed"] is not None],
        }
        for m in metrics:
            vals = [float(r[m]) for r in members if _finite(r.get(m))]
            s[f"{m}_mean"] = statistics.fmean(vals) if vals else None
            s[f"{m}_std"] = statistics.stdev(vals) if len(vals) > 1 else None
            s[f"{m}_min"] = min(vals) if vals else None
            s[f"{m}_max"] = max(vals) if vals else None
        out.append(s)
    return out


def _cell(v: Any) -> str:
    return "" if v is None else repr(v) if isinstance(v, float) else str(v)


def runs_csv(
    rows: Sequence[Mapping[str, Any]], swept: Sequence[str], metrics: Sequence[str]
) -> str:
    """``runs.csv``: one row per (point, estimator), metrics at full precision."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(["run_id", "recording", "seed", *swept, "estimator", *metrics])
    for r in rows:
        params = [value_text(r["params"].get(k)) for k in swept]
        w.writerow(
            [r["run_id"], r["recording"], _cell(r["seed"]), *params, r["estimator"]]
            + [_cell(r.get(m)) for m in metrics]
        )
    return buf.getvalue()


def table_csv(
    summary: Sequence[Mapping[str, Any]], swept: Sequence[str], metrics: Sequence[str]
) -> str:
    """``table.csv``: the seed statistics per group at full precision."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    stat_cols = [f"{m}_{s}" for m in metrics for s in STATS]
    w.writerow(["recording", *swept, "estimator", "n", *stat_cols, "failed"])
    for r in summary:
        params = [value_text(r["params"].get(k)) for k in swept]
        w.writerow(
            [r["recording"], *params, r["estimator"], r["n"]]
            + [_cell(r[c]) for c in stat_cols]
            + [r.get("failed", 0)]
        )
    return buf.getvalue()


def _spec(metric: str) -> str:
    return next((f for k, _, f in COLUMNS if k == metric), ".4g")


def metric_heading(metric: str) -> str:
    """A metric's column heading with its unit (the run tables' heading where there is one)."""
    return next((h for k, h, _ in COLUMNS if k == metric), metric)


def short_names(keys: Sequence[str]) -> dict[str, str]:
    """Each dotted key by its last part, or more parts where the last ones would collide."""
    out: dict[str, str] = {}
    for k in keys:
        parts = k.split(".")
        n = 1
        while n < len(parts) and sum(o.split(".")[-n:] == parts[-n:] for o in keys) > 1:
            n += 1
        out[k] = ".".join(parts[-n:])
    return out


def summary_cells(
    summary: Sequence[Mapping[str, Any]], swept: Sequence[str], metrics: Sequence[str]
) -> tuple[list[str], list[list[str]]]:
    """Headings and text cells of the summary: each metric as ``mean ± std`` (the mean alone
    for n = 1, '-' without values), swept keys by their short names."""
    names = short_names(swept)
    heads = ["recording", *(names[k] for k in swept), "estimator", "n"]
    heads += [metric_heading(m) for m in metrics]
    body = []
    for r in summary:
        cells = [str(r["recording"]), *(value_text(r["params"].get(k)) for k in swept)]
        failed = int(r.get("failed", 0))
        # Partial runs' failed estimators count in n, without metrics: said in the cell.
        cells += [str(r["estimator"]), f"{r['n']} ({failed} failed)" if failed else str(r["n"])]
        for m in metrics:
            mean, std = r[f"{m}_mean"], r[f"{m}_std"]
            spec = _spec(m)
            if mean is None:
                cells.append("-")
            elif std is None:
                cells.append(format(mean, spec))
            else:
                cells.append(f"{format(mean, spec)} ± {format(std, spec)}")
        body.append(cells)
    return heads, body


def table_markdown(
    summary: Sequence[Mapping[str, Any]],
    swept: Sequence[str],
    metrics: Sequence[str],
    title: str | None = None,
) -> str:
    """``table.md``: one line per group (see :func:`summary_cells`)."""
    heads, body = summary_cells(summary, swept, metrics)
    lines = [f"## {title}", ""] if title else []
    lines += ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    lines += ["| " + " | ".join(cells) + " |" for cells in body]
    return "\n".join(lines) + "\n"


def write_tables(
    sweep_dir: Path,
    rows: Sequence[Mapping[str, Any]],
    summary: Sequence[Mapping[str, Any]],
    swept: Sequence[str],
    metrics: Sequence[str],
    title: str | None = None,
) -> list[Path]:
    """Write runs.csv, table.csv and table.md into ``sweep_dir``; returns their paths."""
    sweep_dir = Path(sweep_dir)
    files = {
        "runs.csv": runs_csv(rows, swept, metrics),
        "table.csv": table_csv(summary, swept, metrics),
        "table.md": table_markdown(summary, swept, metrics, title),
    }
    paths = []
    for name, text in files.items():
        path = sweep_dir / name
        tmp = path.with_name(f".{name}.tmp")
        tmp.write_text(text)
        tmp.replace(path)
        paths.append(path)
    return paths
