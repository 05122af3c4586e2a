"""NEES and chi-square bounds: samples drawn from the stated covariance are consistent."""

from __future__ import annotations

import gtsam
import numpy as np
import pytest
from metrics_helpers import smooth_trajectory
from scipy import stats

from muse_graph.geometry import quat_conjugate, quat_multiply, rot_to_quat, rotvec_to_rot
from muse_graph.metrics import (
    Trajectory,
    chi2_bounds,
    chi2_ppf,
    covariance_from_gtsam_pose,
    nees,
    nees_values,
)

N_SAMPLES = 10_000


def _random_spd(rng: np.random.Generator, d: int, n: int) -> np.ndarray:
    """n random SPD matrices (n, d, d) with eigenvalues spread over two decades."""
    A = rng.normal(size=(n, d, d))
    Q, _ = np.linalg.qr(A)
    lam = 10.0 ** rng.uniform(-4, -2, (n, d))
    return Q @ (lam[..., None] * np.swapaxes(Q, 1, 2))


@pytest.mark.parametrize("d", [3, 6])
def test_nees_mean_matches_dimension(d: int) -> None:
    rng = np.random.default_rng(d)
    cov = _random_spd(rng, d, N_SAMPLES)
    e = np.einsum("nij,nj->ni", np.linalg.cholesky(cov), rng.normal(size=(N_SAMPLES, d)))
    vals = nees_values(e, cov)
    assert abs(vals.mean() - d) < 0.05 * d, f"mean NEES {vals.mean():.3f} not within 5% of {d}"
    lo, hi = chi2_bounds(d, N_SAMPLES)
    assert lo < vals.mean() < hi, f"mean {vals.mean():.4f} outside its 95% bounds [{lo}, {hi}]"
    overconfident = nees_values(e, 0.5 * cov).mean()
    assert overconfident > hi, "halving the covariance must fail the consistency bound"


def test_pose_nees_through_trajectories() -> None:
    """Perturb a trajectory with errors drawn from its covariances in the documented convention
    (p_true = p_est + δp, R_true = Exp(δθ) R_est) and get mean NEES 6 and 3."""
    rng = np.random.default_rng(7)
    base = smooth_trajectory(N_SAMPLES, dt=0.01)
    cov = _random_spd(rng, 6, N_SAMPLES)
    e = np.einsum("nij,nj->ni", np.linalg.cholesky(cov), rng.normal(size=(N_SAMPLES, 6)))
    dq = rot_to_quat(rotvec_to_rot(e[:, 3:]))
    est = Trajectory(
        base.t_ns,
        base.positions - e[:, :3],
        quat_multiply(quat_conjugate(dq), base.quats),
        covariances=cov,
    )
    pose = nees(base, est, "pose")
    pos = nees(base, est, "position")
    assert abs(pose.mean - 6) < 0.3, f"pose NEES mean {pose.mean:.3f} not within 5% of 6"
    assert abs(pos.mean - 3) < 0.15, f"position NEES mean {pos.mean:.3f} not within 5% of 3"
    assert abs(pose.fraction_inside - 0.95) < 0.01, (
        f"{pose.fraction_inside:.3f} of samples inside the 95% per-sample chi-square bounds"
    )
    assert pose.consistent and pos.consistent, "consistent covariances must pass"


def test_gtsam_covariance_conversion() -> None:
    """Sample GTSAM body-frame tangent errors [ω, v], retract with gtsam.Pose3, and check the
    converted world covariance makes the resulting errors consistent (NEES mean 6)."""
    rng = np.random.default_rng(11)
    n = 4000  # the Python retract loop is the slow part; 5% is still > 5 standard errors
    base = smooth_trajectory(n)
    sig = np.array([0.02, 0.01, 0.05, 0.3, 0.1, 0.05])  # rad, rad, rad, m, m, m
    C = np.diag(sig**2)
    xi = rng.normal(size=(n, 6)) * sig
    p_true = np.empty((n, 3))
    q_true = np.empty((n, 4))
    R = base.rotations
    for k in range(n):
        T = gtsam.Pose3(gtsam.Rot3(R[k]), base.positions[k]).retract(xi[k])
        p_true[k] = T.translation()
        q_true[k] = rot_to_quat(T.rotation().matrix())
    truth = Trajectory(base.t_ns, p_true, q_true)
    cov_w = covariance_from_gtsam_pose(base.quats, np.broadcast_to(C, (n, 6, 6)))
    est = Trajectory(base.t_ns, base.positions, base.quats, covariances=cov_w)
    m = nees(truth, est, "pose").mean
    assert abs(m - 6) < 0.3, f"NEES with converted GTSAM covariance {m:.3f}, want 6 ± 5%"
    raw = Trajectory(base.t_ns, base.positions, base.quats, covariances=np.tile(C, (n, 1, 1)))
    assert nees(truth, raw, "pose").mean > 50, "the unconverted order must be grossly off"


@pytest.mark.parametrize("k", [1, 2, 3, 6, 10, 57, 300, 6_000, 60_000])
def test_chi2_ppf_matches_scipy(k: int) -> None:
    for p in (1e-6, 0.001, 0.025, 0.3, 0.5, 0.9, 0.975, 0.999, 1 - 1e-6):
        ours, ref = chi2_ppf(p, k), stats.chi2.ppf(p, k)
        assert abs(ours - ref) <= 1e-9 * ref, f"chi2_ppf({p}, {k}) = {ours!r}, scipy {ref!r}"
