"""The rest the doctor reports on: one stretch of the log where the robot stands still."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from muse_graph.recording import Recording
from muse_graph.sanitize import first_rest

F64 = NDArray[np.float64]
EDGE_S = 0.1  # s left out at both ends of a detected rest (the detector's window)


@dataclass(frozen=True)
class RestWindow:
    """A rest of the IMU stream; samples [start, stop) are its inner part (EDGE_S from its ends).

    t0_s, t1_s: the detected rest's first and last stamp, s from the first IMU sample.
    acc_mean, acc_std (3,): specific force over [start, stop) in the IMU frame, m/s² (or the
    log's unit); gyro_mean, gyro_std (3,): the same for the angular rate, rad/s.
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
    """The first rest of the IMU stream anywhere in the log, all of it, or None.

    The project's one detector (:func:`muse_graph.rest.find_rest`) with the input check's
    settings: at least REST_WINDOW_S long, no gravity gate (the units are not known yet). The
    statistics (and the samples the doctor uses) leave out EDGE_S at both ends, where the
    detector's 0.1-s windows may still hold the start or end of a motion.
    """
    imu = rec.imu
    r = first_rest(imu)
    if r is None:
        return None
    origin = int(imu.t_ns[0])
    edge = round(EDGE_S * 1e9)
    a = int(np.searchsorted(imu.t_ns, r.t0_ns + edge, side="left"))
    b = int(np.searchsorted(imu.t_ns, r.t1_ns - edge, side="right"))
    if b - a < 10:
        a, b = r.start, r.stop
    acc, gyro = imu.acc[a:b], imu.gyro[a:b]
    return RestWindow(
        a,
        b,
        (r.t0_ns - origin) * 1e-9,
        (r.t1_ns - origin) * 1e-9,
        acc.mean(axis=0),
        acc.std(axis=0),
        gyro.mean(axis=0),
        gyro.std(axis=0),
    )
