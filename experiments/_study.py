"""What every study shares: an atomic study folder of runs, a table and a figure."""

from __future__ import annotations

import argparse
import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from muse_graph.config import Config, config_from_dict, load_config
from muse_graph.plots import DOUBLE_WIDTH_IN, new_figure, paper_style, plot_xyz_with_tables
from muse_graph.recording import Recording
from muse_graph.run.experiment import RunResult, run_experiment
from muse_graph.run.figures import fig2_tables, xyz_series
from muse_graph.run.results import ESTIMATOR_METRIC_KEYS, atomic_run_dir
from muse_graph.run.tables import csv_table, markdown_table, rows_of_runs

ROOT = Path(__file__).resolve().parents[1]
# the shipped configs of a source checkout; $MUSE_GRAPH_CONFIGS points elsewhere
CONFIGS = Path(os.environ.get("MUSE_GRAPH_CONFIGS") or ROOT / "configs")


@dataclass
class StudyResult:
    """A finished study. out_dir holds ``runs/<label>/`` (full run folders), ``table.md``,
    ``table.csv`` and ``figure.png`` / ``figure.pdf``. rows: the table's rows (run, sequence,
    estimator and every metrics.json key). runs: label -> RunResult (paths under out_dir)."""

    out_dir: Path
    rows: list[dict[str, Any]]
    figures: list[Path]
    runs: dict[str, RunResult] = field(default_factory=dict)

    @property
    def markdown(self) -> str:
        """The table as markdown."""
        return markdown_table(self.rows)


def study_config(
    name: str,
    duration: float | None,
    overrides: Sequence[str] = (),
    run_figures: bool = False,
    **changes: Any,
) -> Config:
    """A shipped config (configs/<name>.yaml) with a duration, overrides and top-level changes.

    run_figures: also write each run's own figures (off by default: the study makes its own
    figure, and the per-run figures cost more than the estimators on short recordings).
    """
    cfg = load_config(CONFIGS / f"{name}.yaml", list(overrides))
    data = cfg.model_dump(mode="json")
    if duration is not None and data["dataset"]["simulate"] is not None:
        data["dataset"]["simulate"]["duration"] = duration
    for key, value in changes.items():
        data[key] = value
    data["outputs"]["progress"] = False
    data["outputs"]["figures"] = run_figures
    return config_from_dict(data)


class Study:
    """Context manager: runs configs inside an atomic study folder, then writes the table.

    Usage::

        with Study(out, force) as st:
            st.run("stairs", cfg)            # -> RunResult
            st.figure(fig)                   # saves figure.png / figure.pdf
        result = st.result
    """

    def __init__(self, out: Path, force: bool = False, quiet: bool = True) -> None:
        self.out = Path(out)
        self.force = force
        self.quiet = quiet
        self.runs: dict[str, RunResult] = {}
        self.figures: list[Path] = []
        self._ctx: Any = None
        self.tmp: Path | None = None
        self.result: StudyResult | None = None

    def __enter__(self) -> Study:
        self._ctx = atomic_run_dir(self.out, self.force)
        self.tmp = self._ctx.__enter__()
        return self

    def run(self, label: str, cfg: Config, recording: Recording | None = None) -> RunResult:
        """Run one config into ``runs/<label>``."""
        assert self.tmp is not None
        res = run_experiment(
            cfg, out=self.tmp / "runs" / label, recording=recording, quiet=self.quiet
        )
        self.runs[label] = res
        return res

    def figure(self, fig: Any, stem: str = "figure") -> None:
        """Save the study's figure as PNG and PDF."""
        from muse_graph.plots import save_figure

        assert self.tmp is not None
        self.figures += [self.out / p.name for p in save_figure(fig, self.tmp / stem)]

    def __exit__(self, *exc: Any) -> bool | None:
        assert self.tmp is not None
        if exc[0] is None:
            rows = rows_of_runs([(lab, r.metrics) for lab, r in self.runs.items()])
            (self.tmp / "table.md").write_text(markdown_table(rows))
            (self.tmp / "table.csv").write_text(csv_table(rows, ESTIMATOR_METRIC_KEYS))
            runs = {
                lab: _moved(r, self.tmp, self.out) for lab, r in self.runs.items()
            }  # paths as they will be after the rename
            self.result = StudyResult(self.out, rows, self.figures, runs)
        return self._ctx.__exit__(*exc)


FIG2_SHOWN = ("groundtruth", "camera", "filter", "isam2")


def fig2_figure(st: Study, res: RunResult, title: str) -> None:
    """Add the paper's Fig. 2 (x, y, z against time with ATE/RPE tables) of one run to a study:
    ground truth, camera, MUSE filter and iSAM2, at double column width."""
    series = xyz_series(res.aligned, res.t0_ns, FIG2_SHOWN)
    shown = {n: m for n, m in res.metrics["estimators"].items() if n in FIG2_SHOWN}
    with paper_style():
        fig = new_figure(DOUBLE_WIDTH_IN, 3.2)
        plot_xyz_with_tables(fig, series, fig2_tables(shown), t0_s=0.0)
        fig.suptitle(title, fontsize=8)
        st.figure(fig)


def _moved(r: RunResult, tmp: Path, out: Path) -> RunResult:
    r.out_dir = out / r.out_dir.relative_to(tmp)
    r.figures = [out / p.relative_to(tmp) for p in r.figures]
    return r


def cli(description: str, default_out: str) -> argparse.Namespace:
    """Common command line of the studies: --out, --duration, --force."""
    ap = argparse.ArgumentParser(description=description)
    ap.add_argument("--out", type=Path, default=Path("results") / default_out)
    ap.add_argument("--duration", type=float, default=None, help="seconds per recording")
    ap.add_argument("--force", action="store_true", help="replace an existing --out")
    return ap.parse_args()
