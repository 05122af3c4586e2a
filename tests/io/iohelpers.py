"""Hand-built recordings and exact-equality checks for the I/O tests (a few hundred samples)."""

from __future__ import annotations

from typing import Any

import numpy as np

from muse_graph.geometry import quat_normalize
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)

LEGS = {"FL": "FL_foot", "FR": "FR_foot", "RL": "RL_foot", "RR": "RR_foot"}
JOINTS = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in ("hip", "thigh", "calf"))
T0_NS = 1_700_000_000_123_456_789  # a realistic epoch: beyond float64's exact-integer range


def _stamps(rng: np.random.Generator, n: int, rate_hz: float, offset_ns: int) -> np.ndarray:
    """Increasing int64 stamps near ``rate_hz`` with up to 10 % jitter and one 5-sample gap."""
    period = int(1e9 / rate_hz)
    steps = period + rng.integers(-period // 10, period // 10, size=n)
    steps[n // 2] += 5 * period
    return T0_NS + offset_ns + np.cumsum(steps).astype(np.int64)


def build_recording(
    *,
    camera: bool = True,
    full_force: bool = True,
    optional_fields: bool = True,
    seed: int = 0,
) -> Recording:
    """A recording with every stream; the flags drop the camera, the tangential foot forces, or
    the optional fields (dq, tau, foot flags, camera variances, ground-truth velocity)."""
    rng = np.random.default_rng(seed)
    n_imu, n_feet, n_cam, n_gt = 300, 280, 240, 260
    legs = tuple(LEGS)
    imu = ImuStream(
        t_ns=_stamps(rng, n_imu, 250.0, 0),
        acc=rng.normal(0.0, 3.0, (n_imu, 3)) + np.array([0.0, 0.0, -9.81]),
        gyro=rng.normal(0.0, 0.5, (n_imu, 3)),
    )
    nj = len(JOINTS)
    joints = JointStream(
        t_ns=_stamps(rng, n_imu, 250.0, 1_000),
        names=JOINTS,
        q=rng.uniform(-2.0, 2.0, (n_imu, nj)),
        dq=rng.normal(0.0, 3.0, (n_imu, nj)) if optional_fields else None,
        tau=rng.normal(0.0, 20.0, (n_imu, nj)) if optional_fields else None,
    )
    force = rng.normal(0.0, 40.0, (n_feet, 4, 3))
    flags = (lambda: rng.random((n_feet, 4)) < 0.5) if optional_fields else (lambda: None)
    feet = FeetStream(
        t_ns=_stamps(rng, n_feet, 250.0, 2_000),
        legs=legs,
        force=force if full_force else None,
        normal_force=None if full_force else force[..., 2],
        contact=flags(),
        gt_contact=flags(),
        gt_slip=flags(),
    )
    cam = None
    if camera:
        cam = CameraStream(
            t_ns=_stamps(rng, n_cam, 200.0, 3_000),
            position=rng.normal(0.0, 2.0, (n_cam, 3)),
            quat=quat_normalize(rng.normal(size=(n_cam, 4))),
            lin_vel=rng.normal(0.0, 1.0, (n_cam, 3)),
            ang_vel=rng.normal(0.0, 1.0, (n_cam, 3)),
            pose_var=rng.uniform(1e-6, 1e-3, (n_cam, 6)) if optional_fields else None,
        )
    gt = GroundTruthStream(
        t_ns=_stamps(rng, n_gt, 250.0, 4_000),
        position=rng.normal(0.0, 2.0, (n_gt, 3)),
        quat=quat_normalize(rng.normal(size=(n_gt, 4))),
        velocity=rng.normal(0.0, 1.0, (n_gt, 3)) if optional_fields else None,
    )
    meta = Meta.from_dict(
        {
            "sequence": "io_fixture",
            "robot": "aliengo",
            "legs": dict(LEGS),
            "T_b_imu": [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],  # 180 deg about y
            "T_b_c": [0.3, 0.01, 0.05, 0.9238795325112867, 0.0, 0.3826834323650898, 0.0],
            "gravity": 9.81,
            "imu_noise": {"acc_noise_density": 1.7e-3, "gyro_noise_density": 2.4e-4},
            "notes": ["hand-built", 3],
        }
    )
    return Recording(meta=meta, imu=imu, joints=joints, feet=feet, camera=cam, groundtruth=gt)


def assert_same_stream(a: Any, b: Any, what: str) -> None:
    """Every array of two streams equal bit for bit (same dtype, shape, values; None as None)."""
    if a is None or b is None:
        assert a is None and b is None, f"{what}: one side is None ({a is None}, {b is None})"
        return
    assert type(a) is type(b), f"{what}: stream types differ"
    assert np.array_equal(a.t_ns, b.t_ns) and b.t_ns.dtype == np.int64, f"{what}.t_ns differ"
    for name in ("names", "legs"):
        if hasattr(a, name):
            assert getattr(a, name) == getattr(b, name), f"{what}.{name} differ"
    for f in a._array_fields():
        x, y = getattr(a, f), getattr(b, f)
        if x is None or y is None:
            assert x is None and y is None, f"{what}.{f}: present on one side only"
            continue
        assert x.dtype == y.dtype, f"{what}.{f}: dtype {x.dtype} became {y.dtype}"
        assert x.shape == y.shape, f"{what}.{f}: shape {x.shape} became {y.shape}"
        # Bit-exact: float64 survives every format unchanged.
        assert np.array_equal(x, y), f"{what}.{f}: max diff {np.max(np.abs(x - y))}"


def assert_same_meta(a: Meta, b: Meta) -> None:
    """Meta equal: scalars, legs (with order) and extras exactly; the transforms to 1e-15,
    since the files hold [x, y, z, q] and the Recording a 4x4 matrix (one conversion each way)."""
    assert (a.sequence, a.robot, a.gravity) == (b.sequence, b.robot, b.gravity), "meta scalars"
    assert list(a.legs.items()) == list(b.legs.items()), "meta.legs (or their order) differ"
    assert a.extra == b.extra, f"meta.extra {a.extra} became {b.extra}"
    for name in ("T_b_imu", "T_b_c"):
        x, y = getattr(a, name), getattr(b, name)
        assert np.allclose(x, y, rtol=0.0, atol=1e-15), f"meta.{name} differs: {x} vs {y}"


def assert_same_recording(a: Recording, b: Recording) -> None:
    assert_same_meta(a.meta, b.meta)
    for name in ("imu", "joints", "feet", "camera", "groundtruth"):
        assert_same_stream(getattr(a, name), getattr(b, name), name)
