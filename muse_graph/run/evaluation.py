"""Score one estimate against the ground truth: the per-estimator numbers of ``metrics.json``.

Every number comes from :mod:`muse_graph.metrics` (the same values as evo). The choices that
docs/metrics.md §9 names are kept in :func:`settings` so that metrics.json says what was used.
"""

from __future__ import annotations

import contextlib
from dataclasses import dataclass
from typing import Any

import numpy as np

from muse_graph.config import EvaluationConfig
from muse_graph.metrics import AteResult, MetricsError, Trajectory, ate, rpe


@dataclass(frozen=True)
class Score:
    """Metrics of one estimator (keys of metrics.json) and the se3-aligned ATE used for plots."""

    values: dict[str, float | None]
    ate: AteResult | None
    reason: str = ""  # why nothing was computed, when values are empty


def settings(ev: EvaluationConfig) -> dict[str, Any]:
    """The ``settings`` block of metrics.json."""
    return {
        "alignment": ev.alignment,
        "association": "nearest",
        "max_diff_s": ev.max_diff,
        "reference": "groundtruth",
        "ate_posyaw_alignment": "posyaw",
        "ate_z_alignment": "posyaw",
        "rpe_delta_m": ev.rpe_delta_m,
        "rpe_delta_s": ev.rpe_delta_s,
        "rpe_pairs": "consecutive, from the estimate",
        "rpe_alignment": "none",
        "drift": "final position error after aligning the first pose / ground-truth path length",
        "vel_rmse": "world-frame velocity error after the ATE alignment",
        "nees": "position NEES (3 dof) after the ATE alignment",
    }


def _rmse(x: Any) -> float:
    return float(np.sqrt(np.mean(np.square(x)))) if np.size(x) else float("nan")


def score(
    gt: Trajectory, est: Trajectory, ev: EvaluationConfig, covariances: Trajectory | None = None
) -> Score:
    """All metrics of ``est`` against ``gt`` (see :func:`settings` for the conventions).

    covariances: another trajectory of the same estimator that carries covariances (e.g. the
    smoother's keyframes with marginals), used for the NEES when ``est`` has none. A metric that
    cannot be computed (no velocity, no covariance, path shorter than the RPE delta) is None.
    Returns an empty Score with the reason when the two do not overlap.
    """
    md = ev.max_diff
    try:
        a = ate(gt, est, align=ev.alignment, max_diff=md)
    except MetricsError as exc:
        return Score({}, None, str(exc))
    out: dict[str, float | None] = {
        "ate_trans_rmse_m": a.stats["rmse"],
        "ate_rot_rmse_deg": a.rot_stats["rmse"],
    }
    try:
        py = ate(gt, est, align="posyaw", max_diff=md)
        out["ate_posyaw_trans_rmse_m"] = py.stats["rmse"]
        out["ate_z_rmse_m"] = py.z_stats["rmse"]
    except MetricsError:
        out["ate_posyaw_trans_rmse_m"] = out["ate_z_rmse_m"] = None
    for key_t, key_r, delta, unit in (
        ("rpe_trans_rmse_m", "rpe_rot_rmse_deg", ev.rpe_delta_m, "m"),
        ("rpe1s_trans_rmse_m", None, ev.rpe_delta_s, "s"),
    ):
        try:
            r = rpe(gt, est, delta=delta, delta_unit=unit, max_diff=md)
            ok = r.trans_m.size > 0
            out[key_t] = r.stats["rmse"] if ok else None
            if key_r:
                out[key_r] = r.rot_stats["rmse"] if ok else None
        except MetricsError:
            out[key_t] = None
            if key_r:
                out[key_r] = None
    out["drift_pct"] = _drift_pct(a)
    out["vel_rmse_mps"] = _vel_rmse(a)
    out["nees_mean"] = _nees_mean(a)
    if out["nees_mean"] is None and covariances is not None:
        with contextlib.suppress(MetricsError):  # no overlap: the NEES stays unknown
            out["nees_mean"] = _nees_mean(ate(gt, covariances, align=ev.alignment, max_diff=md))
    return Score(out, a)


def _drift_pct(a: AteResult) -> float | None:
    """Final position error, first poses aligned, in % of the ground truth's path length."""
    ref, est = a.ref, a.est
    length = ref.path_length
    if len(ref) < 2 or length <= 0:
        return None
    from muse_graph.metrics import compute_alignment

    e0 = compute_alignment(ref, est, "origin").apply(est)
    return float(100.0 * np.linalg.norm(e0.positions[-1] - ref.positions[-1]) / length)


def _vel_rmse(a: AteResult) -> float | None:
    if a.est.velocities is None or a.ref.velocities is None:
        return None
    return _rmse(np.linalg.norm(a.est.velocities - a.ref.velocities, axis=1))


def _nees_mean(a: AteResult) -> float | None:
    cov = a.est.covariances
    if cov is None:
        return None
    P = cov[:, :3, :3]
    e = a.ref.positions - a.est.positions
    ok = np.linalg.det(P) > 0
    if not ok.any():
        return None
    sol = np.linalg.solve(P[ok], e[ok][..., None])[..., 0]
    return float(np.mean(np.einsum("ni,ni->n", e[ok], sol)))
