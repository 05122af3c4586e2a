"""Robot model speed: batched leg kinematics, IK and torque-based foot forces (aliengo).

``python -m benchmarks robot`` prints one table. Sizes follow the front end's use: 15 000
samples (30 s at 500 Hz) times 4 legs.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np

from muse_graph.robot import load_robot

N = 15_000


def _best(fn: Callable[[], object], repeat: int = 3) -> float:
    """Best wall time of ``repeat`` runs, s."""
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    robot = load_robot("aliengo")
    rng = np.random.default_rng(0)
    Q = rng.uniform(robot.lower_limits, robot.upper_limits, size=(N, robot.nq))
    tau = rng.normal(0, 10, size=(N, robot.nv))
    p, _ = robot.leg_kinematics(Q)
    n_ik = 2000
    guess = Q + 0.02

    def per_sample_pinocchio() -> None:
        for i in range(N // 10):
            for leg in robot.legs:
                robot.foot_position(leg, Q[i])
                robot.foot_jacobian(leg, Q[i])

    def ik_warm() -> None:
        for i in range(n_ik):
            robot.leg_ik("FL", p[i, 0], guess[i])

    def ik_cold() -> None:
        for i in range(n_ik):
            robot.leg_ik("FL", p[i, 0])

    rows = [
        ("leg_kinematics, 15000 x 4 legs (p and J)", _best(lambda: robot.leg_kinematics(Q)), N),
        ("foot_position + foot_jacobian per call, x4 legs", _best(per_sample_pinocchio) * 10, N),
        ("leg_ik per call, warm start (1 leg)", _best(ik_warm) * N / n_ik, N),
        ("leg_ik per call, no start (1 leg)", _best(ik_cold) * N / n_ik, N),
        (
            "leg_ik_batch, 15000 targets (1 leg)",
            _best(lambda: robot.leg_ik_batch("FL", p[:, 0], guess)),
            N,
        ),
        (
            "foot_forces_from_torque batched, 15000 x 4 legs",
            _best(lambda: robot.foot_forces_from_torque(Q, None, None, tau), repeat=1),
            N,
        ),
    ]
    print(f"{'operation':52s} {'total s':>9s} {'us/sample':>10s}")
    for name, seconds, n in rows:
        print(f"{name:52s} {seconds:9.3f} {seconds / n * 1e6:10.2f}")
