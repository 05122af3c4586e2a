"""GTSAM legged peers on the simulator's noise-off flat trot, through our robot kinematics.

With ideal sensors the foot positions from the aliengo model are exact and the feet do not
slip on flat ground, so what remains is the peers' own discretisation (zero-order hold of a
250 Hz IMU, 0.1 s between smoother events) and filter lag: measured 0.5-1.5 mm translation
ATE. The 1 cm bound is an order above that and far below the metre-scale failure of a frame
mistake (reversed gravity) or the several-centimetre error of a wrong foot frame.

Seed 0 only: with noise and realism off a flat trot is the same recording for every dev seed
(tests/simulate/test_scenarios.py), so issue 15's three seeds would run one recording thrice.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
import pytest

from muse_graph.metrics import Trajectory, ate
from muse_graph.peers import KINDS, run_gtsam_legged
from muse_graph.robot import load_robot


@pytest.fixture(scope="module")
def trot(sim: Callable[..., Any]) -> Any:
    # realism off (issue 16): noise-off peer checks (ATE < 1 cm, label-driven contacts) need
    # the estimators' own model and one clock for joints and IMU; point feet, the peers' model
    # (GTSAM's legged estimators hold the FK point still: with rolling feet combined_fixed_lag
    # read 6.8 cm)
    return sim("flat_trot", duration=10.0, noise=False, realism="off")


@pytest.mark.parametrize("kind", KINDS)
def test_noise_off_trot_ate_under_1cm(kind: str, trot: Any) -> None:
    robot = load_robot(trot.meta.robot, legs=trot.meta.legs)
    res = run_gtsam_legged(trot, robot, None, kind)
    ref = Trajectory.from_groundtruth(trot)
    a = ate(ref, res.to_trajectory(), align="se3")
    assert a.stats["rmse"] < 0.01, f"{kind}: translation ATE {a.stats['rmse']:.4f} m, noise off"
    assert a.rot_stats["rmse"] < 0.5, f"{kind}: rotation ATE {a.rot_stats['rmse']:.3f} deg"
    path = float(np.sum(np.linalg.norm(np.diff(ref.positions, axis=0), axis=1)))
    assert path > 1.0, f"trot covers only {path:.2f} m: the test would not exercise motion"


def test_ground_truth_contact_in_other_leg_order_gives_same_result(trot: Any) -> None:
    robot = load_robot(trot.meta.robot, legs=trot.meta.legs)
    legs = list(trot.feet.legs)
    gt = trot.feet.gt_contact
    assert gt is not None
    a = run_gtsam_legged(trot, robot, gt, "ekf", contact_legs=legs)
    perm = legs[::-1]
    b = run_gtsam_legged(trot, robot, gt[:, ::-1], "ekf", contact_legs=perm)
    diff = np.abs(a.position - b.position).max()
    assert diff < 1e-9, f"reversed contact columns, named as such, changed the estimate by {diff} m"


def test_slip_flags_remove_the_slipping_foot_from_contact(trot: Any) -> None:
    robot = load_robot(trot.meta.robot, legs=trot.meta.legs)
    gt = trot.feet.gt_contact
    slip = np.zeros_like(gt)
    slip[:, 0] = gt[:, 0]  # declare the first leg slipping whenever it stands
    res = run_gtsam_legged(trot, robot, gt, "ekf", contact_legs=trot.feet.legs, slip=slip)
    col = list(res.legs).index(trot.feet.legs[0])
    assert not res.contact[:, col].any(), "a slipping foot was still fed as a contact"
    others = [i for i in range(len(res.legs)) if i != col]
    want = gt[:, [list(trot.feet.legs).index(res.legs[i]) for i in others]]
    assert np.array_equal(res.contact[:, others], want), "slip flags changed other legs' contact"
