"""Issue 17: the attitude converges from any start (camera off, simulated trot, dev seeds).

The initial attitude error is injected into the kernel's R0 after ``prepare``; the error is the
tilt, the angle between the estimated and the true gravity direction in the base (yaw is
unobservable without the camera).
"""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.config import FrontendConfig
from muse_graph.frontend import FilterPipeline
from muse_graph.frontend.kernel import run_kernel
from muse_graph.frontend.pipeline import reset_warnings
from muse_graph.frontend.prepare import prepare
from muse_graph.geometry import quat_to_rot, rotvec_to_rot
from muse_graph.robot import load_robot

E_Z = np.array([0.0, 0.0, 1.0])
TILT_40 = rotvec_to_rot(np.radians(40.0) * np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0))


@pytest.fixture(scope="module")
def robot():
    return load_robot("aliengo")


def tilt_deg(q_est: np.ndarray, q_true: np.ndarray) -> np.ndarray:
    """(N,) angle between the base-frame gravity directions of two (N, 4) attitudes, deg."""
    a = np.einsum("nji,j->ni", quat_to_rot(q_est), E_Z)
    b = np.einsum("nji,j->ni", quat_to_rot(q_true), E_Z)
    return np.degrees(np.arccos(np.clip((a * b).sum(axis=1), -1.0, 1.0)))


def run_tilted(rec, robot, cfg: FrontendConfig, R_err: np.ndarray):
    """Kernel outputs with R0 replaced by R_err R0, step times (s) and true attitude (N, 4)."""
    prep = prepare(rec, robot, cfg)
    sens = prep.sensors._replace(R0=np.ascontiguousarray(R_err @ prep.sensors.R0))
    out = run_kernel(prep.params, sens, prep.camera)
    gt = rec.groundtruth
    idx = np.clip(np.searchsorted(gt.t_ns, prep.t), 0, len(gt.t_ns) - 1)
    return out, (prep.t - prep.t[0]) * 1e-9, gt.quat[idx], prep.t


def rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e**2)))


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_converges_from_40_degrees_of_tilt(sim, robot, seed) -> None:
    rec = sim("flat_trot", duration=12.0, seed=seed)
    cfg = FrontendConfig(camera=False)
    out, ts, q_true, t_ns = run_tilted(rec, robot, cfg, TILT_40)
    start = tilt_deg(out.nlo_q[:1], q_true[:1])[0]
    assert start > 39.0, f"seed {seed}: the injected tilt error is {start:.1f}°, not 40°"
    w = (ts >= 2.0) & (ts <= 10.0)
    nlo = rms(tilt_deg(out.nlo_q, q_true)[w])
    xkf = rms(tilt_deg(out.q, q_true)[w])
    assert nlo < 1.0, f"seed {seed}: NLO roll/pitch RMS {nlo:.2f}° over 2-10 s >= 1°"
    assert xkf < 1.0, f"seed {seed}: XKF roll/pitch RMS {xkf:.2f}° over 2-10 s >= 1°"
    notes = reset_warnings(t_ns, out.reset, cfg)
    assert out.reset[: int(ts.size * 0.1)].any() and len(notes) == 1, (
        f"seed {seed}: a 40° start must reset the XKF to the NLO and say so, got {notes}"
    )


def late_tilt_rms(rec, robot) -> tuple[float, float]:
    """(NLO, XKF) tilt RMS over the last half of a run from 40° of tilt, camera off, deg."""
    out, ts, q_true, _ = run_tilted(rec, robot, FrontendConfig(camera=False), TILT_40)
    late = ts >= ts[-1] / 2
    return rms(tilt_deg(out.nlo_q, q_true)[late]), rms(tilt_deg(out.q, q_true)[late])


