"""The paper's Fig. 2 on slippery rocks, plus the proprioceptive table with slip detection
off and on.

Three configs on one recording: ``rocks_slippery`` (camera on, slip detection on),
``rocks_slippery_no_camera`` (slip on) and ``rocks_slippery_no_camera_no_slip`` (slip off).
The figure is x, y, z against time of the first (ground truth, T265, MUSE, smoother) with the
ATE/RPE tables beside it; the table holds every run, so the two proprioceptive rows for the
filter compare slip detection off and on.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from experiments._study import Study, StudyResult, cli, fig2_figure, study_config
from muse_graph.config import config_from_dict
from muse_graph.run.experiment import load_input

CONFIGS = ("rocks_slippery", "rocks_slippery_no_camera", "rocks_slippery_no_camera_no_slip")


def run(
    out: Path,
    duration: float | None = None,
    force: bool = False,
    quiet: bool = True,
    slippery_start: float | None = None,
) -> StudyResult:
    """Run the study into ``out``.

    duration: seconds of the simulated recording. slippery_start: x (m) where the slippery
    sheet begins, to bring the slips into a short recording (default: the scenario's).
    """
    cfgs = {}
    for name in CONFIGS:
        data = study_config(name, duration).model_dump(mode="json")
        if slippery_start is not None:
            data["dataset"]["simulate"]["options"]["slippery_start"] = slippery_start
        cfgs[name] = config_from_dict(data)
    rec = load_input(cfgs[CONFIGS[0]])  # one recording for all three: a fair ablation
    with Study(out, force, quiet) as st:
        runs = {name: st.run(name, cfg, recording=rec) for name, cfg in cfgs.items()}
        res = runs[CONFIGS[0]]
        fig2_figure(st, res, "Slippery rocks: ground truth vs T265 vs MUSE (+ iSAM2)")
    assert st.result is not None
    return st.result


def proprioceptive_rows(result: StudyResult) -> list[dict[str, Any]]:
    """The filter's rows of the two camera-off runs: slip detection on, then off."""
    return [
        r
        for label in CONFIGS[1:]
        for r in result.rows
        if r["run"] == label and r["estimator"] == "filter"
    ]


if __name__ == "__main__":
    args = cli(__doc__.splitlines()[0], "paper_fig2_slippery")
    print(run(args.out, args.duration, args.force, quiet=False).markdown)
