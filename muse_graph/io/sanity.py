"""Sanity statistics of a recording for ``muse-graph inspect``: what a new user checks first.

The accelerometer's norm (about 9.81 m/s² at rest when it is in m/s²), the gyro's mean and
spread at rest (its bias and noise; a mean of several deg/s hints at wrong units or a bad rest),
and per-leg foot force levels (newtons look like a robot's weight share, raw counts do not).
"""

from __future__ import annotations

import numpy as np

from muse_graph.recording import ImuStream, Recording
from muse_graph.sanitize import REST_WINDOW_S, first_rest

_NS = 1e-9


def rest_span(imu: ImuStream) -> tuple[int, int] | None:
    """Sample indices [i0, i1) of the first rest anywhere in the log (muse_graph.rest, with the
    sanitiser's gyro bound and no gravity gate: units are not known yet); None if none."""
    rest = first_rest(imu)
    return None if rest is None else (rest.start, rest.stop)


def imu_lines(rec: Recording) -> list[str]:
    """Accelerometer norm over the log and at rest, gyro mean and spread at rest."""
    imu = rec.imu
    if len(imu) < 2:
        return ["imu: fewer than 2 samples"]
    norm = np.linalg.norm(imu.acc, axis=1)
    w_max = float(np.linalg.norm(imu.gyro, axis=1).max())
    lines = [
        f"imu: |acc| mean {norm.mean():.3f} m/s² (median {np.median(norm):.3f}, min "
        f"{norm.min():.3f}, max {norm.max():.3f}); |gyro| max {w_max:.3f} rad/s"
    ]
    rest = rest_span(imu)
    if rest is None:
        lines.append(
            f"imu: no rest found ({REST_WINDOW_S:g} s of quiet gyro and accelerometer): "
            "no rest statistics"
        )
        return lines
    i0, i1 = rest
    t0, t1 = int(imu.t_ns[i0]), int(imu.t_ns[i1 - 1])
    acc_norm = float(norm[i0:i1].mean())
    g = imu.gyro[i0:i1]
    mean, std = g.mean(axis=0), g.std(axis=0)
    start = rec.t0_ns
    means = ", ".join(f"{v:+.4f}" for v in mean)
    stds = ", ".join(f"{v:.4f}" for v in std)
    lines.append(
        f"imu at rest {(t0 - start) * _NS:.2f}–{(t1 - start) * _NS:.2f} s: |acc| "
        f"{acc_norm:.3f} m/s²; gyro mean [{means}] rad/s "
        f"({np.degrees(np.linalg.norm(mean)):.2f} deg/s), std [{stds}] rad/s"
    )
    return lines


def feet_lines(rec: Recording) -> list[str]:
    """Per leg: the 5th, 50th and 95th percentile of the normal force (N if the log is in N)."""
    feet = rec.feet
    if feet is None or len(feet) == 0:
        return []
    if feet.force is None and feet.normal_force is None and feet.contact is not None:
        share = ", ".join(
            f"{leg} {m:.0%}" for leg, m in zip(feet.legs, feet.contact.mean(0), strict=True)
        )
        return [f"feet: contact flags only (no forces); stance share per leg: {share}"]
    fz = feet.fz
    cells = []
    for k, leg in enumerate(feet.legs):
        p5, p50, p95 = np.nanpercentile(fz[:, k], [5, 50, 95])
        cells.append(f"{leg} {p5:.4g}/{p50:.4g}/{p95:.4g}")
    return ["feet: normal force p5/p50/p95 per leg: " + ", ".join(cells)]


def sanity_lines(rec: Recording) -> list[str]:
    """Every line of the sanity block, IMU first."""
    return imu_lines(rec) + feet_lines(rec)
