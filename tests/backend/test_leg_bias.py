"""The leg-velocity bias (backend.leg.bias_sigma): states, links, and what it estimates, on
analytic data whose legs read the true base velocity plus a constant offset."""

from __future__ import annotations

from dataclasses import replace

import gtsam
import numpy as np
import pytest
from backend_samples import analytic_recording
from gtsam.symbol_shorthand import L

from muse_graph.backend import build_problem, run_smoother
from muse_graph.backend.leg_bias import add_leg_bias
from muse_graph.config import BackendConfig, BackendLegConfig

OFFSET_B = np.array([0.03, -0.02, 0.01])  # m/s, added to every leg sample (base frame)


def _offset_legs(duration: float = 4.0):
    """The analytic recording with its exact camera, and legs reading v_b + OFFSET_B."""
    rec, track = analytic_recording(duration=duration)
    v = np.asarray(track.leg_velocity_b) + OFFSET_B
    return rec, replace(track, leg_velocity_b=v)


def _cfg(bias: float) -> BackendConfig:
    cfg = BackendConfig()
    cfg.prior.source = "groundtruth"
    cfg.initial_values = "imu"
    cfg.leg.bias_sigma = (bias, bias, bias)
    cfg.leg.bias_walk_sigma = (0.1 * bias,) * 3
    cfg.covariances = False
    return cfg


def test_one_bias_per_keyframe_with_a_prior_and_random_walk_links() -> None:
    rec, track = _offset_legs(1.0)
    problem = build_problem(rec, _cfg(0.02), track)
    keys = [s.leg_bias for s in problem.steps]
    assert keys == [int(L(k)) for k in range(len(problem.steps))], "L(k) at every keyframe"
    g = problem.graph()
    links = [g.at(i) for i in range(g.size()) if isinstance(g.at(i), gtsam.BetweenFactorVector)]
    links = [f for f in links if chr(gtsam.Symbol(f.keys()[0]).chr()) == "l"]
    assert len(links) == len(problem.steps) - 1, "one random-walk link per keyframe pair"
    legs = [g.at(i) for i in range(g.size()) if isinstance(g.at(i), gtsam.CustomFactor)]
    assert legs and all(len(f.keys()) == 3 for f in legs), "leg factors take (X, V, L)"


@pytest.mark.parametrize(
    ("mode", "camera", "expected"),
    [("with_camera", True, True), ("with_camera", False, False), ("on", False, True),
     ("off", True, False)],
)  # fmt: skip
def test_bias_states_only_where_the_mode_asks(mode: str, camera: bool, expected: bool) -> None:
    """with_camera (the default): bias states only when the graph has camera factors."""
    rec, track = _offset_legs(1.0)
    cfg = _cfg(0.02)
    cfg.leg.bias = mode  # type: ignore[assignment]
    if not camera:
        cfg.camera.mode = "off"
    problem = build_problem(rec, cfg, track)
    has = [s.leg_bias is not None for s in problem.steps]
    assert all(has) if expected else not any(has), f"{mode}, camera {camera}: states {has[:3]}"


def test_random_walk_sigma_grows_with_the_square_root_of_the_spacing() -> None:
    cfg = BackendLegConfig(bias_sigma=(0.01, 0.002, 0.01), bias_walk_sigma=(0.002, 0.001, 0.0))
    g = gtsam.NonlinearFactorGraph()
    vals = gtsam.Values()
    add_leg_bias(g, vals, 0, 0.0, cfg)
    add_leg_bias(g, vals, 1, 0.25, cfg)
    prior = g.at(0).noiseModel().sigmas()
    link = g.at(1).noiseModel().sigmas()
    np.testing.assert_allclose(prior, [0.01, 0.002, 0.01], rtol=1e-12, err_msg="prior sigmas")
    # 0.002·√0.25 = 1e-3, 0.001·√0.25 = 5e-4; a zero walk is held by the 1 µm/s floor.
    np.testing.assert_allclose(link, [1e-3, 5e-4, 1e-6], rtol=1e-12, err_msg="walk sigmas")
    np.testing.assert_allclose(vals.atVector(L(1)), 0.0, err_msg="biases start at zero")


@pytest.mark.parametrize("solver", ["batch", "isam2", "fixed_lag"])
def test_the_bias_takes_up_a_constant_leg_offset(solver: str) -> None:
    """Legs 3.7 cm/s off for 4 s disagree with the camera by ~15 cm. With the bias the smoother
    finds the offset (within 3 mm/s at the last keyframe) and keeps the base on the truth
    (within 1.5 cm; the camera's 1-cm pose noise, averaged); without it the legs pull the
    base off by several cm."""
    rec, track = _offset_legs()
    gt = rec.groundtruth
    assert gt is not None
    cfg = _cfg(0.05)
    problem = build_problem(rec, cfg, track)
    res = run_smoother(rec, track, cfg, outputs=[solver])[solver]
    plain = run_smoother(rec, track, _cfg(0.0), outputs=[solver])[solver]
    idx = np.searchsorted(gt.t_ns, res.keyframes.t_ns)
    err = np.linalg.norm(res.keyframes.position - gt.position[idx], axis=1).max()
    err0 = np.linalg.norm(plain.keyframes.position - gt.position[idx], axis=1).max()
    assert err0 > 0.03, f"{solver}: without the bias the offset must pull the base off, {err0:.3f}"
    assert err < 0.015, f"{solver}: with the bias the base stays within 1.5 cm, got {err:.4f} m"
    if solver == "batch":
        est = gtsam.LevenbergMarquardtOptimizer(problem.graph(), problem.initial()).optimize()
        b = est.atVector(L(len(problem.steps) - 1))
        np.testing.assert_allclose(b, OFFSET_B, atol=3e-3, err_msg="estimated leg bias")
