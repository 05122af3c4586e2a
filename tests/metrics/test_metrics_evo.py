"""Our ATE / RPE / association against evo 1.38.1's Python API, to 1e-9."""

from __future__ import annotations

import functools

import numpy as np
import pytest
from evo.core import sync
from evo.core.sync_method import SyncMethod
from evo.core.trajectory import PoseTrajectory3D
from hypothesis import given, settings
from hypothesis import strategies as st
from metrics_helpers import (
    evo_ape,
    evo_associated_aligned,
    evo_rpe,
    noisy_copy,
    random_trajectory,
    smooth_trajectory,
    to_evo,
)

from muse_graph.metrics import Trajectory, associate, ate, rpe, statistics

TOL = 1e-9


def _cases() -> dict[str, tuple[Trajectory, Trajectory]]:
    rng = np.random.default_rng(42)
    ref_r = random_trajectory(rng, 400)
    est_r = noisy_copy(ref_r, rng, sigma_p=0.05, sigma_rot_deg=3.0, drift=0.05)
    smooth = smooth_trajectory(1600)  # 16 s, 8 m of path
    est_s = noisy_copy(smooth, rng)
    # The estimate denser than the reference: evo then walks the reference's stamps instead.
    sparse_ref = smooth.take(np.arange(0, len(smooth), 3))
    return {
        "random": (ref_r, est_r),
        "smooth_noisy": (smooth, est_s),
        "est_denser": (Trajectory(sparse_ref.t_ns, sparse_ref.positions, sparse_ref.quats), est_s),
    }


CASES = _cases()


@functools.cache
def _evo_pair(case: str, align: str) -> tuple[PoseTrajectory3D, PoseTrajectory3D]:
    """evo's associated + aligned pair, computed once (evo's metrics do not modify it)."""
    ref, est = CASES[case]
    return evo_associated_aligned(ref, est, align)


@pytest.mark.parametrize("case", list(CASES))
def test_association_matches_evo(case: str) -> None:
    ref, est = CASES[case]
    r_evo, e_evo = sync.associate_trajectories(to_evo(ref), to_evo(est), max_diff=0.01)
    r, e = associate(ref, est, max_diff=0.01)
    assert len(r) == r_evo.num_poses, f"{case}: {len(r)} pairs, evo found {r_evo.num_poses}"
    assert np.array_equal(r.t_ns / 1e9, r_evo.timestamps), f"{case}: reference stamps differ"
    assert np.array_equal(e.t_ns / 1e9, e_evo.timestamps), f"{case}: estimate stamps differ"
    assert np.abs(np.diff(r.t_ns - e.t_ns)).max() > 0, f"{case}: jitter expected in the test data"


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("align", ["none", "se3", "sim3"])
def test_ate_matches_evo(case: str, align: str) -> None:
    ref, est = CASES[case]
    r_evo, e_evo = _evo_pair(case, align)
    trans, rot = evo_ape(r_evo, e_evo)
    res = ate(ref, est, align=align)
    assert res.trans_m.shape == trans.shape, f"{case}/{align}: pose count differs from evo"
    dt = np.abs(res.trans_m - trans).max()
    dr = np.abs(res.rot_deg - rot).max()
    assert dt < TOL, f"{case}/{align}: ATE translation differs from evo by {dt:.3g} m"
    assert dr < TOL, f"{case}/{align}: ATE angle differs from evo by {dr:.3g} deg"
    for name, ours in res.stats.items():
        assert abs(ours - statistics(trans)[name]) < TOL, f"{case}/{align}: ATE {name} differs"
    assert np.abs(res.est.positions - e_evo.positions_xyz).max() < TOL, (
        f"{case}/{align}: aligned positions differ from evo's"
    )


@pytest.mark.parametrize("case", list(CASES))
@pytest.mark.parametrize("align", ["none", "se3", "sim3"])
@pytest.mark.parametrize(
    ("delta", "unit", "all_pairs"),
    # With delta = 1 frame all pairs and consecutive pairs coincide: tested once.
    [(1, "f", False), (10, "f", False), (10, "f", True), (1.0, "m", False), (1.0, "m", True)],
)
def test_rpe_matches_evo(case: str, align: str, delta: float, unit: str, all_pairs: bool) -> None:
    ref, est = CASES[case]
    r_evo, e_evo = _evo_pair(case, align)
    trans, rot, ids = evo_rpe(r_evo, e_evo, delta, unit, all_pairs)
    res = rpe(ref, est, delta, unit, align=align, all_pairs=all_pairs)
    label = f"{case}/{align}/{delta}{unit}/all_pairs={all_pairs}"
    assert res.j.tolist() == ids, f"{label}: pair end indices differ from evo's"
    dt = np.abs(res.trans_m - trans).max()
    dr = np.abs(res.rot_deg - rot).max()
    assert dt < TOL, f"{label}: RPE translation differs from evo by {dt:.3g} m"
    assert dr < TOL, f"{label}: RPE angle differs from evo by {dr:.3g} deg"
    assert res.trans_m.max() > 1e-3, f"{label}: the test data should have visible RPE"


def test_offset_matches_evo() -> None:
    ref, est = CASES["smooth_noisy"]
    shifted = Trajectory(est.t_ns + 2_500_000_000, est.positions, est.quats)
    r_evo, e_evo = evo_associated_aligned(ref, shifted, "se3", offset=-2.5)
    trans, _ = evo_ape(r_evo, e_evo)
    res = ate(ref, shifted, align="se3", offset=-2.5)
    assert res.trans_m.shape == trans.shape, "offset association: pose count differs from evo"
    assert np.abs(res.trans_m - trans).max() < TOL, "offset association: ATE differs from evo"
    assert res.t_ns[0] == shifted.t_ns[np.searchsorted(shifted.t_ns, res.t_ns[0])], (
        "associated poses must keep their own (unshifted) stamps"
    )


