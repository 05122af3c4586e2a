"""Back-end speed and accuracy: iSAM2 / batch / fixed-lag on a 60-s 250 Hz recording with all
factor types (IMU, leg velocity, camera between), the share of time in Python CustomFactors, and
the fixed-lag smoother's resident memory on long_trot (10 min).

``python -m benchmarks backend`` (set MUSE_BENCH_LONG=0 to skip the 10-min memory run).
"""

from __future__ import annotations

import cProfile
import os
import pstats
import resource
import time

from muse_graph.backend import SmootherError, build_problem
from muse_graph.backend.solvers import solve_batch, solve_fixed_lag, solve_isam2
from muse_graph.config import Config
from muse_graph.frontend.pipeline import FilterPipeline
from muse_graph.metrics import Trajectory, ate, nees
from muse_graph.robot import load_robot
from muse_graph.simulate import simulate


def _rss_mb() -> float:
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * resource.getpagesize() / 2**20


def _timed(fn, *args):
    w, c = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, time.perf_counter() - w, time.process_time() - c


def accuracy_and_speed(scenario: str = "rocks_slippery_trot", duration: float = 60.0) -> None:
    rec = simulate(scenario, duration=duration)
    robot = load_robot(rec.meta.robot, rec.meta.legs or None)
    cfg = Config()
    cfg.backend.prior.source = "groundtruth"
    fr = FilterPipeline(robot, cfg.frontend).run(rec)
    gt = Trajectory.from_groundtruth(rec)
    bc = cfg.backend
    problem, bw, bcpu = _timed(build_problem, rec, bc, fr, robot)
    print(
        f"{scenario} {duration:.0f} s, {problem.kf_idx.size} keyframes, "
        f"{problem.n_custom} CustomFactors; graph build {bw:.2f} s wall / {bcpu:.2f} s CPU"
    )
    print(f"filter ATE {ate(gt, fr.to_trajectory()).stats['rmse']:.4f} m")
    print(f"{'output':<14}{'ATE m':>9}{'wall s':>9}{'CPU s':>8}{'RT x (CPU)':>12}{'NEES6':>8}")
    (isam, online), w, c = _timed(solve_isam2, problem, bc, bw)
    rows = [(isam, w, c), (online, w, c)]
    batch, w, c = _timed(solve_batch, problem, bc, bw)
    rows.append((batch, w, c))
    fl, w, c = _timed(solve_fixed_lag, problem, bc, bw)
    rows.append((fl, w, c))
    for r, _w, c in rows:
        # Solve time only (IMU-rate prediction for the output is post-processing).
        a = ate(gt, r.to_trajectory()).stats["rmse"]
        ne = nees(gt, r.to_trajectory(keyframes_only=True), kind="pose").mean
        print(
            f"{r.name:<14}{a:>9.4f}{r.runtime_s:>9.2f}{c:>8.2f}"
            f"{duration / (c + bcpu):>12.1f}{ne:>8.2f}"
        )
    # Share of iSAM2 time spent in the Python leg-velocity CustomFactor.
    prof = cProfile.Profile()
    prof.enable()
    solve_isam2(problem, bc, bw)
    prof.disable()
    st = pstats.Stats(prof)
    total = sum(v[3] for k, v in st.stats.items() if k[2] == "solve_isam2")  # type: ignore[attr-defined]
    custom = sum(v[3] for k, v in st.stats.items() if k[2] == "_error" and "factors" in k[0])  # type: ignore[attr-defined]
    calls = sum(v[1] for k, v in st.stats.items() if k[2] == "_error" and "factors" in k[0])  # type: ignore[attr-defined]
    print(
        f"CustomFactor share of iSAM2 (cProfile): {100 * custom / total:.1f}% "
        f"({calls} evaluations of {problem.n_custom} factors)"
    )


def fixed_lag_memory(duration: float = 600.0) -> None:
    rec = simulate("long_trot", duration=duration)
    robot = load_robot(rec.meta.robot, rec.meta.legs or None)
    cfg = Config()
    fr = FilterPipeline(robot, cfg.frontend).run(rec)
    bc = cfg.backend
    bc.covariances = False
    problem = build_problem(rec, bc, fr, robot)
    two_min = problem.kf_t_ns[0] + 120_000_000_000
    rss: dict[str, float] = {}

    def sample(k: int) -> None:
        if "2min" not in rss and problem.kf_t_ns[k] >= two_min:
            rss["2min"] = _rss_mb()

    last = {"k": 0}

    def sample_last(k: int) -> None:
        sample(k)
        last["k"] = k
        rss["end"] = _rss_mb()

    t = time.process_time()
    try:
        r = solve_fixed_lag(problem, bc, 0.0, sample_last)
        done = f"({duration / r.solve_s:.1f}x real time by wall)"
    except SmootherError as err:
        done = f"STOPPED at keyframe {last['k']}: {err}"
    end_s = float(problem.kf_t_ns[last["k"]] - problem.kf_t_ns[0]) * 1e-9
    print(
        f"fixed-lag on long_trot {duration:.0f} s ({problem.kf_idx.size} keyframes): RSS at "
        f"minute 2 {rss.get('2min', float('nan')):.0f} MB, at {end_s:.0f} s {rss['end']:.0f} MB, "
        f"ratio {rss['end'] / rss.get('2min', float('nan')):.3f}; "
        f"CPU {time.process_time() - t:.1f} s {done}"
    )


def main() -> None:
    accuracy_and_speed()
    if os.environ.get("MUSE_BENCH_LONG", "1") != "0":
        fixed_lag_memory()


if __name__ == "__main__":
    main()
