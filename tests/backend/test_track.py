"""The filter -> smoother hand-off (muse_graph.track.FrontendTrack) is checked where it is made."""

from __future__ import annotations

import re

import numpy as np
import pytest

from muse_graph.track import FrontendTrack

N = 5
T_NS = np.arange(N, dtype=np.int64) * 4_000_000


def _fields(**change: object) -> dict[str, object]:
    d: dict[str, object] = {
        "t_ns": T_NS,
        "legs": ("FL", "FR"),
        "contact": np.ones((N, 2), dtype=bool),
        "slip": np.zeros((N, 2), dtype=bool),
        "leg_velocity_b": np.zeros((N, 3)),
        "leg_velocity_cov_b": np.tile(np.eye(3), (N, 1, 1)),
    }
    d.update(change)
    return d


@pytest.mark.parametrize(
    "name", ["t_ns", "legs", "contact", "slip", "leg_velocity_b", "leg_velocity_cov_b"]
)
def test_a_missing_required_field_is_a_type_error_naming_it(name: str) -> None:
    d = _fields()
    del d[name]
    with pytest.raises(TypeError, match=re.escape(f"'{name}'")):
        FrontendTrack(**d)  # type: ignore[arg-type]


def test_a_wrong_shape_names_the_field_and_both_shapes() -> None:
    with pytest.raises(ValueError, match=r"FrontendTrack\.slip must be \(5, 2\), got \(5, 3\)"):
        FrontendTrack(**_fields(slip=np.zeros((N, 3), dtype=bool)))  # type: ignore[arg-type]
    with pytest.raises(ValueError, match=r"FrontendTrack\.R_wb must be \(5, 3, 3\)"):
        FrontendTrack(  # type: ignore[arg-type]
            **_fields(R_wb=np.zeros((N, 4)), p_w=np.zeros((N, 3)), v_w=np.zeros((N, 3)))
        )


def test_the_state_comes_all_or_none() -> None:
    with pytest.raises(ValueError, match=r"\['R_wb'\] given without \['p_w', 'v_w'\]"):
        FrontendTrack(**_fields(R_wb=np.tile(np.eye(3), (N, 1, 1))))  # type: ignore[arg-type]
    legs_only = FrontendTrack(**_fields())  # type: ignore[arg-type]
    assert not legs_only.has_state, "a legs-only track carries no state"


def test_resampling_takes_the_nearest_sample() -> None:
    v = np.arange(N, dtype=float)[:, None] * np.ones(3)
    track = FrontendTrack(**_fields(leg_velocity_b=v))  # type: ignore[arg-type]
    # 5.9 ms is nearer 4 ms (sample 1) than 8 ms; 6.1 ms nearer 8 ms; 100 ms beyond the end.
    q = np.array([5_900_000, 6_100_000, 100_000_000], dtype=np.int64)
    got = track.at(q)
    np.testing.assert_array_equal(got.t_ns, q, err_msg="resampled stamps are the query's")
    np.testing.assert_array_equal(got.leg_velocity_b[:, 0], [1.0, 2.0, 4.0], "nearest rows")
    assert got.contact.shape == (3, 2) and got.legs == track.legs, "every field resampled"


def test_filter_result_hands_over_its_attitude_as_rotations(robot_free_filter_result) -> None:
    fr = robot_free_filter_result
    track = fr.track()
    assert track.has_state and track.R_wb is not None
    # R_wb must map the base x axis to the world direction the quaternion's rotation gives.
    w, x, y, z = fr.quat[0]
    want = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y)])
    np.testing.assert_allclose(track.R_wb[0][:, 0], want, atol=1e-12, err_msg="R_wb e_x")
    np.testing.assert_array_equal(track.p_w, fr.position, err_msg="positions handed over")
    assert track.legs == fr.legs and track.contact.shape == fr.contact.shape


@pytest.fixture
def robot_free_filter_result():
    """A FilterResult built by hand (no filter run): a base yawed 90° and pitched."""
    from muse_graph.frontend import FilterResult

    half = np.deg2rad(45.0)
    q = np.tile([np.cos(half), 0.0, np.sin(half) * 0.6, np.sin(half) * 0.8], (N, 1))
    z3, z33 = np.zeros((N, 3)), np.zeros((N, 3, 3))
    return FilterResult(
        t_ns=T_NS,
        position=np.arange(3 * N, dtype=float).reshape(N, 3),
        quat=q,
        velocity=z3,
        gyro_bias=z3,
        cov_p=z33,
        cov_v=z33,
        cov_att=z33,
        legs=("FL", "FR"),
        contact=np.ones((N, 2), dtype=bool),
        slip=np.zeros((N, 2), dtype=bool),
        leg_velocity_b=z3,
        leg_velocity_cov_b=np.tile(np.eye(3), (N, 1, 1)),
        step_time_s=np.zeros(N),
    )
