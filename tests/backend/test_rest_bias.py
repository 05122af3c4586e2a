"""Gyro bias from the initial standstill (muse_graph.backend.rest)."""

from __future__ import annotations

import numpy as np

from muse_graph.backend.imu import BaseImu
from muse_graph.backend.rest import rest_gyro_bias

RATE = 250.0
SIGMA_G = 2.4e-4 * np.sqrt(RATE)  # per-sample gyro noise of a 2.4e-4 rad/s/√Hz density
BIAS = np.array([-3.0e-3, 2.0e-3, 4.0e-3])  # rad/s


def _imu(rest_s: float, total_s: float, seed: int = 0) -> BaseImu:
    """Still for rest_s s (gyro = bias + noise, f = (0, 0, g) + noise), then a trot-like sway:
    0.3 rad/s roll rate at 2 Hz and 1 m/s² of lateral specific force."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, total_s, 1.0 / RATE)
    move = np.clip(t - rest_s, 0.0, None)
    on = (t >= rest_s).astype(float)
    gyro = BIAS + rng.normal(0.0, SIGMA_G, (t.size, 3))
    gyro[:, 0] += 0.3 * np.sin(2 * np.pi * 2.0 * move) * on
    acc = np.array([0.0, 0.0, 9.81]) + rng.normal(0.0, 0.03, (t.size, 3))
    acc[:, 1] += 1.0 * np.sin(2 * np.pi * 2.0 * move) * on
    return BaseImu(t_ns=np.round(t * 1e9).astype(np.int64), acc=acc, gyro=gyro)


def _bias(imu: BaseImu):
    return rest_gyro_bias(imu, 2.4e-4, 5e-4, 0.5, 0.02, 0.3, 9.81)


def test_rest_gives_the_bias_within_its_standard_error() -> None:
    for seed in range(5):
        got = _bias(_imu(2.0, 6.0, seed))
        assert got is not None, f"seed {seed}: a 2-s standstill was not found"
        # The sway's first 0.1 s stays under the 6-sigma gate while it builds up: at most
        # about 0.1 s of it may count as rest.
        assert 1.85 <= got.duration_s <= 2.1, f"seed {seed}: rest {got.duration_s:.3f} s, not 2 s"
        se = SIGMA_G / np.sqrt(RATE * got.duration_s)
        err = np.abs(got.bias - BIAS)
        assert (err < 5 * se + 2e-4).all(), f"seed {seed}: bias off by {err} rad/s (se {se:.1e})"
        assert 5e-4 <= got.sigma < 6e-4, f"seed {seed}: sigma {got.sigma:.2e} (floor 5e-4)"


def test_no_rest_prior_when_the_log_starts_moving_or_rests_too_briefly() -> None:
    assert _bias(_imu(0.0, 4.0)) is None, "a log that starts swaying has no initial rest"
    assert _bias(_imu(0.3, 4.0)) is None, "0.3 s of rest is under rest_min_s = 0.5 s"


def test_a_log_that_starts_walking_is_warned_about(sim) -> None:
    from muse_graph.backend import build_problem
    from muse_graph.config import BackendConfig

    rec = sim("flat_trot", duration=6.0)  # stands for ~2.1 s, then trots
    cfg = BackendConfig()
    cfg.camera.mode = "off"
    standing = build_problem(rec, cfg)
    walking = build_problem(rec.slice(int(rec.imu.t_ns[0]) + 3_000_000_000), cfg)
    hint = "does not start with 0.5 s at rest"
    assert not any(hint in w for w in standing.warnings), f"rest missed: {standing.warnings}"
    assert any(hint in w for w in walking.warnings), f"no rest warning: {walking.warnings}"
