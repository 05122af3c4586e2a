"""Aliengo foot kinematics against forward kinematics written out by hand from the issue's
dimensions, and Jacobians against finite differences."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from muse_graph.robot import RobotModel

# Public Aliengo dimensions (issue 2), independent of the URDF file.
HIP_X, HIP_Y, THIGH_Y, L_THIGH, L_CALF = 0.2407, 0.051, 0.0868, 0.25, 0.25
SIGNS = {"FL": (1, 1), "FR": (1, -1), "RL": (-1, 1), "RR": (-1, -1)}


def hand_fk(leg: str, q1: float, q2: float, q3: float) -> np.ndarray:
    """Foot in the trunk frame: hip about x, then thigh offset, thigh and calf about y."""
    sx, sy = SIGNS[leg]
    d = sy * THIGH_Y
    # distance of the foot below the thigh joint along the rotated leg plane
    down = L_THIGH * np.cos(q2) + L_CALF * np.cos(q2 + q3)
    x = sx * HIP_X - L_THIGH * np.sin(q2) - L_CALF * np.sin(q2 + q3)
    y = sy * HIP_Y + d * np.cos(q1) + down * np.sin(q1)
    z = d * np.sin(q1) - down * np.cos(q1)
    return np.array([x, y, z])


CONFIGS = {
    "zero": (0.0, 0.0, 0.0),
    "stance": (0.1, 0.8, -1.5),
    "twisted": (-0.6, 2.2, -2.6),
}


def leg_q(robot: RobotModel, leg: str, angles: tuple[float, float, float]) -> np.ndarray:
    q = robot.neutral()
    for name, a in zip(robot.leg_joints(leg), angles, strict=True):
        q[robot.model.idx_qs[robot.model.getJointId(name)]] = a
    return q


def test_legs_and_joint_names(aliengo: RobotModel) -> None:
    assert aliengo.legs == ("FL", "FR", "RL", "RR"), f"legs are {aliengo.legs}"
    assert aliengo.leg_joints("RL") == ("RL_hip_joint", "RL_thigh_joint", "RL_calf_joint")
    assert len(aliengo.joint_names) == 12 and aliengo.nq == aliengo.nv == 12


def test_total_mass_matches_published_masses(aliengo: RobotModel) -> None:
    expected = 11.644 + 4 * (1.993 + 0.639 + 0.207 + 0.06)
    assert aliengo.total_mass == pytest.approx(expected, abs=1e-9), (
        f"total mass {aliengo.total_mass} kg != {expected} kg"
    )


def test_straight_leg_foot_is_half_a_metre_below_thigh_joint(aliengo: RobotModel) -> None:
    p = aliengo.foot_position("FL", aliengo.neutral())
    assert np.allclose(p, [0.2407, 0.051 + 0.0868, -0.5], atol=1e-12), f"FL foot at zero: {p}"


@pytest.mark.parametrize("config", CONFIGS)
@pytest.mark.parametrize("leg", list(SIGNS))
def test_foot_position_matches_hand_fk(aliengo: RobotModel, leg: str, config: str) -> None:
    angles = CONFIGS[config]
    q = leg_q(aliengo, leg, angles)
    expected = hand_fk(leg, *angles)
    got = aliengo.foot_position(leg, q)
    assert np.abs(got - expected).max() < 1e-9, f"{leg} {config}: {got} vs hand FK {expected}"
    p_all, _ = aliengo.leg_kinematics(q[None])
    k = aliengo.legs.index(leg)
    assert np.abs(p_all[0, k] - expected).max() < 1e-9, (
        f"leg_kinematics {leg} {config}: {p_all[0, k]} vs hand FK {expected}"
    )


@pytest.mark.parametrize("config", CONFIGS)
def test_jacobian_matches_finite_differences(aliengo: RobotModel, config: str) -> None:
    rng = np.random.default_rng(3)
    q = np.concatenate([CONFIGS[config]] * 4) + rng.normal(0, 0.05, 12)
    _, J_batch = aliengo.leg_kinematics(q[None])
    h = 1e-6
    for k, leg in enumerate(aliengo.legs):
        J = aliengo.foot_jacobian(leg, q)
        J_fd = np.empty((3, aliengo.nv))
        for i in range(aliengo.nv):
            dv = np.zeros(aliengo.nv)
            dv[i] = h
            plus = aliengo.foot_position(leg, pin.integrate(aliengo.model, q, dv))
            minus = aliengo.foot_position(leg, pin.integrate(aliengo.model, q, -dv))
            J_fd[:, i] = (plus - minus) / (2 * h)
        assert np.abs(J - J_fd).max() < 1e-6, (
            f"{leg} {config}: |J - J_fd| = {np.abs(J - J_fd).max()}"
        )
        assert np.abs(J_batch[0, k] - J_fd).max() < 1e-6, f"leg_kinematics J of {leg} {config}"
        other = [i for i in range(12) if i not in aliengo.leg_v_indices(leg)]
        assert np.all(J[:, other] == 0.0), f"{leg}'s foot moves with another leg's joints"


def test_batch_kinematics_equals_pinocchio_per_sample(aliengo: RobotModel) -> None:
    rng = np.random.default_rng(7)
    Q = rng.uniform(aliengo.lower_limits, aliengo.upper_limits, size=(40, aliengo.nq))
    p, J = aliengo.leg_kinematics(Q)
    assert p.shape == (40, 4, 3) and J.shape == (40, 4, 3, 12), f"shapes {p.shape} {J.shape}"
    for i in range(0, 40, 7):
        for k, leg in enumerate(aliengo.legs):
            assert np.abs(p[i, k] - aliengo.foot_position(leg, Q[i])).max() < 1e-12
            assert np.abs(J[i, k] - aliengo.foot_jacobian(leg, Q[i])).max() < 1e-12
