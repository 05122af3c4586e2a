"""What a peer run returns: an IMU-rate base trajectory plus its timing."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:
    from muse_graph.metrics import Trajectory

F64 = NDArray[np.float64]
I64 = NDArray[np.int64]
BoolA = NDArray[np.bool_]


@dataclass(frozen=True, eq=False)
class PeerResult:
    """One peer estimator's output on a Recording (N IMU samples, L legs).

    name: e.g. "gtsam_ekf". t_ns (N,) IMU times, ns. position (N, 3) base origin in world, m;
    quat (N, 4) wxyz R_wb; velocity (N, 3) base velocity in world, m/s: each the estimate right
    after sample i was processed (causal, also for the fixed-lag smoother, whose API only
    exposes its current state). legs (L,) names; contact (N, L) the stance flags fed in;
    is_event (N,) samples that carried a contact event.

    Timing, s: predict_s (N,) and update_s (N,) inside the GTSAM calls (0 where none was made);
    prep_s kinematics and contact preparation; loop_s the whole feeding loop (GTSAM calls,
    building contact packets, reading the estimate out); runtime_s = prep_s + loop_s.
    """

    name: str
    t_ns: I64
    position: F64
    quat: F64
    velocity: F64
    legs: tuple[str, ...]
    contact: BoolA
    is_event: BoolA
    predict_s: F64
    update_s: F64
    prep_s: float
    loop_s: float
    init_source: str
    warnings: list[str] = field(default_factory=list)

    @property
    def runtime_s(self) -> float:
        """End-to-end time of the run, s (kinematics, contacts, the estimator loop)."""
        return self.prep_s + self.loop_s

    @property
    def duration_s(self) -> float:
        """Span of the IMU timestamps, s."""
        return float(self.t_ns[-1] - self.t_ns[0]) * 1e-9 if self.t_ns.size else 0.0

    @property
    def realtime_factor(self) -> float:
        """Sequence duration divided by runtime_s."""
        return self.duration_s / self.runtime_s if self.runtime_s > 0 else float("inf")

    @property
    def us_per_predict(self) -> float:
        """Mean time of one IMU prediction inside GTSAM, µs."""
        n = max(self.t_ns.size - 1, 1)
        return float(self.predict_s.sum()) / n * 1e6

    @property
    def ms_per_update(self) -> float:
        """Mean time of one contact update inside GTSAM, ms."""
        n = int(self.is_event.sum())
        return float(self.update_s[self.is_event].sum()) / n * 1e3 if n else 0.0

    def to_trajectory(self) -> Trajectory:
        """The base trajectory as a metrics Trajectory (IMU rate, no covariances)."""
        from muse_graph.metrics import Trajectory

        return Trajectory(self.t_ns, self.position, self.quat, velocities=self.velocity)
