"""Issue 18: the front end calibrates on the log itself (rest, noise, per-leg contact levels).

The real iCub figures (ATE, slipping share, no swing) are in tests/real/test_icub_real.py.
"""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.config import Config
from muse_graph.frontend import FilterPipeline
from muse_graph.recording import FeetStream
from muse_graph.robot import load_robot


def _normal_only(rec, scale: float, offset: float):
    feet = rec.feet
    fz = np.asarray(feet.fz, dtype=float)
    new = FeetStream(t_ns=feet.t_ns, legs=feet.legs, normal_force=scale * fz + offset)
    return rec.replace(feet=new)


def test_contact_decisions_follow_any_force_unit(sim) -> None:
    robot = load_robot("aliengo")
    rec = sim("flat_trot", duration=8.0)
    assert rec.feet is not None
    newton = _normal_only(rec, 1.0, 0.0)
    counts = _normal_only(rec, 7.3, 40.0)  # raw counts: a gain and an offset
    cfg = Config().frontend
    a = FilterPipeline(robot, cfg).run(newton)
    b = FilterPipeline(robot, cfg).run(counts)
    assert a.calibration["rest_s"] is not None, "flat_trot starts at rest"
    assert not a.calibration["all_stance"], "a trot swings its legs"
    for i, leg in enumerate(a.legs):
        phases = int(np.sum(np.diff(a.contact[:, i].astype(int)) != 0)) + 1
        diff = int(np.sum(a.contact[:, i] != b.contact[:, i]))
        assert phases > 4, f"{leg}: {phases} contact phases, expected a gait"
        assert diff <= 3 * phases, f"{leg}: {diff} samples differ over {phases} phases"
    # Thresholds themselves are in the log's unit: counts = 7.3 N + 40.
    fa, fb = a.calibration["f_enter"], b.calibration["f_enter"]
    for leg in a.legs:
        assert fb[leg] == pytest.approx(7.3 * fa[leg] + 40.0, rel=1e-6), (leg, fa, fb)


def test_no_rest_falls_back_and_warns(sim) -> None:
    robot = load_robot("aliengo")
    rec = sim("flat_trot", duration=8.0)
    # A rest longer than the log cannot be found.
    cfg = Config.model_validate({"frontend": {"calibration": {"min_rest_s": 30.0}}}).frontend
    fr = FilterPipeline(robot, cfg).run(rec)
    assert fr.calibration["rest_s"] is None, fr.calibration
    assert any("no rest" in w for w in fr.warnings), fr.warnings
    assert fr.calibration["f_enter"] is None, "without a rest the configured thresholds apply"


def test_event_precision_recall_counts_runs_above_the_speed() -> None:
    from muse_graph.frontend.slip import event_precision_recall

    n = 40
    truth = np.zeros((n, 1), bool)
    pred = np.zeros((n, 1), bool)
    speed = np.zeros((n, 1))
    truth[5:10], speed[5:10] = True, 0.3  # a fast slip, detected late but inside
    pred[8:12] = True
    truth[20:24], speed[20:24] = True, 0.05  # a micro-slip: not counted for recall
    truth[30:35], speed[30:35] = True, 0.2  # a fast slip missed
    pred[15:17] = True  # a false alarm
    p, r, n_p, n_t = event_precision_recall(pred, truth, speed, 0.1)
    assert (n_p, n_t) == (2, 2), f"events: {n_p} predicted, {n_t} counted (expected 2, 2)"
    assert p == pytest.approx(0.5) and r == pytest.approx(0.5), (p, r)


def test_per_event_slip_precision_and_recall_on_the_slippery_sheet(sim) -> None:
    # Issue 18's acceptance: per-event precision >= 0.9 and recall >= 0.8 for slips faster than
    # 0.1 m/s, at defaults, realism nominal; pooled over dev seeds 0-2. It was an xfail at 0.895
    # while a slip was reported after 2 samples (8 ms): a slip is now reported once it has
    # lasted slip.report_s (0.04 s), the estimate acts after slip.debounce_s (0.012 s); per
    # seed P / R 0.93/0.94, 1.00/0.94, 0.98/0.83, pooled 0.97 / 0.90 (dev seeds 0-9 0.979 / 0.935).
    from benchmarks.bench_slip_events import figures

    robot = load_robot("aliengo")
    hit_p = n_p = hit_t = n_t = 0.0
    for seed in (0, 1, 2):
        rec = sim("rocks_slippery_trot", duration=30.0, seed=seed).replace(camera=None)
        f = figures(rec, robot)
        hit_p += f["event_p"] * f["n_pred"]
        n_p += f["n_pred"]
        hit_t += f["event_r"] * f["n_counted"]
        n_t += f["n_counted"]
    assert n_t > 100, f"only {n_t:.0f} labelled slips above 0.1 m/s on three 30-s runs"
    assert hit_p / n_p >= 0.9, f"per-event slip precision {hit_p / n_p:.3f} < 0.9"
    assert hit_t / n_t >= 0.8, f"per-event slip recall {hit_t / n_t:.3f} < 0.8"


