"""The leg-velocity bias (VILENS-style): a base-frame velocity offset L(k) (Vector3, m/s) per
keyframe, added to the predicted base velocity by every leg-velocity factor.

The legs' velocity error has a part that no average over a keyframe removes: link-length and
encoder-offset errors turn into a speed-proportional error of the base velocity, foot roll and
soil compliance into errors that last a stance. Treated as white, such an error makes the
smoother over-confident and lets the legs outvote the camera. The bias carries that part: a
zero-mean prior N(0, diag(bias_sigma)²) at the first keyframe and a random walk
L(k) − L(k−1) ~ N(0, diag(bias_walk_sigma)² Δt) between keyframes Δt s apart (per base axis).
"""

from __future__ import annotations

import gtsam
import numpy as np
from gtsam.symbol_shorthand import L

from muse_graph.config import BackendLegConfig

MIN_SIGMA = 1e-6  # m/s: the prior and walk sigma of an axis without a bias (and the floor)


def uses_leg_bias(cfg: BackendLegConfig, camera: bool) -> bool:
    """Whether the graph has leg-velocity bias states: ``bias`` on, or with_camera and the
    graph has camera factors (``camera``), and some ``bias_sigma`` > 0."""
    wanted = cfg.bias == "on" or (cfg.bias == "with_camera" and camera)
    return wanted and max(cfg.bias_sigma) > 0


def add_leg_bias(
    g: gtsam.NonlinearFactorGraph,
    values: gtsam.Values,
    k: int,
    dt_s: float,
    cfg: BackendLegConfig,
) -> int:
    """Keyframe k's bias L(k) (initial value zero) into ``values`` and its prior (k = 0) or its
    random-walk link to L(k−1) over ``dt_s`` s into ``g``; returns the key L(k)."""
    # An axis without a bias (sigma 0) is held at zero by a 1 µm/s sigma: the key stays 3-D.
    prior = np.maximum(np.asarray(cfg.bias_sigma, dtype=float), MIN_SIGMA)
    if k == 0:
        nm = gtsam.noiseModel.Diagonal.Sigmas(prior)
        g.push_back(gtsam.PriorFactorVector(L(0), np.zeros(3), nm))
    else:
        walk = np.asarray(cfg.bias_walk_sigma, dtype=float) * np.sqrt(max(dt_s, 0.0))
        nm = gtsam.noiseModel.Diagonal.Sigmas(np.maximum(walk, MIN_SIGMA))
        g.push_back(gtsam.BetweenFactorVector(L(k - 1), L(k), np.zeros(3), nm))
    values.insert(L(k), np.zeros(3))
    return int(L(k))
