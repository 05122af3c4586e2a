"""Joint names against the URDF, the joints that move no foot, and joint angles against the
URDF's limits (a sign-flipped joint usually leaves them)."""

from __future__ import annotations

import numpy as np

from muse_graph.doctor.context import DoctorInput
from muse_graph.doctor.report import Report

LIMIT_TOL = 0.1  # rad: beyond a limit by more than this counts as outside
OUTSIDE_FAIL = 0.1  # a joint outside its limits for more than this share of samples fails


def joint_checks(di: DoctorInput, report: Report) -> bool:
    """Rows "robot", "joint names" and "joint limits"; True when the leg checks can run."""
    if di.robot is None:
        report.add("robot", "fail", di.robot_error or "no robot")
        return False
    robot = di.robot
    report.add(
        "robot",
        "pass",
        f"{robot.name}: {len(robot.legs)} legs {list(robot.legs)}, {robot.total_mass:.1f} kg",
    )
    names = list(di.rec.joints.names)
    model = set(robot.joint_names)
    leg_joints = {j for leg in robot.legs for j in robot.leg_joints(leg)}
    extra = [n for n in names if n not in model]
    missing = sorted(leg_joints - set(names))
    no_foot = [n for n in names if n in model and n not in leg_joints]
    parts = [f"{len(names)} joints in the log"]
    if no_foot:
        parts.append(f"moving no foot (not used by leg odometry): {no_foot}")
    if missing or extra:
        if extra:
            parts.append(f"not in the URDF: {extra}")
        if missing:
            parts.append(f"leg joints missing from the log: {missing}")
        parts.append(f"the URDF's joints are {list(robot.joint_names)}")
        report.add("joint names", "fail", "; ".join(parts))
        return not missing
    report.add("joint names", "pass", "; ".join(parts))
    _limits(di, report)
    return True


def _limits(di: DoctorInput, report: Report) -> None:
    assert di.robot is not None
    robot, js = di.robot, di.rec.joints
    lo_all, hi_all = robot.lower_limits, robot.upper_limits
    bad: list[str] = []
    for j, name in enumerate(js.names):
        if name not in robot.joint_names:
            continue
        jid = int(robot.model.getJointId(name))
        if robot.model.nqs[jid] != 1:
            continue  # continuous joints have no limits
        iq = int(robot.model.idx_qs[jid])
        lo, hi = float(lo_all[iq]), float(hi_all[iq])
        if not (np.isfinite(lo) and np.isfinite(hi)) or hi <= lo:
            continue
        q = js.q[:, j]
        out = float(np.mean((q < lo - LIMIT_TOL) | (q > hi + LIMIT_TOL)))
        if out > OUTSIDE_FAIL:
            flipped = float(np.mean((-q >= lo - LIMIT_TOL) & (-q <= hi + LIMIT_TOL)))
            hint = ", its sign looks flipped" if flipped > 0.9 else ""
            bad.append(
                f"{name} outside [{lo:.2f}, {hi:.2f}] rad in {100 * out:.0f} % of samples "
                f"(median {np.median(q):.2f} rad{hint})"
            )
    if bad:
        report.add("joint limits", "fail", "; ".join(bad))
    else:
        report.add("joint limits", "pass", "every logged joint stays within its URDF limits")
