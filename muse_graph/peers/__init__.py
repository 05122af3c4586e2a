"""Benchmark peers: other estimators run on the same Recording with the same contact decisions.

``run_gtsam_legged(rec, robot, contact, kind)`` drives GTSAM 4.3's built-in legged estimators
(``kind`` "ekf", "iekf", "fixed_lag", "combined_fixed_lag") and returns a :class:`PeerResult`
whose ``to_trajectory()`` is a metrics Trajectory.
"""

from muse_graph.peers.contact import contact_events
from muse_graph.peers.gtsam_legged import (
    KINDS,
    LeggedPeerConfig,
    make_config,
    run_gtsam_legged,
    run_on_feet,
)
from muse_graph.peers.result import PeerResult

__all__ = [
    "KINDS",
    "LeggedPeerConfig",
    "PeerResult",
    "contact_events",
    "make_config",
    "run_gtsam_legged",
    "run_on_feet",
]
