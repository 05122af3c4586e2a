"""Simulator speed: wall time to generate each scenario at 60 s (the issue's budget: < 30 s).

``python -m benchmarks simulate`` prints one table. Set ``MUSE_BENCH_LONG=1`` to add the full
10-min long_trot. Each row is one run (the robot model is loaded once beforehand).
"""

from __future__ import annotations

import os
import time

from muse_graph.robot import load_robot
from muse_graph.simulate import simulate

CASES: list[tuple[str, float]] = [
    ("static", 60.0),
    ("flat_trot", 60.0),
    ("stairs_crawl", 60.0),
    ("rocks_slippery_trot", 60.0),
]


def main() -> None:
    load_robot("aliengo")  # warm pinocchio's URDF parser and imports out of the timings
    cases = list(CASES)
    if os.environ.get("MUSE_BENCH_LONG"):
        cases.append(("long_trot", 600.0))
    print(f"{'scenario':<22}{'length s':>10}{'noise':>7}{'wall s':>9}{'x real time':>13}")
    for name, dur in cases:
        for noise in (True, False):
            t0 = time.perf_counter()
            rec = simulate(name, duration=dur, noise=noise)
            wall = time.perf_counter() - t0
            print(
                f"{name:<22}{rec.duration_s:>10.1f}{'on' if noise else 'off':>7}{wall:>9.2f}"
                f"{rec.duration_s / wall:>13.1f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