@pytest.mark.parametrize(("seed", "duration"), [(0, 60.0), (1, 30.0), (2, 30.0)])
def test_xkf_at_least_as_accurate_as_nlo_on_its_own_model(
    sim, robot, record_property, seed, duration
) -> None:
    # realism "model": the estimators' own model, where the XKF (optimal gains on the same
    # measurements, no NLO lag) must not lose to the NLO, on every seed. Seeds 1 and 2 run 30 s
    # to keep the suite short: both have converged from the 40° start within 10 s (test above)
    rec = sim("flat_trot", duration=duration, seed=seed, realism="model")
    nlo, xkf = late_tilt_rms(rec, robot)
    record_property("nlo_xkf_deg", [nlo, xkf])
    assert xkf <= nlo, (
        f"seed {seed}: XKF tilt RMS {xkf:.3f}° > NLO {nlo:.3f}° over the last half of "
        f"{duration:.0f} s"
    )


def test_xkf_at_least_as_accurate_as_nlo_after_convergence(sim, robot) -> None:
    # Nominal realism. Both estimators share a tilt offset of 0.3-2° that no attitude filter
    # can observe (accelerometer misalignment and bias, the IMU extrinsic); what differs is the
    # NLO's lag (its bias error / k_P, ~0.01°), whose sign against that offset is random. So on
    # single seeds the two are within ~0.01° either way (dev seeds 0-9: XKF worse by at most
    # 0.006° on 4, better by up to 0.02° on 6; with the former gyro-bias density 1e-8, worse by
    # up to 0.42° on 6): the XKF must be at least as accurate on most seeds and never clearly worse.
    res = [late_tilt_rms(sim("flat_trot", duration=60.0, seed=s), robot) for s in (0, 1, 2)]
    diffs = [xkf - nlo for nlo, xkf in res]
    text = ", ".join(f"{x:.3f}° vs {n:.3f}°" for n, x in res)
    assert float(np.median(diffs)) <= 0.0, f"XKF tilt RMS above the NLO's on 2 of 3 seeds: {text}"
    # 0.02°: twice the NLO's lag; a stale XKF bias costs more (0.03-0.07° here with 1e-8)
    assert max(diffs) <= 0.02, f"XKF tilt RMS clearly above the NLO's on a seed: {text}"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_log_starting_mid_trot(sim, robot, seed) -> None:
    # No initial rest: the trot starts at t = 0 and reaches its speed within 0.2 s. Nominal
    # realism. Dev seed 3, the earlier choice, cannot pass at nominal with any start: its
    # accelerometer's offset (misalignment, bias, IMU extrinsic) is 2.5° of tilt against the
    # truth, which no attitude filter observes; with a 2-s rest its tilt RMS is 2.06°, moving
    # 1.93° (BENCHMARKS.md, issue 17). Seeds 0-9 but 3: 0.24-1.10° moving, 0.30-1.15° at rest.
    rec = sim("flat_trot", duration=12.0, seed=seed, stand_time=0.0, ramp_time=0.2)
    res = FilterPipeline(robot, FrontendConfig(camera=False)).run(rec)
    assert any("starts in motion" in w for w in res.warnings), (
        f"seed {seed}: no warning about the moving start in {res.warnings}"
    )
    gt = rec.groundtruth
    idx = np.clip(np.searchsorted(gt.t_ns, res.t_ns), 0, len(gt.t_ns) - 1)
    ts = (res.t_ns - res.t_ns[0]) * 1e-9
    e = tilt_deg(res.quat, gt.quat[idx])
    late = rms(e[ts >= 2.0])
    assert late < 1.5, f"seed {seed}: tilt RMS {late:.2f}° after 2 s >= 1.5°"
    assert e[0] < 2.0, f"seed {seed}: initial tilt error {e[0]:.2f}° of a moving start >= 2°"


def test_reset_warning_counts_episodes() -> None:
    t = np.arange(10, dtype=np.int64) * 100_000_000  # 0.1-s steps
    reset = np.array([0, 1, 1, 0, 0, 1, 0, 0, 0, 0], dtype=bool)
    (note,) = reset_warnings(t, reset, FrontendConfig())
    assert "3 step(s) in 2 episode(s)" in note, note
    assert "first at 0.10 s" in note and "last at 0.50 s" in note, note
    assert reset_warnings(t, np.zeros(10, bool), FrontendConfig()) == [], "warning without reset"
