"""Per-leg foot-force levels in stance and swing, suggested contact thresholds, and whether the
forces are newtons or raw sensor counts."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.doctor.context import DoctorInput
from muse_graph.doctor.report import Report, Status
from muse_graph.frontend.contact import hysteresis
from muse_graph.frontend.resample import interp_columns

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]
SPLIT_MIN = 0.6  # Otsu's between-class share of the variance: below it there is no clear split
SEPARATION_MIN = 1.5  # (stance - swing) / (σ_swing + σ_stance): classes this far apart split
# ... and the step from swing to stance carries at least this share of a leg's mean load (a
# biped shifting its weight between two standing feet shows two levels, neither of them swing).
STEP_MIN = 0.35
# f_enter at this fraction of the swing-to-stance step (a trot's stance carries half the weight,
# standing on four legs a quarter, so it stays below half the step), f_leave at half of f_enter.
ENTER_AT = 0.3
STANDING_AT = 0.6  # ... and below this fraction of the way from swing to the standing level
NEWTON_BAND = (0.6, 1.6)  # mean total force / robot weight for forces in N


@dataclass(frozen=True)
class LegLevels:
    """One leg's force distribution: swing and stance levels (medians of the two classes),
    suggested thresholds, and how clearly the two classes separate (Otsu's eta, 0..1)."""

    leg: str
    swing: float
    stance: float
    f_enter: float
    f_leave: float
    eta: float
    separation: float
    standing: float

    @property
    def split(self) -> bool:
        """Whether the leg shows both stance and swing (not one noisy level)."""
        return self.eta >= SPLIT_MIN and self.separation >= SEPARATION_MIN


def otsu(x: F64, bins: int = 256) -> tuple[float, float]:
    """(threshold, eta) of Otsu's two-class split of samples x (N,): eta is the share of the
    variance between the classes (1 for two spikes, ~0.75 for a uniform spread)."""
    lo, hi = np.percentile(x, [0.5, 99.5])
    if not hi > lo:
        return float(lo), 0.0
    h, edges = np.histogram(np.clip(x, lo, hi), bins=bins, range=(lo, hi))
    c = 0.5 * (edges[1:] + edges[:-1])
    w = h / h.sum()
    w0 = np.cumsum(w)
    m0 = np.cumsum(w * c)
    mt = m0[-1]
    with np.errstate(divide="ignore", invalid="ignore"):
        sb = (mt * w0 - m0) ** 2 / (w0 * (1 - w0))
    sb = np.nan_to_num(sb[:-1])
    k = int(np.argmax(sb))
    var = float(np.sum(w * (c - mt) ** 2))
    return float(edges[k + 1]), float(sb[k] / var) if var > 0 else 0.0


def force_signal(di: DoctorInput) -> tuple[NDArray[np.int64], F64] | None:
    """Stamps and the per-leg force the contact detector uses (N, L) in robot leg order:
    |f| with full forces, f_z with normal forces only; None without forces."""
    feet = di.rec.feet
    if feet is None or di.robot is None or (feet.force is None and feet.normal_force is None):
        return None
    order = [feet.legs.index(leg) for leg in di.robot.legs if leg in feet.legs]
    if len(order) != len(di.robot.legs):
        return None
    mag = np.linalg.norm(feet.force, axis=-1) if feet.force is not None else feet.fz
    return feet.t_ns, np.asarray(mag[:, order], dtype=float)


def leg_levels(leg: str, x: F64, min_step: float = 0.0, standing: float | None = None) -> LegLevels:
    """Levels of one leg's force samples x (N,); a step under ``min_step`` is no split.

    swing: the 20th percentile of the low class (touch-down and lift-off ramps fill the rest of
    it); stance: the high class's median. standing: the leg's level at rest, when known; enter
    then stays below STANDING_AT of the way from swing to it, so that standing counts as stance.
    """
    thr, eta = otsu(x)
    lo, hi = x[x <= thr], x[x > thr]
    swing = float(np.percentile(lo, 20)) if lo.size else float(np.min(x))
    stance = float(np.median(hi)) if hi.size else float(np.max(x))
    step = stance - swing
    spread = (float(np.std(lo)) if lo.size else 0.0) + (float(np.std(hi)) if hi.size else 0.0)
    sep = step / spread if spread > 0 else np.inf
    if step < min_step:
        sep = 0.0
    up = ENTER_AT * step
    if standing is not None and standing > swing:
        up = min(up, STANDING_AT * (standing - swing))
    stand = standing if standing is not None else swing + 0.5 * step
    return LegLevels(leg, swing, stance, swing + up, swing + 0.5 * up, eta, float(sep), stand)


def _standing(di: DoctorInput, sig: tuple[NDArray[np.int64], F64]) -> F64 | None:
    """Each leg's median force over the rest (L,), or None without a rest."""
    if di.rest is None:
        return None
    t0 = int(di.rec.imu.t_ns[di.rest.start])
    t1 = int(di.rec.imu.t_ns[di.rest.stop - 1])
    t, x = sig
    m = (t >= t0) & (t <= t1)
    return np.median(x[m], axis=0) if m.sum() >= 3 else None


def force_checks(di: DoctorInput, report: Report) -> list[LegLevels]:
    """Rows "foot forces" and "contact thresholds"; returns the per-leg levels."""
    sig = force_signal(di)
    feet = di.rec.feet
    if sig is None:
        if feet is not None and feet.contact is not None:
            frac = ", ".join(
                f"{leg} {100 * feet.contact[:, i].mean():.0f} %" for i, leg in enumerate(feet.legs)
            )
            report.add("foot forces", "pass", f"contact flags only (mode recorded); stance {frac}")
        else:
            report.add("foot forces", "warn", "no foot forces: contact from joint torques, if any")
        return []
    assert di.robot is not None
    _, x = sig
    share = float(np.mean(x.sum(axis=1))) / x.shape[1]  # mean load per leg, the log's unit
    stand = _standing(di, sig)
    levels = [
        leg_levels(leg, x[:, i], STEP_MIN * share, None if stand is None else float(stand[i]))
        for i, leg in enumerate(di.robot.legs)
    ]
    weight = di.robot.total_mass * float(di.rec.meta.gravity)
    ratio = float(np.mean(x.sum(axis=1))) / weight
    newtons = NEWTON_BAND[0] <= ratio <= NEWTON_BAND[1]
    unit = "N" if newtons else "counts"
    per_leg = "; ".join(
        f"{lv.leg} swing {lv.swing:.4g} / stance {lv.stance:.4g} {unit}"
        + ("" if lv.split else " (no clear stance/swing split)")
        for lv in levels
    )
    head = f"mean total {ratio * weight:.4g} vs weight {weight:.0f} N (x{ratio:.3g}): " + (
        "newtons" if newtons else "raw counts, not newtons"
    )
    report.add("foot forces", "pass" if newtons else "warn", f"{head}; {per_leg}")
    _thresholds(di, levels, unit, report)
    return levels


def _thresholds(di: DoctorInput, levels: list[LegLevels], unit: str, report: Report) -> None:
    c = di.cfg.frontend.contact
    split = [lv for lv in levels if lv.split]
    if not split:
        low = [lv.leg for lv in levels if np.median([lv.swing, lv.stance]) < c.f_enter]
        if low:
            report.add(
                "contact thresholds",
                "fail",
                f"no leg shows swing; leg(s) {low} stay below frontend.contact.f_enter "
                f"{c.f_enter:g}: never in stance",
            )
        else:
            report.add("contact thresholds", "warn", "no leg shows both stance and swing")
        return
    wrong = [lv.leg for lv in split if not (lv.swing < c.f_leave < c.f_enter < lv.stance)]
    per_leg = ", ".join(f"{lv.leg} {lv.f_enter:.4g}/{lv.f_leave:.4g}" for lv in split)
    # One pair for all legs: between the highest swing level and the lowest standing level
    # (half-way up a leg's step), leave at a third and enter at two thirds of that gap.
    lo = max(lv.swing for lv in split)
    hi = min(lv.standing for lv in split)
    leave, enter = lo + (hi - lo) / 3.0, lo + 2.0 * (hi - lo) / 3.0
    fits = lo < hi
    status: Status = "fail" if wrong else "pass"
    detail = f"suggested f_enter/f_leave per leg: {per_leg} {unit}"
    if wrong:
        detail = (
            f"frontend.contact f_enter {c.f_enter:g} / f_leave {c.f_leave:g} do not separate "
            f"stance and swing of leg(s) {wrong}; " + detail
        )
    if fits:
        if wrong:
            report.suggest["frontend.contact.f_enter"] = float(f"{enter:.4g}")
            report.suggest["frontend.contact.f_leave"] = float(f"{leave:.4g}")
        detail += f"; one pair for all legs: {enter:.4g}/{leave:.4g}"
    else:
        status = "fail" if wrong else "warn"
        detail += (
            "; no single pair fits every leg: one leg's swing level is above another's standing "
            "level (per-leg offsets: calibrate the sensors)"
        )
    report.add("contact thresholds", status, detail)


def stance_masks(di: DoctorInput, levels: list[LegLevels]) -> BoolA | None:
    """Stance (M, L) on the doctor's IMU clock: per-leg thresholds where a leg splits, the
    config's otherwise; the robot's own flags for a flags-only feet stream; None without."""
    feet = di.rec.feet
    if feet is None or di.robot is None:
        return None
    t = di.rec.imu.t_ns[di.kin.idx]
    sig = force_signal(di)
    if sig is None:
        if feet.contact is None:
            return None
        order = [feet.legs.index(leg) for leg in di.robot.legs]
        k = np.clip(np.searchsorted(feet.t_ns, t, side="right") - 1, 0, len(feet) - 1)
        return feet.contact[k][:, order]
    t_f, x = sig
    c = di.cfg.frontend.contact
    out = np.zeros((t.size, x.shape[1]), dtype=bool)
    xi = interp_columns(t_f, x, t)
    for i, lv in enumerate(levels):
        enter, leave = (lv.f_enter, lv.f_leave) if lv.split else (c.f_enter, c.f_leave)
        out[:, i] = hysteresis(xi[:, i : i + 1], enter, leave)[:, 0]
    return out
