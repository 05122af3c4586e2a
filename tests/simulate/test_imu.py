"""The simulated IMU: exact against the truth with noise off, configured noise with it on."""

from __future__ import annotations

import numpy as np
import pytest
from simhelpers import DUR, G_W

from muse_graph.geometry import quat_to_rot, rot_to_rotvec, rotation_angle, rotvec_to_rot
from muse_graph.recording import Recording

LEVER = (0.12, -0.04, 0.06)


def integrate_imu(rec: Recording, t_end: float, second_order: bool, step: int = 1):
    """Dead-reckon the recorded IMU from the true state at t = 0, in the base frame.

    Second order: midpoint rotation Exp((ω_k + ω_k+1)/2 dt), trapezoidal velocity, position
    with the matching (2 a_k + a_k+1)/6 dt² term; lever arm moved to the base origin with
    ω̇ from central differences of the gyro. First order (zero-order hold): ω_k and a_k held
    over the step, as GTSAM's preintegration does. ``step`` subsamples the IMU (rate / step).
    Returns (positions (M, 3), rotations (M, 3, 3), indices into the truth (M,)).
    """
    T = np.asarray(rec.meta.T_b_imu)
    R_bi, r = T[:3, :3], T[:3, 3]
    idx = np.flatnonzero(rec.imu.t_s <= t_end)[::step]
    t = rec.imu.t_s[idx]
    w = rec.imu.gyro[idx] @ R_bi.T
    f = rec.imu.acc[idx] @ R_bi.T
    dw = np.gradient(w, t, axis=0)
    f = f - np.cross(dw, r) - np.cross(w, np.cross(w, r))
    gt = rec.groundtruth
    assert gt is not None and gt.velocity is not None
    assert np.array_equal(gt.t_ns, rec.imu.t_ns)
    R = quat_to_rot(gt.quat[0])
    p, v = gt.position[0].copy(), gt.velocity[0].copy()
    ps, Rs = [p.copy()], [R.copy()]
    for k in range(len(t) - 1):
        h = t[k + 1] - t[k]
        a0 = R @ f[k] + G_W
        if second_order:
            R_next = R @ rotvec_to_rot(0.5 * (w[k] + w[k + 1]) * h)
            a1 = R_next @ f[k + 1] + G_W
            p = p + v * h + h * h * (2 * a0 + a1) / 6
            v = v + 0.5 * (a0 + a1) * h
        else:
            R_next = R @ rotvec_to_rot(w[k] * h)
            p = p + v * h + 0.5 * a0 * h * h
            v = v + a0 * h
        R = R_next
        ps.append(p.copy())
        Rs.append(R.copy())
    return np.array(ps), np.array(Rs), idx


def errors(rec: Recording, t_end: float, second_order: bool, step: int = 1) -> tuple[float, float]:
    """Max position error (m) and attitude error (deg) of :func:`integrate_imu` over [0, t_end]."""
    p, R, idx = integrate_imu(rec, t_end, second_order, step)
    gt = rec.groundtruth
    assert gt is not None
    ep = np.linalg.norm(p - gt.position[idx], axis=1).max()
    ea = np.degrees(rotation_angle(np.swapaxes(R, 1, 2) @ quat_to_rot(gt.quat[idx]))).max()
    return float(ep), float(ea)


@pytest.mark.parametrize(
    ("scenario", "kw"),
    [("flat_trot", {}), ("stairs_crawl", {}), ("flat_trot", {"lever_arm": LEVER})],
    ids=["flat_trot", "stairs_crawl", "flat_trot_lever_arm"],
)
def test_second_order_integration_reproduces_the_truth(sim, scenario, kw):
    rec = sim(scenario, duration=DUR if not kw else 10.0, noise=False, **kw)
    ep, ea = errors(rec, 10.0, second_order=True)
    assert ep < 5e-3, f"{scenario} {kw}: IMU integration drifts {ep * 1e3:.3f} mm in 10 s"
    assert ea < 0.05, f"{scenario} {kw}: IMU attitude drifts {ea:.4f} deg in 10 s"


def test_first_order_integration_error_is_first_order_in_dt(sim):
    # zero-order hold (GTSAM-style) has an O(dt) error: halving the rate doubles it
    rec = sim("flat_trot", duration=DUR, noise=False)
    ep1, ea1 = errors(rec, 10.0, second_order=False)
    ep2, ea2 = errors(rec, 10.0, second_order=False, step=2)
    ep_2nd, _ = errors(rec, 10.0, second_order=True)
    print(
        f"\nfirst-order 10 s error at 250 Hz: {ep1 * 1e3:.2f} mm, {ea1:.4f} deg; 125 Hz: "
        f"{ep2 * 1e3:.2f} mm, {ea2:.4f} deg; second order at 250 Hz: {ep_2nd * 1e3:.4f} mm"
    )
    assert ep1 > 20 * ep_2nd, "zero-order hold should be far worse than the second-order scheme"
    assert 1.6 < ep2 / ep1 < 2.4, f"position error ratio {ep2 / ep1:.2f} at half rate, not ~2"
    assert 1.6 < ea2 / ea1 < 2.4, f"attitude error ratio {ea2 / ea1:.2f} at half rate, not ~2"


