"""The one rest detector (muse_graph.rest.find_rest) on hand-made IMU streams and shipped data.

Hand-made streams: 250 Hz, a BMI088-like white noise (σ_g = 2.4e-4·√250 ≈ 3.8e-3 rad/s,
σ_a = 0.03 m/s² per sample), a constant gyro bias. "Moving" is a trot-like sway, 0.3 rad/s of
roll rate and 1 m/s² of lateral specific force at 2 Hz, or the robot being lowered onto its feet
(1.5 m/s² vertical and 0.2 rad/s of pitch rate at 3 Hz). A rest edge is found to within
0.1 s, the averaging window: a sway starting from zero stays under the 6-σ gate for its first
few samples, and a window straddling the edge is judged as a whole.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from muse_graph.io import load_recording
from muse_graph.rest import find_rest

RATE = 250.0
SIGMA_G = 2.4e-4 * np.sqrt(RATE)  # rad/s per sample
SIGMA_A = 0.03  # m/s² per sample
BIAS = np.array([-3.0e-3, 2.0e-3, 4.0e-3])  # rad/s
G = 9.81
EDGE_S = 0.1  # the averaging window: how precisely a rest's ends can be placed


def _imu(still: list[tuple[float, float]], total_s: float, seed: int = 0):
    """(t_ns, acc, gyro): at rest inside the (t0, t1) spans of ``still``, moving elsewhere
    (being lowered before the first rest, a trot-like sway after it)."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, total_s, 1.0 / RATE)
    at_rest = np.zeros(t.size, bool)
    for t0, t1 in still:
        at_rest |= (t >= t0) & (t < t1)
    first = still[0][0] if still else np.inf
    lowering = ~at_rest & (t < first)
    sway = ~at_rest & ~lowering
    gyro = BIAS + rng.normal(0.0, SIGMA_G, (t.size, 3))
    acc = np.array([0.0, 0.0, G]) + rng.normal(0.0, SIGMA_A, (t.size, 3))
    gyro[sway, 0] += 0.3 * np.sin(2 * np.pi * 2.0 * t[sway])
    acc[sway, 1] += 1.0 * np.sin(2 * np.pi * 2.0 * t[sway])
    gyro[lowering, 1] += 0.2 * np.cos(2 * np.pi * 3.0 * t[lowering])
    acc[lowering, 2] += 1.5 * np.cos(2 * np.pi * 3.0 * t[lowering])
    return np.round(t * 1e9).astype(np.int64) + 10**18, acc, gyro


def _bias_ok(got, n: int, edge: int = 0) -> None:
    """Mean and spread of a rest of n samples match the still segment's noise; ``edge``
    samples of a motion that stops abruptly (up to 0.2 rad/s, 1.5 m/s²) may be included, as
    the 0.1-s windows cannot place the edge to the sample."""
    se = SIGMA_G / np.sqrt(n) + edge * 0.2 / n
    err = np.abs(got.gyro_mean - BIAS)
    assert (err < 5 * se).all(), f"gyro mean off the bias by {err} rad/s (5 se = {5 * se:.1e})"
    g_spread = np.sqrt(SIGMA_G**2 + edge * 0.2**2 / n)
    a_spread = np.sqrt(SIGMA_A**2 + edge * 1.5**2 / n)
    assert np.all((got.gyro_std > 0.8 * SIGMA_G) & (got.gyro_std < 1.2 * g_spread)), (
        f"gyro spread {got.gyro_std} rad/s, noise {SIGMA_G:.2e}"
    )
    assert np.all((got.acc_std > 0.8 * SIGMA_A) & (got.acc_std < 1.2 * a_spread)), (
        f"acc spread {got.acc_std} m/s², noise {SIGMA_A:.2e}"
    )
    f_tol = 0.02 + edge * 1.5 / n  # noise allowance plus the edge samples' pull
    assert abs(np.linalg.norm(got.acc_mean) - G) < f_tol, f"|f| at rest {got.acc_mean} m/s²"


