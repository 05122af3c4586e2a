"""Rotation and pose helpers in numpy (Hamilton quaternions stored w, x, y, z).

Every function is vectorised over a leading axis: quaternions are (..., 4), rotation
matrices (..., 3, 3), vectors (..., 3). Homogeneous transforms are (4, 4).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

F64 = NDArray[np.float64]


def skew(v: ArrayLike) -> F64:
    """Skew-symmetric matrix S(v) with S(v) u = v x u; v (..., 3) -> (..., 3, 3)."""
    v = np.asarray(v, dtype=float)
    z = np.zeros(v.shape[:-1])
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [np.stack([z, -w, y], -1), np.stack([w, z, -x], -1), np.stack([-y, x, z], -1)], -2
    )


def quat_normalize(q: ArrayLike) -> F64:
    """Unit quaternion(s) (..., 4)."""
    q = np.asarray(q, dtype=float)
    return q / np.linalg.norm(q, axis=-1, keepdims=True)


def quat_multiply(a: ArrayLike, b: ArrayLike) -> F64:
    """Hamilton product a * b of (..., 4) wxyz quaternions."""
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    aw, ax, ay, az = np.moveaxis(a, -1, 0)
    bw, bx, by, bz = np.moveaxis(b, -1, 0)
    return np.stack(
        [
            aw * bw - ax * bx - ay * by - az * bz,
            aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
        ],
        -1,
    )


def quat_conjugate(q: ArrayLike) -> F64:
    """Inverse of unit quaternion(s) (..., 4)."""
    q = np.array(q, dtype=float)
    q[..., 1:] *= -1.0
    return q


def quat_to_rot(q: ArrayLike) -> F64:
    """Rotation matrices (..., 3, 3) of unit wxyz quaternions (..., 4)."""
    w, x, y, z = np.moveaxis(quat_normalize(q), -1, 0)
    return np.stack(
        [
            np.stack([1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)], -1),
            np.stack([2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)], -1),
            np.stack([2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)], -1),
        ],
        -2,
    )


def rot_to_quat(R: ArrayLike) -> F64:
    """Unit wxyz quaternions (..., 4) with w >= 0 of rotation matrices (..., 3, 3)."""
    R = np.asarray(R, dtype=float)
    m00, m11, m22 = R[..., 0, 0], R[..., 1, 1], R[..., 2, 2]
    # Shepperd's method: pick the largest of the four squared components for stability.
    cands = np.stack(
        [1 + m00 + m11 + m22, 1 + m00 - m11 - m22, 1 - m00 + m11 - m22, 1 - m00 - m11 + m22], -1
    )
    k = np.argmax(cands, axis=-1)
    s = np.sqrt(np.maximum(np.take_along_axis(cands, k[..., None], -1)[..., 0], 1e-300)) * 2
    q = np.empty((*R.shape[:-2], 4))
    r21, r12 = R[..., 2, 1], R[..., 1, 2]
    r02, r20 = R[..., 0, 2], R[..., 2, 0]
    r10, r01 = R[..., 1, 0], R[..., 0, 1]
    with np.errstate(divide="ignore", invalid="ignore"):
        opts = [
            (0.25 * s, (r21 - r12) / s, (r02 - r20) / s, (r10 - r01) / s),
            ((r21 - r12) / s, 0.25 * s, (r01 + r10) / s, (r02 + r20) / s),
            ((r02 - r20) / s, (r01 + r10) / s, 0.25 * s, (r12 + r21) / s),
            ((r10 - r01) / s, (r02 + r20) / s, (r12 + r21) / s, 0.25 * s),
        ]
    for i, comps in enumerate(opts):
        sel = k == i
        q[sel] = np.stack(comps, -1)[sel]
    q = quat_normalize(q)
    return np.where(q[..., :1] < 0, -q, q)


def rotvec_to_rot(phi: ArrayLike) -> F64:
    """Rodrigues' formula: rotation vectors (..., 3) in rad -> matrices (..., 3, 3)."""
    phi = np.asarray(phi, dtype=float)
    th = np.linalg.norm(phi, axis=-1)[..., None, None]
    K = skew(phi)
    small = th < 1e-8
    th_safe = np.where(small, 1.0, th)
    a = np.where(small, 1.0 - th**2 / 6.0, np.sin(th_safe) / th_safe)
    b = np.where(small, 0.5 - th**2 / 24.0, (1.0 - np.cos(th_safe)) / th_safe**2)
    return np.eye(3) + a * K + b * (K @ K)


def rot_to_rotvec(R: ArrayLike) -> F64:
    """Rotation vectors (..., 3), rad, of matrices (..., 3, 3), via the quaternion."""
    q = rot_to_quat(R)
    return quat_to_rotvec(q)


