"""MUSE front end: speed, and the paper's accuracy claims on noisy default scenarios.

Run with ``python -m benchmarks frontend``. Prints one table per question:
- speed: real-time factor of FilterPipeline.run on rocks 60 s at 250 Hz (one core), realism off
  and nominal, with the one-time compile (or numba cache load) reported apart, and the median
  per-step kernel time;
- stairs_crawl: filter (legs + camera) ATE against the camera alone (claim: ratio <= 0.5);
- rocks_slippery_trot, camera off: ATE with slip detection on against off (claim: >= 30% cut);
- slip precision / recall, noise-off 60 s tracking and proprioceptive velocity RMS.
ATE is SE3-aligned translation RMSE with nearest association within 10 ms (evo's defaults).
"""

from __future__ import annotations

import os
from typing import Any

import numpy as np

from muse_graph.config import FrontendConfig
from muse_graph.frontend import FilterPipeline, FilterResult
from muse_graph.frontend.slip import precision_recall
from muse_graph.geometry import quat_to_rot
from muse_graph.metrics import Trajectory, ate
from muse_graph.recording import Recording
from muse_graph.robot import load_robot
from muse_graph.simulate import simulate

SEED = 0


def _run(rec: Recording, **cfg: Any) -> FilterResult:
    return FilterPipeline(load_robot("aliengo"), FrontendConfig(**cfg)).run(rec)


def _ate(rec: Recording, est: Trajectory, axis: int | None = None) -> float:
    res = ate(Trajectory.from_groundtruth(rec), est, align="se3")
    if axis is None:
        return float(res.stats["rmse"])
    # Per-axis RMSE after the same alignment.
    ref = Trajectory.from_groundtruth(rec)
    est_a = res.alignment.apply(est)
    idx = np.searchsorted(ref.t_ns, est_a.t_ns).clip(0, len(ref.t_ns) - 1)
    return float(np.sqrt(np.mean((est_a.positions[:, axis] - ref.positions[idx, axis]) ** 2)))


def speed() -> None:
    """Issue 17's speed figure: rocks_slippery_trot 60 s, IMU 250 Hz, realism off (and at
    realism nominal's rates), camera on, one core; best of 3 runs of FilterPipeline.run."""
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {int(os.environ.get("MUSE_BENCH_CORE", "0"))})
    print("\n-- speed: rocks_slippery_trot 60 s, 250 Hz IMU/joints, 200 Hz camera, one core")
    compile_s = FilterPipeline.warmup()
    print(f"compile / cache load: {compile_s:.2f} s (first call in this process)")
    head = ("realism", "steps", "runtime s", "realtime x", "step median us")
    print("{:>8} {:>7} {:>10} {:>11} {:>15}".format(*head))
    for realism in ("off", "nominal"):
        rec = simulate("rocks_slippery_trot", duration=60.0, seed=SEED, realism=realism)
        best = None
        for _ in range(3):
            res = _run(rec)
            if best is None or res.runtime_s < best.runtime_s:
                best = res
        assert best is not None
        step = float(np.median(best.step_time_s[1:])) * 1e6
        print(
            f"{realism:>8} {best.t_ns.size:7d} {best.runtime_s:10.3f} "
            f"{best.realtime_factor:11.0f} {step:15.2f}"
        )


def stairs() -> None:
    print("\n-- stairs_crawl (noisy, 60 s): filter with legs + camera vs camera alone")
    rec = simulate("stairs_crawl", duration=60.0, seed=SEED)
    cam = Trajectory.from_camera(rec, np.asarray(rec.meta.T_b_c))
    res = _run(rec).to_trajectory()
    a_f, a_c = _ate(rec, res), _ate(rec, cam)
    z_f, z_c = _ate(rec, res, 2), _ate(rec, cam, 2)
    print(f"{'':10} {'ATE m':>8} {'z RMSE m':>9}")
    print(f"{'camera':10} {a_c:8.4f} {z_c:9.4f}")
    print(f"{'filter':10} {a_f:8.4f} {z_f:9.4f}")
    print(f"ratio filter/camera: {a_f / a_c:.2f} (claim <= 0.5); z ratio {z_f / z_c:.2f}")


def rocks() -> None:
    print("\n-- rocks_slippery_trot (noisy, 30 s), camera off: slip detection on vs off")
    rec = simulate("rocks_slippery_trot", duration=30.0, seed=SEED)
    assert rec.feet is not None and rec.feet.gt_slip is not None
    print(f"{'v_slip':>6} {'ATE on':>8} {'ATE off':>8} {'cut':>6} {'precision':>9} {'recall':>7}")
    off = _ate(rec, _run(rec, camera=False, slip={"enabled": False}).to_trajectory())
    for v in (FrontendConfig().slip.v_slip, 0.15, 0.1):  # the default first
        res = _run(rec, camera=False, slip={"v_slip": v})
        on = _ate(rec, res.to_trajectory())
        p, r = precision_recall(res.slip, rec.feet.gt_slip)
        print(f"{v:6.2f} {on:8.4f} {off:8.4f} {1 - on / off:6.0%} {p:9.3f} {r:7.3f}")


def noise_off() -> None:
    print("\n-- noise-off, 60 s: ATE with camera; proprioceptive velocity RMS (not slipping)")
    print(f"{'scenario':22} {'ATE rmse m':>10} {'ATE max m':>10} {'vel RMS m/s':>12}")
    for name in ("flat_trot", "stairs_crawl", "rocks_slippery_trot", "long_trot", "static"):
        rec = simulate(name, duration=60.0, seed=SEED, noise=False)
        assert rec.groundtruth is not None and rec.groundtruth.velocity is not None
        assert rec.feet is not None and rec.feet.gt_slip is not None
        res = _run(rec)
        align = "origin" if name == "static" else "se3"
        a = ate(Trajectory.from_groundtruth(rec), res.to_trajectory(), align=align).stats
        prop = _run(rec, camera=False)
        R0 = quat_to_rot(rec.groundtruth.quat[0]) @ quat_to_rot(prop.quat[0]).T
        e = np.linalg.norm(prop.velocity @ R0.T - rec.groundtruth.velocity, axis=1)
        e = e[~rec.feet.gt_slip.any(axis=1)]
        vr = float(np.sqrt(np.mean(e**2)))
        print(f"{name:22} {a['rmse']:10.4f} {a['max']:10.4f} {vr:12.4f}")


def main() -> None:
    speed()
    stairs()
    rocks()
    noise_off()


if __name__ == "__main__":
    main()
