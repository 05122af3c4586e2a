"""Issue 19: the fixed-lag smoother keeps its tilt on a nominal-realism trot.

Its marginals keep the Jacobians of the point each keyframe left the window at; relinearizing
the poses they tie (at 1e-3, nearly every update) made the window's information inconsistent
and tilt and accelerometer bias walked off together
(``backend.fixed_lag_relinearize_threshold_pose``).
"""

from __future__ import annotations

from typing import Any

import gtsam
import numpy as np
import pytest

from muse_graph.backend import build_problem
from muse_graph.backend.solvers import solve_fixed_lag
from muse_graph.config import Config
from muse_graph.frontend import FilterPipeline
from muse_graph.geometry import quat_to_rot
from muse_graph.run.runner import resolve_robot
from muse_graph.sanitize import check_recording


def _tilt_rms_deg(rec: Any, problem: Any, result: Any) -> float:
    """RMS over keyframes of the roll-pitch part of the world-frame attitude error, deg."""
    gt = rec.groundtruth.interpolate(problem.kf_t_ns)
    err = []
    for q_gt, q in zip(gt.quat, result.keyframes.quat, strict=True):
        w = gtsam.Rot3(quat_to_rot(q) @ quat_to_rot(q_gt).T).xyz()  # small: world x, y = tilt
        err.append(np.hypot(w[0], w[1]))
    return float(np.degrees(np.sqrt(np.mean(np.square(err)))))


@pytest.mark.slow
def test_the_fixed_lag_keeps_its_tilt_on_a_nominal_trot(sim: Any) -> None:
    # Dev seed 0, realism nominal: 0.50 deg RMS (isam2 0.34); 3.8 with the poses relinearized
    # at isam2's 1e-3, which shows the check can fail.
    rec, _ = check_recording(sim("flat_trot", duration=10.0))
    cfg = Config()
    robot, rec = resolve_robot(cfg, rec)
    track = FilterPipeline(robot, cfg.frontend).run(rec).track()
    tilt = {}
    for pose in (0.1, None):
        bcfg = cfg.backend.model_copy(update={"fixed_lag_relinearize_threshold_pose": pose})
        problem = build_problem(rec, bcfg, track)
        tilt[pose] = _tilt_rms_deg(rec, problem, solve_fixed_lag(problem, bcfg)[0])
    assert tilt[0.1] < 1.0, f"fixed_lag tilt RMS {tilt[0.1]:.2f} deg"
    assert tilt[None] > 2 * tilt[0.1], f"poses relinearized at 1e-3: {tilt[None]:.2f} deg"
