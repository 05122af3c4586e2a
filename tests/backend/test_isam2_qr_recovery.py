"""iSAM2 whose Cholesky loses positive definiteness on a long chain is rebuilt with QR, without
weak priors, and finishes with the exact solution (backend/solvers.py, _isam2_update).

The chain: 2000 keyframes, each pose 5 cm forward and 0.01 rad of yaw from the last with a
1e-3 between-factor sigma, the first held by a prior; velocity and bias have their own priors.
The initial poses lie on a straight line instead of the circle the factors describe, so the
linearization points are far off: GTSAM's incremental Cholesky finds the system indeterminant
near keyframe 1885 while QR, on the Jacobian, does not: the same failure as on the 10-min
long_trot (BENCHMARKS.md, long logs), in a second of CPU instead of minutes.
"""

from __future__ import annotations

from typing import Any

import gtsam
import numpy as np
import pytest
from gtsam.symbol_shorthand import B, V, X

from muse_graph.backend.errors import SmootherError
from muse_graph.backend.problem import Problem, Step
from muse_graph.backend.solvers import _isam2_params, _isam2_update
from muse_graph.config import BackendConfig

K = 2000
STEP = gtsam.Pose3(gtsam.Rot3.Yaw(0.01), np.array([0.05, 0.0, 0.0]))


def _chain() -> Problem:
    """The chain as a Problem with keyframes 0.1 s apart (only what the iSAM2 update reads)."""
    pose_nm = gtsam.noiseModel.Isotropic.Sigma(6, 1e-3)
    vel_nm = gtsam.noiseModel.Isotropic.Sigma(3, 0.1)
    bias_nm = gtsam.noiseModel.Isotropic.Sigma(6, 0.1)
    rng = np.random.default_rng(0)
    steps = []
    for k in range(K):
        g = gtsam.NonlinearFactorGraph()
        if k == 0:
            g.push_back(gtsam.PriorFactorPose3(X(0), gtsam.Pose3(), pose_nm))
        else:
            g.push_back(gtsam.BetweenFactorPose3(X(k - 1), X(k), STEP, pose_nm))
        g.push_back(gtsam.PriorFactorVector(V(k), np.zeros(3), vel_nm))
        g.push_back(gtsam.PriorFactorConstantBias(B(k), gtsam.imuBias.ConstantBias(), bias_nm))
        yaw = 0.01 * k + 1e-3 * rng.standard_normal()
        vals = gtsam.Values()
        vals.insert(X(k), gtsam.Pose3(gtsam.Rot3.Yaw(yaw), np.array([0.05 * k, 0.0, 0.0])))
        vals.insert(V(k), np.zeros(3))
        vals.insert(B(k), gtsam.imuBias.ConstantBias())
        steps.append(Step(k, k * 100_000_000, g, vals))
    kf_t = np.arange(K, dtype=np.int64) * 100_000_000
    none: Any = None  # the IMU and its parameters are not read by the iSAM2 update
    return Problem(none, none, np.arange(K), kf_t, steps)


def _run(problem: Problem, cfg: BackendConfig) -> tuple[gtsam.ISAM2, list[str]]:
    """Feed the steps one by one as solve_isam2 does; returns the final iSAM2 and warnings."""
    params = _isam2_params(cfg)
    isam = gtsam.ISAM2(params)
    warnings: list[str] = []
    all_factors = gtsam.NonlinearFactorGraph()
    for k, step in enumerate(problem.steps):
        all_factors.push_back(step.factors)
        fresh = _isam2_update(problem, cfg, params, isam, all_factors, step.values, k, warnings)
        if fresh is not isam:
            isam = fresh
    return isam, warnings


@pytest.fixture(scope="module")
def chain() -> Problem:
    return _chain()


def test_cholesky_alone_fails_on_the_chain(chain: Problem) -> None:
    cfg = BackendConfig(recover=False)
    with pytest.raises(SmootherError, match="indeterminant"):
        _run(chain, cfg)


def test_qr_rebuild_finishes_without_priors_at_the_exact_solution(chain: Problem) -> None:
    isam, warnings = _run(chain, BackendConfig())
    assert len(warnings) == 1 and "rebuilt with QR" in warnings[0], warnings
    assert not any("weak priors" in w for w in warnings), warnings
    for _ in range(5):
        isam.update()
    est = isam.calculateBestEstimate()
    # Noise-free measurements: the solution is the composition of K-1 steps from the origin.
    truth = gtsam.Pose3()
    for _ in range(K - 1):
        truth = truth.compose(STEP)
    err = np.linalg.norm(est.atPose3(X(K - 1)).translation() - truth.translation())
    assert err < 1e-6, f"last pose {err:.2e} m from the composed steps"
