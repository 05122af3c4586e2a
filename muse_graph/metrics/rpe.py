"""Relative pose error, the same numbers as evo 1.38.1's RPE.

For a pose pair (i, j), with Q the reference and P the estimate (TUM RGB-D notation):
E_ij = (Q_i⁻¹ Q_j)⁻¹ (P_i⁻¹ P_j). Its translation norm equals ‖t(P_i⁻¹P_j) − t(Q_i⁻¹Q_j)‖, m,
and its rotation angle is |Log(R(E_ij))| in degrees. Pairs come from the (aligned) estimate by
default, as evo's ``pairs_from_reference=False`` does; see :mod:`muse_graph.metrics.pairs`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.geometry import quat_conjugate
from muse_graph.metrics.alignment import Alignment, compute_alignment
from muse_graph.metrics.association import Method, associate
from muse_graph.metrics.pairs import rpe_pairs
from muse_graph.metrics.rotation import quat_angle, quat_rotate, relative_quat
from muse_graph.metrics.stats import TransRotErrors
from muse_graph.metrics.trajectory import Trajectory

F64 = NDArray[np.float64]
IntA = NDArray[np.intp]


@dataclass(frozen=True)
class RpeResult(TransRotErrors):
    """Per-pair RPE errors (K,) for pairs (i, j) of associated poses, and the settings used.

    i, j: (K,) indices into the associated trajectories. trans_m, rot_deg: errors.
    delta, delta_unit ("f" | "m" | "s"), all_pairs: the pair rule. alignment: applied first.
    """

    i: IntA
    j: IntA
    trans_m: F64
    rot_deg: F64
    delta: float
    delta_unit: str
    all_pairs: bool
    alignment: Alignment

    def to_dict(self) -> dict[str, dict[str, float]]:
        """{"trans_m": stats, "rot_deg": stats}."""
        return {"trans_m": self.stats, "rot_deg": self.rot_stats}


def relative_pose_errors(ref: Trajectory, est: Trajectory, i: IntA, j: IntA) -> tuple[F64, F64]:
    """(translation m, angle rad) of E_ij for associated trajectories and pairs i, j (K,)."""
    q_ref = relative_quat(ref.quats[i], ref.quats[j])
    q_est = relative_quat(est.quats[i], est.quats[j])
    t_ref = quat_rotate(quat_conjugate(ref.quats[i]), ref.positions[j] - ref.positions[i])
    t_est = quat_rotate(quat_conjugate(est.quats[i]), est.positions[j] - est.positions[i])
    trans = np.linalg.norm(t_est - t_ref, axis=1)
    return trans, quat_angle(relative_quat(q_ref, q_est))


def rpe(
    ref: Trajectory,
    est: Trajectory,
    delta: float = 1.0,
    delta_unit: str = "f",
    *,
    align: str = "none",
    n_align: int | None = None,
    all_pairs: bool = False,
    pairs_from_reference: bool = False,
    rel_delta_tol: float = 0.1,
    max_diff: float = 0.01,
    offset: float = 0.0,
    method: Method = "nearest",
) -> RpeResult:
    """Associate, optionally align, pick pairs and compute the RPE of ``est`` against ``ref``.

    delta in delta_unit: ``f`` frames, ``m`` metres of path, ``s`` seconds. The defaults are
    evo_rpe's (1 frame, consecutive pairs from the estimate, no alignment).
    """
    r, e = associate(ref, est, max_diff=max_diff, offset=offset, method=method)
    al = compute_alignment(r, e, align, n_align)
    e = al.apply(e)
    src = r if pairs_from_reference else e
    i, j = rpe_pairs(src.positions, src.t_ns, delta, delta_unit, rel_delta_tol, all_pairs)
    trans, ang = relative_pose_errors(r, e, i, j)
    return RpeResult(
        i=i,
        j=j,
        trans_m=trans,
        rot_deg=np.rad2deg(ang),
        delta=float(delta),
        delta_unit=delta_unit,
        all_pairs=all_pairs,
        alignment=al,
    )
