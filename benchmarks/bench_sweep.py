"""Wall time of the shipped sweeps (configs/sweeps/*.yaml) with 1 and 2 local worker processes.

Each sweep runs from scratch into a fresh temporary folder (no finished runs to skip), so the
time includes the workers' start-up (spawned processes import the stack once each) and every
run's simulation (an empty recording cache each time), estimators and evaluation. Run it with
``python -m benchmarks sweep``; the environment variables ``SWEEPS=keyframe_period,camera_noise``
and ``WORKERS=1,2`` choose the sweeps and worker counts.
"""

from __future__ import annotations

import os
import tempfile
import time
from pathlib import Path

from muse_graph.sweep.driver import run_sweep

ROOT = Path(__file__).resolve().parents[1]
SWEEPS = ("keyframe_period", "slip_threshold", "camera_noise")


def main() -> None:
    names = [n for n in os.environ.get("SWEEPS", ",".join(SWEEPS)).split(",") if n]
    workers = [int(w) for w in os.environ.get("WORKERS", "1,2").split(",") if w]
    print(f"cores: {os.cpu_count()}")
    print(f"{'sweep':<18}{'runs':>6}{'workers':>9}{'wall [s]':>10}{'s/run':>8}{'failed':>8}")
    for name in names:
        spec = ROOT / "configs" / "sweeps" / f"{name}.yaml"
        for w in workers:
            with tempfile.TemporaryDirectory(prefix=f"bench_sweep_{name}_") as tmp:
                # an empty recording cache: every measurement simulates its recordings
                os.environ["MUSE_GRAPH_CACHE"] = str(Path(tmp) / "cache")
                t0 = time.perf_counter()
                res = run_sweep(spec, out=Path(tmp) / name, workers=w, progress=False)
                wall = time.perf_counter() - t0
            n = len(res.plan.runs())
            print(f"{name:<18}{n:>6}{w:>9}{wall:>10.1f}{wall / n:>8.2f}{len(res.failed):>8}")


if __name__ == "__main__":
    main()