def quat_to_rotvec(q: ArrayLike) -> F64:
    """Rotation vectors (..., 3) in rad of wxyz quaternions (..., 4); angle in [0, pi]."""
    q = quat_normalize(q)
    q = np.where(q[..., :1] < 0, -q, q)
    vnorm = np.linalg.norm(q[..., 1:], axis=-1)
    angle = 2.0 * np.arctan2(vnorm, q[..., 0])
    small = vnorm < 1e-12
    scale = np.where(small, 2.0 / np.maximum(q[..., 0], 1e-300), angle / np.where(small, 1, vnorm))
    return q[..., 1:] * scale[..., None]


def rotation_angle(R: ArrayLike) -> F64:
    """Rotation angle in rad of matrices (..., 3, 3), taken from the rotation vector."""
    return np.linalg.norm(rot_to_rotvec(R), axis=-1)


def level_attitude(t_ns: ArrayLike, f_b: ArrayLike, window_s: float) -> F64:
    """R_wb (3, 3), base to world, with yaw 0 whose roll and pitch make gravity explain the mean
    specific force over the first ``window_s`` s (the samples before t_ns[0] + window_s, at
    least one): gravity levelling of a robot at rest.

    t_ns (N,) int64 stamps, ns; f_b (N, 3) specific force in the base frame, m/s² (at rest
    R_wb^T (0, 0, g)). R_wb = R_y(pitch) R_x(roll).
    """
    t = np.asarray(t_ns, dtype=np.int64)
    n = max(1, int(np.searchsorted(t, t[0] + int(window_s * 1e9))))
    f = np.asarray(f_b, dtype=float).reshape(-1, 3)[:n].mean(axis=0)
    roll = math.atan2(f[1], f[2])
    pitch = math.atan2(-f[0], math.hypot(f[1], f[2]))
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    Ry = np.array([[cp, 0.0, sp], [0.0, 1.0, 0.0], [-sp, 0.0, cp]])
    Rx = np.array([[1.0, 0.0, 0.0], [0.0, cr, -sr], [0.0, sr, cr]])
    return Ry @ Rx


def quat_slerp(q0: ArrayLike, q1: ArrayLike, s: ArrayLike) -> F64:
    """Spherical interpolation between unit quaternions q0, q1 (..., 4) at fractions s (...)."""
    q0 = quat_normalize(q0)
    q1 = quat_normalize(q1)
    s = np.asarray(s, dtype=float)[..., None]
    d = np.sum(q0 * q1, axis=-1, keepdims=True)
    q1 = np.where(d < 0, -q1, q1)
    d = np.abs(d)
    theta = np.arccos(np.clip(d, -1.0, 1.0))
    sin_t = np.sin(theta)
    lin = sin_t < 1e-9
    sin_safe = np.where(lin, 1.0, sin_t)
    w0 = np.where(lin, 1.0 - s, np.sin((1.0 - s) * theta) / sin_safe)
    w1 = np.where(lin, s, np.sin(s * theta) / sin_safe)
    return quat_normalize(w0 * q0 + w1 * q1)


def pose_to_matrix(position: ArrayLike, quat_wxyz: ArrayLike) -> F64:
    """Homogeneous transforms (..., 4, 4) from positions (..., 3) and wxyz quaternions (..., 4)."""
    p = np.asarray(position, dtype=float)
    T = np.zeros((*p.shape[:-1], 4, 4))
    T[..., :3, :3] = quat_to_rot(quat_wxyz)
    T[..., :3, 3] = p
    T[..., 3, 3] = 1.0
    return T


def pose7_to_matrix(pose7: ArrayLike) -> F64:
    """[x, y, z, qw, qx, qy, qz] (7,) -> homogeneous transform (4, 4)."""
    v = np.asarray(pose7, dtype=float).reshape(7)
    return pose_to_matrix(v[:3], v[3:])


def matrix_to_pose7(T: ArrayLike) -> F64:
    """Homogeneous transform (4, 4) -> [x, y, z, qw, qx, qy, qz] (7,)."""
    T = np.asarray(T, dtype=float)
    return np.concatenate([T[:3, 3], rot_to_quat(T[:3, :3])])


def invert_transform(T: ArrayLike) -> F64:
    """Inverse of homogeneous transforms (..., 4, 4)."""
    T = np.asarray(T, dtype=float)
    R = T[..., :3, :3]
    out = np.zeros_like(T)
    Rt = np.swapaxes(R, -1, -2)
    out[..., :3, :3] = Rt
    out[..., :3, 3] = -np.einsum("...ij,...j->...i", Rt, T[..., :3, 3])
    out[..., 3, 3] = 1.0
    return out
