"""The smoother's bridge over an IMU gap takes the legs' displacement (gaps.leg_motion)."""

from __future__ import annotations

import numpy as np

from muse_graph.backend.gaps import leg_motion
from muse_graph.track import FrontendTrack


def _turning_front(v_b: np.ndarray, yaw_rate: float, nan_at: int | None = None):
    """A front-end result of a base moving at constant body velocity v_b (3,) m/s while turning
    at yaw_rate rad/s, sampled at 250 Hz for 1 s."""
    t_ns = np.arange(0, 1_000_000_001, 4_000_000, dtype=np.int64)
    yaw = yaw_rate * t_ns * 1e-9
    c, s = np.cos(yaw), np.sin(yaw)
    R = np.zeros((t_ns.size, 3, 3))
    R[:, 0, 0], R[:, 0, 1], R[:, 1, 0], R[:, 1, 1], R[:, 2, 2] = c, -s, s, c, 1.0
    v = np.tile(v_b, (t_ns.size, 1))
    if nan_at is not None:
        v[nan_at] = np.nan
    n = t_ns.size
    return FrontendTrack(
        t_ns=t_ns,
        legs=("FL",),
        contact=np.ones((n, 1), dtype=bool),
        slip=np.zeros((n, 1), dtype=bool),
        leg_velocity_b=v,
        leg_velocity_cov_b=np.tile(np.eye(3) * 1e-4, (n, 1, 1)),
        R_wb=R,
        p_w=np.zeros((n, 3)),
        v_w=np.einsum("nij,nj->ni", R, v),
    )


def test_leg_motion_integrates_a_turning_walk() -> None:
    v_b, w = np.array([0.4, 0.1, 0.0]), 0.5
    front = _turning_front(v_b, w)
    got = leg_motion(front, 0, 1_000_000_000)
    assert got is not None, "a fully covered span must give a displacement"
    # Closed form in the start frame: ∫ Rz(w t) v_b dt over 1 s.
    T = 1.0
    a = np.array([[np.sin(w * T), np.cos(w * T) - 1.0], [1.0 - np.cos(w * T), np.sin(w * T)]]) / w
    want = np.array([*(a @ v_b[:2]), 0.0])
    err = np.abs(got - want).max()
    assert err < 1e-5, f"displacement {got} vs closed form {want} (trapezoid error {err:.1e} m)"


def test_leg_motion_refuses_spans_without_legs() -> None:
    front = _turning_front(np.array([0.4, 0.0, 0.0]), 0.0, nan_at=100)
    assert leg_motion(front, 0, 1_000_000_000) is None, "a stance-less sample must void it"
    assert leg_motion(None, 0, 1_000_000_000) is None, "no front end, no leg displacement"
