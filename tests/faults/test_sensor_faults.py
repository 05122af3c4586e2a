"""Sensor faults on simulated trots, run through ``muse-graph run``: camera dropout, IMU gaps,
a lifted robot, every leg slipping.

Error bounds: the drift over the fault's window (translation error of the motion since the
window's start, see helpers.window_drift) is at most 1.5 times that of a proprioceptive-only
run (legs + IMU, camera off) over the same window.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from muse_graph.config import FrontendConfig
from muse_graph.frontend import FilterPipeline
from muse_graph.geometry import quat_to_rot
from muse_graph.io import load_recording
from muse_graph.robot import load_robot
from tests.faults.helpers import (
    assert_completes,
    assert_exit2,
    imu_gap,
    lift_robot,
    run_cli,
    run_drift,
    write_config,
)

BOUND = 1.5  # the factor over the proprioceptive-only run
FILTER_AIR_BOUND = 2.5  # the lifted filter against the fault-free legs (camera drift, see test)


@pytest.fixture(scope="module")
def robot() -> Any:
    return load_robot("aliengo")


@pytest.fixture(scope="module")
def work(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("sensor_faults")


@pytest.fixture(scope="module")
def cfg(work: Path) -> Path:
    return write_config(work, ["filter", "isam2"])


def _run(cfg: Path, data: Path, out: Path, capsys: Any, *extra: str) -> Any:
    return run_cli(["run", str(cfg), "--data", str(data), "--out", str(out), *extra], capsys)


@pytest.fixture(scope="module")
def flat15(sim: Callable[..., Any]) -> Any:
    # realism off (issue 16): the injected fault is the only irregularity; realism's own gaps
    # and bursts would change the gap counts and bounds asserted here
    return sim("flat_trot", duration=15.0, realism="model")


def reference_run(cfg: Path, data: Path, out: Path, overrides: list[str]) -> Path:
    """A reference run (library call, quiet): the run folder."""
    from muse_graph.run.experiment import run_experiment

    run_experiment(cfg, data=data, out=out, overrides=overrides, quiet=True)
    return out


PROPRIO_SET = ["frontend.camera=false", "backend.camera.mode=off"]


@pytest.fixture(scope="module")
def proprio15(flat15: Any, save_csv: Callable[..., Path], cfg: Path, work: Path) -> Path:
    """Proprioceptive-only run of the fault-free 15-s trot (the reference of the bounds)."""
    return reference_run(cfg, save_csv(flat15, "flat15"), work / "proprio15", PROPRIO_SET)


def test_camera_dropout_10s(
    sim: Callable[..., Any], save_csv: Callable[..., Path], cfg: Path, work: Path, capsys: Any
) -> None:
    rec = sim("flat_trot", duration=20.0, camera_dropouts=((6.0, 16.0),))
    clean = sim("flat_trot", duration=20.0)
    out = work / "dropout"
    res = _run(cfg, save_csv(rec, "dropout"), out, capsys)
    assert_completes(res, out, "camera dropout 6.0–16.0 s", "keyframes have no camera pose")
    ref = reference_run(cfg, save_csv(clean, "flat20"), work / "dropout_ref", PROPRIO_SET)
    t0 = int(rec.imu.t_ns[0])
    for name in ("filter", "isam2"):
        got = run_drift(out, name, 6.0, 16.0, t0)
        bound = run_drift(ref, name, 6.0, 16.0, t0)
        assert got <= BOUND * bound, (
            f"{name}: drift {got:.4f} m over the 10-s dropout > {BOUND} x the proprioceptive-only "
            f"run's {bound:.4f} m"
        )


@pytest.mark.parametrize("length", [0.05, 1.0])
def test_imu_gap_completes_bounded_and_inflates_covariance(
    length: float,
    flat15: Any,
    robot: Any,
    save_csv: Callable[..., Path],
    cfg: Path,
    work: Path,
    proprio15: Path,
    capsys: Any,
) -> None:
    rec = imu_gap(flat15, 8.0, length)
    data = save_csv(rec, f"imugap{length}")
    out = work / f"imugap{length}"
    res = _run(cfg, data, out, capsys)
    gap = f"{length + 0.002:.3f}" if length < 0.1 else f"{length:.3f}"  # 4-ms grid: 52 ms, 1 s
    assert_completes(res, out, f"imu: 1 gap(s) longer than 3 sample periods, longest {gap} s")
    assert_completes(res, out, f"IMU gaps: 1 longer than 0.02 s (longest {gap} s at 8.000 s)")

    # The filter steps through the gap on joint stamps without accelerometer: its velocity
    # covariance there is inflated over the fault-free run's at the same times.
    fr = FilterPipeline(robot, FrontendConfig()).run(load_recording(data))
    ref = FilterPipeline(robot, FrontendConfig()).run(load_recording(save_csv(flat15, "flat15")))
    t = (fr.t_ns - fr.t_ns[0]) * 1e-9
    inside = (t > 8.0) & (t < 8.0 + length)
    assert inside.sum() >= round(length / 0.004) - 2, "the gap is bridged on joint stamps"
    j = np.searchsorted(ref.t_ns, fr.t_ns[inside])
    var = np.trace(fr.cov_v[inside], axis1=1, axis2=2)
    var_ref = np.trace(ref.cov_v[j], axis1=1, axis2=2)
    assert (var[-3:] > 3 * var_ref[-3:]).all(), (
        f"velocity variance at the end of the gap {var[-3:]} is not inflated over the fault-free "
        f"{var_ref[-3:]} m²/s²"
    )
    after = (t > 8.0 + length + 0.5) & (t < 8.0 + length + 1.0)
    j2 = np.searchsorted(ref.t_ns, fr.t_ns[after])
    ratio = np.trace(fr.cov_v[after], axis1=1, axis2=2) / np.trace(ref.cov_v[j2], axis1=1, axis2=2)
    assert ratio.max() < 1.5, f"covariance still {ratio.max():.2f}x inflated 0.5 s after the gap"

    if length >= 1.0:
        # The legs kept measuring through the gap: the smoother bridges it with their motion.
        assert_completes(res, out, "bridged with weak priors on the legs' displacement")
        t0 = int(rec.imu.t_ns[0])
        for name in ("filter", "isam2"):
            got = run_drift(out, name, 8.0, 9.0 + length, t0)
            bound = run_drift(proprio15, name, 8.0, 9.0 + length, t0)
            assert got <= BOUND * bound, (
                f"{name}: drift {got:.4f} m over the 1-s IMU gap and 1 s after > {BOUND} x the "
                f"proprioceptive-only run's {bound:.4f} m"
            )


def test_imu_gap_over_max_gap_stops_naming_the_time(
    flat15: Any, save_csv: Callable[..., Path], cfg: Path, work: Path, capsys: Any
) -> None:
    data = save_csv(imu_gap(flat15, 8.0, 2.5), "imugap2.5")
    out = work / "imugap_long"
    res = _run(cfg, data, out, capsys)
    assert_exit2(res, out, "imu: gap of 2.500 s at t=8.000 s", "dataset.max_gap_s = 2 s")
    # The limit is the config key: raising it lets the same recording run.
    res = _run(cfg, data, out, capsys, "--set", "dataset.max_gap_s=3")
    assert_completes(res, out, "imu: 1 gap(s) longer than 3 sample periods, longest 2.500 s")


def test_lifted_robot_has_no_leg_information_and_bounded_error(
    flat15: Any,
    robot: Any,
    save_csv: Callable[..., Path],
    cfg: Path,
    work: Path,
    proprio15: Path,
    capsys: Any,
) -> None:
    rec = lift_robot(flat15, 7.0, 9.0)
    data = save_csv(rec, "lifted")
    out = work / "lifted"
    res = _run(cfg, data, out, capsys)
    doc = assert_completes(res, out, "no stance leg 7.0–9.0 s", "keyframes have no stance leg")
    # One keyframe every 0.1 s: the 2 s in the air hold 19-21 keyframes, all without leg factor.
    n = [
        int(m.group(1))
        for w in doc["warnings"]
        if (m := re.match(r"(\d+) of \d+ keyframes have no stance", w))
    ]
    assert n and 19 <= n[0] <= 21, f"keyframes without a leg factor: {n} (expected 19-21 in 2 s)"

    fr = FilterPipeline(robot, FrontendConfig()).run(load_recording(data))
    t = (fr.t_ns - fr.t_ns[0]) * 1e-9
    air = (t >= 7.0) & (t < 9.0)
    assert not fr.contact[air].any(), "a leg was taken as in stance while the robot was lifted"
    assert np.isnan(fr.leg_velocity_b[air]).all(), "leg odometry reported while lifted"
    assert np.isfinite(fr.leg_velocity_b[(t > 9.2) & (t < 10.0)]).all(), "legs back after 9 s"

    # Reference: legs + IMU only on the same recording (IMU alone in the air).
    ref = reference_run(cfg, data, work / "lifted_ref", PROPRIO_SET)
    t0 = int(rec.imu.t_ns[0])
    for name in ("filter", "isam2"):
        got = run_drift(out, name, 7.0, 9.0, t0)
        bound = run_drift(ref, name, 7.0, 9.0, t0)
        assert got <= BOUND * bound, (
            f"{name}: drift {got:.4f} m while lifted > {BOUND} x the proprioceptive-only run's "
            f"{bound:.4f} m"
        )
    # The smoother, which fills the window from both sides, also stays within 1.5 x the
    # fault-free proprioceptive run.
    got = run_drift(out, "isam2", 7.0, 9.0, t0)
    clean = run_drift(proprio15, "isam2", 7.0, 9.0, t0)
    assert got <= BOUND * clean, (
        f"isam2 lifted drift {got:.4f} m > {BOUND} x fault-free {clean:.4f}"
    )
    # The causal filter in the air follows the camera velocity, whose own drift over these 2 s
    # (1% of the distance plus heading drift: 0.8-1.5 cm on seeds 0-2) is already 1.1-1.7 x the
    # fault-free legs'; measured 1.9-2.3 x on seeds 0-2 (it was 2-2.8 x before the attitude's
    # acceleration aiding removed most of the 1° tilt error at the window's start).
    got = run_drift(out, "filter", 7.0, 9.0, t0)
    clean = run_drift(proprio15, "filter", 7.0, 9.0, t0)
    assert got <= FILTER_AIR_BOUND * clean, (
        f"filter lifted drift {got:.4f} m > {FILTER_AIR_BOUND} x fault-free {clean:.4f}"
    )


SLIPPERY = {
    "turns": (),
    "slippery_start": 2.0,
    "slippery_length": 2.3,  # every leg on the sheet over 7.5-10.5 s
    "slip_probability": 1.0,
    "slip_fraction": 0.9,
}


def test_every_leg_slipping_is_down_weighted(
    sim: Callable[..., Any],
    robot: Any,
    save_csv: Callable[..., Path],
    cfg: Path,
    work: Path,
    capsys: Any,
) -> None:
    rec = sim("flat_trot", duration=15.0, **SLIPPERY)
    f = rec.feet
    t_f = (f.t_ns - rec.imu.t_ns[0]) * 1e-9
    # The injected fault: a 3-s window in which every leg slips in (nearly) every stance.
    win = (t_f >= 7.5) & (t_f < 10.5)
    per_leg = (f.gt_slip[win] & f.gt_contact[win]).sum(axis=0) / f.gt_contact[win].sum(axis=0)
    assert (per_leg > 0.75).all(), f"fault not as intended: slipping share per leg {per_leg}"

    data = save_csv(rec, "slipping")
    out = work / "slipping"
    assert_completes(_run(cfg, data, out, capsys), out, "only slipping stance legs for")

    loaded = load_recording(data)
    gain = FrontendConfig().slip.slip_covariance_gain
    # Slips reported as the estimate flags them (one-sample debounce, no report delay), so the
    # result's flags are the estimate's state that §4.4 describes.
    now = {"n_debounce": 1, "debounce_s": 0.0, "report_s": 0.0}
    a = FilterPipeline(robot, FrontendConfig(slip=now)).run(loaded)
    b = FilterPipeline(robot, FrontendConfig(slip={**now, "slip_covariance_gain": 1.0})).run(loaded)
    c = FilterPipeline(robot, FrontendConfig(slip={"enabled": False})).run(loaded)
    same = (a.slip == b.slip).all(axis=1)
    only_slip = a.contact.any(axis=1) & ~(a.contact & ~a.slip).any(axis=1) & same
    mixed = (a.contact & a.slip).any(axis=1) & (a.contact & ~a.slip).any(axis=1) & same
    assert only_slip.sum() > 100 and mixed.sum() > 100, "too few slip samples to judge"
    # docs/frontend.md §4.4: with only slipping stance legs left, R1 is multiplied by the gain ...
    ratio = a.leg_velocity_cov_b[only_slip] / b.leg_velocity_cov_b[only_slip]
    assert np.allclose(ratio, gain, rtol=1e-9), f"R1 ratio {ratio.min()}..{ratio.max()}, not {gain}"
    # ... and while a good stance leg remains the slipping ones leave the average and R1 is not
    # inflated. The two runs' states differ, so their not-yet-debounced "suspect" legs (left out
    # too) may differ, and R1 scales with the number of legs averaged: at most 4x either way,
    # far from the 1e3 gain.
    tr = np.trace(a.leg_velocity_cov_b[mixed], axis1=1, axis2=2)
    ratio = tr / np.trace(b.leg_velocity_cov_b[mixed], axis1=1, axis2=2)
    assert ((ratio > 0.2) & (ratio < 5.0)).all(), (
        f"R1 inflated although a good stance leg remained: ratio {ratio.min()}..{ratio.max()}"
    )
    gt = loaded.groundtruth.interpolate(a.t_ns[mixed])
    v_true = np.einsum("nji,nj->ni", quat_to_rot(gt.quat), gt.velocity)
    err_a = np.linalg.norm(a.leg_velocity_b[mixed] - v_true, axis=1).mean()
    err_c = np.linalg.norm(c.leg_velocity_b[mixed] - v_true, axis=1).mean()
    assert err_a < 0.7 * err_c, (
        f"leg velocity error {err_a:.3f} m/s with slipping legs removed is not clearly below "
        f"{err_c:.3f} m/s with them averaged in"
    )
