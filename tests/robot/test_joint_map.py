"""Matching a log's joint columns to the model by name, never by position."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from muse_graph.errors import RobotError
from muse_graph.robot import RobotModel


@settings(max_examples=30, deadline=None)
@given(perm=st.permutations(list(range(12))))
def test_shuffled_columns_give_the_same_configuration(aliengo: RobotModel, perm: list[int]) -> None:
    rng = np.random.default_rng(sum(i * p for i, p in enumerate(perm)))
    q_true = rng.uniform(aliengo.lower_limits, aliengo.upper_limits, size=(5, 12))
    dq_true = rng.normal(size=(5, 12))
    names = [aliengo.joint_names[i] for i in perm]
    jm = aliengo.joint_map(names)
    # the shuffled log holds, in column c, the values of joint names[c]
    q = jm.to_q(q_true[:, perm])
    v = jm.to_v(dq_true[:, perm])
    assert np.array_equal(q, q_true), "to_q did not put the shuffled columns back by name"
    assert np.array_equal(v, dq_true), "to_v did not put the shuffled columns back by name"
    assert np.array_equal(jm.from_q(q_true), q_true[:, perm]), "from_q is not to_q's inverse"


def test_shuffled_log_gives_same_feet(aliengo: RobotModel) -> None:
    q_leg = {"FL": (0.1, 0.7, -1.4), "FR": (-0.1, 0.9, -1.6), "RL": (0.2, 1.0, -1.2)}
    q_leg["RR"] = (0.0, 0.5, -1.0)
    names = [j for leg in aliengo.legs for j in aliengo.leg_joints(leg)]
    values = [a for leg in aliengo.legs for a in q_leg[leg]]
    order = [7, 2, 11, 0, 5, 9, 1, 4, 10, 3, 8, 6]
    jm = aliengo.joint_map([names[i] for i in order])
    q = jm.to_q(np.array([[values[i] for i in order]]))[0]
    for leg in aliengo.legs:
        iq = aliengo.leg_q_indices(leg)
        assert np.allclose(q[list(iq)], q_leg[leg], atol=0), (
            f"{leg} joints misplaced: {q[list(iq)]}"
        )


def test_missing_leg_joint_is_an_error_naming_it(aliengo: RobotModel) -> None:
    names = [n for n in aliengo.joint_names if n != "RR_calf_joint"]
    with pytest.raises(RobotError, match="RR_calf_joint") as err:
        aliengo.joint_map(names)
    assert "FL_hip_joint" in str(err.value), "the error should list the URDF's joints"


def test_unknown_joint_is_an_error_listing_the_urdf_joints(aliengo: RobotModel) -> None:
    names = [*aliengo.joint_names, "gripper_joint"]
    with pytest.raises(RobotError, match="gripper_joint") as err:
        aliengo.joint_map(names)
    assert "RR_calf_joint" in str(err.value), "the error should list the URDF's joints"


def test_unknown_joint_can_be_ignored(aliengo: RobotModel) -> None:
    names = ["gripper_joint", *aliengo.joint_names]
    jm = aliengo.joint_map(names, unknown="ignore")
    log = np.concatenate([[[99.0]], np.linspace(-0.5, 0.5, 12)[None]], axis=1)
    q = jm.to_q(log)
    assert np.array_equal(q[0], np.linspace(-0.5, 0.5, 12)), "ignored column leaked into q"
    assert np.isnan(jm.from_q(q)[0, 0]), "an ignored column has no model value: NaN expected"


def test_duplicate_names_and_wrong_width_are_errors(aliengo: RobotModel) -> None:
    with pytest.raises(RobotError, match="more than once"):
        aliengo.joint_map([*aliengo.joint_names, "FL_hip_joint"])
    jm = aliengo.joint_map(aliengo.joint_names)
    with pytest.raises(RobotError, match=r"\(N, 12\)"):
        jm.to_q(np.zeros((3, 11)))
