"""No estimator reads the simulator's truth (issue 15, leak test).

Every number under the recording's meta ``simulation:`` is scaled by 10, every other noise key
in the meta is removed, the camera's ``pose_var`` is scaled by 10 and the ground truth (pose
stream and foot labels) is deleted. Each estimator's trajectory must not change by a single
bit: its noise comes from the run config's ``sensors:`` and its start from the log.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from muse_graph.config import ESTIMATORS, Config
from muse_graph.recording import Recording
from muse_graph.run.runner import run_estimators
from muse_graph.simulate import simulate

NAMES = list(ESTIMATORS)


def _scaled(value: Any) -> Any:
    """Every int or float inside ``value`` (nested dicts and lists) times 10."""
    if isinstance(value, bool | str) or value is None:
        return value
    if isinstance(value, int | float):
        return value * 10
    if isinstance(value, dict):
        return {k: _scaled(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_scaled(v) for v in value]
    return value


def _tampered(rec: Recording) -> Recording:
    extra = {k: v for k, v in rec.meta.extra.items() if "noise" not in k and k != "simulation"}
    extra["simulation"] = _scaled(rec.meta.extra["simulation"])
    meta = dataclasses.replace(rec.meta, extra=extra)
    cam = rec.camera
    assert cam is not None and cam.pose_var is not None, "the simulated camera reports variances"
    cam = dataclasses.replace(cam, pose_var=cam.pose_var * 10.0)
    feet = rec.feet
    if feet is not None:
        feet = dataclasses.replace(feet, gt_contact=None, gt_slip=None)
    return dataclasses.replace(rec, meta=meta, camera=cam, feet=feet, groundtruth=None)


@pytest.fixture(scope="module")
def runs() -> tuple[dict[str, Any], dict[str, Any]]:
    # 7 s of the slippery rocks: camera, slips and an initial rest, every estimator runs.
    rec = simulate("rocks_slippery_trot", duration=7.0, seed=3)
    assert rec.groundtruth is not None and "imu_noise" in rec.meta.extra["simulation"]
    cfg = Config()
    cfg.peers.lag_s = 0.5  # shorter peer windows keep the test fast; both runs use the same
    a = run_estimators(rec, cfg, NAMES)
    b = run_estimators(_tampered(rec), cfg, NAMES)
    return a.trajectories, b.trajectories


@pytest.mark.parametrize("name", NAMES)
def test_trajectory_unchanged_bit_for_bit(
    runs: tuple[dict[str, Any], dict[str, Any]], name: str
) -> None:
    a, b = runs
    assert name in a and name in b, f"{name} did not run"
    ta, tb = a[name], b[name]
    assert np.array_equal(ta.t_ns, tb.t_ns), f"{name}: timestamps changed"
    assert np.array_equal(ta.positions, tb.positions), (
        f"{name}: positions moved by up to {np.abs(ta.positions - tb.positions).max():.3g} m "
        "when only the simulator's truth changed"
    )
    assert np.array_equal(ta.quats, tb.quats), f"{name}: attitudes changed"


def test_anchor_mode_ignores_the_cameras_variances() -> None:
    """Anchor mode is where ``use_pose_var`` would read the camera's (simulated, exact)
    variances: off by default, so scaling them by 10 must not move the smoother."""
    rec = simulate("rocks_slippery_trot", duration=7.0, seed=3)
    cfg = Config()
    cfg.backend.camera.mode = "anchor"
    assert not cfg.backend.camera.use_pose_var, "no estimator uses a recording's variances"
    a = run_estimators(rec, cfg, ["isam2"]).trajectories["isam2"]
    b = run_estimators(_tampered(rec), cfg, ["isam2"]).trajectories["isam2"]
    assert np.array_equal(a.positions, b.positions), (
        f"anchor-mode isam2 moved by {np.abs(a.positions - b.positions).max():.3g} m"
    )
    cfg.backend.camera.use_pose_var = True  # opting in must read them: the test can fail
    c = run_estimators(_tampered(rec), cfg, ["isam2"]).trajectories["isam2"]
    assert not np.array_equal(a.positions, c.positions), "use_pose_var had no effect"
