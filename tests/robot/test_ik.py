"""leg_ik and leg_ik_batch: round trips to 1e-12 m, inside the joint limits, one leg at a time."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.errors import RobotError
from muse_graph.robot import RobotModel
from muse_graph.robot.ik import HipKneeLeg


def random_configs(robot: RobotModel, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return rng.uniform(robot.lower_limits, robot.upper_limits, size=(n, robot.nq))


@pytest.mark.parametrize("leg", ["FL", "FR", "RL", "RR"])
def test_round_trip_without_initial_guess(aliengo: RobotModel, leg: str) -> None:
    iq = list(aliengo.leg_q_indices(leg))
    for q_true in random_configs(aliengo, 25, seed="FLFRRLRR".index(leg)):
        target = aliengo.foot_position(leg, q_true)
        q = aliengo.leg_ik(leg, target)
        err = np.linalg.norm(aliengo.foot_position(leg, q) - target)
        assert err < 1e-12, f"{leg}: foot misses {target} by {err} m"
        lo, hi = aliengo.lower_limits[iq], aliengo.upper_limits[iq]
        assert np.all((q[iq] >= lo - 1e-9) & (q[iq] <= hi + 1e-9)), f"{leg} outside limits {q[iq]}"
        others = [i for i in range(aliengo.nq) if i not in iq]
        assert np.array_equal(q[others], aliengo.neutral()[others]), "IK moved another leg"


def test_initial_guess_keeps_the_branch_and_other_joints(aliengo: RobotModel) -> None:
    # a trot-like stance: the nearby guess must lead back to the same joint angles
    for q_true in random_configs(aliengo, 30, seed=5):
        q_true[[2, 5, 8, 11]] = np.clip(q_true[[2, 5, 8, 11]], -2.4, -0.9)
        guess = q_true + 0.03
        q = aliengo.leg_ik("RL", aliengo.foot_position("RL", q_true), guess)
        iq = list(aliengo.leg_q_indices("RL"))
        assert np.abs(q[iq] - q_true[iq]).max() < 1e-9, f"other branch: {q[iq]} vs {q_true[iq]}"
        others = [i for i in range(12) if i not in iq]
        assert np.array_equal(q[others], guess[others]), (
            "joints of other legs must come from q_init"
        )


def test_all_closed_form_branches_reach_the_target(aliengo: RobotModel) -> None:
    hk = aliengo._solvers["FR"].hk
    assert isinstance(hk, HipKneeLeg), "aliengo legs have the hip-x / thigh-y / knee-y shape"
    q_true = random_configs(aliengo, 20, seed=11)
    target = np.stack([aliengo.foot_position("FR", q) for q in q_true])
    sols = hk.branches(target)
    iq = list(aliengo.leg_q_indices("FR"))
    for i in range(20):
        for b in range(4):
            if np.isnan(sols[i, b]).any():
                continue
            q = aliengo.neutral()
            q[iq] = sols[i, b]
            err = np.linalg.norm(aliengo.foot_position("FR", q) - target[i])
            assert err < 1e-12, f"branch {b} misses by {err} m"
            one = hk.branches_one(target[i])
            assert any(np.allclose(s, sols[i, b], atol=1e-12) for s in one), "scalar != batch"


def test_batch_ik_matches_targets(aliengo: RobotModel) -> None:
    Q = random_configs(aliengo, 500, seed=2)
    p, _ = aliengo.leg_kinematics(Q)
    for k, leg in enumerate(aliengo.legs):
        q = aliengo.leg_ik_batch(leg, p[:, k], Q + 0.02)
        p2, _ = aliengo.leg_kinematics(q)
        err = np.linalg.norm(p2[:, k] - p[:, k], axis=1).max()
        assert err < 1e-12, f"{leg}: batch IK misses by {err} m"
        iq = list(aliengo.leg_q_indices(leg))
        lo, hi = aliengo.lower_limits[iq], aliengo.upper_limits[iq]
        assert np.all((q[:, iq] >= lo - 1e-9) & (q[:, iq] <= hi + 1e-9)), f"{leg} out of limits"


def test_unreachable_target_is_an_error(aliengo: RobotModel) -> None:
    with pytest.raises(RobotError, match="cannot reach"):
        aliengo.leg_ik("FL", [0.9, 0.1, -0.1])
    with pytest.raises(RobotError, match="finite"):
        aliengo.leg_ik("FL", [np.nan, 0.0, -0.3])
    with pytest.raises(RobotError, match="no leg"):
        aliengo.leg_ik("XX", [0.2, 0.1, -0.3])
