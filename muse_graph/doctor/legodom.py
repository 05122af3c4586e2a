"""The sign and frame of leg odometry, and the slip gate at rest.

Leg odometry: within each stance of a leg (cut into windows of at most WINDOW_S), the change of
that leg's base-velocity estimate, rotated into the world, must equal the IMU's integrated
acceleration R f + g over the same window, in direction and magnitude. Both are velocity
changes over a short window, so no initial velocity is needed and the IMU's drift has no time
to grow; the attitude comes from the frontend's nonlinear observer with its quasi-static
gravity reference (no legs involved). Over all windows the correlation of the two 3-vectors
gives the direction (a wrong foot frame or a flipped joint makes it small or negative) and the
regression slope the magnitude.

Slip gate: at rest every stance foot is still, so each flag the front end's slip gate raises
there is a false alarm (the speed gate: speed over ``frontend.slip.v_slip`` for ``n_debounce``
samples, replayed here; the chi2 gate: the front end's own flags).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from muse_graph.doctor.context import DoctorInput
from muse_graph.doctor.imu import rest_rows
from muse_graph.doctor.report import Report, Status
from muse_graph.frontend.attitude import nlo_step
from muse_graph.frontend.pipeline import FilterPipeline
from muse_graph.frontend.slip import debounce_step
from muse_graph.geometry import level_attitude

F64 = NDArray[np.float64]
BoolA = NDArray[np.bool_]
WINDOW_S = 0.5  # s: longest window; a stance longer than this is cut into several
MIN_WINDOW_S = 0.08  # s: shortest usable window
TRIM_S = 0.02  # s cut from both ends of a stance (touch-down and lift-off transients)
END_S = 0.01  # s: the leg velocity at a window's ends is its mean over this
MIN_WINDOWS = 8
MIN_DV = 0.03  # m/s: RMS of the IMU's velocity changes below this is too little motion
NLO_KP, NLO_KI = 1.0, 0.02  # 1/s: a slow observer; gait accelerations average out
CORR_PASS, CORR_FAIL = 0.5, 0.2  # correlation of the legs' and the IMU's velocity changes
SLOPE_WARN, SLOPE_FAIL = 1.5, 3.0  # legs / IMU magnitude (or its inverse) limits
FALSE_ALARM_WARN, FALSE_ALARM_FAIL = 0.01, 0.10  # share of rest samples flagged as slipping


def level_rotation(up_b: F64) -> F64:
    """R_wb (3, 3) with zero yaw that maps the base's up direction ``up_b`` onto world z."""
    u = up_b / np.linalg.norm(up_b)
    z = np.array([0.0, 0.0, 1.0])
    axis = np.cross(u, z)
    s, c = float(np.linalg.norm(axis)), float(np.dot(u, z))
    if s < 1e-12:
        return np.eye(3) if c > 0 else np.diag([1.0, -1.0, -1.0])
    k = axis / s
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + s * K + (1 - c) * K @ K


