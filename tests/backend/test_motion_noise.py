"""Issue 19: the IMU white noise per keyframe interval, measured on the log by second
differences, recovers a known density and rises where touchdown rings shake the trunk."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

from muse_graph.backend.imu import BaseImu, imu_to_base
from muse_graph.backend.motion_noise import MOTION_WINDOW_S, motion_densities
from muse_graph.config import Config
from muse_graph.run.runner import resolve_robot
from muse_graph.sanitize import check_recording

RATE = 250.0  # Hz
ACC_D, GYRO_D = 2e-3, 3e-4  # white-noise densities, m/s²/√Hz and rad/s/√Hz


def _imu(duration: float, seed: int = 0) -> BaseImu:
    """White noise of ACC_D, GYRO_D on a smooth 2 Hz sway of 3 m/s² and 0.5 rad/s."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration, 1.0 / RATE)
    sway = np.sin(2 * np.pi * 2.0 * t)[:, None]
    acc = 3.0 * sway + ACC_D * np.sqrt(RATE) * rng.standard_normal((t.size, 3))
    gyro = 0.5 * sway + GYRO_D * np.sqrt(RATE) * rng.standard_normal((t.size, 3))
    return BaseImu(np.round(t * 1e9).astype(np.int64), acc, gyro)


def test_second_differences_recover_the_white_noise_density_under_smooth_motion() -> None:
    imu = _imu(6.0)
    kf = np.arange(0, imu.t_ns.size, 25)  # 0.1-s keyframes
    d = motion_densities(imu, kf, 1e-6, 1e-7)
    # Each estimate averages ~300 samples × 3 axes (±5 % one sigma); the 2 Hz sway adds
    # (2π·2)² · 3 m/s² · dt² ≈ 0.008 m/s² to a second difference of ~0.08 m/s² of noise.
    assert np.allclose(d[:, 0], ACC_D, rtol=0.2), f"acc {d[:, 0].min()}..{d[:, 0].max()}"
    assert np.allclose(d[:, 1], GYRO_D, rtol=0.2), f"gyro {d[:, 1].min()}..{d[:, 1].max()}"


def test_the_configured_density_is_a_floor() -> None:
    imu = _imu(3.0)
    kf = np.arange(0, imu.t_ns.size, 25)
    d = motion_densities(imu, kf, 10 * ACC_D, 10 * GYRO_D)
    assert np.all(d[:, 0] == 10 * ACC_D) and np.all(d[:, 1] == 10 * GYRO_D), "floor kept"


def test_a_ringing_stretch_raises_only_its_own_keyframes() -> None:
    imu = _imu(8.0)
    t = imu.t_ns * 1e-9
    ring = np.zeros_like(t)
    for td in np.arange(5.0, 7.0, 0.25):  # touchdowns: a 45 Hz ring of 3 m/s² decaying in 20 ms
        s = t - td
        ring += np.where(s >= 0, 3.0 * np.exp(-np.clip(s, 0, None) / 0.02), 0.0) * np.sin(
            2 * np.pi * 45.0 * s
        )
    acc = imu.acc + ring[:, None] * np.array([0.0, 0.0, 1.0])
    kf = np.arange(0, t.size, 25)
    d = motion_densities(BaseImu(imu.t_ns, acc, imu.gyro), kf, 1e-6, 1e-7)[:, 0]
    t_kf = t[kf[:-1]]
    quiet = t_kf < 5.0 - MOTION_WINDOW_S - 0.1
    shaken = (t_kf > 5.2) & (t_kf < 6.8)
    assert np.allclose(d[quiet], ACC_D, rtol=0.2), f"quiet stretch {d[quiet].max()}"
    # A 45 Hz ring's second difference at 250 Hz is 2(1 − cos(2π·45/250)) = 1.15 of it; its
    # mean square over a 0.25-s step, (1.15·3)²/2 · (τ/2)/0.25 = 0.24 (m/s²)² on one of three
    # axes, gives √(0.24/3/6 · dt) = 7.3 mm/s²/√Hz, with the noise 7.6.
    expect = np.hypot(np.sqrt(0.238 / 3 / 6 / RATE), ACC_D)
    lo, hi = d[shaken].min(), d[shaken].max()
    assert 0.75 * expect < lo <= hi < 1.25 * expect, f"ringing {lo}..{hi} vs {expect} m/s²/√Hz"


def test_uneven_intervals_are_left_out() -> None:
    imu = _imu(3.0)
    t = imu.t_ns.copy()
    t[200:] += 40_000_000  # a 44-ms stall: its ends would read as a huge second difference
    acc = imu.acc.copy()
    acc[200:] += 5.0  # and the stall's step in specific force
    kf = np.arange(0, t.size, 25)
    d = motion_densities(BaseImu(t, acc, imu.gyro), kf, 1e-6, 1e-7)
    assert np.allclose(d[:, 0], ACC_D, rtol=0.25), f"acc {d[:, 0].max()} across the stall"


def _trot_densities(rec: Any) -> tuple[float, float]:
    """Median acc density (m/s²/√Hz) over the keyframe intervals of a recording's first 1.5 s
    (standing) and after 3 s (trotting), measured in the base frame."""
    cfg = Config()
    _robot, rec = resolve_robot(cfg, rec)
    imu = imu_to_base(rec.imu, np.asarray(rec.meta.T_b_imu))
    kf = np.arange(0, imu.t_ns.size, 25)
    d = motion_densities(imu, kf, 1e-6, 1e-7)[:, 0]
    t = (imu.t_ns[kf[:-1]] - imu.t_ns[0]) * 1e-9
    return float(np.median(d[t < 1.5 - MOTION_WINDOW_S])), float(np.median(d[t > 3.0]))


def test_a_nominal_trot_reads_several_times_its_rest_noise_and_a_model_trot_does_not(
    sim: Any,
) -> None:
    # Nominal realism rings the trunk at each touchdown (3 m/s² at 30-60 Hz); the model's
    # IMU has only its white noise, 1.7 mm/s²/√Hz, standing or trotting.
    rest, trot = _trot_densities(check_recording(sim("flat_trot", duration=10.0))[0])
    assert trot > 2.5 * rest, f"nominal: trot {trot:.4f} vs rest {rest:.4f} m/s²/√Hz"
    rest_m, trot_m = _trot_densities(sim("flat_trot", duration=10.0, realism="model"))
    assert trot_m == pytest.approx(rest_m, rel=0.2), f"model: trot {trot_m} vs rest {rest_m}"
    assert rest_m == pytest.approx(1.7e-3, rel=0.2), "the simulator's BMI088 density"
