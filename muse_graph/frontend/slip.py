"""Slip detection on stance feet (docs/frontend.md §4, after Nisticò et al., Sensors 2022).

Kinematic test: a stance foot's world velocity is v_foot = v̂_w⁻ − R_wb v_b,ℓ, with v̂_w⁻ the
filter's predicted base velocity before this step's update and v_b,ℓ the leg's base-velocity
estimate. The leg slips when the horizontal norm of v_foot (or its Mahalanobis norm, the χ²
gate) exceeds v_slip for n_debounce consecutive samples, and stays slipping until it falls
below v_slip_leave; the kernel reports the slip once it has lasted its report span. Optional
friction-cone test: |f_t| > μ f_n. The kinematic test needs the
filter state and runs inside the filter kernel; the cone test is precomputed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from muse_graph.frontend._so3 import mm3, mmt3, mv3

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]


@njit(cache=True)
def foot_speed_horizontal(v_pred_w, R_wb, v_leg_b):
    """Horizontal speed |(v̂_w⁻ − R_wb v_b,ℓ)_xy| of a stance foot in world, m/s.

    v_pred_w: (3,) predicted base velocity in world; R_wb: (3, 3); v_leg_b: (3,) the leg's
    base-velocity estimate −(J q̇ + ω × p) in base.
    """
    vf = v_pred_w - mv3(R_wb, v_leg_b)
    return math.sqrt(vf[0] * vf[0] + vf[1] * vf[1])


@njit(cache=True)
def foot_chi2_horizontal(v_pred_w, P_vv, R_wb, v_leg_b, cov_leg_b):
    """Squared Mahalanobis norm d² of a stance foot's horizontal world velocity (2 dof).

    v_f = v̂_w⁻ − R_wb v_b,ℓ with covariance S = P_vv + R_wb Σ_ℓ R_wbᵀ, where P_vv (3, 3) is the
    predicted base-velocity covariance (world, m²/s²) and Σ_ℓ (3, 3) the leg's measurement
    covariance in base (joint noise through J plus the ω×p term). Returns v_xyᵀ S_xy⁻¹ v_xy,
    which is χ²(2) for a foot that does not slip.
    """
    vf = v_pred_w - mv3(R_wb, v_leg_b)
    S = P_vv + mmt3(mm3(R_wb, cov_leg_b), R_wb)
    a, b, c = S[0, 0], S[0, 1], S[1, 1]
    det = a * c - b * b
    if det <= 0.0:
        return 0.0
    return (c * vf[0] * vf[0] - 2.0 * b * vf[0] * vf[1] + a * vf[1] * vf[1]) / det


def chi2_2dof_threshold(false_alarm: float) -> float:
    """χ²(2) quantile at 1 − false_alarm: exactly −2 ln(false_alarm) for two dof."""
    return -2.0 * math.log(false_alarm)


@njit(cache=True)
def debounce_step(counter, slipping, speed, stance, v_enter, v_leave, n_debounce):
    """Advance one leg's slip state; returns (counter, slipping).

    counter counts consecutive stance samples with foot speed above v_enter; the leg starts
    slipping once counter >= n_debounce. A slipping leg stays flagged until its speed drops
    below v_leave (<= v_enter) or the stance ends, so the slow end of a slide is kept.
    """
    if not stance:
        return 0, False
    counter = counter + 1 if speed > v_enter else 0
    if slipping:
        return counter, speed >= v_leave
    return counter, counter >= n_debounce


def friction_cone_violation(force: F64, mu: float) -> BoolA:
    """(N, L) True where the tangential force leaves the friction cone: |f_t| > μ f_n.

    force: (N, L, 3) ground's force on the foot, base frame (z taken as the normal), N.
    """
    f = np.asarray(force, dtype=float)
    ft = np.hypot(f[..., 0], f[..., 1])
    return np.asarray((ft > mu * f[..., 2]) & (f[..., 2] > 0), dtype=bool)


def precision_recall(pred: BoolA, truth: BoolA) -> tuple[float, float]:
    """Per-sample precision and recall of slip flags (N, L) against labels (N, L).

    Precision is 1 when nothing is predicted and recall is 1 when nothing is labelled.
    """
    p = np.asarray(pred, dtype=bool)
    t = np.asarray(truth, dtype=bool)
    tp = int(np.sum(p & t))
    n_pred, n_true = int(p.sum()), int(t.sum())
    return (tp / n_pred if n_pred else 1.0), (tp / n_true if n_true else 1.0)


def _events(mask: NDArray[np.bool_]) -> list[tuple[int, int]]:
    """[start, end) sample ranges of the True runs of a (N,) mask."""
    edges = np.diff(np.concatenate([[0], mask.astype(np.int8), [0]]))
    return list(zip(np.flatnonzero(edges == 1), np.flatnonzero(edges == -1), strict=True))


def event_precision_recall(
    pred: BoolA, truth: BoolA, foot_speed: F64, min_speed: float, tol: int = 0
) -> tuple[float, float, int, int]:
    """Per-event slip precision and recall over (N, L) flags.

    An event is a run of consecutive flagged samples of one leg. Recall counts the labelled
    events whose peak foot speed (``foot_speed`` (N, L), m/s) exceeds ``min_speed``, and the
    share of them that a predicted flag touches (within ``tol`` samples); micro-slips below it
    are below any honest gate and do not count. Precision is the share of predicted events that
    touch a labelled event of any speed. Returns (precision, recall, n_predicted, n_counted);
    1.0 for an empty denominator.
    """
    p = np.asarray(pred, dtype=bool)
    t = np.asarray(truth, dtype=bool)
    hit_p = hit_t = n_p = n_t = 0
    for leg in range(p.shape[1]):
        n = p.shape[0]
        grow_p = np.zeros(n, bool)
        grow_t = np.zeros(n, bool)
        for a, b in _events(p[:, leg]):
            grow_p[max(0, a - tol) : b + tol] = True
        for a, b in _events(t[:, leg]):
            grow_t[max(0, a - tol) : b + tol] = True
        for a, b in _events(t[:, leg]):
            if float(np.max(foot_speed[a:b, leg])) > min_speed:
                n_t += 1
                hit_t += int(grow_p[a:b].any())
        for a, b in _events(p[:, leg]):
            n_p += 1
            hit_p += int(grow_t[a:b].any())
    return (hit_p / n_p if n_p else 1.0), (hit_t / n_t if n_t else 1.0), n_p, n_t
