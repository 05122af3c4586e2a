"""The real iCub log in data/icub_com_sinusoid through the normal run path (run_experiment).

The robot stands in double support for 20.1 s while its centre of mass sways (~7 cm); Vicon
gives the ground truth. What holds today (measured at the commit that added this file):

- the filter completes with finite output, but its ATE is 0.929 m for a robot that never takes
  a step (issue 18: absolute contact/slip thresholds flag "only slipping" for 9.5 of 20 s);
- fixed_lag completes, ATE 0.0133 m;
- isam2 stops at t = 2.6 s with "indeterminant system near x33" and batch with GTSAM's raw
  "Indeterminate linear system" RuntimeError (issue 19: keyframes a fraction of a millisecond
  apart after the log's timing gaps).

The bug-documenting values are stated here, not asserted; the targets of issues 18 and 19 are
strict xfails, so they flip to failures (to be turned into plain tests) when fixed.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from muse_graph.backend.errors import SmootherError
from muse_graph.config import config_from_dict
from muse_graph.experiment import RunResult, run_experiment
from muse_graph.io import load_recording
from muse_graph.metrics.errors import MetricsError

DATA = Path(__file__).resolve().parents[2] / "data" / "icub_com_sinusoid"


def _run(tmp: Path, estimators: list[str]) -> RunResult:
    cfg = config_from_dict(
        {
            "dataset": {"path": str(DATA)},
            "estimators": estimators,
            "outputs": {"figures": False},
        }
    )
    return run_experiment(cfg, out=tmp / "run", quiet=True)


@pytest.fixture(scope="module")
def filter_run(tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    return _run(tmp_path_factory.mktemp("icub"), ["filter", "fixed_lag"])


def _assert_finite_and_scored(res: RunResult, name: str) -> float:
    traj = res.trajectories[name]
    assert len(traj) > 100, f"{name}: only {len(traj)} poses on a 20-s log"
    span = (traj.t_ns[-1] - traj.t_ns[0]) * 1e-9
    assert span > 19.0, f"{name}: trajectory covers {span:.1f} s of the 20.1-s log"
    assert np.isfinite(traj.positions).all() and np.isfinite(traj.quats).all(), name
    ate = res.metrics["estimators"][name]["ate_trans_rmse_m"]
    assert ate is not None and np.isfinite(ate), f"{name}: ATE {ate}"
    return float(ate)


def test_the_vendored_log_is_what_data_readme_says() -> None:
    rec = load_recording(DATA)
    assert abs(rec.duration_s - 20.1) < 0.1, f"duration {rec.duration_s:.2f} s"
    assert rec.meta.legs == {"L": "l_sole", "R": "r_sole"}
    assert rec.camera is None, "the iCub log has no camera"
    assert rec.feet is not None and rec.feet.force is None, "normal forces only"
    assert rec.groundtruth is not None and len(rec.joints.names) == 26
    steps = np.diff(rec.imu.t_ns) * 1e-9
    assert steps.min() < 1e-4 and steps.max() > 0.15, "real jitter: 46 µs … 0.17 s steps"
    # Standing in double support, the two normal forces carry the weight: the URDF's link
    # masses sum to 33.08 kg, m g = 324 N (within 5 %: force estimates, accelerations of the sway).
    mass = sum(map(float, re.findall(r'<mass value="([^"]+)"', (DATA / "icub.urdf").read_text())))
    assert rec.feet.normal_force is not None
    total = rec.feet.normal_force.sum(axis=1)
    mg = mass * 9.81
    assert np.abs(total / mg - 1).max() < 0.05, (
        f"total normal force {total.mean():.0f} N vs {mg:.0f}"
    )
    assert (DATA / "LICENSE").read_text().startswith("BSD 3-Clause License"), "LICENSE kept"


def test_the_filter_completes_with_finite_output(filter_run: RunResult) -> None:
    # ATE today: 0.929 m (issue 18). Not asserted: a tolerance here would only pin the bug.
    _assert_finite_and_scored(filter_run, "filter")


@pytest.mark.xfail(
    strict=True,
    reason="issue 18: absolute contact/slip thresholds; the filter's ATE is 0.929 m on a robot "
    "standing still (target: <= 1 cm at defaults)",
)
def test_filter_ate_meets_the_issue_18_target(filter_run: RunResult) -> None:
    ate = filter_run.metrics["estimators"]["filter"]["ate_trans_rmse_m"]
    assert ate <= 0.01, f"filter ATE {ate:.3f} m > 1 cm on the real iCub standing"


def test_the_fixed_lag_smoother_completes_with_finite_output(filter_run: RunResult) -> None:
    # ATE today: 0.0133 m. Issue 19's target (isam2 <= 5 mm) is stated for isam2.
    _assert_finite_and_scored(filter_run, "fixed_lag")


@pytest.mark.xfail(
    strict=True,
    raises=(SmootherError, MetricsError),
    reason="issue 19: iSAM2 stops at t=2.6 s, 'indeterminant system near x33', on keyframes "
    "a fraction of a millisecond apart after the log's timing gaps (with the issue-17 front "
    "end it completes, but its marginal covariance is non-finite at keyframe 110)",
)
def test_isam2_completes_with_finite_output(tmp_path: Path) -> None:
    res = _run(tmp_path, ["isam2", "isam2_online"])
    _assert_finite_and_scored(res, "isam2")
    _assert_finite_and_scored(res, "isam2_online")


@pytest.mark.xfail(
    strict=True,
    raises=(RuntimeError, SmootherError),
    reason="issue 19: batch LM hits GTSAM's 'Indeterminate linear system' near b33 (same "
    "keyframe spacing as isam2); the raw RuntimeError also escapes the CLI as a traceback",
)
def test_batch_completes_with_finite_output(tmp_path: Path) -> None:
    res = _run(tmp_path, ["batch"])
    _assert_finite_and_scored(res, "batch")