def test_gyro_matches_the_truth_attitude_increments(sim):
    # independent of the Euler-rate formula: log(R_k^T R_k+1)/dt vs the mean of two gyro samples
    rec = sim("stairs_crawl", duration=DUR, noise=False)
    R = quat_to_rot(rec.groundtruth.quat)
    t = rec.imu.t_s
    w = rec.imu.gyro @ np.asarray(rec.meta.T_b_imu)[:3, :3].T
    inc = rot_to_rotvec(np.swapaxes(R[:-1], 1, 2) @ R[1:]) / np.diff(t)[:, None]
    err = np.abs(inc - 0.5 * (w[1:] + w[:-1])).max()
    assert np.abs(w).max() > 0.05, "the base should rotate"
    assert err < 1e-4, f"gyro disagrees with the truth rotation by {err:.3g} rad/s"


def test_accelerometer_matches_the_truth_velocity(sim):
    rec = sim("flat_trot", duration=DUR, noise=False)
    R = quat_to_rot(rec.groundtruth.quat)
    t = rec.imu.t_s
    a = np.gradient(rec.groundtruth.velocity, t, axis=0)
    f_true = np.einsum("nji,nj->ni", R, a - G_W)
    f_b = rec.imu.acc @ np.asarray(rec.meta.T_b_imu)[:3, :3].T
    err = np.abs(f_b - f_true)[2:-2].max()
    # central differences at 250 Hz: error dt²/6 · jerk, a few mm/s² for this gait
    assert err < 0.05, f"specific force disagrees with d(v)/dt - g by {err:.3g} m/s²"
    assert np.abs(a).max() > 1.0, "the trot should shake the base"


def test_imu_at_rest_reads_gravity_in_its_own_frame(sim):
    rec = sim("flat_trot", duration=DUR, noise=False)
    rest = rec.imu.t_s < 2.0
    # default T_b_imu: 180 deg about y, so the level IMU's z points down: it reads -9.81 on z
    assert np.allclose(rec.imu.acc[rest], [0.0, 0.0, -9.81], atol=1e-9), "standing IMU reading"
    assert np.abs(rec.imu.gyro[rest]).max() < 1e-9, "the standing base rotates"


STATIC_S = 100.0  # s of `static` for the Allan deviation (60 s scatters ~±15 % per axis)


def allan_deviation(x: np.ndarray, m: int) -> np.ndarray:
    """Overlapping Allan deviation (3,) of rate samples x (N, 3) for clusters of m samples."""
    c = np.cumsum(np.vstack([np.zeros((1, x.shape[1])), x]), axis=0)
    avg = (c[m:] - c[:-m]) / m
    d = avg[m:] - avg[:-m]
    return np.sqrt(0.5 * np.mean(d**2, axis=0))


def test_allan_deviation_at_one_second_matches_the_densities(sim):
    rec = sim("static", duration=STATIC_S, noise=True)
    noise = rec.meta.extra["simulation"]["imu_noise"]
    m = round(rec.imu.t_s.size / rec.duration_s)  # samples per second
    for name, x in (("acc", rec.imu.acc), ("gyro", rec.imu.gyro)):
        nd = noise[f"{name}_noise_density"]
        # white noise of density N has sigma_Allan(tau) = N / sqrt(tau): at tau = 1 s, N
        ad = allan_deviation(x, m)
        pooled = float(np.sqrt(np.mean(ad**2)))
        assert abs(pooled / nd - 1) < 0.2, f"{name}: Allan dev {pooled:.3g} vs density {nd:.3g}"
        assert np.all(np.abs(ad / nd - 1) < 0.2), f"{name}: per-axis Allan dev {ad} vs {nd:.3g}"


def test_biases_have_the_configured_size(sim):
    rec = sim("static", duration=STATIC_S, noise=True)
    ideal = np.array([0.0, 0.0, -9.81])
    ba = np.linalg.norm(rec.imu.acc.mean(axis=0) - ideal)
    bg = np.linalg.norm(rec.imu.gyro.mean(axis=0))
    # initial norms 0.05 m/s² and 0.005 rad/s; in 100 s the walks add ~3e-3 and ~2e-4
    assert 0.04 < ba < 0.06, f"accelerometer bias {ba:.4f} m/s², configured 0.05"
    assert 0.004 < bg < 0.006, f"gyro bias {bg:.5f} rad/s, configured 0.005"


def test_acc_bias_zero_removes_the_accelerometer_bias(sim):
    rec = sim("static", duration=30.0, noise=True, acc_bias_zero=True)
    n = rec.imu.t_s.size
    sigma = 1.7e-3 * np.sqrt(250.0)
    err = np.abs(rec.imu.acc.mean(axis=0) - [0.0, 0.0, -9.81])
    assert (err < 5 * sigma / np.sqrt(n)).all(), f"mean acc off the ideal by {err} with no bias"
    assert rec.meta.extra["simulation"]["imu_noise"]["acc_bias_rw"] == 0.0, (
        "meta must say the walk is off"
    )
    assert np.linalg.norm(rec.imu.gyro.mean(axis=0)) > 0.003, "the gyro bias stays on"
