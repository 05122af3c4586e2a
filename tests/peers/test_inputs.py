"""Streams brought onto the IMU clock for the peers (muse_graph.peers.inputs.on_imu_clock)."""

from __future__ import annotations

import numpy as np
import pytest

from muse_graph.errors import RecordingError
from muse_graph.peers.inputs import on_imu_clock
from muse_graph.recording import FeetStream, JointStream


def test_joints_interpolate_inside_and_hold_the_ends_outside() -> None:
    # A joint moving at 1 rad/s sampled at 100 Hz, read at 400 Hz from 20 ms before its first
    # sample to 20 ms after its last: linear inside (exact for a ramp), held outside.
    t = np.arange(11, dtype=np.int64) * 10_000_000
    js = JointStream(t_ns=t, names=("a",), q=(t * 1e-9)[:, None])
    t_imu = np.arange(-8, 49, dtype=np.int64) * 2_500_000
    got = on_imu_clock(js, t_imu)
    want = np.clip(t_imu * 1e-9, 0.0, 0.1)
    assert np.array_equal(got.t_ns, t_imu), "stamps are not the IMU's"
    np.testing.assert_allclose(got.q[:, 0], want, atol=1e-15, err_msg="ramp not reproduced")
    assert on_imu_clock(js, t) is js, "a stream already on the IMU clock is copied"


def test_contact_flags_hold_the_earlier_sample() -> None:
    t = np.array([0, 10, 20], dtype=np.int64) * 1_000_000
    force = np.full((3, 1, 3), 50.0)
    feet = FeetStream(t_ns=t, legs=("FL",), force=force, contact=np.array([[0], [1], [0]], bool))
    got = on_imu_clock(feet, np.array([5, 10, 15, 25], dtype=np.int64) * 1_000_000)
    assert got.contact is not None
    assert got.contact[:, 0].tolist() == [False, True, True, False], "flags not held"


def test_a_single_sample_stream_is_refused() -> None:
    js = JointStream(t_ns=np.array([0], np.int64), names=("a",), q=np.zeros((1, 1)))
    with pytest.raises(RecordingError, match="at least 2"):
        on_imu_clock(js, np.array([0, 5], dtype=np.int64))
