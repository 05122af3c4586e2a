"""End-to-end run speed: ``configs/default.yaml`` (20 s flat trot) with every estimator.

Prints, per estimator, the runtime, the real-time factor (sequence duration / runtime, one-time
compilation excluded) and the compile time, plus the wall time of the whole run with and
without writing figures. One run each; numbers vary with machine load.
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from muse_graph.config import load_config
from muse_graph.run.experiment import load_input, run_experiment

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    cfg = load_config(
        ROOT / "configs" / "default.yaml",
        [
            "estimators=[camera, filter, isam2, isam2_online, batch, fixed_lag]",
            "outputs.progress=false",
        ],
    )
    t = time.perf_counter()
    rec = load_input(cfg)
    sim_s = time.perf_counter() - t
    with tempfile.TemporaryDirectory() as tmp:
        walls = {}
        for figures in (False, True):
            c = cfg.model_copy(
                update={"outputs": cfg.outputs.model_copy(update={"figures": figures})}
            )
            t = time.perf_counter()
            res = run_experiment(c, out=Path(tmp) / f"r{figures}", recording=rec, quiet=True)
            walls[figures] = time.perf_counter() - t
    print(f"recording: {res.metrics['sequence']}, {res.metrics['duration_s']:.1f} s "
          f"(simulated in {sim_s:.2f} s)")  # fmt: skip
    print(f"{'estimator':<14}{'runtime [s]':>12}{'x realtime':>12}{'compile [s]':>13}")
    for name, m in res.metrics["estimators"].items():
        print(
            f"{name:<14}{m['runtime_s']:>12.3f}{m['realtime_factor']:>12.1f}{m['compile_s']:>13.3f}"
        )
    print(f"whole run without figures: {walls[False]:.2f} s; with figures: {walls[True]:.2f} s")


if __name__ == "__main__":
    main()
