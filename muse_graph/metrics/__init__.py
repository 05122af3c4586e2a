"""Trajectory metrics with evo 1.38.1's numbers (numpy only): association, alignment, ATE, RPE,
drift, velocity error and NEES.

Typical use::

    ref = Trajectory.from_groundtruth(rec)
    res = ate(ref, est, align="se3")        # res.stats["rmse"] in m, res.rot_stats in degrees
    rel = rpe(ref, est, delta=1.0, delta_unit="m")
"""

from muse_graph.metrics.alignment import ALIGN_METHODS, Alignment, compute_alignment
from muse_graph.metrics.association import associate
from muse_graph.metrics.ate import AteResult, ate
from muse_graph.metrics.chi2 import chi2_ppf
from muse_graph.metrics.covariance import covariance_from_gtsam_pose
from muse_graph.metrics.drift import final_drift_pct, velocity_errors, velocity_rmse
from muse_graph.metrics.errors import MetricsError
from muse_graph.metrics.nees import NeesResult, chi2_bounds, nees, nees_values, pose_errors_world
from muse_graph.metrics.rpe import RpeResult, rpe
from muse_graph.metrics.stats import STAT_NAMES, statistics
from muse_graph.metrics.trajectory import Trajectory

__all__ = [
    "ALIGN_METHODS",
    "STAT_NAMES",
    "Alignment",
    "AteResult",
    "MetricsError",
    "NeesResult",
    "RpeResult",
    "Trajectory",
    "associate",
    "ate",
    "chi2_bounds",
    "chi2_ppf",
    "compute_alignment",
    "covariance_from_gtsam_pose",
    "final_drift_pct",
    "nees",
    "nees_values",
    "pose_errors_world",
    "rpe",
    "statistics",
    "velocity_errors",
    "velocity_rmse",
]
