"""Hour-long logs (issue 19 item 4): iSAM2's per-keyframe cost over a long_trot run.

Prints, for each relinearization setting, the mean wall time of an iSAM2 update in the first
and the last minute (their ratio is the acceptance figure: <= 1.5 on 10 min), the final
passes, peak resident memory, and whether the run finished with finite covariances (NaN ones
are left out of the keyframe trajectory with a warning, never failing the run).

``python -m benchmarks long`` (10 min; ``MUSE_BENCH_LONG_S=180`` for a shorter estimate). Do
not run 60 min on a shared machine: the per-minute cost printed here extrapolates it.
"""

from __future__ import annotations

import os
import resource
import time

import numpy as np

from muse_graph.backend.problem import build_problem
from muse_graph.backend.solvers import solve_isam2
from muse_graph.config import config_from_dict
from muse_graph.run.runner import resolve_robot, run_estimators
from muse_graph.simulate import simulate


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def isam2_cost(duration: float, position_threshold: float | None) -> dict[str, float]:
    """iSAM2 on long_trot (seed 0) with ``backend.isam2.relinearize_threshold_position``."""
    rec = simulate("long_trot", duration=duration, seed=0)
    cfg = config_from_dict(
        {
            "estimators": ["filter"],
            "backend": {"isam2": {"relinearize_threshold_position": position_threshold}},
        }
    )
    robot, rec = resolve_robot(cfg, rec)
    fr = run_estimators(rec, cfg, robot=robot).filter
    assert fr is not None
    problem = build_problem(rec, cfg.backend, fr.track())
    t = time.perf_counter()
    final, _online = solve_isam2(problem, cfg.backend)
    wall = time.perf_counter() - t
    upd = np.asarray(final.update_s)
    kf_t = problem.kf_t_ns * 1e-9 - problem.kf_t_ns[0] * 1e-9
    first = upd[:-1][kf_t[:-1] < 60.0]
    last = upd[:-1][kf_t[:-1] >= kf_t[-1] - 60.0]
    cov = final.keyframes.cov_pose
    n_nan = 0 if cov is None else int((~np.isfinite(cov).reshape(len(cov), -1).all(axis=1)).sum())
    return {
        "keyframes": float(problem.kf_idx.size),
        "first_ms": 1e3 * float(first.mean()),
        "last_ms": 1e3 * float(last.mean()),
        "ratio": float(last.mean() / first.mean()),
        "final_s": float(upd[-1]),
        "wall_s": wall,
        "nan_cov": float(n_nan),
        "peak_mb": _peak_mb(),
    }


def main() -> None:
    duration = float(os.environ.get("MUSE_BENCH_LONG_S", "600"))
    print(f"iSAM2 on long_trot {duration:.0f} s, seed 0: mean update in the first / last minute")
    for thr in (None, 0.05):
        r = isam2_cost(duration, thr)
        label = "one threshold (1e-3)" if thr is None else f"position {thr:g} m, yaw 1e-2 rad"
        print(
            f"  {label:28s} K={r['keyframes']:.0f}  first {r['first_ms']:.2f} ms  last "
            f"{r['last_ms']:.2f} ms  ratio {r['ratio']:.2f}  final passes+cov {r['final_s']:.1f} s"
            f"  solve {r['wall_s']:.0f} s  NaN covs {r['nan_cov']:.0f}  peak {r['peak_mb']:.0f} MB"
        )


if __name__ == "__main__":
    main()
