"""Filter versus smoother: every scenario x {filter, isam2, batch, fixed_lag}.

One run per scenario (camera on, default settings). The table holds every metric; the figure
shows the ATE of each estimator per scenario as grouped bars.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

from experiments._study import Study, StudyResult, cli, study_config
from muse_graph.config import config_from_dict
from muse_graph.plots import DOUBLE_WIDTH_IN, new_figure, paper_style, plot_metric_bars
from muse_graph.run.tables import COLUMNS

SCENARIOS = ("static", "flat_trot", "stairs_crawl", "rocks_slippery_trot", "long_trot")
ESTIMATORS = ["filter", "isam2", "batch", "fixed_lag"]


def run(
    out: Path,
    duration: float | None = None,
    force: bool = False,
    quiet: bool = True,
    scenarios: Sequence[str] = SCENARIOS,
    metric: str = "ate_trans_rmse_m",
) -> StudyResult:
    """Run the study into ``out``: ``scenarios`` (default all five), ``duration`` s each."""
    base = study_config("flat_trot", duration, estimators=ESTIMATORS)
    with Study(out, force, quiet) as st:
        for scenario in scenarios:
            data = base.model_dump(mode="json")
            data["dataset"]["simulate"]["scenario"] = scenario
            st.run(scenario, config_from_dict(data))
        values = {
            lab: {n: r.metrics["estimators"][n].get(metric) for n in ESTIMATORS}
            for lab, r in st.runs.items()
        }
        with paper_style():
            fig = new_figure(DOUBLE_WIDTH_IN, 2.4)
            ax = fig.add_subplot()
            heading = next((h for k, h, _ in COLUMNS if k == metric), metric)
            plot_metric_bars(ax, values, heading)
            fig.suptitle("Filter vs smoother across scenarios", fontsize=8)
            st.figure(fig)
    assert st.result is not None
    return st.result


if __name__ == "__main__":
    args = cli(__doc__.splitlines()[0], "filter_vs_smoother")
    print(run(args.out, args.duration, args.force, quiet=False).markdown)
