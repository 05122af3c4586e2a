"""Issue 18: per-event slip precision / recall on the simulated slippery sheet, and the slip
test's ATE effect with the camera off, at the front end's defaults, on the report seeds.

    PYTHONPATH=$PWD .venv/bin/python -m benchmarks.bench_slip_events [n_seeds] [dev]

``dev``: the first n_seeds development seeds (0, 1, ...) instead of the report seeds, for
choosing settings (the report seeds are for the report tables only).

rocks_slippery_trot, 30 s, realism nominal (the simulator's default), camera removed. An event
is a run of flagged samples of one leg (:func:`muse_graph.frontend.slip.event_precision_recall`,
2-sample tolerance); recall counts the labelled slips whose peak ground-truth foot speed exceeds
``MIN_SPEED`` (micro-slip and creep are below any honest gate). The ground-truth foot speed is
the horizontal world velocity of the foot from the true base pose and forward kinematics of the
logged joint angles, differenced over ``SPEED_SPAN_S`` (so encoder noise stays below 0.02 m/s).
"""

from __future__ import annotations

import sys

import numpy as np

from benchmarks.seeds import REPORT_SEEDS
from muse_graph.config import FrontendConfig
from muse_graph.frontend import FilterPipeline
from muse_graph.frontend.resample import interp_columns, previous_sample
from muse_graph.frontend.slip import event_precision_recall, precision_recall
from muse_graph.geometry import quat_to_rot
from muse_graph.metrics import Trajectory, ate
from muse_graph.recording import Recording
from muse_graph.robot import RobotModel, load_robot
from muse_graph.simulate import simulate

MIN_SPEED = 0.1  # m/s, the stated speed above which slips count for recall
SPEED_SPAN_S = 0.02  # s, the difference span of the ground-truth foot speed
TOL = 2  # samples


def foot_speed(rec: Recording, robot: RobotModel, t: np.ndarray) -> np.ndarray:
    """(N, L) horizontal world speed of each foot from the truth at the stamps t (N,) ns, m/s
    (robot.legs order)."""
    gt = rec.groundtruth
    assert gt is not None
    js = rec.joints
    q = robot.joint_map(js.names).to_q(interp_columns(js.t_ns, js.q, t))
    p_b, _ = robot.leg_kinematics(q)
    pos = interp_columns(gt.t_ns, gt.position, t)
    quat = interp_columns(gt.t_ns, gt.quat, t)
    R = quat_to_rot(quat / np.linalg.norm(quat, axis=1, keepdims=True))
    p_w = pos[:, None, :] + np.einsum("nij,nlj->nli", R, p_b)
    j = np.clip(np.searchsorted(t, t + round(SPEED_SPAN_S * 1e9)), 0, t.size - 1)
    dt = np.maximum((t[j] - t) * 1e-9, 1e-9)
    v = (p_w[j] - p_w) / dt[:, None, None]
    return np.asarray(np.linalg.norm(v[..., :2], axis=-1))


def one(seed: int, robot: RobotModel) -> dict[str, float]:
    """Figures of one seed (see the module docstring)."""
    rec = simulate("rocks_slippery_trot", duration=30.0, seed=seed).replace(camera=None)
    return {"seed": seed, **figures(rec, robot)}


def figures(rec: Recording, robot: RobotModel) -> dict[str, float]:
    """ATE with slip on and off (m), per-event and per-sample slip precision / recall and the
    event counts of one recording with labelled slips, at the front end's defaults."""
    assert rec.feet is not None and rec.feet.gt_slip is not None
    gt = Trajectory.from_groundtruth(rec)
    on = FilterPipeline(robot, FrontendConfig()).run(rec)
    off = FilterPipeline(robot, FrontendConfig(slip={"enabled": False})).run(rec)
    # The feet stream has its own clock (realism nominal): labels at the filter's steps.
    order = [rec.feet.legs.index(g) for g in on.legs]
    truth = rec.feet.gt_slip[previous_sample(rec.feet.t_ns, on.t_ns)][:, order]
    speed = foot_speed(rec, robot, on.t_ns)
    p_ev, r_ev, n_p, n_t = event_precision_recall(on.slip, truth, speed, MIN_SPEED, TOL)
    p_s, r_s = precision_recall(on.slip, truth)
    return {
        "ate_on": float(ate(gt, on.to_trajectory(), align="se3").stats["rmse"]),
        "ate_off": float(ate(gt, off.to_trajectory(), align="se3").stats["rmse"]),
        "event_p": p_ev,
        "event_r": r_ev,
        "n_pred": n_p,
        "n_counted": n_t,
        "sample_p": p_s,
        "sample_r": r_s,
    }


def main() -> int:
    n = int(sys.argv[1]) if len(sys.argv) > 1 and sys.argv[1].isdigit() else 5
    seeds = list(range(n)) if "dev" in sys.argv[1:] else list(REPORT_SEEDS[:n])
    robot = load_robot("aliengo")
    head = "seed  ATE on m  ATE off m  on/off  event P  event R  events  sample P  sample R"
    print(head)
    rows = []
    for seed in seeds:
        r = one(seed, robot)
        rows.append(r)
        print(
            f"{r['seed']:4d}  {r['ate_on']:8.4f}  {r['ate_off']:9.4f}  "
            f"{r['ate_on'] / r['ate_off']:6.3f}  {r['event_p']:7.3f}  {r['event_r']:7.3f}  "
            f"{r['n_pred']:3.0f}/{r['n_counted']:<3.0f} {r['sample_p']:8.3f}  {r['sample_r']:8.3f}"
        )
    for k in ("event_p", "event_r", "sample_p", "sample_r"):
        print(f"mean {k}: {np.mean([r[k] for r in rows]):.3f}")
    n_p, n_t = sum(r["n_pred"] for r in rows), sum(r["n_counted"] for r in rows)
    hit_p = sum(r["event_p"] * r["n_pred"] for r in rows)
    hit_t = sum(r["event_r"] * r["n_counted"] for r in rows)
    print(f"pooled event P / R: {hit_p / max(n_p, 1):.3f} / {hit_t / max(n_t, 1):.3f}")
    print(f"max ATE on/off: {max(r['ate_on'] / r['ate_off'] for r in rows):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
