"""Issue 17: configs/muse_paper.yaml runs the paper's method (docs/frontend.md §10)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from muse_graph.config import FrontendConfig, load_config
from muse_graph.frontend import FilterPipeline
from muse_graph.metrics import Trajectory, ate
from muse_graph.robot import load_robot

PAPER = Path(__file__).resolve().parents[2] / "configs" / "muse_paper.yaml"


def paper_frontend(**changes) -> FrontendConfig:
    """The paper config's front end with top-level keys or whole sub-sections merged in."""
    data = load_config(PAPER).frontend.model_dump()
    for key, value in changes.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) else value
    return FrontendConfig(**data)


def test_paper_config_sets_the_paper_options() -> None:
    cfg = paper_frontend()
    assert cfg.attitude.gravity_reference == "constant", "paper NLO: constant gravity reference"
    assert cfg.slip.mode == "inflate", "paper slip: inflate R1, keep the slipping legs"
    assert cfg.fusion.camera_position_drift == 0 and cfg.fusion.camera_climb_drift == 0, (
        "paper R3 is white: no consider drift"
    )
    assert cfg.fusion.tilt_offset_std == 0 and cfg.fusion.yaw_drift_density == 0, (
        "paper KF covariance: white leg-velocity errors, no attitude-error part"
    )
    assert cfg.camera and cfg.fusion.camera_velocity and cfg.fusion.camera_position, (
        "paper KF: z = [leg velocity, camera velocity, camera position]"
    )


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_inflate_mode_keeps_slipping_legs_with_a_larger_r1(sim, record_property, seed) -> None:
    """Dev seeds 0-2 (the 30-s rocks recordings test_calibration uses too), each must hold:
    every seed's slippery sheet makes the legs' velocity wrong on slip steps, so each run
    shows what inflating R1 there is for."""
    # realism nominal: pinned to off (0.80x) until the rolling-foot term, which restored it
    rec = sim("rocks_slippery_trot", duration=30.0, seed=seed)
    robot = load_robot("aliengo")
    res = FilterPipeline(robot, paper_frontend(camera=False)).run(rec)
    slip_step = (res.slip & res.contact).any(axis=1)
    assert slip_step.sum() > 100, f"seed {seed}: the slippery scenario must give slip steps"
    tr = np.trace(res.leg_velocity_cov_b, axis1=1, axis2=2)
    clean = ~slip_step & res.contact.any(axis=1)
    gain = FrontendConfig().slip.slip_covariance_gain
    # Same legs, same per-leg covariances up to the gait: a slip step's R1 is the gain larger.
    assert np.median(tr[slip_step]) > 0.1 * gain * np.median(tr[clean]), (
        f"seed {seed}: inflate mode: R1 not inflated on slip steps"
    )
    assert np.isfinite(res.leg_velocity_b[slip_step]).all(), (
        f"seed {seed}: slip steps lost their leg odometry"
    )
    off = FilterPipeline(robot, paper_frontend(camera=False, slip={"enabled": False})).run(rec)
    gt = Trajectory.from_groundtruth(rec)
    on_ate = float(ate(gt, res.to_trajectory(), align="se3").stats["rmse"])
    off_ate = float(ate(gt, off.to_trajectory(), align="se3").stats["rmse"])
    record_property("on_off_ate_m", [on_ate, off_ate])
    assert on_ate <= 0.7 * off_ate, (
        f"seed {seed}: paper slip-on ATE {on_ate:.3f} m > 0.7 x off {off_ate:.3f}"
    )
