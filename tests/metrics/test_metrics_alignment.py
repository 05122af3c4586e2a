"""Alignment by construction: transform a copy, align it back, recover the transform."""

from __future__ import annotations

import numpy as np
import pytest
from metrics_helpers import random_trajectory, smooth_trajectory

from muse_graph.geometry import rotvec_to_rot
from muse_graph.metrics import MetricsError, Trajectory, ate, compute_alignment


def _random_rotation(rng: np.random.Generator) -> np.ndarray:
    axis = rng.normal(size=3)
    return rotvec_to_rot(axis / np.linalg.norm(axis) * rng.uniform(0.3, 3.0))


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("method", ["se3", "sim3"])
def test_umeyama_recovers_random_transform(seed: int, method: str) -> None:
    rng = np.random.default_rng(seed)
    ref = random_trajectory(rng, 300)
    R, t = _random_rotation(rng), rng.normal(0, 20, 3)
    s = float(rng.uniform(0.3, 3.0)) if method == "sim3" else 1.0
    # est = S⁻¹(ref): aligning est back onto ref must find S = (s, R, t).
    Rinv, sinv = R.T, 1.0 / s
    est = ref.transformed(Rinv, -sinv * Rinv @ t, sinv)
    al = compute_alignment(ref, est, method)
    assert np.abs(al.rotation - R).max() < 1e-9, f"{method}: rotation not recovered"
    assert np.abs(al.translation - t).max() < 1e-9, f"{method}: translation not recovered"
    assert abs(al.scale - s) < 1e-9, f"{method}: scale {al.scale} != {s}"
    res = ate(ref, est, align=method)
    assert res.stats["max"] < 1e-9, f"{method}: aligned copy has ATE {res.stats['max']:.3g} m"
    assert res.rot_stats["max"] < 1e-7, f"{method}: aligned copy has angle error"


def test_se3_cannot_fix_scale_but_sim3_can() -> None:
    ref = smooth_trajectory(800)
    est = ref.transformed(np.eye(3), np.zeros(3), 1.2)
    assert ate(ref, est, align="se3").stats["rmse"] > 0.1, "se3 must leave a 20% scale error"
    assert ate(ref, est, align="sim3").stats["rmse"] < 1e-9, "sim3 must remove a pure scale"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_posyaw_recovers_yaw_and_translation(seed: int) -> None:
    rng = np.random.default_rng(seed)
    ref = random_trajectory(rng, 300)
    yaw = float(rng.uniform(-np.pi, np.pi))
    Rz = rotvec_to_rot(np.array([0.0, 0.0, yaw]))
    t = rng.normal(0, 10, 3)
    est = ref.transformed(Rz.T, -Rz.T @ t)
    al = compute_alignment(ref, est, "posyaw")
    dyaw = np.angle(np.exp(1j * (al.yaw - yaw)))
    assert abs(dyaw) < 1e-9, f"posyaw: yaw off by {dyaw:.3g} rad"
    assert np.abs(al.translation - t).max() < 1e-9, "posyaw: translation not recovered"
    res = ate(ref, est, align="posyaw")
    assert res.stats["max"] < 1e-9 and res.rot_stats["max"] < 1e-7, "posyaw residual not ~0"


def test_posyaw_leaves_roll_and_pitch_visible() -> None:
    ref = smooth_trajectory(1500)
    tilt = rotvec_to_rot(np.deg2rad([2.0, -2.0, 0.0]))  # 2.83° tilt of the whole world
    tilt_deg = np.rad2deg(np.linalg.norm(np.deg2rad([2.0, -2.0])))
    Rz = rotvec_to_rot(np.array([0.0, 0.0, 0.7]))
    est = ref.transformed(Rz @ tilt, np.array([1.0, -2.0, 0.5]))
    posyaw = ate(ref, est, align="posyaw")
    assert posyaw.rot_stats["min"] > tilt_deg - 1e-6, (
        f"posyaw must keep the {tilt_deg:.2f}° tilt visible, min error "
        f"{posyaw.rot_stats['min']:.3f}°"
    )
    assert posyaw.stats["rmse"] > 0.01, "a tilted 3 m circle must leave position error"
    full = ate(ref, est, align="se3")
    assert full.rot_stats["max"] < 1e-7 and full.stats["max"] < 1e-9, "se3 must remove the tilt"


def test_origin_alignment_maps_first_pose() -> None:
    rng = np.random.default_rng(5)
    ref = random_trajectory(rng, 200)
    R, t = _random_rotation(rng), rng.normal(0, 5, 3)
    est = ref.transformed(R, t)
    res = ate(ref, est, align="origin")
    assert res.stats["max"] < 1e-9, "origin alignment of a rigidly moved copy must be exact"
    assert np.abs(res.alignment.rotation - R.T).max() < 1e-9, "origin: rotation not R⁻¹"


def test_alignment_on_first_n_poses() -> None:
    rng = np.random.default_rng(3)
    ref = random_trajectory(rng, 400)
    R, t = _random_rotation(rng), rng.normal(0, 5, 3)
    moved = ref.transformed(R.T, -R.T @ t)
    # The second half of the estimate drifts away; only the first 150 poses are clean.
    p = moved.positions.copy()
    p[200:] += np.linspace(0, 3, 200)[:, None] * np.array([1.0, 0.5, 0.0])
    est = Trajectory(moved.t_ns, p, moved.quats)
    first = compute_alignment(ref, est, "se3", n=150)
    assert np.abs(first.rotation - R).max() < 1e-9, "first-150 alignment must recover R"
    assert np.abs(first.translation - t).max() < 1e-9, "first-150 alignment must recover t"
    allp = compute_alignment(ref, est, "se3")
    assert np.abs(allp.translation - t).max() > 1e-3, "all-pose alignment should be biased"
    res = ate(ref, est, align="se3", n_align=150)
    assert res.trans_m[:200].max() < 1e-9, "poses before the drift must align exactly"


def test_degenerate_inputs_say_why() -> None:
    n = 50
    t = np.arange(n) * 10_000_000
    line = np.stack([np.linspace(0, 5, n), 2 * np.linspace(0, 5, n), np.zeros(n)], 1)
    q = np.tile([1.0, 0.0, 0.0, 0.0], (n, 1))
    straight = Trajectory(t, line, q)
    for method in ("se3", "sim3"):
        with pytest.raises(MetricsError, match="collinear"):
            ate(straight, straight, align=method)
    vertical = Trajectory(t, np.stack([np.zeros(n), np.zeros(n), np.linspace(0, 1, n)], 1), q)
    with pytest.raises(MetricsError, match="horizontal"):
        ate(vertical, vertical, align="posyaw")
    with pytest.raises(MetricsError, match="no time overlap"):
        ate(straight, Trajectory(t + 10**10, line, q), align="none")
    with pytest.raises(MetricsError, match="only 2 poses"):
        ate(straight, straight.take([0, 1]), align="none")
    with pytest.raises(MetricsError, match="unknown alignment"):
        ate(straight, straight, align="se2")
