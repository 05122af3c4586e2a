"""Drift, velocity error, z-only error, seconds deltas and association rules, by construction."""

from __future__ import annotations

import numpy as np
import pytest
from metrics_helpers import smooth_trajectory

from muse_graph.metrics import (
    MetricsError,
    Trajectory,
    associate,
    ate,
    final_drift_pct,
    rpe,
    velocity_rmse,
)


def _straight(n: int = 1001, dt_ns: int = 10_000_000, speed: float = 0.5) -> Trajectory:
    t = np.arange(n) * dt_ns
    p = np.stack([speed * t * 1e-9, np.zeros(n), np.zeros(n)], 1)
    v = np.tile([speed, 0.0, 0.0], (n, 1))
    return Trajectory(t, p, np.tile([1.0, 0, 0, 0], (n, 1)), velocities=v)


def test_final_drift_percent() -> None:
    ref = smooth_trajectory(2000)  # 20 s at 0.5 m/s
    secs = (ref.t_ns - ref.t_ns[0]) * 1e-9
    drift = np.stack([0.03 * secs, -0.04 * secs, 0 * secs], 1)  # 5 cm/s off, 1.0 m at the end
    est = Trajectory(ref.t_ns, ref.positions + drift, ref.quats)
    expected = 100.0 * np.linalg.norm(drift[-1]) / ref.path_length
    got = final_drift_pct(ref, est)
    assert abs(got - expected) < 1e-9, f"drift {got:.6f}% != {expected:.6f}%"
    assert 9.0 < got < 11.5, f"1 m over ~10 m of path should be ~10%, got {got:.3f}%"
    still = Trajectory(ref.t_ns, np.zeros((len(ref), 3)), ref.quats)
    with pytest.raises(MetricsError, match="travels only"):
        final_drift_pct(still, still)


def test_velocity_rmse_of_a_constant_bias() -> None:
    ref = smooth_trajectory(1000)
    assert ref.velocities is not None
    bias = np.array([0.03, -0.04, 0.12])
    est = Trajectory(ref.t_ns, ref.positions, ref.quats, velocities=ref.velocities + bias)
    got = velocity_rmse(ref, est)
    assert abs(got - 0.13) < 1e-12, f"velocity RMSE {got} for a 0.13 m/s bias"
    # A rigidly rotated estimate: se3 alignment rotates its velocities back.
    Rz = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    turned = ref.transformed(Rz, np.array([1.0, 2.0, 0.0]))
    assert velocity_rmse(ref, turned, align="se3") < 1e-9, "aligned velocities must match"
    assert velocity_rmse(ref, turned) > 0.3, "unaligned rotated velocities must not match"
    with pytest.raises(MetricsError, match="no velocities"):
        velocity_rmse(ref, Trajectory(ref.t_ns, ref.positions, ref.quats))


def test_z_only_error() -> None:
    ref = smooth_trajectory(1000)
    dz = 0.05 * np.sin(np.linspace(0, 6 * np.pi, len(ref)))
    est = Trajectory(ref.t_ns, ref.positions + np.outer(dz, [0, 0, 1.0]), ref.quats)
    res = ate(ref, est, align="none")
    assert np.allclose(res.z_m, np.abs(dz), atol=1e-12), "z error is |Δz| per pose"
    assert abs(res.z_stats["rmse"] - np.sqrt(np.mean(dz**2))) < 1e-12, "z rmse"
    assert np.allclose(res.trans_m, res.z_m, atol=1e-12), "pure z error: norm equals |Δz|"


def test_rpe_seconds_delta_by_construction() -> None:
    """A constant 0.1 m/s velocity error: each pair's RPE translation is 0.1·Δt exactly."""
    rng = np.random.default_rng(4)
    t = np.cumsum(rng.integers(8_000_000, 12_000_000, 1500))
    ref = Trajectory(t, np.zeros((t.size, 3)), np.tile([1.0, 0, 0, 0], (t.size, 1)))
    err_v = np.array([0.06, 0.0, 0.08])
    est = Trajectory(t, np.outer((t - t[0]) * 1e-9, err_v), ref.quats)
    res = rpe(ref, est, 0.5, "s")
    dt = (t[res.j] - t[res.i]) * 1e-9
    assert np.all(dt >= 0.5), "every consecutive pair spans at least delta"
    assert np.all((t[res.j - 1] - t[res.i]) * 1e-9 < 0.5), "each pair ends at the first pose"
    assert np.array_equal(res.i[1:], res.j[:-1]), "consecutive pairs chain end to start"
    assert res.i[0] == 0, "the first pair starts at the first pose"
    assert np.abs(res.trans_m - 0.1 * dt).max() < 1e-12, "RPE translation = 0.1 m/s · Δt"
    allp = rpe(ref, est, 0.5, "s", all_pairs=True)
    gap = np.abs((t[allp.j] - t[allp.i]) * 1e-9 - 0.5)
    assert gap.max() <= 0.05, "all-pairs deltas within the 10% tolerance"
    assert allp.i.size > 5 * res.i.size, "all pairs starts a pair at (nearly) every pose"
    cand = np.abs((t[None, :] - t[allp.i][:, None]) * 1e-9 - 0.5)
    cand[np.arange(t.size)[None, :] <= allp.i[:, None]] = np.inf
    assert np.array_equal(allp.j, np.argmin(cand, axis=1)), "all-pairs j is the nearest in time"


def test_association_tie_goes_to_earlier_stamp() -> None:
    q = np.tile([1.0, 0, 0, 0], (5, 1))
    ref = Trajectory(np.arange(5) * 10_000_000, np.arange(15.0).reshape(5, 3), q)
    est_t = np.array([5_000_000, 15_000_000, 24_000_000, 36_000_000])
    est = Trajectory(est_t, np.zeros((4, 3)), q[:4])
    r, e = associate(ref, est, max_diff=0.005)
    assert r.t_ns.tolist() == [0, 10_000_000, 20_000_000, 40_000_000], (
        f"ties (5 ms each way) must go to the earlier stamp; got {r.t_ns.tolist()}"
    )
    assert e.t_ns.tolist() == est_t.tolist(), "estimate stamps unchanged"
    r2, _ = associate(ref, est, max_diff=0.0049, min_pairs=1)
    assert r2.t_ns.tolist() == [20_000_000, 40_000_000], "pairs beyond max_diff are dropped"


def test_time_offset_association() -> None:
    ref = _straight()
    late = Trajectory(ref.t_ns + 30_000_000_000, ref.positions, ref.quats)
    with pytest.raises(MetricsError, match="no time overlap"):
        associate(ref, late)
    r, e = associate(ref, late, offset=-30.0)
    assert len(r) == len(ref) and np.array_equal(r.positions, e.positions), "offset realigns"
