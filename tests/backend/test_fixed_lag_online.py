"""``fixed_lag_online`` (issue 15): the fixed-lag smoother's current estimate is causal.

The online state of keyframe k is read right after keyframe k's update, so a run that stops
after keyframe k (the problem cut there) gives the same state at k; the lagged ``fixed_lag``
output of k has seen the 2-s window after k and must differ, which shows the check can fail.
"""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np
import pytest

from muse_graph.backend import build_problem
from muse_graph.backend.solvers import solve_fixed_lag
from muse_graph.config import Config
from muse_graph.frontend import FilterPipeline
from muse_graph.metrics import Trajectory, ate
from muse_graph.run.runner import resolve_robot, run_estimators

_solved: dict[int, Any] = {}


def solved(sim, seed: int):
    """(recording, config, problem, (lagged, online)) of an 8-s flat trot (nominal realism),
    solved once per seed and session."""
    if seed not in _solved:
        rec = sim("flat_trot", duration=8.0, seed=seed)
        cfg = Config()
        robot, rec = resolve_robot(cfg, rec)
        fr = FilterPipeline(robot, cfg.frontend).run(rec)
        problem = build_problem(rec, cfg.backend, fr.track())
        _solved[seed] = rec, cfg, problem, solve_fixed_lag(problem, cfg.backend)
    return _solved[seed]


@pytest.fixture(scope="module")
def trot(sim):
    return solved(sim, 1)  # dev seed


def test_online_state_uses_no_later_keyframe(trot) -> None:
    _rec, cfg, problem, (lagged, online) = trot
    k = int(np.searchsorted(problem.kf_t_ns, problem.kf_t_ns[0] + 5_000_000_000))
    assert k + 10 < len(problem.steps), "need keyframes after k for the check to mean anything"
    cut = dataclasses.replace(
        problem,
        steps=problem.steps[: k + 1],
        kf_idx=problem.kf_idx[: k + 1],
        kf_t_ns=problem.kf_t_ns[: k + 1],
        warnings=list(problem.warnings),
    )
    _, online_cut = solve_fixed_lag(cut, cfg.backend)
    a, b = online.keyframes, online_cut.keyframes
    for what in ("position", "velocity", "quat", "acc_bias", "gyro_bias"):
        d = np.abs(getattr(a, what)[k] - getattr(b, what)[k]).max()
        assert d < 1e-9, f"fixed_lag_online {what} at keyframe {k} moved {d:.2e} when cut after k"
    lag_d = np.abs(lagged.keyframes.position[k] - a.position[k]).max()
    assert lag_d > 1e-5, f"fixed_lag (lagged) at k equals the online state ({lag_d:.1e} m)"
    assert a.cov_pose is not None and np.isfinite(a.cov_pose[k]).all(), "online covariance"


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_online_ate_near_lagged(sim, record_property, seed) -> None:
    """The current estimate is somewhat worse than the lagged one, never far off: within 1.5x
    of fixed_lag's ATE plus 5 mm (on seed 1 they are about 6 cm both, with yaw and position
    unobservable by legs and IMU dominating the error). Dev seeds 0-2, each must hold."""
    rec, _cfg, _problem, (lagged, online) = solved(sim, seed)
    gt = Trajectory.from_groundtruth(rec)
    e_lag = ate(gt, lagged.to_trajectory()).stats["rmse"]
    e_on = ate(gt, online.to_trajectory()).stats["rmse"]
    record_property("online_lagged_ate_m", [e_on, e_lag])
    assert np.isfinite(e_on), f"seed {seed}: fixed_lag_online ATE not finite"
    assert e_on <= 1.5 * e_lag + 0.005, (
        f"seed {seed}: online ATE {e_on:.4f} m vs lagged {e_lag:.4f} m"
    )


def test_runner_accepts_the_name(trot) -> None:
    """``fixed_lag_online`` is an estimator name: the runner returns it from the same solver
    run as ``fixed_lag`` (one solve: identical keyframe count and timing)."""
    rec, cfg, _problem, _ = trot
    got = run_estimators(rec, cfg, ["fixed_lag", "fixed_lag_online"])
    assert list(got.runs) == ["fixed_lag", "fixed_lag_online"], f"runs {list(got.runs)}"
    assert got.runs["fixed_lag"].runtime_s == got.runs["fixed_lag_online"].runtime_s, (
        "both outputs must come from one solver run"
    )
    assert got.runs["fixed_lag_online"].keyframes is not None, "online keyframe covariances"
