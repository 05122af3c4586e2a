"""Gyro units (rad/s or deg/s) from two motions: the tilt the accelerometer sees (the input
check's :func:`muse_graph.sanitize.gyro_units_evidence`) and the turn the legs see.

Legs: while two feet stand, the vector between them is fixed in the world, so in the base it
turns by minus the base's yaw. Over each window where a pair of legs is in stance together,
that turn (from the URDF kinematics) is compared with the gyro's integrated z rate; their
ratio is 1 for rad/s and pi/180 for deg/s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.doctor.context import DoctorInput
from muse_graph.doctor.report import Report
from muse_graph.sanitize import GYRO_DEG_RATIO_MAX, gyro_units_evidence

BoolA = NDArray[np.bool_]
MIN_WINDOWS = 10
MIN_WINDOW_S = 0.08  # s of joint stance
TRIM = 2  # samples cut from both ends of a joint stance
MIN_SPAN_M = 0.1  # m: the feet must be this far apart horizontally for a clean angle
MIN_CORR = 0.5
MIN_TURN_DEG = 0.5  # RMS turn per window the legs must see to judge


@dataclass(frozen=True)
class LegTurn:
    """windows: count; corr: correlation of legs' and gyro's turns; ratio: legs / gyro (RMS);
    rms_deg: RMS turn per window the legs see, deg."""

    windows: int
    corr: float
    ratio: float
    rms_deg: float

    @property
    def usable(self) -> bool:
        return (
            self.windows >= MIN_WINDOWS and self.corr >= MIN_CORR and self.rms_deg >= MIN_TURN_DEG
        )


def leg_turns(di: DoctorInput, stance: BoolA) -> LegTurn | None:
    """The legs' yaw turns against the gyro's over every two-leg stance window, or None."""
    kin = di.kin
    period = float(np.median(np.diff(kin.t_s)))
    shortest = max(3, round(MIN_WINDOW_S / period))
    x: list[float] = []
    y: list[float] = []
    n_legs = stance.shape[1]
    for i in range(n_legs):
        for j in range(i + 1, n_legs):
            both = np.diff(
                np.concatenate([[0], (stance[:, i] & stance[:, j]).astype(np.int8), [0]])
            )
            for on, off in zip(np.flatnonzero(both == 1), np.flatnonzero(both == -1), strict=True):
                s, e = int(on) + TRIM, int(off) - TRIM
                if e - s < shortest:
                    continue
                d0, d1 = kin.p[s, i] - kin.p[s, j], kin.p[e - 1, i] - kin.p[e - 1, j]
                if min(np.hypot(d0[0], d0[1]), np.hypot(d1[0], d1[1])) < MIN_SPAN_M:
                    continue
                turn = np.arctan2(d1[1], d1[0]) - np.arctan2(d0[1], d0[0])
                y.append(-float(np.angle(np.exp(1j * turn))))  # the base turns the other way
                x.append(float(np.sum(kin.omega_b[s : e - 1, 2] * np.diff(kin.t_s[s:e]))))
    if len(x) < 3:
        return None
    xa, ya = np.asarray(x), np.asarray(y)
    sxx, syy = float(np.sum(xa * xa)), float(np.sum(ya * ya))
    if sxx <= 0 or syy <= 0:
        return None
    corr = float(np.sum(xa * ya)) / float(np.sqrt(sxx * syy))
    return LegTurn(
        len(x), corr, float(np.sqrt(syy / sxx)), float(np.degrees(np.sqrt(syy / len(y))))
    )


def gyro_check(di: DoctorInput, stance: BoolA | None, report: Report) -> None:
    """Row "gyro units": deg/s fails when the accelerometer's tilt or the legs' turn says so."""
    ev = gyro_units_evidence(di.rec.imu)
    legs = leg_turns(di, stance) if stance is not None and di.robot is not None else None
    verdicts = {"accelerometer": ev.verdict}
    parts = [f"accelerometer: {ev.reason}"]
    if legs is not None and legs.usable:
        verdicts["legs"] = "deg/s" if legs.ratio < GYRO_DEG_RATIO_MAX else "rad/s"
        parts.append(
            f"legs: they see {legs.ratio:.3g}x the yaw turn the integrated gyro gives "
            f"(correlation {legs.corr:.2f} over {legs.windows} two-leg stances)"
        )
    else:
        parts.append("legs: too little turning in two-leg stances to compare")
    said = set(verdicts.values()) - {"unknown"}
    detail = "; ".join(parts)
    if said == {"deg/s"}:
        report.add("gyro units", "fail", f"deg/s: {detail}; multiply the gyro by pi/180")
    elif said == {"rad/s"}:
        report.add("gyro units", "pass", f"rad/s: {detail}")
    elif not said:
        report.add("gyro units", "warn", f"not decided (peak {ev.peak:.3g} rad/s): {detail}")
    else:
        report.add("gyro units", "fail", f"the motions disagree: {detail}")
