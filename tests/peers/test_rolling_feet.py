"""The peers' foot point on rolling feet (issue 15): the contact point, not the sphere centre."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from muse_graph.config import Config
from muse_graph.frontend import FilterPipeline
from muse_graph.metrics import Trajectory, ate
from muse_graph.peers.inputs import contact_points_in_base
from muse_graph.run.runner import peer_result, resolve_robot


def test_contact_point_is_centre_minus_rotated_offset() -> None:
    # A base yawed 90° and pitched: R_wbᵀ o_w by hand; a zero offset falls back to r e_z.
    c, s = np.cos(0.3), np.sin(0.3)
    R = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]) @ np.array(
        [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]
    )
    feet = np.array([[[0.3, 0.2, -0.4], [-0.3, -0.2, -0.4]]])
    off = np.array([[[0.01, -0.02, 0.02], [0.0, 0.0, 0.0]]])
    p = contact_points_in_base(feet, R[None], np.array([0.02, 0.02]), off)
    assert np.allclose(p[0, 0], feet[0, 0] - R.T @ off[0, 0], atol=1e-15), "stance: c − Rᵀ o"
    assert np.allclose(p[0, 1], feet[0, 1] - R.T @ [0, 0, 0.02], atol=1e-15), (
        "fallback: c − r Rᵀ e_z"
    )
    # The contact point lies r below the centre in the world when the offset is r e_z.
    assert np.isclose((R @ (p[0, 1] - feet[0, 1]))[2], -0.02, atol=1e-15), "r below the centre"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_rolling_feet_remove_most_of_the_peer_rolling_error(
    sim: Callable[..., Any], record_property: Callable[[str, object], None], seed: int
) -> None:
    # realism "model": every realism effect off except the rolling sphere feet, so the gap
    # between the two foot points is the rolling model alone. Measured (dev seed 0, 10 s,
    # noise on): gtsam_ekf ATE 8.9 mm with rolling_feet, 75 mm with the FK centre. Each dev
    # seed 0-2 must hold: the rolling error is geometric, the same on every seed.
    rec0 = sim("flat_trot", duration=10.0, seed=seed, realism="model")
    cfg = Config()
    robot, rec = resolve_robot(cfg, rec0)
    assert robot.foot_radii.max() > 0.01, "aliengo's URDF foot sphere radius"
    fr = FilterPipeline(robot, cfg.frontend).run(rec)
    ref = Trajectory.from_groundtruth(rec)
    rmse = {}
    for rolling in (True, False):
        peers = cfg.peers.model_copy(update={"rolling_feet": rolling})
        res = peer_result(rec, robot, fr, "gtsam_ekf", peers, use_slip=cfg.frontend.slip.enabled)
        rmse[rolling] = ate(ref, res.to_trajectory(), align="se3").stats["rmse"]
    record_property("rolling_centre_ate_m", [rmse[True], rmse[False]])
    assert rmse[True] < 0.5 * rmse[False], (
        f"seed {seed}: gtsam_ekf ATE {rmse[True]:.4f} m with the contact point vs "
        f"{rmse[False]:.4f} m with the sphere centre: the rolling compensation should remove "
        "most of the error"
    )
