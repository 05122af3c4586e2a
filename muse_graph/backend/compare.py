"""Same-data comparison: the filter and the chosen smoothers on one Recording, with the front
end's contact and slip decisions shared, all as world-frame trajectories at the IMU stamps."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

from muse_graph.backend.pipeline import run_smoother
from muse_graph.backend.result import SmootherResult
from muse_graph.config import Config
from muse_graph.recording import Recording

if TYPE_CHECKING:
    from muse_graph.frontend import FilterResult
    from muse_graph.metrics import Trajectory


@dataclass(eq=False)
class Comparison:
    """trajectories: name -> Trajectory (filter, isam2, isam2_online, batch, fixed_lag, and
    groundtruth when the recording has it), all at the same IMU timestamps ``t_ns`` (N,) and in
    the same world frame (the front end's, which also seeds the smoother's first-pose prior).
    filter: the FilterResult; smoothers: name -> SmootherResult."""

    t_ns: np.ndarray
    trajectories: dict[str, Trajectory]
    filter: FilterResult
    smoothers: dict[str, SmootherResult]
    warnings: list[str] = field(default_factory=list)


def run_all(
    rec: Recording,
    robot: Any,
    config: Config | None = None,
    outputs: Sequence[str] = ("isam2", "isam2_online", "batch", "fixed_lag"),
) -> Comparison:
    """Run the MUSE filter, then the smoothers on its contact/slip decisions and leg velocities.

    rec: the recording; robot: its RobotModel; config: the experiment config (its ``frontend``
    and ``backend`` sections are used); outputs: smoother outputs to compute.
    """
    from muse_graph.frontend.pipeline import FilterPipeline
    from muse_graph.metrics import Trajectory

    cfg = config or Config()
    fr = FilterPipeline(robot, cfg.frontend).run(rec)
    sm = run_smoother(rec, fr, robot, cfg.backend, outputs=outputs)
    t = fr.t_ns
    trajs: dict[str, Trajectory] = {"filter": fr.to_trajectory()}
    for name, r in sm.items():
        if not np.array_equal(r.t_ns, t):
            raise AssertionError(f"{name}: IMU-rate stamps differ from the filter's")
        trajs[name] = r.to_trajectory()
    if rec.groundtruth is not None and len(rec.groundtruth) > 1:
        gt = rec.groundtruth
        inside = t[(t >= gt.t_ns[0]) & (t <= gt.t_ns[-1])]
        g = gt.interpolate(inside)
        trajs["groundtruth"] = Trajectory(inside, g.position, g.quat, velocities=g.velocity)
    warnings = list(fr.warnings)
    for r in sm.values():
        warnings.extend(w for w in r.warnings if w not in warnings)
    return Comparison(t, trajs, fr, sm, warnings)
