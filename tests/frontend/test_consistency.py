"""Issue 17: the filter's position covariance is consistent with its error (position NEES).

The NEES is the evaluation's (``metrics.json``), with the first pose aligned: the filter's
covariance is that of its own world frame, fixed at its first pose (P0 = 1e-6 m²), whereas the
se3 ATE alignment moves the start by about half the final drift, an error no causal covariance
can hold (BENCHMARKS.md, issue 17, gives both).
"""

from __future__ import annotations

import numpy as np

from muse_graph.config import EvaluationConfig, FrontendConfig
from muse_graph.frontend import FilterPipeline
from muse_graph.metrics import Trajectory, ate, nees_values
from muse_graph.robot import load_robot
from muse_graph.run.evaluation import score


def test_position_nees_of_a_trot_is_consistent(sim) -> None:
    # Nominal realism, dev seeds 0-2, 20-s flat trots with the camera. Without the legs' slow
    # error (fusion.leg_drift_std 0) the NEES was 39 (median of 10 seeds), with it 3.7.
    robot = load_robot("aliengo")
    ev = EvaluationConfig(alignment="origin")
    nees = []
    for seed in (0, 1, 2):
        rec = sim("flat_trot", duration=20.0, seed=seed)
        est = FilterPipeline(robot, FrontendConfig()).run(rec).to_trajectory()
        value = score(Trajectory.from_groundtruth(rec), est, ev).values["nees_mean"]
        assert value is not None, f"seed {seed}: no NEES (no covariances?)"
        nees.append(value)
    med = float(np.median(nees))
    # [0.5, 2] x 3 dof: the consistency band for the median
    assert 1.5 <= med <= 6.0, f"position NEES median {med:.2f} outside [1.5, 6]: {nees}"


def test_position_nees_grows_with_the_error_camera_off(sim) -> None:
    # Camera off, the same recordings. The position error grows with the distance walked
    # through the attitude error (the IMU's tilt offset, the gyro-only heading), which the
    # velocity updates cannot average away; the covariance must grow with it. Without the
    # attitude-error part (fusion.tilt_offset_std and yaw_drift_density 0) the NEES over the
    # last third was 5.6, 14.1, 10.8 on seeds 0-2; with it 1.4, 3.4, 5.7.
    robot = load_robot("aliengo")
    nees = []
    for seed in (0, 1, 2):
        rec = sim("flat_trot", duration=20.0, seed=seed)
        est = FilterPipeline(robot, FrontendConfig(camera=False)).run(rec).to_trajectory()
        a = ate(Trajectory.from_groundtruth(rec), est, align="origin", max_diff=0.01)
        assert a.est.covariances is not None, f"seed {seed}: no covariances"
        t = (a.ref.t_ns - a.ref.t_ns[0]) * 1e-9
        late = t >= 2.0 * t[-1] / 3.0
        e = (a.ref.positions - a.est.positions)[late]
        vals = nees_values(e, a.est.covariances[late, :3, :3])
        nees.append(float(vals.mean()))
    med = float(np.median(nees))
    assert 1.5 <= med <= 6.0, f"camera-off position NEES (last third) median {med:.2f}: {nees}"


def test_attitude_error_changes_the_covariance_not_the_estimate(sim) -> None:
    # docs/frontend.md §7.6: the filter keeps its gain, so the estimate is the same bit for bit,
    # and the reported covariance is P + D with D a covariance (positive semi-definite)
    robot = load_robot("aliengo")
    rec = sim("flat_trot", duration=20.0, seed=0)
    on = FilterPipeline(robot, FrontendConfig(camera=False)).run(rec)
    cfg = FrontendConfig(camera=False)
    cfg = cfg.model_copy(
        update={
            "fusion": cfg.fusion.model_copy(
                update={"tilt_offset_std": 0.0, "yaw_drift_density": 0.0}
            )
        }
    )
    off = FilterPipeline(robot, cfg).run(rec)
    assert np.array_equal(on.position, off.position), "the attitude-error part moved the estimate"
    assert np.array_equal(on.quat, off.quat), "the attitude-error part moved the attitude"
    eig = np.linalg.eigvalsh(on.cov_p - off.cov_p)
    assert eig.min() > -1e-12, f"P + D - P is not positive semi-definite: {eig.min():.2e}"
    grow = np.trace(on.cov_p[-1]) / np.trace(off.cov_p[-1])
    # 7.5 on this seed (camera off: the heading error grows with the path)
    assert grow > 3.0, f"after 20 s of trot the attitude error adds too little: x{grow:.2f}"