def test_interpolated_association_matches_evo() -> None:
    ref, est = CASES["smooth_noisy"]  # the estimate is the shorter one, as in evo's branch
    r_evo, e_evo = sync.associate_trajectories(
        to_evo(ref), to_evo(est), max_diff=0.01, sync_method=SyncMethod.interpolation
    )
    r, e = associate(ref, est, max_diff=0.01, method="interpolate")
    assert np.array_equal(e.t_ns / 1e9, e_evo.timestamps), "interpolation: estimate stamps"
    dp = np.abs(r.positions - r_evo.positions_xyz).max()
    assert dp < TOL, f"interpolated reference positions differ from evo by {dp:.3g} m"
    dq = np.minimum(
        np.abs(r.quats - r_evo.orientations_quat_wxyz).max(axis=1),
        np.abs(r.quats + r_evo.orientations_quat_wxyz).max(axis=1),
    ).max()
    assert dq < TOL, f"interpolated (slerp) reference orientations differ from evo by {dq:.3g}"
    inside = (e.t_ns >= ref.t_ns[0]) & (e.t_ns <= ref.t_ns[-1])
    assert not inside.all(), "test data should have estimate stamps just past the reference"
    assert np.array_equal(r.t_ns[inside], e.t_ns[inside]), "reference not at estimate stamps"
    assert np.array_equal(r.t_ns[~inside], np.clip(e.t_ns[~inside], ref.t_ns[0], ref.t_ns[-1])), (
        "outside the reference's span the reference must be clamped to its end pose"
    )


@pytest.mark.parametrize(("delta", "unit"), [(10, "f"), (1.0, "m")])
def test_rpe_pairs_from_reference_match_evo(delta: float, unit: str) -> None:
    from evo.core import metrics as em

    ref, est = CASES["smooth_noisy"]
    r_evo, e_evo = _evo_pair("smooth_noisy", "sim3")
    u = em.Unit.frames if unit == "f" else em.Unit.meters
    m = em.RPE(em.PoseRelation.translation_part, delta, u, pairs_from_reference=True)
    m.process_data((r_evo, e_evo))
    res = rpe(ref, est, delta, unit, align="sim3", pairs_from_reference=True)
    assert res.j.tolist() == m.delta_ids, f"{delta}{unit}: reference-chosen pairs differ"
    assert np.abs(res.trans_m - m.error).max() < TOL, f"{delta}{unit}: RPE differs from evo"


_TICK_NS = 7_812_500  # 2⁻⁷ s: stamps on this grid are exact in float seconds, so ties are exact


@given(
    st.lists(st.integers(0, 60), min_size=1, max_size=30, unique=True),
    st.lists(st.integers(0, 60), min_size=1, max_size=30, unique=True),
    st.integers(0, 3),
)
@settings(max_examples=300, deadline=None)
def test_nearest_matching_equals_evo_including_ties(a: list[int], b: list[int], md: int) -> None:
    """Random stamp grids with many exact ties and boundary cases (|Δt| == max_diff)."""
    ref_t = np.array(sorted(a), dtype=np.int64) * _TICK_NS
    est_t = np.array(sorted(b), dtype=np.int64) * _TICK_NS
    max_diff = md / 128.0  # exact in binary, like the stamps
    ident = np.array([1.0, 0.0, 0.0, 0.0])
    ref = Trajectory(ref_t, np.zeros((ref_t.size, 3)), np.tile(ident, (ref_t.size, 1)))
    est = Trajectory(est_t, np.zeros((est_t.size, 3)), np.tile(ident, (est_t.size, 1)))
    r, e = associate(ref, est, max_diff=max_diff, min_pairs=0)
    if len(est_t) > len(ref_t):
        i_s, i_l = sync.matching_time_indices(ref_t / 1e9, est_t / 1e9, max_diff)
        want_r, want_e = ref_t[i_s], est_t[i_l]
    else:
        i_s, i_l = sync.matching_time_indices(est_t / 1e9, ref_t / 1e9, max_diff)
        want_r, want_e = ref_t[i_l], est_t[i_s]
    assert r.t_ns.tolist() == want_r.tolist(), "reference side of the matches differs from evo"
    assert e.t_ns.tolist() == want_e.tolist(), "estimate side of the matches differs from evo"


@pytest.mark.parametrize("epoch_ns", [0, 1_700_000_000_123_456_789])
def test_multi_rate_ties_break_like_evo_reading_tum(epoch_ns: int) -> None:
    """200 Hz against 250 Hz stamps tie exactly in ns every 20 ms; evo sees float seconds parsed
    from the TUM text, so each tie breaks by float rounding. Ours must pick the same poses."""
    ref_t = epoch_ns + np.arange(0, 2_000) * 4_000_000  # 250 Hz
    est_t = epoch_ns + np.arange(0, 1_600) * 5_000_000 + 2_000_000  # 200 Hz, ties at odd 2 ms
    ident = np.array([1.0, 0.0, 0.0, 0.0])
    ref = Trajectory(ref_t, np.zeros((ref_t.size, 3)), np.tile(ident, (ref_t.size, 1)))
    est = Trajectory(est_t, np.zeros((est_t.size, 3)), np.tile(ident, (est_t.size, 1)))
    r, e = associate(ref, est, max_diff=0.01)
    i_s, i_l = sync.matching_time_indices(est_t / 1e9, ref_t / 1e9, 0.01)
    assert e.t_ns.tolist() == est_t[i_s].tolist(), "estimate poses kept differ from evo"
    assert r.t_ns.tolist() == ref_t[i_l].tolist(), "tie-breaking on 200/250 Hz stamps differs"
