"""ATE + RPE speed on 100 000 poses, ours against evo 1.38.1 on the same data.

Run with ``python -m benchmarks metrics``. evo is a test-only dependency: without it the evo
column is skipped. The evo timing runs the same steps through its Python API (association,
SE(3) Umeyama alignment, APE translation + angle, RPE translation + angle).
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable

import numpy as np

from muse_graph.geometry import quat_multiply, quat_normalize, rot_to_quat, rotvec_to_rot
from muse_graph.metrics import Trajectory, ate, rpe

N_POSES = 100_000


def _data(n: int, seed: int = 0) -> tuple[Trajectory, Trajectory]:
    """A 100 Hz random walk (~1 cm steps) and a noisy copy of it with jittered stamps."""
    rng = np.random.default_rng(seed)
    t = np.arange(n, dtype=np.int64) * 10_000_000
    p = np.cumsum(rng.normal(0, 0.01, (n, 3)), axis=0)
    yaw = np.cumsum(rng.normal(0, 0.01, n))
    q = rot_to_quat(rotvec_to_rot(np.stack([0 * yaw, 0 * yaw, yaw], 1)))
    ref = Trajectory(t, p, q)
    dq = rot_to_quat(rotvec_to_rot(rng.normal(0, 0.01, (n, 3))))
    est = Trajectory(
        t + rng.integers(-2_000_000, 2_000_000, n),
        p + rng.normal(0, 0.02, (n, 3)),
        quat_normalize(quat_multiply(q, dq)),
    )
    return ref, est


def _best(fn: Callable[[], object], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _ours(ref: Trajectory, est: Trajectory, delta: float, unit: str) -> None:
    a = ate(ref, est, align="se3")
    r = rpe(ref, est, delta, unit, align="se3")
    _ = (a.stats, a.rot_stats, r.stats, r.rot_stats)


def _evo(ref: Trajectory, est: Trajectory, delta: float, unit: str) -> None:
    from evo.core import metrics as em
    from evo.core import sync
    from evo.core.trajectory import PoseTrajectory3D

    r = PoseTrajectory3D(ref.positions, ref.quats, ref.t_ns * 1e-9)
    e = PoseTrajectory3D(est.positions, est.quats, est.t_ns * 1e-9)
    r, e = sync.associate_trajectories(r, e, max_diff=0.01)
    e = copy.deepcopy(e)
    e.align(r)
    u = em.Unit.frames if unit == "f" else em.Unit.meters
    for rel in (em.PoseRelation.translation_part, em.PoseRelation.rotation_angle_deg):
        m = em.APE(rel)
        m.process_data((r, e))
        m.get_all_statistics()
        k = em.RPE(rel, delta, u)
        k.process_data((r, e))
        k.get_all_statistics()


def main() -> None:
    ref, est = _data(N_POSES)
    try:
        import evo  # noqa: F401

        have_evo = True
    except ImportError:
        have_evo = False
    print(f"ATE (se3) + RPE on {N_POSES} poses, best of 3 (evo: 1 run)")
    print(f"{'rpe delta':<12}{'ours s':>10}{'evo s':>10}{'evo/ours':>10}")
    for delta, unit in ((1, "f"), (1.0, "m")):
        ours = _best(lambda d=delta, u=unit: _ours(ref, est, d, u), 3)
        if have_evo:
            theirs = _best(lambda d=delta, u=unit: _evo(ref, est, d, u), 1)
            print(f"{f'{delta} {unit}':<12}{ours:>10.3f}{theirs:>10.2f}{theirs / ours:>10.0f}")
        else:
            print(f"{f'{delta} {unit}':<12}{ours:>10.3f}{'-':>10}{'-':>10}")


if __name__ == "__main__":
    main()
