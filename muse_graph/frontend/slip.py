"""Slip detection on stance feet (DESIGN §5.3, after Nisticò et al., Sensors 2022).

Kinematic test: a stance foot's world velocity is v_foot = v̂_w⁻ − R_wb v_b,ℓ, with v̂_w⁻ the
filter's predicted base velocity before this step's update and v_b,ℓ the leg's base-velocity
estimate. The leg slips when the horizontal norm of v_foot exceeds v_slip for n_debounce
consecutive samples, and stays slipping until the speed falls below v_slip_leave. Optional
friction-cone test: |f_t| > μ f_n. The kinematic test needs the
filter state and runs inside the filter kernel; the cone test is precomputed.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit
from numpy.typing import NDArray

from muse_graph.frontend._so3 import mv3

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
