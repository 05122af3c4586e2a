"""Issue 19 item 3: the simulated iCub burst pattern (issue 16's clocks) against the same log
without timing defects, through the normal run path."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from muse_graph.config import config_from_dict
from muse_graph.robot import load_robot
from muse_graph.run.experiment import run_experiment
from muse_graph.simulate import simulate

# Dev seeds (issue 15); each seed must meet each bound: both are claims about one log. Ratios
# burst/clean at 5de4768: 0.95, 1.17, 1.11 (seeds 3-7: 0.80, 0.79, 0.79, 0.76, 1.02).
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


@pytest.fixture(scope="module", params=SEEDS, ids=lambda k: f"seed{k}")
def ates(
    tmp_path_factory: pytest.TempPathFactory, request: pytest.FixtureRequest
) -> tuple[int, float, float]:
    """(seed, clean isam2 ATE m, burst isam2 ATE m) of one dev seed's 20-s trot."""
    seed = int(request.param)
    tmp = tmp_path_factory.mktemp("burst")
    return seed, _isam2_ate(tmp, seed, 0.0), _isam2_ate(tmp, seed, 2.7)


@pytest.mark.slow
def test_the_burst_log_completes_with_a_bounded_error(
    ates: tuple[int, float, float], record_property: Callable[[str, object], None]
) -> None:
    # Before the keyframe minimum spacing, keyframes 0.1 ms apart in a burst stopped iSAM2.
    seed, clean, burst = ates
    record_property("clean_burst_ate_m", [clean, burst])
    assert burst < 0.1, (
        f"seed {seed}: isam2 ATE {burst:.4f} m on a 20-s trot with bursts (clean {clean:.4f})"
    )


@pytest.mark.slow
def test_the_burst_log_is_as_accurate_as_the_clean_one(ates: tuple[int, float, float]) -> None:
    # Issue 19's target. Stale repeats are dropped (sanitize.drop_stale) and stalls are
    # integrated on interpolated samples (backend.missing); before: 24.6 mm vs 4.7 mm clean.
    seed, clean, burst = ates
    assert burst <= 1.2 * clean, (
        f"seed {seed}: isam2 ATE {burst:.4f} m with bursts vs {clean:.4f} m clean"
    )
