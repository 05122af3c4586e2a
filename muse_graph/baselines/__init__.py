"""Simple baselines a user would try before a filter: estimators built from one sensor alone.

``camera_smoothed_trajectory(rec, window_s)`` is the tracking camera's pose under a centred
moving average (non-causal), mapped to the base like the raw ``camera`` baseline
(:meth:`muse_graph.metrics.Trajectory.from_camera`).
"""

from muse_graph.baselines.camera_smoothed import (
    camera_smoothed_trajectory,
    chordal_mean,
    smooth_camera,
    window_bounds,
)

__all__ = ["camera_smoothed_trajectory", "chordal_mean", "smooth_camera", "window_bounds"]
