"""The rest the doctor reports on: one stretch of the log where the robot stands still."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.recording import Recording
from muse_graph.sanitize import rest_accelerometer_norm

F64 = NDArray[np.float64]


@dataclass(frozen=True)
class RestWindow:
    """Samples [start, stop) of the IMU stream where the robot stands still.

    t0_s, t1_s: its first and last stamp, s from the first IMU sample. acc_mean, acc_std (3,):
    specific force in the IMU frame, m/s² (or the log's unit); gyro_mean, gyro_std (3,): rad/s.
    """

    start: int
    stop: int
    t0_s: float
    t1_s: float
    acc_mean: F64
    acc_std: F64
    gyro_mean: F64
    gyro_std: F64


def find_rest_window(rec: Recording) -> RestWindow | None:
    """The first rest of the IMU stream, or None.

    The detector is the input check's (:func:`muse_graph.sanitize.rest_accelerometer_norm`:
    the first 0.5-s block with a quiet gyro and a steady accelerometer norm), so the doctor
    and the run agree on where the rest is.
    """
    got = rest_accelerometer_norm(rec)
    if got is None:
        return None
    _, t0, t1 = got
    imu = rec.imu
    i0 = int(np.searchsorted(imu.t_ns, t0, side="left"))
    i1 = int(np.searchsorted(imu.t_ns, t1, side="right"))
    a, g = imu.acc[i0:i1], imu.gyro[i0:i1]
    origin = int(imu.t_ns[0])
    return RestWindow(
        i0,
        i1,
        (t0 - origin) * 1e-9,
        (t1 - origin) * 1e-9,
        a.mean(axis=0),
        a.std(axis=0),
        g.mean(axis=0),
        g.std(axis=0),
    )
