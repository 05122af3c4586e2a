"""MUSE front end: contact, leg odometry, slip detection, NLO + XKF attitude and the [p, v] KF.

``FilterPipeline(robot, config).run(recording) -> FilterResult`` (docs/frontend.md).
"""

from muse_graph.frontend._jitcache import invalidate_stale_caches

invalidate_stale_caches()  # before any compiled module is imported

from muse_graph.frontend.pipeline import CAMERA_OFF_WARNING, FilterPipeline  # noqa: E402
from muse_graph.frontend.result import FilterResult  # noqa: E402

__all__ = ["CAMERA_OFF_WARNING", "FilterPipeline", "FilterResult"]
