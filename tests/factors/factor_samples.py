"""Random states for factor tests (seeded, so failures reproduce)."""

from __future__ import annotations

import gtsam
import numpy as np


def random_pose(rng: np.random.Generator, trans_scale: float = 3.0) -> gtsam.Pose3:
    """A pose with a uniformly random rotation and a translation of a few metres."""
    q = rng.normal(size=4)
    q /= np.linalg.norm(q)
    rot = gtsam.Rot3.Quaternion(q[0], q[1], q[2], q[3])
    return gtsam.Pose3(rot, rng.normal(scale=trans_scale, size=3))


def random_transform(rng: np.random.Generator, trans_scale: float = 0.3) -> np.ndarray:
    """A (4, 4) homogeneous transform such as an extrinsic."""
    return random_pose(rng, trans_scale).matrix()


def random_spd(rng: np.random.Generator, n: int, scale: float) -> np.ndarray:
    """A random symmetric positive-definite matrix (n, n) with eigenvalues ~ scale²."""
    A = rng.normal(size=(n, n))
    Q, _ = np.linalg.qr(A)
    return Q @ np.diag((scale * rng.uniform(0.3, 3.0, size=n)) ** 2) @ Q.T