def test_rest_at_the_start_is_found_by_default() -> None:
    for seed in range(3):
        t_ns, acc, gyro = _imu([(0.0, 2.0)], 6.0, seed)
        got = find_rest(t_ns, acc, gyro, gravity=G)
        assert got is not None, f"seed {seed}: a 2-s standstill at t = 0 was not found"
        assert got.start == 0 and got.t0_ns == t_ns[0], f"seed {seed}: starts at {got.start}"
        assert abs(got.duration_s - 2.0) < EDGE_S, f"seed {seed}: rest {got.duration_s:.3f} s"
        assert got.stop - got.start == round(got.duration_s * RATE) + 1, "stop/stamps differ"
        _bias_ok(got, got.stop - got.start)


def test_rest_after_being_lowered_is_found_only_when_searched_for() -> None:
    # The real Go1's pattern (issue 18): lowered onto its feet, at rest 0.75-2.2 s, then trots.
    for seed in range(3):
        t_ns, acc, gyro = _imu([(0.75, 2.2)], 6.0, seed)
        assert find_rest(t_ns, acc, gyro, gravity=G) is None, "the log starts moving"
        got = find_rest(t_ns, acc, gyro, gravity=G, search_s=3.0)
        assert got is not None, f"seed {seed}: the rest from 0.75 s was not found"
        t0 = (got.t0_ns - t_ns[0]) * 1e-9
        t1 = (got.t1_ns - t_ns[0]) * 1e-9
        assert abs(t0 - 0.75) < EDGE_S, f"seed {seed}: rest starts at {t0:.3f} s, not 0.75"
        # It ends before the first window that holds motion: up to one window early.
        assert -EDGE_S - 1 / RATE <= t1 - 2.2 < 0, f"seed {seed}: rest ends at {t1:.3f} s, not 2.2"
        _bias_ok(got, got.stop - got.start, edge=8)
        cut = find_rest(t_ns, acc, gyro, gravity=G, search_s=3.0, max_s=1.0)
        assert cut is not None and cut.start == got.start, "max_s moved the start"
        assert abs(cut.duration_s - 1.0) <= 1.0 / RATE, f"max_s 1 s gave {cut.duration_s:.3f} s"


def test_a_rest_starting_after_the_search_span_is_not_taken() -> None:
    t_ns, acc, gyro = _imu([(0.75, 2.2)], 6.0)
    assert find_rest(t_ns, acc, gyro, gravity=G, search_s=0.5) is None, "rest 0.25 s too late"


def test_no_rest_in_a_moving_log_or_a_short_pause() -> None:
    t_ns, acc, gyro = _imu([], 6.0)
    assert find_rest(t_ns, acc, gyro, gravity=G, search_s=None) is None, "moving all along"
    t_ns, acc, gyro = _imu([(1.0, 1.3)], 6.0)
    assert find_rest(t_ns, acc, gyro, gravity=G, search_s=None) is None, "0.3 s < min_s 0.5 s"


def test_gravity_gate_and_unknown_units() -> None:
    t_ns, acc, gyro = _imu([(0.0, 2.0)], 4.0)
    # An accelerometer in g: rejected against 9.81 m/s², found when units are not assumed.
    assert find_rest(t_ns, acc / G, gyro, gravity=G) is None, "|f| = 1 accepted as 9.81 m/s²"
    got = find_rest(t_ns, acc / G, gyro)
    assert got is not None and abs(np.linalg.norm(got.acc_mean) - 1.0) < 2e-3, "rest in g"