def world_attitude(di: DoctorInput) -> F64:
    """R_wb (M, 3, 3) on the doctor's IMU clock from the frontend's NLO with the quasi-static
    gravity reference and no heading aid (yaw drifts with the gyro; tilt is what matters)."""
    kin = di.kin
    n = kin.t_s.size
    rows = rest_rows(di)
    head = kin.f_b[rows] if rows is not None else kin.f_b[: max(2, n // 100)]
    R = np.empty((n, 3, 3))
    # Level by the mean of every head sample (1-ns stamps, so a 1-s window spans them all).
    cur = level_attitude(np.arange(len(head), dtype=np.int64), head, 1.0)
    bias = np.zeros(3) if di.rest is None else di.R_bi @ di.rest.gyro_mean
    dt = np.diff(kin.t_s, prepend=kin.t_s[0])
    ref = np.array([1.0, 0.0, 0.0])
    for k in range(n):
        if k:
            cur, bias = nlo_step(
                cur, bias, kin.omega_b[k], kin.f_b[k], ref, ref, dt[k], NLO_KP, NLO_KI, 0.1, False
            )
        R[k] = cur
    return R


def _windows(stance: BoolA, period: float) -> list[tuple[int, int]]:
    """[start, end) rows of the stance windows of one leg (trimmed, cut to WINDOW_S)."""
    trim = max(1, round(TRIM_S / period))
    longest, shortest = round(WINDOW_S / period), max(2, round(MIN_WINDOW_S / period))
    d = np.diff(np.concatenate([[0], stance.astype(np.int8), [0]]))
    out: list[tuple[int, int]] = []
    for on, off in zip(np.flatnonzero(d == 1), np.flatnonzero(d == -1), strict=True):
        a, b = int(on) + trim, int(off) - trim
        while b - a >= shortest:
            out.append((a, min(b, a + longest)))
            a = out[-1][1]
    return out


def _verdict(corr: float, slope: float) -> Status:
    r = max(slope, 1.0 / slope) if slope > 0 else np.inf
    if corr < CORR_FAIL or r > SLOPE_FAIL:
        return "fail"
    if corr < CORR_PASS or r > SLOPE_WARN:
        return "warn"
    return "pass"


def leg_odometry_check(di: DoctorInput, stance: BoolA | None, report: Report) -> None:
    """Row "leg odometry": per leg, correlation and slope of its stance velocity changes
    against the IMU's (see the module docstring)."""
    name = "leg odometry"
    if stance is None or di.robot is None:
        report.add(name, "warn", "not checked: needs the robot and stance information")
        return
    kin = di.kin
    R = world_attitude(di)
    g = (
        float(np.linalg.norm(di.rest.acc_mean))
        if di.rest is not None
        else float(di.rec.meta.gravity)
    )
    dt = np.diff(kin.t_s, prepend=kin.t_s[0])
    acc = np.einsum("nij,nj->ni", R, kin.f_b) - np.array([0.0, 0.0, g])
    cv = np.cumsum(acc * dt[:, None], axis=0)  # IMU velocity up to a constant, m/s
    w = np.einsum("nij,nlj->nli", R, kin.v)  # legs' base velocity in world (M, L, 3)
    period = float(np.median(np.diff(kin.t_s)))
    e = max(1, round(END_S / period))
    worst: Status = "pass"
    parts = []
    for i, leg in enumerate(di.robot.legs):
        win = [(s, t) for s, t in _windows(stance[:, i], period) if t - s > 2 * e]
        if len(win) < MIN_WINDOWS:
            parts.append(f"{leg}: {len(win)} stance window(s), too few")
            worst = "warn" if worst == "pass" else worst
            continue
        x = np.array([cv[t - 1 - e // 2] - cv[s + e // 2] for s, t in win])
        y = np.array([w[t - e : t, i].mean(axis=0) - w[s : s + e, i].mean(axis=0) for s, t in win])
        rms = float(np.sqrt(np.mean(np.sum(x * x, axis=1))))
        if rms < MIN_DV:
            parts.append(f"{leg}: too little motion (IMU {rms:.3f} m/s)")
            worst = "warn" if worst == "pass" else worst
            continue
        corr = float(np.sum(x * y)) / float(np.sqrt(np.sum(x * x) * np.sum(y * y)) or 1.0)
        slope = float(np.sum(x * y)) / float(np.sum(x * x))
        v = _verdict(corr, slope)
        worst = v if v == "fail" or (v == "warn" and worst == "pass") else worst
        parts.append(
            f"{leg} corr {corr:.2f} slope {slope:.2f} ({len(win)} windows"
            + ("" if v == "pass" else f", {v}")
            + ")"
        )
    head = "legs' stance velocity changes vs the IMU's (1 and 1 when they agree): "
    tail = "; a wrong foot frame, a flipped joint or a wrong T_b_imu" if worst == "fail" else ""
    report.add(name, worst, head + ", ".join(parts) + tail)


def slip_gate_check(di: DoctorInput, stance: BoolA | None, report: Report) -> None:
    """Row "slip gate at rest": the share of rest stance samples the slip gate flags, per leg.

    The speed gate is replayed here on the rest's leg velocities (and a ``v_slip`` suggested);
    the chi2 gate needs the front end's covariances, so its own flags are counted.
    """
    name = "slip gate at rest"
    rows = rest_rows(di)
    sc = di.cfg.frontend.slip
    if rows is None or di.rest is None or di.robot is None:
        report.add(name, "warn", "not checked: needs a rest and the robot")
        return
    if not sc.enabled:
        report.add(name, "pass", "slip detection is off (frontend.slip.enabled: false)")
        return
    if sc.gate == "chi2":
        rates, head = _chi2_rates(di), f"chi2 gate (false_alarm {sc.false_alarm:g})"
        p999 = None
    else:
        rates, p999 = _speed_rates(di, stance, rows)
        head = f"speed gate (v_slip {sc.v_slip:g} m/s)"
    worst = max(rates)
    status: Status = "pass"
    if worst >= FALSE_ALARM_FAIL:
        status = "fail"
    elif worst >= FALSE_ALARM_WARN:
        status = "warn"
    per_leg = ", ".join(
        f"{leg} {100 * r:.1f} %" for leg, r in zip(di.robot.legs, rates, strict=True)
    )
    detail = f"false alarms of the {head}: {per_leg}"
    if p999 is not None:
        detail += f"; foot speed at rest p99.9 {p999:.3f} m/s"
        if status != "pass":
            report.suggest["frontend.slip.v_slip"] = float(f"{max(sc.v_slip, 1.5 * p999):.2g}")
    report.add(name, status, detail)


def _speed_rates(di: DoctorInput, stance: BoolA | None, rows: slice) -> tuple[list[float], float]:
    """Per leg, the share of rest stance samples the speed gate flags, and the p99.9 of the
    stance feet's horizontal speed at rest, m/s."""
    assert di.rest is not None
    sc = di.cfg.frontend.slip
    R0 = level_rotation(di.R_bi @ di.rest.acc_mean)
    v = np.einsum("ij,nlj->nli", R0, di.kin.v[rows])  # base at rest: feet move by -v_leg
    speed = np.linalg.norm(v[..., :2], axis=-1)  # (M, L)
    st = np.ones_like(speed, dtype=bool) if stance is None else stance[rows]
    leave = min(sc.v_slip_leave, sc.v_slip)
    rates = []
    for i in range(speed.shape[1]):
        counter, slipping, flagged = 0, False, 0
        for k in range(speed.shape[0]):
            counter, slipping = debounce_step(
                counter, slipping, speed[k, i], bool(st[k, i]), sc.v_slip, leave, sc.n_debounce
            )
            flagged += int(slipping)
        rates.append(flagged / max(1, int(st[:, i].sum())))
    return rates, float(np.percentile(speed[st], 99.9)) if st.any() else 0.0


def _chi2_rates(di: DoctorInput) -> list[float]:
    """Per leg, the share of the front end's stance samples inside the rest (its inner part) that
    it flags."""
    assert di.rest is not None and di.robot is not None
    fr = FilterPipeline(di.robot, di.cfg.frontend).run(di.rec)
    t_imu = di.rec.imu.t_ns
    inside = (fr.t_ns >= t_imu[di.rest.start]) & (fr.t_ns <= t_imu[di.rest.stop - 1])
    st, sl = fr.contact[inside], fr.slip[inside]
    return [float((sl[:, i] & st[:, i]).sum() / max(1, st[:, i].sum())) for i in range(st.shape[1])]
