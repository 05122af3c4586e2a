"""Issue 16 sensitivity table: how much each realism effect, alone at nominal, moves the ATE.

For every effect group (below) the recording is simulated with ``realism: off`` plus that
group's keys at their nominal values, and once with every effect (``realism: nominal``); the
table gives the mean change in ATE RMSE (SE3-aligned, m) against ``realism: off`` of the camera
odometry, the MUSE filter, iSAM2 and the GTSAM EKF peer (initial-rest bias removed, the
harness's ``gtsam_ekf``), noise on, over report seeds (benchmarks/seeds.py).

Small effects are grouped (GROUPS: 14 groups, plus the off reference and all-at-nominal rows,
16 recordings per case and seed) so that the full run, ``python -m benchmarks realism``
(flat_trot 30 s and stairs 60 s, the first 10 report seeds), stays near two hours on 2 cores:
the quick run below took 140 s for one seed at a fifth of the durations on a loaded machine.
Quick run:
``MUSE_BENCH_REALISM_SEEDS=1 MUSE_BENCH_REALISM_DURATION_SCALE=0.2 python -m benchmarks realism``.
"""

from __future__ import annotations

import os
import time
from typing import Any

import numpy as np

from benchmarks.harness import PEER_BY_NAME, VARIANTS, run_variant, variant_config
from benchmarks.seeds import REPORT_SEEDS
from muse_graph.config import apply_overrides, config_from_dict
from muse_graph.metrics import Trajectory, ate
from muse_graph.simulate import simulate
from muse_graph.simulate.realism import nominal_value

CASES = (("flat_trot", 30.0), ("stairs_crawl", 60.0))  # (variant name, duration s)
ESTIMATORS = ("camera", "filter", "isam2", "gtsam_ekf")

GROUPS: dict[str, tuple[str, ...]] = {
    "link lengths": ("link_length_error",),
    "encoder offsets": ("encoder_offset",),
    "mass and CoM": ("mass_error", "com_offset"),
    "rolling feet": ("foot_radius",),
    "stance creep + compliance": ("stance_micro_slip", "soil_compliance"),
    "slips (stick-slip, rare)": (
        "stick_slip_episodes",
        "slip_vertical_fraction",
        "rare_slip_probability",
    ),
    "jitter, drops, gaps, bursts": (
        "clock_jitter",
        "clock_drop_probability",
        "clock_duplicate_probability",
        "clock_gap_rate",
        "clock_burst_rate",
    ),
    "clock offsets": ("clock_offset",),
    "camera latency": ("camera_latency",),
    "IMU scale, misalignment, turn-on bias": (
        "imu_scale_error",
        "imu_misalignment",
        "acc_turn_on_bias",
        "gyro_turn_on_bias",
    ),
    "touchdown vibration": ("touchdown_vibration",),
    "force bias, scale, ringing": ("force_bias", "force_scale_error", "swing_ringing"),
    "camera noise, scale, jumps, loss": (
        "camera_correlated_position",
        "camera_correlated_rotation",
        "camera_lin_vel_noise",
        "camera_ang_vel_noise",
        "camera_scale_drift",
        "camera_jump_rate",
        "camera_loss_turn_rate",
    ),
    "extrinsics": ("extrinsic_rotation_error", "extrinsic_translation_error"),
}


def configurations() -> dict[str, dict[str, Any]]:
    """Row name -> simulator options: off, each group alone at nominal, all at nominal."""
    rows: dict[str, dict[str, Any]] = {"off (reference)": {"realism": "off"}}
    for name, keys in GROUPS.items():
        rows[name] = {"realism": "off", **{k: nominal_value(k) for k in keys}}
    rows["all (nominal)"] = {"realism": "nominal"}
    return rows


def _ates(case: str, duration: float, seed: int, options: dict[str, Any]) -> dict[str, float]:
    variant = next(v for v in VARIANTS if v.name == case)
    cfg = variant_config(variant, seed=seed, duration=duration)
    cfg = config_from_dict(
        apply_overrides(cfg.model_dump(mode="json"), ["estimators=[camera, filter, isam2]"])
    )
    rec = simulate(variant.scenario, duration=duration, seed=seed, **options)
    out = run_variant(variant, rec, cfg, peers=[PEER_BY_NAME["gtsam_ekf"]], solvers=("isam2",))
    gt = Trajectory.from_groundtruth(rec)
    res: dict[str, float] = {}
    for name in ESTIMATORS:
        traj = out.trajectories.get(name)
        res[name] = float(ate(gt, traj, align="se3").stats["rmse"]) if traj else float("nan")
    return res


def main() -> None:
    n_seeds = int(os.environ.get("MUSE_BENCH_REALISM_SEEDS", "10"))
    scale = float(os.environ.get("MUSE_BENCH_REALISM_DURATION_SCALE", "1"))
    seeds = REPORT_SEEDS[:n_seeds]
    rows = configurations()
    print(
        f"Change of ATE RMSE (se3, mm) against realism off, each effect group alone at nominal; "
        f"noise on; mean over report seeds {list(seeds)}; durations x{scale:g}"
    )
    t_all = time.perf_counter()
    for case, dur in CASES:
        duration = dur * scale
        ates: dict[str, list[dict[str, float]]] = {r: [] for r in rows}
        for seed in seeds:
            for row, opts in rows.items():
                ates[row].append(_ates(case, duration, seed, opts))
        print(f"\n{case}, {duration:g} s")
        print(f"{'effect':40s} " + " ".join(f"{e:>10s}" for e in ESTIMATORS))
        ref = {e: np.array([a[e] for a in ates["off (reference)"]]) for e in ESTIMATORS}
        for row in rows:
            vals = {e: np.array([a[e] for a in ates[row]]) for e in ESTIMATORS}
            if row == "off (reference)":
                cells = [f"{1e3 * np.nanmean(vals[e]):10.2f}" for e in ESTIMATORS]
            else:
                cells = [f"{1e3 * np.nanmean(vals[e] - ref[e]):+10.2f}" for e in ESTIMATORS]
            print(f"{row:40s} " + " ".join(cells), flush=True)
    print(f"\n(off row: absolute ATE, mm; wall time {time.perf_counter() - t_all:.0f} s)")


if __name__ == "__main__":
    main()