def test_moving_joints_end_the_rest() -> None:
    # IMU quiet for 4 s, but a leg starts moving at 1.5 s (0.2 rad at 1 Hz, 1e-3 rad noise).
    t_ns, acc, gyro = _imu([(0.0, 4.0)], 4.0)
    t = (t_ns - t_ns[0]) * 1e-9
    rng = np.random.default_rng(1)
    q = 0.8 + rng.normal(0.0, 1e-3, (t.size, 3))
    q[t >= 1.5, 1] += 0.2 * np.sin(2 * np.pi * 1.0 * (t[t >= 1.5] - 1.5))
    imu_only = find_rest(t_ns, acc, gyro, gravity=G)
    assert imu_only is not None and imu_only.duration_s > 3.9, "quiet IMU: rest to the end"
    got = find_rest(t_ns, acc, gyro, q=q, gravity=G)
    assert got is not None and abs(got.duration_s - 1.5) < EDGE_S, (
        f"joints move at 1.5 s; rest {got.duration_s if got else None} s"
    )


def test_the_shipped_standing_recording_is_at_rest_throughout() -> None:
    # data/standing_still: 5 s standing, BMI088 noise densities, no bias (data/README.md).
    rec = load_recording(Path(__file__).resolve().parents[1] / "data" / "standing_still")
    imu = rec.imu
    got = find_rest(imu.t_ns, imu.acc, imu.gyro, gravity=rec.meta.gravity)
    assert got is not None and got.start == 0, "standing still from t = 0"
    assert got.duration_s > 5.0 - EDGE_S, f"rest of {got.duration_s:.3f} s in a 5-s log"
    se = 2.4e-4 * np.sqrt(250.0) / np.sqrt(got.stop)
    assert (np.abs(got.gyro_mean) < 5 * se).all(), f"no gyro bias, mean {got.gyro_mean} rad/s"
    assert abs(np.linalg.norm(got.acc_mean) - 9.81) < 0.01, f"|f| {got.acc_mean} m/s²"
    sigma_a = 1.7e-3 * np.sqrt(250.0)
    assert np.allclose(got.acc_std, sigma_a, rtol=0.25), f"acc spread {got.acc_std} vs {sigma_a}"


def test_the_first_of_two_rests_is_taken() -> None:
    t_ns, acc, gyro = _imu([(3.3, 3.9), (7.0, 8.5)], 10.0)
    got = find_rest(t_ns, acc, gyro, gravity=G, search_s=None)
    assert got is not None, "two rests, none found"
    t0 = (got.t0_ns - t_ns[0]) * 1e-9
    assert abs(t0 - 3.3) < EDGE_S, f"first rest starts at 3.3 s, found {t0:.3f} s"
    later = find_rest(t_ns, acc, gyro, gravity=G, search_s=None, min_s=1.0)
    assert later is not None, "the 1.5-s rest was not found"
    t0 = (later.t0_ns - t_ns[0]) * 1e-9
    assert abs(t0 - 7.0) < EDGE_S, f"min_s 1 s skips the 0.6-s rest: found {t0:.3f} s, not 7"


def test_a_poor_gyros_zero_rate_offset_does_not_hide_the_rest() -> None:
    # A consumer MEMS gyro may read 1-3 deg/s at rest; the rest must still be found (and its
    # mean is then that offset), since the calibration exists to measure it.
    offset = np.array([0.03, -0.02, 0.025])  # rad/s, |offset| = 0.044 rad/s = 2.5 deg/s
    t_ns, acc, gyro = _imu([(0.0, 2.0)], 6.0)
    got = find_rest(t_ns, acc, gyro + offset, gravity=G)
    assert got is not None, "a 2-s standstill with a 2.5 deg/s gyro offset was not found"
    assert abs(got.duration_s - 2.0) < EDGE_S, f"rest {got.duration_s:.3f} s, not 2 s"
    err = np.abs(got.gyro_mean - (BIAS + offset))
    assert (err < 5 * SIGMA_G / np.sqrt(got.stop - got.start)).all(), f"offset off by {err}"
    spun = find_rest(t_ns, acc, gyro + np.array([0.0, 0.0, 0.2]), gravity=G)
    assert spun is None, "a steady 0.2 rad/s turn on the spot was taken for a rest"
