"""The paper's Fig. 2 on stairs: ground truth vs camera (T265) vs MUSE filter (+ smoother).

One run of ``configs/stairs.yaml``; the figure is x, y, z against time with the ATE/RPE tables
beside it, the table every estimator's metrics.
"""

from __future__ import annotations

from pathlib import Path

from experiments._study import Study, StudyResult, cli, study_config
from muse_graph.plots import DOUBLE_WIDTH_IN, new_figure, paper_style, plot_xyz_with_tables
from muse_graph.run_figures import fig2_tables, xyz_series

SHOWN = ("groundtruth", "camera", "filter", "isam2")


def run(
    out: Path, duration: float | None = None, force: bool = False, quiet: bool = True
) -> StudyResult:
    """Run the study into ``out`` (see :class:`experiments._study.StudyResult`).

    duration: seconds of the simulated stairs crawl (default: the scenario's own).
    """
    cfg = study_config("stairs", duration, estimators=["camera", "filter", "isam2", "batch"])
    with Study(out, force, quiet) as st:
        res = st.run("stairs", cfg)
        series = xyz_series(res.aligned, res.t0_ns, SHOWN)
        shown_metrics = {n: m for n, m in res.metrics["estimators"].items() if n in SHOWN}
        with paper_style():
            fig = new_figure(DOUBLE_WIDTH_IN, 3.2)
            plot_xyz_with_tables(fig, series, fig2_tables(shown_metrics), t0_s=0.0)
            fig.suptitle("Stairs: ground truth vs T265 vs MUSE (+ iSAM2)", fontsize=8)
            st.figure(fig)
    assert st.result is not None
    return st.result


if __name__ == "__main__":
    args = cli(__doc__.splitlines()[0], "paper_fig2_stairs")
    print(run(args.out, args.duration, args.force, quiet=False).markdown)
