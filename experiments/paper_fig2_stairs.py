"""The paper's Fig. 2 on stairs: ground truth vs camera (T265) vs MUSE filter (+ smoother).

One run of ``configs/stairs.yaml``; the figure is x, y, z against time with the ATE/RPE tables
beside it, the table every estimator's metrics.
"""

from __future__ import annotations

from pathlib import Path

from experiments._study import Study, StudyResult, cli, fig2_figure, study_config


def run(
    out: Path, duration: float | None = None, force: bool = False, quiet: bool = True
) -> StudyResult:
    """Run the study into ``out`` (see :class:`experiments._study.StudyResult`).

    duration: seconds of the simulated stairs crawl (default: the scenario's own).
    """
    cfg = study_config("stairs", duration, estimators=["camera", "filter", "isam2", "batch"])
    with Study(out, force, quiet) as st:
        res = st.run("stairs", cfg)
        fig2_figure(st, res, "Stairs: ground truth vs T265 vs MUSE (+ iSAM2)")
    assert st.result is not None
    return st.result


if __name__ == "__main__":
    args = cli(__doc__.splitlines()[0], "paper_fig2_stairs")
    print(run(args.out, args.duration, args.force, quiet=False).markdown)
