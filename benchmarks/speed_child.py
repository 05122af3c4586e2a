"""One speed measurement in its own process, pinned to one core (the child of bench_speed).

``python -m benchmarks.speed_child WORKDIR ESTIMATOR CONFIG CORE`` loads ``WORKDIR/rec.pkl``
(the Recording) and, except for the filter itself, ``WORKDIR/filter.pkl`` (the FilterResult
whose contact/slip flags and leg velocities the others use), runs ESTIMATOR once and prints
one JSON line. Peak memory is this process's VmHWM: the kernel's high-water mark only grows,
so each estimator needs a fresh process for its peak to be its own. ``rss_before_mb`` is the
resident size just before the estimator starts (recording, inputs and imports), so
``peak - before`` is what the estimator itself added.
"""

from __future__ import annotations

import json
import os
import pickle
import sys
import time
from pathlib import Path
from typing import Any


def _status_mb(field: str) -> float:
    """A memory line of /proc/self/status (VmHWM, VmRSS), MB."""
    with open("/proc/self/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1]) / 1024.0
    raise RuntimeError(f"{field} not in /proc/self/status")


def measure(workdir: Path, estimator: str, config: str) -> dict[str, Any]:
    """Run ``estimator`` on the pickled inputs; returns timing (s) and memory (MB)."""
    import numpy as np

    from benchmarks.harness import PEER_BY_NAME, ROOT, run_filter, run_peer, run_smoother_output
    from muse_graph.config import Config, load_config
    from muse_graph.metrics import Trajectory
    from muse_graph.run.experiment import resolve_robot

    cfg = load_config(ROOT / "configs" / config) if config != "default" else Config()
    with open(workdir / "rec.pkl", "rb") as f:
        rec = pickle.load(f)
    robot, rec = resolve_robot(cfg, rec)
    fr = None
    if estimator not in ("filter", "camera", "baseline"):
        with open(workdir / "filter.pkl", "rb") as f:
            fr = pickle.load(f)
    out: dict[str, Any] = {
        "estimator": estimator,
        "duration_s": rec.duration_s,
        "n_imu": len(rec.imu),
        "rss_before_mb": _status_mb("VmRSS"),
    }
    if estimator == "filter":
        from muse_graph.frontend import FilterPipeline

        out["compile_s"] = FilterPipeline.warmup()  # numba compile or cache load, not timed
    w0, c0 = time.perf_counter(), time.process_time()
    if estimator == "baseline":
        pass  # imports and inputs only: the floor under every other row
    elif estimator == "camera":
        Trajectory.from_camera(rec, T_b_c=np.asarray(rec.meta.T_b_c))
    elif estimator == "filter":
        res = run_filter(cfg, rec, robot)
        out["runtime_s"] = res.runtime_s
        out["step_median_us"] = float(np.median(res.step_time_s[1:])) * 1e6
    elif estimator in ("isam2", "batch", "fixed_lag"):
        assert fr is not None
        results = run_smoother_output(cfg, rec, robot, fr, estimator)
        res = results[estimator]
        out["runtime_s"] = res.runtime_s
        out["build_s"] = res.build_s
        out["solve_s"] = res.solve_s
        out["n_keyframes"] = len(res.keyframes)
        out["update_s"] = [float(u) for u in res.update_s]
        out["kf_t_s"] = [float(t - res.keyframes.t_ns[0]) * 1e-9 for t in res.keyframes.t_ns]
    elif estimator in PEER_BY_NAME:
        assert fr is not None
        res = run_peer(PEER_BY_NAME[estimator], rec, robot, fr, use_slip=cfg.frontend.slip.enabled)
        out["runtime_s"] = res.runtime_s
        out["n_events"] = int(res.is_event.sum())
        out["us_per_predict"] = res.us_per_predict
        out["ms_per_update"] = res.ms_per_update
        ev = res.is_event
        out["update_s"] = [float(u) for u in res.update_s[ev]]
        out["kf_t_s"] = [float(t - res.t_ns[0]) * 1e-9 for t in res.t_ns[ev]]
    else:
        raise SystemExit(f"unknown estimator {estimator!r}")
    out["wall_s"] = time.perf_counter() - w0
    out["cpu_s"] = time.process_time() - c0
    out.setdefault("runtime_s", out["wall_s"])
    out["peak_rss_mb"] = _status_mb("VmHWM")
    out["loadavg"] = os.getloadavg()
    return out


def main(argv: list[str]) -> int:
    if len(argv) != 4:
        print(__doc__, file=sys.stderr)
        return 2
    workdir, estimator, config, core = Path(argv[0]), argv[1], argv[2], int(argv[3])
    os.sched_setaffinity(0, {core})  # before any library starts threads
    print(json.dumps(measure(workdir, estimator, config)))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
