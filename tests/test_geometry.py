"""Rotation helpers against identities that hold independently of the implementation."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from muse_graph import geometry as g

vec3 = arrays(np.float64, 3, elements=st.floats(-3.0, 3.0))
quat = arrays(np.float64, 4, elements=st.floats(-1.0, 1.0)).filter(
    lambda q: np.linalg.norm(q) > 0.1
)


@settings(max_examples=200, deadline=None)
@given(quat)
def test_quat_rot_round_trip_is_orthonormal_and_exact(q: np.ndarray) -> None:
    q = q / np.linalg.norm(q)
    R = g.quat_to_rot(q)
    assert np.allclose(R @ R.T, np.eye(3), atol=1e-12), (
        "quat_to_rot must give an orthonormal matrix"
    )
    assert np.isclose(np.linalg.det(R), 1.0, atol=1e-12), "rotation must have det +1"
    q2 = g.rot_to_quat(R)
    assert min(np.abs(q2 - q).max(), np.abs(q2 + q).max()) < 1e-12, "q -> R -> q must return ±q"


@settings(max_examples=200, deadline=None)
@given(vec3, vec3)
def test_rotvec_exp_log_and_angle(phi: np.ndarray, v: np.ndarray) -> None:
    R = g.rotvec_to_rot(phi)
    # Rodrigues: the rotation axis is fixed by R, and R v = v cos + (k x v) sin + k (k.v)(1 - cos)
    th = np.linalg.norm(phi)
    if th > 1e-6:
        k = phi / th
        expected = v * np.cos(th) + np.cross(k, v) * np.sin(th) + k * (k @ v) * (1 - np.cos(th))
        assert np.allclose(R @ v, expected, atol=1e-12), "Rodrigues formula mismatch"
    wrapped = np.mod(th + np.pi, 2 * np.pi) - np.pi
    assert np.isclose(g.rotation_angle(R), abs(wrapped), atol=1e-9), (
        "angle of exp(phi) is |phi| mod 2pi"
    )


@settings(max_examples=100, deadline=None)
@given(quat, quat)
def test_quaternion_product_matches_matrix_product(a: np.ndarray, b: np.ndarray) -> None:
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    lhs = g.quat_to_rot(g.quat_multiply(a, b))
    assert np.allclose(lhs, g.quat_to_rot(a) @ g.quat_to_rot(b), atol=1e-12), (
        "Hamilton product must compose rotations as R(a) R(b)"
    )
    assert np.allclose(g.quat_to_rot(g.quat_conjugate(a)), g.quat_to_rot(a).T, atol=1e-12), (
        "conjugate is the inverse rotation"
    )


def test_slerp_halfway_about_fixed_axis() -> None:
    q0 = np.array([1.0, 0.0, 0.0, 0.0])
    q1 = g.rot_to_quat(g.rotvec_to_rot([0.0, 0.0, 1.2]))
    mid = g.quat_slerp(q0, q1, 0.5)
    assert np.allclose(g.quat_to_rotvec(mid), [0.0, 0.0, 0.6], atol=1e-12), (
        "slerp halfway about z by 1.2 rad must be a 0.6 rad rotation about z"
    )


def test_skew_is_cross_product_and_transform_inverse() -> None:
    rng = np.random.default_rng(0)
    a, b = rng.normal(size=3), rng.normal(size=3)
    assert np.allclose(g.skew(a) @ b, np.cross(a, b), atol=1e-15), "S(a) b must equal a x b"
    T = g.pose7_to_matrix(np.r_[rng.normal(size=3), g.quat_normalize(rng.normal(size=4))])
    assert np.allclose(T @ g.invert_transform(T), np.eye(4), atol=1e-12), "T T^-1 must be I"
    assert np.allclose(g.pose7_to_matrix(g.matrix_to_pose7(T)), T, atol=1e-12), (
        "pose7 round trip must be exact"
    )


def test_camera_to_base_is_the_rigid_body_transform() -> None:
    rng = np.random.default_rng(3)
    m = 5
    T_b_c = g.pose_to_matrix(rng.normal(size=3), g.quat_normalize(rng.normal(size=4)))
    q_oc = g.quat_normalize(rng.normal(size=(m, 4)))
    p_oc = rng.normal(size=(m, 3))
    v_c, w_c = rng.normal(size=(m, 3)), rng.normal(size=(m, 3))
    R_ob, p_ob, v_ob = g.camera_to_base(T_b_c, q_oc, p_oc, v_c, w_c)
    # T_o_b = T_o_c T_b_c⁻¹ by matrix product.
    T_o_b = g.pose_to_matrix(p_oc, q_oc) @ g.invert_transform(T_b_c)
    np.testing.assert_allclose(R_ob, T_o_b[:, :3, :3], atol=1e-12, err_msg="R_ob = R_oc R_cb")
    np.testing.assert_allclose(p_ob, T_o_b[:, :3, 3], atol=1e-12, err_msg="p_ob = p_oc + R_oc p_cb")
    # A point fixed to the camera body moves with v = v_oc + ω_o × (p − p_oc) in o.
    R_oc = g.quat_to_rot(q_oc)
    v_oc = np.einsum("mij,mj->mi", R_oc, v_c)
    w_o = np.einsum("mij,mj->mi", R_oc, w_c)
    np.testing.assert_allclose(
        v_ob, v_oc + np.cross(w_o, p_ob - p_oc), atol=1e-12, err_msg="rigid-body velocity"
    )
