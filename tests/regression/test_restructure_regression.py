"""Issue 14 (restructuring) regression: every estimator's ATE is unchanged by the refactor.

The expected values were recorded at commit a54cf00 (the last commit before the restructuring)
by ``python -m tests.regression.record_baseline``. They are not physical facts: they pin the
refactor to the old code's numbers, to 1e-9 m for the filter and the camera (same arithmetic)
and 1e-6 m for the smoothers (GTSAM's elimination order may change). Issues 15–16 change results
on purpose and may retire this test, saying so in their notes.

The noise values are written into the config (the simulator's BMI088 densities and its encoder
noise), so the numbers do not depend on where an estimator takes its defaults from.
"""

from __future__ import annotations

from functools import cache

import pytest

from benchmarks.harness import PEER_BY_NAME, VARIANTS, run_variant, score_outcome, variant_config
from muse_graph.simulate import simulate

DURATION_S = 20.0
CASES = ("stairs_crawl", "rocks (camera on)")
PEERS = ("gtsam_ekf", "gtsam_iekf", "gtsam_fixed_lag")
# Explicit noise: the simulator's defaults (BMI088 densities, 0.05 rad/s encoder velocity).
NOISE_SETS = (
    "backend.imu.acc_noise_density=1.7e-3",
    "backend.imu.gyro_noise_density=2.4e-4",
    "backend.imu.acc_bias_rw=3e-4",
    "backend.imu.gyro_bias_rw=2e-5",
    "frontend.leg_odometry.joint_velocity_std=0.05",
    "backend.camera.pos_sigma=0.005",
    "backend.camera.rot_sigma=0.005",
)
PEER_NOISE = {
    "acc_noise_density": 1.7e-3,
    "gyro_noise_density": 2.4e-4,
    "acc_bias_rw": 3e-4,
    "gyro_bias_rw": 2e-5,
}

# ATE RMSE, m, at a54cf00.
EXPECTED: dict[str, dict[str, float]] = {
    "stairs_crawl": {
        "camera": 0.010577917790835216,
        "filter": 0.0036801443897523196,
        "isam2": 0.003088023028552881,
        "isam2_online": 0.003152627669909906,
        "batch": 0.003001553088897902,
        "fixed_lag": 0.0031753570043861574,
        "gtsam_ekf": 0.002419289332690315,
        "gtsam_iekf": 0.002423029050585623,
        "gtsam_fixed_lag": 0.00794445822770616,
    },
    "rocks (camera on)": {
        "camera": 0.018732510910518124,
        "filter": 0.009200184116871945,
        "isam2": 0.003952701628771464,
        "isam2_online": 0.0052262935239680425,
        "batch": 0.00383872970270048,
        "fixed_lag": 0.004777195680823689,
        "gtsam_ekf": 0.015225920337298917,
        "gtsam_iekf": 0.015656794959828482,
        "gtsam_fixed_lag": 0.15373533026098077,
    },
}

TIGHT = {"camera", "filter"}


@cache
def ate_by_estimator(case: str) -> dict[str, float]:
    """ATE RMSE (m) of every estimator on the 20-s, seed-0 recording of ``case``."""
    variant = next(v for v in VARIANTS if v.name == case)
    cfg = variant_config(variant, seed=0, duration=DURATION_S)
    from muse_graph.config import apply_overrides, config_from_dict

    sets = [*NOISE_SETS, "dataset.simulate.realism=off"]
    cfg = config_from_dict(apply_overrides(cfg.model_dump(mode="json"), sets))
    # realism off: the recordings of a54cf00 (issue 16 made nominal realism the default)
    rec = simulate(variant.scenario, duration=DURATION_S, seed=0, realism="off")
    peers = [PEER_BY_NAME[p] for p in PEERS]
    out = run_variant(variant, rec, cfg, peers=peers, peer_params=PEER_NOISE)
    scores = score_outcome(rec, cfg, out)
    return {name: float(v["ate_trans_rmse_m"]) for name, v in scores.items()}  # type: ignore[arg-type]


@pytest.mark.slow
@pytest.mark.parametrize("case", CASES)
def test_every_estimator_keeps_its_ate(case: str) -> None:
    got = ate_by_estimator(case)
    want = EXPECTED[case]
    assert set(got) == set(want), f"{case}: estimators {sorted(got)} != {sorted(want)}"
    for name, value in want.items():
        tol = 1e-9 if name in TIGHT else 1e-6
        assert abs(got[name] - value) <= tol, (
            f"{case}/{name}: ATE {got[name]:.12f} m differs from {value:.12f} m at a54cf00 "
            f"by more than {tol:g} m"
        )
