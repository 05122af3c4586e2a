"""Hour-long logs (issue 19 item 4): iSAM2's per-keyframe cost over a long_trot run.

Prints the mean CPU time of an iSAM2 keyframe (update, estimate of the newest keyframe and its
marginal covariance) per minute of the log, the ratio of the last minute to the first (the
acceptance figure: <= 1.5 on 10 min), the final passes with all marginals, peak resident memory,
and whether every covariance is finite (NaN ones are left out of the keyframe trajectory with a
warning, never failing the run). CPU time, not wall time: the shared machine's load changes
the wall time of a niced process several-fold within a run.

The recording goes through ``check_recording`` as in ``muse-graph run`` (stale samples dropped),
so the estimators see what the CLI gives them.

``python -m benchmarks long`` (10 min; ``MUSE_BENCH_LONG_S=180`` for a shorter estimate;
``MUSE_BENCH_LONG_SOLVERS=isam2,batch,fixed_lag`` also times the other two smoothers).
"""

from __future__ import annotations

import os
import resource
import time

import numpy as np

from muse_graph.backend.problem import build_problem
from muse_graph.backend.solvers import solve_batch, solve_fixed_lag, solve_isam2
from muse_graph.config import config_from_dict
from muse_graph.run.runner import resolve_robot, run_estimators
from muse_graph.sanitize import check_recording
from muse_graph.simulate import simulate


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def _n_nan(cov: np.ndarray | None) -> int:
    if cov is None:
        return 0
    return int((~np.isfinite(cov).reshape(len(cov), -1).all(axis=1)).sum())


def per_minute(upd: np.ndarray, kf_t: np.ndarray) -> list[float]:
    """Mean of ``upd`` (K,) s over the keyframes of each whole or last partial minute of
    ``kf_t`` (K,) s from the first keyframe, the last keyframe (final passes) left out, ms."""
    u, t = upd[:-1], kf_t[:-1]
    n = int(t[-1] // 60.0) + 1
    return [1e3 * float(u[(t >= 60.0 * m) & (t < 60.0 * (m + 1))].mean()) for m in range(n)]


def long_run(duration: float, solvers: list[str]) -> dict[str, object]:
    """Simulate long_trot (seed 0, realism nominal), run the filter, then the smoothers."""
    t0 = time.perf_counter()
    rec = simulate("long_trot", duration=duration, seed=0)
    rec, _ = check_recording(rec)
    cfg = config_from_dict({"estimators": ["filter"]})
    robot, rec = resolve_robot(cfg, rec)
    fr = run_estimators(rec, cfg, robot=robot).filter
    assert fr is not None
    problem = build_problem(rec, cfg.backend, fr.track())
    out: dict[str, object] = {"prep_s": time.perf_counter() - t0, "K": problem.kf_idx.size}
    kf_t = (problem.kf_t_ns - problem.kf_t_ns[0]) * 1e-9
    for name in solvers:
        w, c = time.perf_counter(), time.process_time()
        if name == "isam2":
            final, _ = solve_isam2(problem, cfg.backend, clock=time.process_time)
            upd = np.asarray(final.update_s)
            out["minutes_ms"] = per_minute(upd, kf_t)
            out["final_s"] = float(upd[-1])
            out["n_warn"] = len(final.warnings) - len(problem.warnings)
        elif name == "batch":
            final = solve_batch(problem, cfg.backend)
        else:
            final, _ = solve_fixed_lag(problem, cfg.backend)
        out[name] = {
            "wall_s": time.perf_counter() - w,
            "cpu_s": time.process_time() - c,
            "nan_cov": _n_nan(final.keyframes.cov_pose),
            "peak_mb": _peak_mb(),
        }
    return out


def main() -> None:
    duration = float(os.environ.get("MUSE_BENCH_LONG_S", "600"))
    solvers = os.environ.get("MUSE_BENCH_LONG_SOLVERS", "isam2").split(",")
    r = long_run(duration, solvers)
    print(f"long_trot {duration:.0f} s, seed 0, realism nominal: K={r['K']} keyframes")
    print(f"  simulate + filter + graph: {r['prep_s']:.0f} s wall")
    if "minutes_ms" in r:
        mins = r["minutes_ms"]
        assert isinstance(mins, list)
        print("  iSAM2 CPU per keyframe by minute, ms: " + ", ".join(f"{v:.2f}" for v in mins))
        print(
            f"  last / first minute: {mins[-1] / mins[0]:.2f}; final passes + all marginals "
            f"{r['final_s']:.1f} s CPU; recovery warnings {r['n_warn']}"
        )
    for name in solvers:
        s = r[name]
        assert isinstance(s, dict)
        print(
            f"  {name:9s} wall {s['wall_s']:.0f} s, CPU {s['cpu_s']:.0f} s, NaN covariances "
            f"{s['nan_cov']}, peak RSS so far {s['peak_mb']:.0f} MB"
        )


if __name__ == "__main__":
    main()
