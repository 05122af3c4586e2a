"""Issue 20 item 13: `inspect` prints sanity statistics (jitter, accelerometer norm, gyro bias
and noise at rest, foot force levels), checked on streams built with known values."""

from __future__ import annotations

import re
import subprocess
from pathlib import Path

import numpy as np
import pytest

from muse_graph.io.sanity import imu_lines, rest_span
from muse_graph.io.summary import jitter_ms
from muse_graph.recording import ImuStream

ROOT = Path(__file__).resolve().parents[2]
RATE = 400.0


def _imu(rest_s: float, move_s: float, bias: np.ndarray, sigma: float) -> ImuStream:
    rng = np.random.default_rng(3)
    n_rest, n_move = int(rest_s * RATE), int(move_s * RATE)
    n = n_rest + n_move
    t_ns = (np.arange(n) * (1e9 / RATE)).astype(np.int64) + 5 * 10**9
    gyro = bias + sigma * rng.standard_normal((n, 3))
    t = np.arange(n_move) / RATE
    gyro[n_rest:, 2] += 2.0 * np.sin(2 * np.pi * 1.5 * t)  # turning in place after the rest
    acc = np.tile([0.0, 0.0, 9.81], (n, 1)) + 0.02 * rng.standard_normal((n, 3))
    acc[n_rest:, 0] += 3.0 * np.sin(2 * np.pi * 2.0 * t)
    return ImuStream(t_ns=t_ns, acc=acc, gyro=gyro)


def test_rest_statistics_give_the_bias_and_noise_they_were_built_with() -> None:
    bias, sigma = np.array([0.01, -0.02, 0.005]), 0.004
    imu = _imu(2.0, 2.0, bias, sigma)
    span = rest_span(imu)
    assert span is not None
    i0, i1 = span
    assert i0 == 0 and 1.5 * RATE <= i1 <= 2.0 * RATE, f"rest found over samples {span}"
    g = imu.gyro[i0:i1]
    tol = 4 * sigma / np.sqrt(i1 - i0)
    np.testing.assert_allclose(g.mean(axis=0), bias, atol=tol, err_msg="gyro mean = bias")
    from muse_graph.recording import JointStream, Meta, Recording

    joints = JointStream(t_ns=imu.t_ns, names=("j",), q=np.zeros((len(imu), 1)))
    lines = imu_lines(Recording(meta=Meta(), imu=imu, joints=joints))
    assert lines[1].startswith("imu at rest 0.00–"), lines
    printed = re.search(r"gyro mean \[(.*?)\] rad/s .* std \[(.*?)\] rad/s", lines[1])
    assert printed, lines[1]
    mean_p, std_p = (np.array([float(v) for v in g.split(",")]) for g in printed.groups())
    np.testing.assert_allclose(mean_p, bias, atol=tol + 5e-5, err_msg="printed gyro mean")
    np.testing.assert_allclose(std_p, sigma, rtol=0.1, err_msg="printed gyro noise")
    assert "|acc| 9.81" in lines[1], lines[1]


def test_jitter_is_the_spread_of_the_regular_steps() -> None:
    rng = np.random.default_rng(0)
    dt = 4e6 + rng.uniform(-0.5e6, 0.5e6, 20000)  # 4 ms ± 0.5 ms uniform: std 0.5/√3 ms
    dt[5000] = 100e6  # one gap, not jitter
    t_ns = np.concatenate([[0], np.cumsum(dt)]).astype(np.int64)
    assert jitter_ms(t_ns) == pytest.approx(0.5 / np.sqrt(3), rel=0.03), "uniform ±0.5 ms"


def test_inspect_prints_the_sanity_block() -> None:
    exe = str(ROOT / ".venv" / "bin" / "muse-graph")
    res = subprocess.run(
        [exe, "inspect", str(ROOT / "data" / "standing_still")],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert res.returncode == 0, res.stderr
    out = res.stdout
    assert "jitter ms" in out and "imu at rest 0.00–" in out, out
    m = next(line for line in out.splitlines() if line.startswith("imu: |acc| mean"))
    assert 9.7 < float(m.split()[3]) < 9.9, f"a standing robot's |acc| is g: {m}"
    assert "feet: normal force p5/p50/p95 per leg: FL " in out, out