def test_dq_source_is_chosen_per_leg_by_its_noise_at_rest(sim) -> None:
    import dataclasses

    robot = load_robot("aliengo")
    rec = sim("flat_trot", duration=8.0)
    js = rec.joints
    assert js.dq is not None
    rng = np.random.default_rng(0)
    # dq noise of 1 rad/s is far above the finite difference of q (encoder noise ~1e-3 rad
    # low-passed at 25 Hz: a few 0.01 rad/s), so every leg must switch to the difference.
    noisy = rec.replace(joints=dataclasses.replace(js, dq=js.dq + rng.normal(0, 1.0, js.dq.shape)))
    cfg = Config().frontend
    fr = FilterPipeline(robot, cfg).run(noisy)
    assert set(fr.calibration["dq_source"].values()) == {"finite_difference"}, fr.calibration
    # Without dq in the log there is only the difference.
    none = FilterPipeline(robot, cfg).run(rec.replace(joints=dataclasses.replace(js, dq=None)))
    assert set(none.calibration["dq_source"].values()) == {"finite_difference"}
    # The chosen source's noise is the one in the leg covariance. Forced to the recording, it is
    # the 1 rad/s noise linearly interpolated to the IMU stamps (its own clock under nominal
    # realism): a (1 - a) mix of two draws has σ √(a² + (1 - a)²), √(2/3) = 0.82 on average.
    forced = Config.model_validate({"frontend": {"leg_odometry": {"dq_source": "recording"}}})
    fr_rec = FilterPipeline(robot, forced.frontend).run(noisy)
    stds = fr_rec.calibration["joint_velocity_std_rad_s"]
    assert all(0.72 < s < 0.92 for leg in stds.values() for s in leg), stds


def test_touchdown_profile_scales_only_the_bins_above_the_chi2_median() -> None:
    # Synthetic gait window: 40 stances of 0.2 s at 400 Hz on one leg, d² drawn from χ²(2)
    # (exponential, mean 2) and multiplied by 9 in the first 0.02 s after touchdown.
    from muse_graph.frontend.impact import BIN_S, scale_at, time_since_touchdown, touchdown_profile

    rng = np.random.default_rng(1)
    rate, n_st, n_sw = 400, 80, 40
    contact = np.tile(np.r_[np.ones(n_st, bool), np.zeros(n_sw, bool)], 40)[:, None]
    t = (np.arange(contact.shape[0]) * 1e9 / rate).astype(np.int64)
    tau = time_since_touchdown(t, contact)
    assert np.nanmax(tau) == pytest.approx((n_st - 1) / rate), "time since touchdown"
    d2 = rng.exponential(2.0, contact.shape)
    d2[tau < 0.02] *= 9.0
    prof = touchdown_profile(d2, tau, np.ones(contact.shape[0], bool))
    # 8 samples per bin per stance, 320 per bin: a bin's median has a relative spread of
    # 1.44 / sqrt(320) = 8 %, so the impact bins are ~9 and the others below 1.3 (1 + 3.6 σ).
    n_imp = round(0.02 / BIN_S)
    assert np.all((prof[:n_imp] > 7.0) & (prof[:n_imp] < 11.0)), f"impact scale {prof}, not ~9"
    assert np.all(prof[n_imp:] < 1.3), f"profile {prof}: only the impact bins are far above 1"
    m = scale_at(prof, tau)
    assert np.all(m[~contact[:, 0]] == 1.0), "swing samples must keep scale 1"
    assert np.all(m[tau < 0.02] > 7.0) and np.all(m[tau >= 0.02] < 1.3), "scale by phase"
