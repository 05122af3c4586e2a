"""Issue 19 item 3: the simulated iCub burst pattern (issue 16's clocks) against the same log
without timing defects, through the normal run path."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from muse_graph.config import config_from_dict
from muse_graph.robot import load_robot
from muse_graph.run.experiment import run_experiment
from muse_graph.simulate import simulate

# Dev seeds; issue 19's target is on the median. Ratios burst/clean at 5de4768: 0.95, 1.17,
# 1.11 (seeds 3-7: 0.80, 0.79, 0.79, 0.76, 1.02): the bursts cost less than one seed's draw
# of the clock defects moves the ATE.
SEEDS = (0, 1, 2)


def _isam2_ate(tmp: Path, seed: int, burst_rate: float) -> float:
    # realism off but the feet roll as the estimators model them (the URDF's spheres)
    radius = float(load_robot("aliengo").foot_radii.max())
    rec = simulate(
        "flat_trot", duration=20.0, seed=seed, realism="off", clock_burst_rate=burst_rate,
        foot_radius=radius,
    )  # fmt: skip
    cfg = config_from_dict({"estimators": ["isam2"], "outputs": {"figures": False}})
    res = run_experiment(cfg, out=tmp / f"run{seed}_{burst_rate}", quiet=True, recording=rec)
    assert not res.failures, res.failures
    return float(res.metrics["estimators"]["isam2"]["ate_trans_rmse_m"])


@pytest.fixture(scope="module")
def ates(tmp_path_factory: pytest.TempPathFactory) -> dict[int, tuple[float, float]]:
    """{seed: (clean ATE, burst ATE)}, m."""
    tmp = tmp_path_factory.mktemp("burst")
    return {s: (_isam2_ate(tmp, s, 0.0), _isam2_ate(tmp, s, 2.7)) for s in SEEDS}


@pytest.mark.slow
def test_the_burst_logs_complete_with_a_bounded_error(
    ates: dict[int, tuple[float, float]],
) -> None:
    # Before the keyframe minimum spacing, keyframes 0.1 ms apart in a burst stopped iSAM2.
    for seed, (clean, burst) in ates.items():
        assert burst < 0.1, f"seed {seed}: isam2 ATE {burst:.4f} m with bursts (clean {clean:.4f})"


@pytest.mark.slow
def test_the_burst_logs_are_as_accurate_as_the_clean_ones(
    ates: dict[int, tuple[float, float]],
) -> None:
    # Issue 19's target, on the median over the seeds; no seed more than 1.3x (worst 1.17x).
    # Stale repeats are dropped (sanitize.drop_stale) and stalls are integrated on
    # interpolated samples (backend.missing); before: 24.6 mm vs 4.7 mm clean on seed 4.
    ratios = {s: burst / clean for s, (clean, burst) in ates.items()}
    text = ", ".join(f"seed {s}: {r:.2f}" for s, r in ratios.items())
    assert float(np.median(list(ratios.values()))) <= 1.2, f"isam2 ATE burst/clean {text}"
    assert max(ratios.values()) <= 1.3, f"isam2 ATE burst/clean {text}"
