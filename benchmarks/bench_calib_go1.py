"""Development benchmark (issue 18): the filter at defaults on SEROW's real Go1 trot.

    PYTHONPATH=$PWD .venv/bin/python -m benchmarks.bench_calib_go1

The log (``../shared/real/serow_go1``, GPL-3) is read at run time through
``benchmarks/convert_go1.py`` (issue 12) and never copied; without it (or without the
converter) the benchmark prints why and exits 0. It has no ground truth, so it checks
plausibility: z within ±0.3 m of the start, speed over any 0.1 s ≤ 3.5 m/s, ≤ 5 % of stance
samples flagged slipping, and the ATE (se3) between the filter and the GTSAM EKF peer. The log's
forces are raw counts, so the peer's own force-threshold contact runs with the per-leg
thresholds the filter calibrated (its 30/15 N defaults mean nothing in counts).
"""

from __future__ import annotations

import sys
from typing import Any

import numpy as np

Z_BAND_M = 0.3
SPEED_MAX = 3.5
SLIP_MAX = 0.05
PEER_ATE_MAX = 0.5


def speed_over(t_ns: np.ndarray, p: np.ndarray, span_s: float = 0.1) -> float:
    """Largest |p(t + span) − p(t)| / span over the trajectory, m/s (p: (N, 3), m)."""
    j = np.searchsorted(t_ns, t_ns + round(span_s * 1e9))
    ok = j < t_ns.size
    dt = (t_ns[j[ok]] - t_ns[ok]) * 1e-9
    return float(np.max(np.linalg.norm(p[j[ok]] - p[ok], axis=1) / dt))


def peer_contact(rec: Any, legs: tuple[str, ...], cal: dict[str, Any]) -> np.ndarray:
    """(N_imu, L) stance flags: force hysteresis with the calibrated per-leg thresholds."""
    from muse_graph.frontend.contact import hysteresis
    from muse_graph.frontend.resample import interp_columns

    feet = rec.feet
    fz = interp_columns(feet.t_ns, feet.fz[:, [feet.legs.index(g) for g in legs]], rec.imu.t_ns)
    cols = [
        hysteresis(fz[:, [i]], cal["f_enter"][g], cal["f_leave"][g], initial=False)[:, 0]
        for i, g in enumerate(legs)
    ]
    return np.column_stack(cols)


def run() -> dict[str, Any] | None:
    """The benchmark's figures, or None when the log or the converter is absent."""
    try:
        from benchmarks.convert_go1 import default_source, load_go1
    except ImportError:
        print("skipped: benchmarks/convert_go1.py (issue 12) is not in this checkout")
        return None
    src = default_source()
    if src is None:
        print("skipped: the Go1 log is not there (../shared/real/serow_go1/go1.csv)")
        return None
    from muse_graph.config import Config
    from muse_graph.frontend import FilterPipeline
    from muse_graph.metrics.ate import ate
    from muse_graph.metrics.trajectory import Trajectory
    from muse_graph.peers import run_gtsam_legged
    from muse_graph.run.runner import resolve_robot

    cfg = Config()
    robot, rec = resolve_robot(cfg, load_go1(src))
    fr = FilterPipeline(robot, cfg.frontend).run(rec)
    z = fr.position[:, 2] - fr.position[0, 2]
    out: dict[str, Any] = {
        "z_min_m": float(z.min()),
        "z_max_m": float(z.max()),
        "speed_0.1s_max_m_s": speed_over(fr.t_ns, fr.position),
        "slip_share": float((fr.slip & fr.contact).sum() / max(1, fr.contact.sum())),
        "calibration": fr.calibration,
    }
    contact = peer_contact(rec, fr.legs, fr.calibration)
    peer = run_gtsam_legged(rec, robot, contact, "ekf", contact_legs=fr.legs)
    ref = Trajectory(peer.t_ns, peer.position, peer.quat, name="gtsam_ekf")
    est = Trajectory(fr.t_ns, fr.position, fr.quat, name="filter")
    r = ate(ref, est, max_diff=0.005)
    out["ate_to_gtsam_ekf_m"] = float(np.sqrt(np.mean(r.trans_m**2)))
    return out


def main() -> int:
    res = run()
    if res is None:
        return 0
    checks = {
        f"z within ±{Z_BAND_M} m": max(-res["z_min_m"], res["z_max_m"]) <= Z_BAND_M,
        f"0.1-s speed <= {SPEED_MAX} m/s": res["speed_0.1s_max_m_s"] <= SPEED_MAX,
        f"slip share <= {SLIP_MAX:.0%}": res["slip_share"] <= SLIP_MAX,
        f"ATE to gtsam_ekf <= {PEER_ATE_MAX} m": res["ate_to_gtsam_ekf_m"] <= PEER_ATE_MAX,
    }
    for k, v in res.items():
        if k != "calibration":
            print(f"{k}: {v:.4f}")
    print(f"calibration: {res['calibration']}")
    for name, ok in checks.items():
        print(f"{'PASS' if ok else 'FAIL'}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
