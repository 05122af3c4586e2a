"""RNEA on the fixed-base model and the torque-based foot-force estimate (docs/frontend.md §2.3)."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.robot import RobotModel

G = 9.81


def test_recovers_known_foot_forces(aliengo: RobotModel) -> None:
    rng = np.random.default_rng(4)
    for _ in range(5):
        q = rng.uniform(aliengo.lower_limits, aliengo.upper_limits)
        v, a = rng.normal(size=12), rng.normal(size=12)
        f = rng.normal(0, 60, size=(4, 3))
        J = {leg: aliengo.foot_jacobian(leg, q) for leg in aliengo.legs}
        tau = aliengo.rnea(q, v, a) - sum(J[leg].T @ f[k] for k, leg in enumerate(aliengo.legs))
        est = aliengo.foot_forces_from_torque(q, v, a, tau)
        assert np.abs(est - f).max() < 1e-8, f"force error {np.abs(est - f).max()} N"


def test_batched_force_estimate_equals_single(aliengo: RobotModel) -> None:
    rng = np.random.default_rng(8)
    Q = rng.uniform(aliengo.lower_limits, aliengo.upper_limits, size=(6, 12))
    tau = rng.normal(0, 10, size=(6, 12))
    batch = aliengo.foot_forces_from_torque(Q, None, None, tau)
    assert batch.shape == (6, 4, 3)
    for i in range(6):
        single = aliengo.foot_forces_from_torque(Q[i], None, None, tau[i])
        assert np.abs(batch[i] - single).max() < 1e-9, f"sample {i}: batch != single"


def test_static_hip_torque_balances_leg_weight(aliengo: RobotModel) -> None:
    # Straight FL leg hanging down: the thigh and calf pitch joints carry no gravity torque, the
    # hip-x joint holds sum(m_i * g * y_i) for link masses at lateral offsets y_i from the hip
    # axis (hip COM 0.016 m, thigh/calf/foot on the 0.0868 m thigh offset).
    tau = aliengo.rnea(aliengo.neutral())
    expected_hip = G * (1.993 * 0.016 + (0.639 + 0.207 + 0.06) * 0.0868)
    assert tau[0] == pytest.approx(expected_hip, abs=1e-9), f"hip torque {tau[0]} N·m"
    assert abs(tau[1]) < 1e-12 and abs(tau[2]) < 1e-12, f"pitch torques {tau[1:3]}"


def test_static_thigh_torque_with_horizontal_thigh(aliengo: RobotModel) -> None:
    # Thigh rotated to +pi/2 points the leg backwards (-x) along the base; the knee is straight.
    q = aliengo.neutral()
    q[1] = np.pi / 2
    tau = aliengo.rnea(q)
    # moments about y of the weights at x = -0.04 (thigh), -0.39 (calf), -0.5 (foot):
    # the gravity moment is r x (0, 0, -m g) -> (r_x m g) about y; the joint holds the opposite.
    moment = G * (0.639 * -0.04 + 0.207 * -(0.25 + 0.14) + 0.06 * -0.5)
    assert tau[1] == pytest.approx(-moment, abs=1e-9), f"thigh torque {tau[1]} vs {-moment}"
    assert tau[2] == pytest.approx(-G * (0.207 * -0.14 + 0.06 * -0.25), abs=1e-9), "calf torque"


def test_gravity_in_base_frame_option(aliengo: RobotModel) -> None:
    q = aliengo.neutral()
    q[1] = np.pi / 2
    default = aliengo.rnea(q)
    same = aliengo.rnea(q, gravity_b=[0.0, 0.0, -G])
    flipped = aliengo.rnea(q, gravity_b=[0.0, 0.0, G])
    assert np.allclose(default, same, atol=1e-12), "explicit default gravity changed torques"
    assert np.allclose(flipped, -default, atol=1e-12), "reversed gravity must reverse torques"
    assert np.allclose(aliengo.rnea(q), default, atol=0), "gravity_b must not persist"
