"""GTSAM 4.3's legged estimators as peers: ATE and real-time factor on the default noisy scenarios.

Every peer gets the same Recording and the MUSE filter's own contact flags (FilterResult.contact),
so the table compares estimators, not contact detectors. The MUSE filter's row is a reference
measured in the same process. ``python -m benchmarks peers`` prints the table; set
``MUSE_BENCH_PEERS_DURATION=10`` for a quick run on shorter sequences.
"""

from __future__ import annotations

import os
import time

from muse_graph.frontend import FilterPipeline
from muse_graph.metrics import Trajectory, ate
from muse_graph.peers import KINDS, run_gtsam_legged
from muse_graph.robot import load_robot
from muse_graph.simulate import simulate

SCENARIOS = ("flat_trot", "stairs_crawl", "rocks_slippery_trot")


def _row(
    scenario: str,
    name: str,
    ref: Trajectory,
    est: Trajectory,
    dur: float,
    rt: float,
    predict_us: float,
    update_ms: float,
    events: int,
) -> str:
    a = ate(ref, est, align="se3")
    p = ate(ref, est, align="posyaw")
    return (
        f"{scenario:20s} {name:26s} {a.stats['rmse']:9.3f} {p.stats['rmse']:9.3f} "
        f"{a.rot_stats['rmse']:8.2f} {dur / rt:8.1f} {predict_us:9.1f} {update_ms:9.3f} {events:7d}"
    )


def main() -> None:
    duration = (
        float(os.environ["MUSE_BENCH_PEERS_DURATION"])
        if os.environ.get("MUSE_BENCH_PEERS_DURATION")
        else None
    )
    print(
        "ATE se3/posyaw translation RMSE (m), ATE rotation RMSE (deg), real-time factor "
        "(sequence / wall time, incl. kinematics and readout), µs per IMU predict and ms per "
        "contact update inside GTSAM; contact flags: the MUSE filter's; seed 0, noise on"
    )
    print(
        f"{'scenario':20s} {'estimator':26s} {'ATE[m]':>9s} {'posyaw':>9s} {'rot[deg]':>8s} "
        f"{'RTF':>8s} {'us/pred':>9s} {'ms/upd':>9s} {'events':>7s}"
    )
    for scenario in SCENARIOS:
        rec = simulate(scenario, duration=duration, seed=0, noise=True)
        robot = load_robot(rec.meta.robot, legs=rec.meta.legs)
        ref = Trajectory.from_groundtruth(rec)
        dur = rec.duration_s
        pipe = FilterPipeline(robot)
        pipe.run(rec.slice(None, rec.t0_ns + 1_000_000_000))  # compile once, outside the timing
        t0 = time.perf_counter()
        filt = pipe.run(rec)
        filt_s = time.perf_counter() - t0
        print(
            _row(
                scenario,
                "muse_filter (reference)",
                ref,
                filt.to_trajectory(),
                dur,
                filt_s,
                float(filt.step_time_s.mean()) * 1e6,
                0.0,
                0,
            )
        )
        for kind in KINDS:
            try:
                res = run_gtsam_legged(rec, robot, filt.contact, kind, contact_legs=filt.legs)
            except RuntimeError as exc:
                print(f"{scenario:20s} gtsam_{kind:20s} failed: {exc}")
                continue
            print(
                _row(
                    scenario,
                    res.name,
                    ref,
                    res.to_trajectory(),
                    dur,
                    res.runtime_s,
                    res.us_per_predict,
                    res.ms_per_update,
                    int(res.is_event.sum()),
                )
            )
        # With the filter's slip flags too: slipping feet are left out of the contact packets.
        res = run_gtsam_legged(
            rec, robot, filt.contact, "ekf", contact_legs=filt.legs, slip=filt.slip
        )
        print(
            _row(
                scenario,
                "gtsam_ekf (+ filter slip)",
                ref,
                res.to_trajectory(),
                dur,
                res.runtime_s,
                res.us_per_predict,
                res.ms_per_update,
                int(res.is_event.sum()),
            )
        )
        # Without the standstill bias calibration: what GTSAM's filters do on their own.
        res = run_gtsam_legged(
            rec, robot, filt.contact, "ekf", contact_legs=filt.legs, rest_bias_s=0.0
        )
        print(
            _row(
                scenario,
                "gtsam_ekf (no rest bias)",
                ref,
                res.to_trajectory(),
                dur,
                res.runtime_s,
                res.us_per_predict,
                res.ms_per_update,
                int(res.is_event.sum()),
            )
        )


if __name__ == "__main__":
    main()
