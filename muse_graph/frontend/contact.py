"""Contact (stance) detection per leg (docs/frontend.md §2).

Modes: ``force_norm`` (hysteresis on |f|), ``normal_force`` (the same on f_z, for robots that log
only the normal force), ``torque`` (the foot force estimated from joint torques by
RobotModel.foot_forces_from_torque, f = −(J^T)^+ (τ − τ_dyn), then its normal component), and
``recorded`` (the robot's own flags).
``auto`` picks the mode from what the recording holds. None of this depends on the filter state,
so it is computed for all samples at once before the filter runs.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numba import njit
from numpy.typing import NDArray

from muse_graph.errors import RecordingError

if TYPE_CHECKING:
    from muse_graph.recording import FeetStream, JointStream

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]


@njit(cache=True)
def _hysteresis(force, f_enter, f_leave, initial):
    n, n_legs = force.shape
    out = np.empty((n, n_legs), dtype=np.bool_)
    state = initial.copy()
    for k in range(n):
        for leg in range(n_legs):
            if state[leg]:
                if force[k, leg] < f_leave:
                    state[leg] = False
            elif force[k, leg] > f_enter:
                state[leg] = True
            out[k, leg] = state[leg]
    return out


def hysteresis(
    force: F64, f_enter: float, f_leave: float, initial: bool | BoolA | None = None
) -> BoolA:
    """Stance flags (N, L) from forces (N, L), N: enter above f_enter, leave below f_leave.

    Between the thresholds a foot keeps its previous state. initial: the state before the
    first sample, one flag for every leg or (L,) flags; None (the filter's rule): stance for a
    leg whose first force is at least midway between the thresholds. The GTSAM peers start
    in swing (``initial=False``).
    """
    force = np.ascontiguousarray(force, dtype=np.float64)
    if force.ndim != 2:
        raise ValueError(f"force must be (N, L), got {force.shape}")
    if f_leave > f_enter:
        raise RecordingError(f"contact: f_leave {f_leave} N must not exceed f_enter {f_enter} N")
    if force.shape[0] == 0:
        return np.zeros(force.shape, dtype=bool)
    if initial is None:
        start = force[0] >= 0.5 * (f_enter + f_leave)
    else:
        start = np.broadcast_to(np.asarray(initial, dtype=np.bool_), force.shape[1:]).copy()
    return np.asarray(_hysteresis(force, float(f_enter), float(f_leave), start), dtype=bool)


def resolve_mode(mode: str, feet: FeetStream | None, joints: JointStream) -> str:
    """The concrete contact mode for ``mode`` (``auto`` follows the data).

    Raises RecordingError naming what the chosen mode needs and the recording lacks.
    """
    if mode == "auto":
        if feet is not None and feet.force is not None:
            return "force_norm"
        if feet is not None and feet.normal_force is not None:
            return "normal_force"
        if feet is not None and feet.contact is not None:
            return "recorded"  # a feet stream of flags only (e.g. the DLS benchmark layout)
        if joints.tau is not None:
            return "torque"
        raise RecordingError("contact: the recording has neither foot forces nor joint torques")
    if mode == "force_norm" and (feet is None or feet.force is None):
        raise RecordingError("contact mode force_norm needs full foot forces (feet fx, fy, fz)")
    no_force = feet is None or (feet.force is None and feet.normal_force is None)
    if mode == "normal_force" and no_force:
        raise RecordingError("contact mode normal_force needs foot forces in a feet stream")
    if mode == "recorded" and (feet is None or feet.contact is None):
        raise RecordingError("contact mode recorded needs the robot's contact flags in feet")
    if mode == "torque" and joints.tau is None:
        raise RecordingError("contact mode torque needs joint torques (tau) in the joints stream")
    return mode
