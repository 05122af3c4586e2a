"""Small compiled 3-D rotation helpers for the filter kernels (numba, nopython).

Matrices are (3, 3) float64, vectors (3,), quaternions (4,) wxyz Hamilton. Each function
allocates only its result, so the per-step kernels stay cheap.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit


@njit(cache=True)
def skew(v):
    """S(v) (3, 3) with S(v) u = v × u."""
    S = np.zeros((3, 3))
    S[0, 1] = -v[2]
    S[0, 2] = v[1]
    S[1, 0] = v[2]
    S[1, 2] = -v[0]
    S[2, 0] = -v[1]
    S[2, 1] = v[0]
    return S


@njit(cache=True)
def cross(a, b):
    """a × b for (3,) vectors."""
    out = np.empty(3)
    out[0] = a[1] * b[2] - a[2] * b[1]
    out[1] = a[2] * b[0] - a[0] * b[2]
    out[2] = a[0] * b[1] - a[1] * b[0]
    return out


@njit(cache=True)
def exp_so3(phi):
    """Rodrigues: rotation vector phi (3,) rad -> rotation matrix (3, 3)."""
    th2 = phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2]
    th = math.sqrt(th2)
    if th < 1e-6:
        a = 1.0 - th2 / 6.0
        b = 0.5 - th2 / 24.0
    else:
        a = math.sin(th) / th
        b = (1.0 - math.cos(th)) / th2
    x, y, z = phi[0], phi[1], phi[2]
    R = np.empty((3, 3))
    # I + a S(phi) + b S(phi)^2, with S^2 = phi phi^T - |phi|^2 I
    R[0, 0] = 1.0 + b * (x * x - th2)
    R[1, 1] = 1.0 + b * (y * y - th2)
    R[2, 2] = 1.0 + b * (z * z - th2)
    R[0, 1] = b * x * y - a * z
    R[1, 0] = b * x * y + a * z
    R[0, 2] = b * x * z + a * y
    R[2, 0] = b * x * z - a * y
    R[1, 2] = b * y * z - a * x
    R[2, 1] = b * y * z + a * x
    return R


@njit(cache=True)
def log_so3(R):
    """Rotation vector (3,) rad of a rotation matrix (3, 3), via its quaternion (robust near pi)."""
    q = rot_to_quat(R)
    return quat_to_rotvec(q)


@njit(cache=True)
def quat_to_rotvec(q):
    """Rotation vector (3,) of a unit wxyz quaternion (4,), angle in [0, pi]."""
    w, x, y, z = q[0], q[1], q[2], q[3]
    if w < 0.0:
        w, x, y, z = -w, -x, -y, -z
    vn = math.sqrt(x * x + y * y + z * z)
    out = np.empty(3)
    s = 2.0 / w if vn < 1e-12 else 2.0 * math.atan2(vn, w) / vn
    out[0] = x * s
    out[1] = y * s
    out[2] = z * s
    return out


@njit(cache=True)
def rot_to_quat(R):
    """Unit wxyz quaternion (4,) of a rotation matrix (3, 3) (Shepperd), normalized by its norm."""
    q = np.empty(4)
    tr = R[0, 0] + R[1, 1] + R[2, 2]
    if tr >= R[0, 0] and tr >= R[1, 1] and tr >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + tr, 1e-300))
        q[0] = 0.25 * s
        q[1] = (R[2, 1] - R[1, 2]) / s
        q[2] = (R[0, 2] - R[2, 0]) / s
        q[3] = (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] >= R[1, 1] and R[0, 0] >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 + R[0, 0] - R[1, 1] - R[2, 2], 1e-300))
        q[0] = (R[2, 1] - R[1, 2]) / s
        q[1] = 0.25 * s
        q[2] = (R[0, 1] + R[1, 0]) / s
        q[3] = (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] >= R[2, 2]:
        s = 2.0 * math.sqrt(max(1.0 - R[0, 0] + R[1, 1] - R[2, 2], 1e-300))
        q[0] = (R[0, 2] - R[2, 0]) / s
        q[1] = (R[0, 1] + R[1, 0]) / s
        q[2] = 0.25 * s
        q[3] = (R[1, 2] + R[2, 1]) / s
    else:
        s = 2.0 * math.sqrt(max(1.0 - R[0, 0] - R[1, 1] + R[2, 2], 1e-300))
        q[0] = (R[1, 0] - R[0, 1]) / s
        q[1] = (R[0, 2] + R[2, 0]) / s
        q[2] = (R[1, 2] + R[2, 1]) / s
        q[3] = 0.25 * s
    return quat_normalize(q)


@njit(cache=True)
def quat_normalize(q):
    """q / |q| (divided by the norm, not the squared norm)."""
    n = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return q / n


@njit(cache=True)
def quat_mul(a, b):
    """Hamilton product a ⊗ b of wxyz quaternions (4,)."""
    out = np.empty(4)
    out[0] = a[0] * b[0] - a[1] * b[1] - a[2] * b[2] - a[3] * b[3]
    out[1] = a[0] * b[1] + a[1] * b[0] + a[2] * b[3] - a[3] * b[2]
    out[2] = a[0] * b[2] - a[1] * b[3] + a[2] * b[0] + a[3] * b[1]
    out[3] = a[0] * b[3] + a[1] * b[2] - a[2] * b[1] + a[3] * b[0]
    return out


@njit(cache=True)
def quat_exp(phi):
    """Unit quaternion (4,) of the rotation vector phi (3,) rad."""
    th = math.sqrt(phi[0] * phi[0] + phi[1] * phi[1] + phi[2] * phi[2])
    q = np.empty(4)
    q[0] = math.cos(0.5 * th)
    s = 0.5 - th * th / 48.0 if th < 1e-6 else math.sin(0.5 * th) / th
    q[1] = s * phi[0]
    q[2] = s * phi[1]
    q[3] = s * phi[2]
    return q


@njit(cache=True)
def quat_to_rot(q):
    """Rotation matrix (3, 3) of a wxyz quaternion (4,) (normalized first)."""
    q = quat_normalize(q)
    w, x, y, z = q[0], q[1], q[2], q[3]
    R = np.empty((3, 3))
    R[0, 0] = 1 - 2 * (y * y + z * z)
    R[0, 1] = 2 * (x * y - w * z)
    R[0, 2] = 2 * (x * z + w * y)
    R[1, 0] = 2 * (x * y + w * z)
    R[1, 1] = 1 - 2 * (x * x + z * z)
    R[1, 2] = 2 * (y * z - w * x)
    R[2, 0] = 2 * (x * z - w * y)
    R[2, 1] = 2 * (y * z + w * x)
    R[2, 2] = 1 - 2 * (x * x + y * y)
    return R


@njit(cache=True)
def inv3(A):
    """Inverse of a (3, 3) matrix by cofactors."""
    c00 = A[1, 1] * A[2, 2] - A[1, 2] * A[2, 1]
    c01 = A[1, 2] * A[2, 0] - A[1, 0] * A[2, 2]
    c02 = A[1, 0] * A[2, 1] - A[1, 1] * A[2, 0]
    det = A[0, 0] * c00 + A[0, 1] * c01 + A[0, 2] * c02
    inv = np.empty((3, 3))
    inv[0, 0] = c00 / det
    inv[1, 0] = c01 / det
    inv[2, 0] = c02 / det
    inv[0, 1] = (A[0, 2] * A[2, 1] - A[0, 1] * A[2, 2]) / det
    inv[1, 1] = (A[0, 0] * A[2, 2] - A[0, 2] * A[2, 0]) / det
    inv[2, 1] = (A[0, 1] * A[2, 0] - A[0, 0] * A[2, 1]) / det
    inv[0, 2] = (A[0, 1] * A[1, 2] - A[0, 2] * A[1, 1]) / det
    inv[1, 2] = (A[0, 2] * A[1, 0] - A[0, 0] * A[1, 2]) / det
    inv[2, 2] = (A[0, 0] * A[1, 1] - A[0, 1] * A[1, 0]) / det
    return inv


@njit(cache=True)
def project_so3(M):
    """Nearest rotation (3, 3) to a near-orthogonal M (polar factor, Newton: X <- (X + X^-T)/2).

    Converges quadratically; a few iterations reach machine precision from one filter step's
    drift (|M^T M - I| ~ 1e-2 or less).
    """
    X = M.copy()
    for _ in range(8):
        Xn = 0.5 * (X + inv3(X).T)  # (3, 3) elementwise, no BLAS
        d = 0.0
        for i in range(3):
            for j in range(3):
                d = max(d, abs(Xn[i, j] - X[i, j]))
        X = Xn
        if d < 1e-13:
            break
    return X


# Small products written out: numba's ``@`` on 3x3 operands goes through BLAS, whose call
# overhead dominates at this size.
@njit(cache=True)
def mm3(A, B):
    """A B for (3, 3) matrices."""
    C = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[0, j] + A[i, 1] * B[1, j] + A[i, 2] * B[2, j]
    return C


@njit(cache=True)
def mtm3(A, B):
    """A^T B for (3, 3) matrices."""
    C = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = A[0, i] * B[0, j] + A[1, i] * B[1, j] + A[2, i] * B[2, j]
    return C


@njit(cache=True)
def mmt3(A, B):
    """A B^T for (3, 3) matrices."""
    C = np.empty((3, 3))
    for i in range(3):
        for j in range(3):
            C[i, j] = A[i, 0] * B[j, 0] + A[i, 1] * B[j, 1] + A[i, 2] * B[j, 2]
    return C


@njit(cache=True)
def mv3(A, v):
    """A v for a (3, 3) matrix and a (3,) vector."""
    out = np.empty(3)
    for i in range(3):
        out[i] = A[i, 0] * v[0] + A[i, 1] * v[1] + A[i, 2] * v[2]
    return out


@njit(cache=True)
def mtv3(A, v):
    """A^T v for a (3, 3) matrix and a (3,) vector."""
    out = np.empty(3)
    for i in range(3):
        out[i] = A[0, i] * v[0] + A[1, i] * v[1] + A[2, i] * v[2]
    return out


@njit(cache=True)
def add_outer3(M, a, b):
    """M += a b^T for a (3, 3) matrix and (3,) vectors, in place."""
    for i in range(3):
        for j in range(3):
            M[i, j] += a[i] * b[j]


@njit(cache=True)
def dot3(a, b):
    """a · b for (3,) vectors."""
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
