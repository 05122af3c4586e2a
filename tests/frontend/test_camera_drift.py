"""The camera position drift model of R3: path lengths from the twist, split into horizontal
and vertical world axes, zero at the anchor and growing with the distance travelled."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.frontend.camera import camera_path_length, map_camera
from muse_graph.recording import CameraStream


def test_path_length_of_constant_speeds() -> None:
    t = np.arange(0, 2_000_000_001, 5_000_000, dtype=np.int64)  # 2 s at 200 Hz
    speed = np.column_stack([np.full(t.size, 0.3), np.linspace(0.0, 0.2, t.size)])
    s = camera_path_length(t, speed)
    assert s.shape == (t.size, 2)
    assert s[-1, 0] == pytest.approx(0.6, abs=1e-12), "0.3 m/s for 2 s is 0.6 m"
    # linearly rising speed 0 -> 0.2 m/s over 2 s: trapezoid exact, 0.2 m
    assert s[-1, 1] == pytest.approx(0.2, abs=1e-12), "mean speed 0.1 m/s for 2 s is 0.2 m"


def test_drift_variance_splits_horizontal_and_climb() -> None:
    # Camera with identity mounting, moving at (0.3, 0.4, 0.1) m/s in o = world: 0.5 m/s
    # horizontally, 0.1 m/s vertically, for 4 s at 200 Hz.
    t = np.arange(0, 4_000_000_001, 5_000_000, dtype=np.int64)
    n = t.size
    v = np.array([0.3, 0.4, 0.1])
    cam = CameraStream(
        t_ns=t,
        position=np.outer((t - t[0]) * 1e-9, v),
        quat=np.tile([1.0, 0.0, 0.0, 0.0], (n, 1)),
        lin_vel=np.tile(v, (n, 1)),
        ang_vel=np.zeros((n, 3)),
    )
    t_imu = np.arange(0, 4_000_000_001, 4_000_000, dtype=np.int64)
    out, _ = map_camera(cam, np.eye(4), t_imu, 0.05, 0.5, np.eye(3), 0.01, 0.05)
    var = out.pos_drift_var
    assert var.shape == (t_imu.size, 3)
    assert np.all(var[0] == 0.0), "no drift at the anchor sample"
    # after 4 s: 2 m horizontal (std 2 cm), 0.4 m vertical (std 2 cm)
    np.testing.assert_allclose(
        np.sqrt(var[-1]), [0.02, 0.02, 0.02], rtol=1e-9, err_msg="drift std after 4 s"
    )
    mid = t_imu.size // 2  # 2 s: half of each
    np.testing.assert_allclose(np.sqrt(var[mid]), [0.01, 0.01, 0.01], rtol=1e-6)
