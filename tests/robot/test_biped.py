"""A 2-leg model with continuous hip-yaw joints (nq != nv) and a head joint that moves no foot."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from muse_graph.errors import RobotError
from muse_graph.robot import RobotModel

LEG_JOINTS = {
    "left": ("left_hip_yaw", "left_hip_pitch", "left_knee"),
    "right": ("right_hip_yaw", "right_hip_pitch", "right_knee"),
}


def hand_fk(side: str, yaw: float, pitch: float, knee: float) -> np.ndarray:
    """Foot in the torso: yaw about z at (0, +-0.1, -0.05), pitch 0.05 lower, 0.4 m links."""
    hip = np.array([0.0, 0.1 if side == "left" else -0.1, -0.05])
    u = -0.4 * np.sin(pitch) - 0.4 * np.sin(pitch + knee)  # forward, in the yawed frame
    w = -0.05 - 0.4 * np.cos(pitch) - 0.4 * np.cos(pitch + knee)  # down from the yaw joint
    return hip + np.array([np.cos(yaw) * u, np.sin(yaw) * u, w])


def test_dimensions_and_leg_joints(biped: RobotModel) -> None:
    assert biped.legs == ("left", "right")
    assert (biped.nq, biped.nv) == (9, 7), f"nq, nv = {biped.nq}, {biped.nv}: continuous is 2 in q"
    for leg, joints in LEG_JOINTS.items():
        assert biped.leg_joints(leg) == joints, f"{leg}: {biped.leg_joints(leg)}"
    assert biped.total_mass == pytest.approx(5 + 1 + 2 * (0.5 + 1.0 + 0.6 + 0.1), abs=1e-12)


def test_log_without_head_holds_it_neutral_and_maps_continuous(biped: RobotModel) -> None:
    names = ["right_knee", "left_hip_yaw", "left_knee", "right_hip_pitch", "right_hip_yaw"]
    names.append("left_hip_pitch")
    jm = biped.joint_map(names)
    assert jm.held == ("head_joint",), f"held joints: {jm.held}"
    log = {"left_hip_yaw": 2.5, "left_hip_pitch": 0.4, "left_knee": 0.9}
    log |= {"right_hip_yaw": -3.0, "right_hip_pitch": -0.3, "right_knee": 1.2}
    q = jm.to_q(np.array([[log[n] for n in names]]))[0]
    head = biped.model.idx_qs[biped.model.getJointId("head_joint")]
    assert q[head] == 0.0, f"head joint not held at neutral: {q[head]}"
    yaw = biped.model.idx_qs[biped.model.getJointId("left_hip_yaw")]
    assert np.allclose(q[yaw : yaw + 2], [np.cos(2.5), np.sin(2.5)], atol=1e-15), "continuous q"
    for leg in biped.legs:
        angles = [log[j] for j in LEG_JOINTS[leg]]
        expected = hand_fk(leg, *angles)
        got = biped.foot_position(leg, q)
        assert np.abs(got - expected).max() < 1e-9, f"{leg}: {got} vs hand FK {expected}"
        p, _ = biped.leg_kinematics(q[None])
        k = biped.legs.index(leg)
        assert np.abs(p[0, k] - expected).max() < 1e-9, f"leg_kinematics {leg}: {p[0, k]}"
    back = jm.from_q(q[None])[0]
    assert np.allclose(back, [log[n] for n in names], atol=1e-12), "from_q round trip"
    v = jm.to_v(np.arange(1.0, 7.0)[None])[0]
    assert v.shape == (7,) and v[biped.model.idx_vs[biped.model.getJointId("head_joint")]] == 0.0


def test_missing_leg_joint_in_biped_log(biped: RobotModel) -> None:
    names = ["left_hip_yaw", "left_hip_pitch", "left_knee", "right_hip_yaw", "right_knee"]
    with pytest.raises(RobotError, match="right_hip_pitch"):
        biped.joint_map(names)


def test_jacobian_with_continuous_joint_matches_finite_differences(biped: RobotModel) -> None:
    jm = biped.joint_map(biped.joint_names)
    q = jm.to_q(np.array([[0.3, 2.0, 0.5, 1.1, -1.2, -0.4, 0.7]]))[0]
    _, J_batch = biped.leg_kinematics(q[None])
    h = 1e-6
    for k, leg in enumerate(biped.legs):
        J = biped.foot_jacobian(leg, q)
        J_fd = np.empty((3, biped.nv))
        for i in range(biped.nv):
            dv = np.zeros(biped.nv)
            dv[i] = h
            plus = biped.foot_position(leg, pin.integrate(biped.model, q, dv))
            minus = biped.foot_position(leg, pin.integrate(biped.model, q, -dv))
            J_fd[:, i] = (plus - minus) / (2 * h)
        assert np.abs(J - J_fd).max() < 1e-6, f"{leg}: |J - J_fd| = {np.abs(J - J_fd).max()}"
        assert np.abs(J_batch[0, k] - J).max() < 1e-12, f"{leg}: batch J differs from pinocchio"


def test_biped_leg_ik_round_trip(biped: RobotModel) -> None:
    jm = biped.joint_map(biped.joint_names)
    q_true = jm.to_q(np.array([[0.2, 1.0, 0.6, 0.8, -0.5, 0.3, 1.4]]))[0]
    for leg in biped.legs:
        target = biped.foot_position(leg, q_true)
        q = biped.leg_ik(leg, target)
        err = np.linalg.norm(biped.foot_position(leg, q) - target)
        assert err < 1e-12, f"{leg}: IK misses by {err} m"
        others = [i for i in range(biped.nq) if i not in biped.leg_q_indices(leg)]
        assert np.array_equal(q[others], biped.neutral()[others]), "IK moved another joint"
