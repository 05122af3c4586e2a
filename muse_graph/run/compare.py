"""``muse-graph compare DIR...``: one table across run folders, markdown/CSV export, bar chart."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from muse_graph.errors import ConfigError
from muse_graph.run.results import ESTIMATOR_METRIC_KEYS, read_metrics
from muse_graph.run.tables import csv_table, markdown_table, rows_of_runs


@dataclass(frozen=True)
class Comparison:
    """Runs side by side. rows: one per (run, estimator), keys of metrics.json plus run,
    sequence and estimator. labels: the run labels (folder names, made unique)."""

    labels: list[str]
    rows: list[dict[str, Any]]

    def markdown(self) -> str:
        """The table as GitHub markdown."""
        return markdown_table(self.rows)

    def csv(self) -> str:
        """The table as CSV with every metrics.json key at full precision."""
        return csv_table(self.rows, ESTIMATOR_METRIC_KEYS)

    def values(self, key: str) -> dict[str, dict[str, float | None]]:
        """run label -> estimator -> value of ``key`` (for bar charts)."""
        out: dict[str, dict[str, float | None]] = {lab: {} for lab in self.labels}
        for r in self.rows:
            out[r["run"]][r["estimator"]] = r.get(key)
        return out


def _labels(dirs: Sequence[Path]) -> list[str]:
    """Folder names, with the parent prepended where two runs share a name."""
    names = [d.name or str(d) for d in dirs]
    if len(set(names)) == len(names):
        return names
    return [str(d) for d in dirs]


def load_comparison(dirs: Sequence[Path]) -> Comparison:
    """Read every run folder's metrics.json (ConfigError naming a folder that is not a run)."""
    if not dirs:
        raise ConfigError("compare needs at least one run folder")
    dirs = [Path(d) for d in dirs]
    for d in dirs:
        if not d.is_dir():
            raise ConfigError(f"run folder not found: {d}")
    labels = _labels(dirs)
    docs = [(lab, read_metrics(d)) for lab, d in zip(labels, dirs, strict=True)]
    return Comparison(labels, rows_of_runs(docs))


def _check_metric(key: str) -> None:
    if key not in ESTIMATOR_METRIC_KEYS:
        raise ConfigError(
            f"unknown metric {key!r}; choose one of {', '.join(ESTIMATOR_METRIC_KEYS)}"
        )


def has_values(comp: Comparison, key: str) -> bool:
    """True when at least one run and estimator has a value of ``key`` (runs without ground
    truth have no ATE/RPE). An unknown key is a ConfigError."""
    _check_metric(key)
    return any(v is not None for per in comp.values(key).values() for v in per.values())


def write_bar_chart(
    comp: Comparison,
    stem: Path,
    key: str = "ate_trans_rmse_m",
    formats: Sequence[str] = ("png", "pdf"),
    dpi: int = 200,
) -> list[Path]:
    """Bars of ``key`` per run and estimator, saved as ``stem.png`` / ``stem.pdf``."""
    from muse_graph.plots import COLUMN_WIDTH_IN, new_figure, paper_style, plot_metric_bars
    from muse_graph.run.tables import COLUMNS

    _check_metric(key)
    head = next((h for k, h, _ in COLUMNS if k == key), key)
    from muse_graph.plots import save_figure

    with paper_style():
        width = max(COLUMN_WIDTH_IN, 0.9 * len(comp.labels) + 1.0)
        fig = new_figure(width, 2.4)
        ax = fig.add_subplot()
        plot_metric_bars(ax, comp.values(key), head)
        return save_figure(fig, stem, formats, dpi)
