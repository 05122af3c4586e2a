"""Scenario layout, terrain, gait timing, meta data and options of the simulator."""

from __future__ import annotations

import numpy as np
import pytest
from simhelpers import DUR, runs

from muse_graph.errors import ConfigError
from muse_graph.geometry import rotation_angle
from muse_graph.simulate import SCENARIOS, scenario_config, simulate
from muse_graph.simulate.config import TerrainConfig
from muse_graph.simulate.terrain import Terrain


def test_stairs_are_0_12_by_0_30_up_then_down():
    t = Terrain.from_config(TerrainConfig(stairs_start=1.0), np.random.default_rng(0))
    x_up = 1.0 + 0.30 * np.arange(4) + 0.15  # middle of each tread going up
    assert np.allclose(t.height(np.column_stack([x_up, np.zeros(4)])), 0.12 * np.arange(1, 5))
    assert t.height(np.array([0.9, 0.0])) == 0.0, "ground before the stairs"
    top_end = 1.0 + 0.30 * 3 + 0.9
    x_down = top_end + 0.30 * np.arange(4) + 0.15
    expected = 0.12 * np.arange(3, -1, -1)
    assert np.allclose(t.height(np.column_stack([x_down, np.zeros(4)])), expected), "down flight"
    risers = np.diff(t.stair_levels)
    assert np.allclose(np.abs(risers), 0.12), f"riser heights {risers}"


def test_rocks_are_2_to_8_cm_and_only_in_their_field():
    cfg = TerrainConfig(rocks_start=2.0, rocks_length=3.0)
    t = Terrain.from_config(cfg, np.random.default_rng(1))
    xs, ys = np.meshgrid(np.arange(1.5, 5.5, 0.005), np.arange(-2.0, 2.0, 0.005), indexing="ij")
    h = t.height(np.stack([xs, ys], axis=-1))
    assert h.max() <= 0.08 + 1e-12, f"a rock is {h.max():.3f} m high"
    assert np.all(h[(xs < 2.0) | (xs > 5.0)] == 0.0), "bumps outside the rock field"
    peaks = t.height(t.rocks[:, :2])
    assert np.all(peaks >= 0.02 - 1e-12), "a rock lower than 2 cm"
    assert np.all(peaks >= t.rocks[:, 2] - 1e-12), "a rock's top below its own height"


def test_friction_map_marks_the_sheet():
    t = Terrain.from_config(
        TerrainConfig(slippery_start=3.0, slippery_length=2.0), np.random.default_rng(0)
    )
    pts = np.array([[2.9, 0.0], [3.1, 0.0], [4.9, 1.0], [5.1, 0.0]])
    assert t.friction(pts).tolist() == [0.8, 0.1, 0.1, 0.8]


@pytest.mark.parametrize("scenario", ["flat_trot", "stairs_crawl", "rocks_slippery_trot"])
def test_every_scenario_stands_still_for_two_seconds(sim, scenario):
    rec = sim(scenario, duration=DUR, noise=False)
    gt = rec.groundtruth
    still = gt.t_s < 2.0
    assert np.abs(gt.velocity[still]).max() < 1e-9, f"{scenario}: base moves before 2 s"
    assert np.abs(gt.position[still] - gt.position[0]).max() < 1e-9, f"{scenario}: base drifts"
    assert rec.feet.gt_contact[rec.feet.t_s < 2.0].all(), f"{scenario}: a foot lifts before 2 s"
    assert np.linalg.norm(gt.velocity[-1]) > 0.05, f"{scenario}: robot not walking at the end"


def test_trot_moves_diagonal_pairs_together(sim):
    rec = sim("flat_trot", duration=DUR, noise=False)
    legs = list(rec.feet.legs)
    c = rec.feet.gt_contact
    col = {leg: c[:, legs.index(leg)] for leg in legs}
    assert np.array_equal(col["FL"], col["RR"]) and np.array_equal(col["FR"], col["RL"])
    assert not np.array_equal(col["FL"], col["FR"]), "the two diagonals must alternate"
    swing_frac = 1 - c[rec.feet.t_s > 3.0].mean()
    assert abs(swing_frac - 0.4) < 0.02, f"trot swing fraction {swing_frac:.3f}, duty 0.6"


def test_crawl_has_one_foot_in_swing_at_a_time(sim):
    rec = sim("stairs_crawl", duration=DUR, noise=False)
    n_swing = (~rec.feet.gt_contact).sum(axis=1)
    assert n_swing.max() == 1, f"{n_swing.max()} feet in swing at once in the crawl"
    n_steps = sum(len(runs(~rec.feet.gt_contact[:, k])) for k in range(4))
    assert n_steps >= 20, f"only {n_steps} steps in {DUR} s of crawl"


def test_meta_describes_the_recording(sim):
    rec = sim("flat_trot", duration=DUR, noise=True)
    m = rec.meta
    assert m.robot == "aliengo" and m.legs == {
        leg: f"{leg}_foot" for leg in ("FL", "FR", "RL", "RR")
    }
    T = np.asarray(m.T_b_imu)
    # 180 deg about y, no translation
    assert np.allclose(T[:3, :3], np.diag([-1.0, 1.0, -1.0]), atol=1e-12), f"T_b_imu {T}"
    assert np.allclose(T[:3, 3], 0.0)
    Tc = np.asarray(m.T_b_c)
    assert Tc[0, 3] > 0.2, "camera at the front of the trunk"
    assert np.allclose(Tc[:3, :3] @ [0, 0, 1], [np.cos(0.1745), 0, -np.sin(0.1745)], atol=1e-3), (
        "camera optical axis looks forward and slightly down"
    )
    assert m.extra["simulation"]["imu_noise"] == {
        "acc_noise_density": 1.7e-3,
        "gyro_noise_density": 2.4e-4,
        "acc_bias_rw": 3e-4,
        "gyro_bias_rw": 2e-5,
    }
    info = m.extra["simulation"]
    assert info["scenario"] == "flat_trot" and info["seed"] == 0 and info["noise"] is True
    ideal = sim("flat_trot", duration=DUR, noise=False)
    assert all(v == 0.0 for v in ideal.meta.extra["simulation"]["imu_noise"].values()), (
        "noise off: zero densities"
    )


def test_slippery_regions_are_recorded(sim):
    rec = sim("rocks_slippery_trot", duration=DUR, noise=False)
    info = rec.meta.extra["simulation"]
    assert info["slippery_regions"] == [[4.3, 34.3]], info["slippery_regions"]
    assert info["rough_regions"] == [[1.3, 4.3]]


def test_noise_off_has_the_same_motion_and_exact_truth(sim):
    on = sim("flat_trot", duration=DUR, noise=True)
    off = sim("flat_trot", duration=DUR, noise=False)
    assert np.array_equal(on.groundtruth.velocity, off.groundtruth.velocity), "same motion"
    assert np.array_equal(on.feet.gt_contact, off.feet.gt_contact)
    dp = np.abs(on.groundtruth.position - off.groundtruth.position)
    assert 0.5e-3 < dp.std() < 1.5e-3, f"ground-truth position noise std {dp.std():.3g}, 1 mm set"
    from muse_graph.geometry import quat_to_rot

    da = rotation_angle(
        np.swapaxes(quat_to_rot(on.groundtruth.quat), 1, 2) @ quat_to_rot(off.groundtruth.quat)
    )
    rms = np.degrees(np.sqrt(np.mean(da**2)))
    # three axes of 0.1 deg each: rms angle 0.1·√3 deg
    assert abs(rms / (0.1 * np.sqrt(3)) - 1) < 0.1, f"ground-truth attitude noise rms {rms:.4f} deg"
    dq = on.joints.q - off.joints.q
    assert abs(dq.std() / 1e-3 - 1) < 0.05, f"encoder noise std {dq.std():.3g} rad, 1e-3 set"
    ddq = on.joints.dq - off.joints.dq
    assert abs(ddq.std() / 0.05 - 1) < 0.05, f"encoder rate noise std {ddq.std():.3g}, 0.05 set"
    df = on.feet.force - off.feet.force
    assert abs(df.std() / 5.0 - 1) < 0.05, f"force noise std {df.std():.3g} N, 5 N set"


def test_same_seed_same_recording_other_seed_other_noise():
    # realism off (issue 16): equal lengths, so the arrays compare element by element
    a = simulate("flat_trot", duration=3.0, seed=3, realism="off")
    b = simulate("flat_trot", duration=3.0, seed=3, realism="off")
    c = simulate("flat_trot", duration=3.0, seed=4, realism="off")
    assert np.array_equal(a.imu.acc, b.imu.acc) and np.array_equal(
        a.camera.position, b.camera.position
    )
    assert not np.allclose(a.imu.acc, c.imu.acc), "another seed must draw other noise"


def _streams(rec) -> list[np.ndarray]:
    """Every measured and true array of a recording, for a bit-for-bit comparison."""
    gt = rec.groundtruth
    sensors = [rec.imu.acc, rec.imu.gyro, rec.joints.q, rec.joints.dq, rec.feet.force]
    return [*sensors, rec.camera.position, rec.camera.quat, gt.position, gt.quat]


SEED_FREE = [("static", 4.0), ("flat_trot", 8.0), ("stairs_crawl", 12.0)]


@pytest.mark.parametrize(("scenario", "duration"), SEED_FREE)
def test_noise_and_realism_off_a_seed_free_scenario_is_one_recording(sim, scenario, duration):
    """With noise and realism off the seed draws only the rock field, the slips and long_trot's
    turns: static, flat and stairs are the same recording for every seed, so the noise-off
    acceptance tests (tests/frontend/test_acceptance.py, tests/backend/test_simulated.py,
    tests/peers/test_sim_peers.py) run them on seed 0 alone (issue 15's three dev seeds apply
    where the seed changes the recording)."""
    a = sim(scenario, duration=duration, seed=0, noise=False)
    b = sim(scenario, duration=duration, seed=1, noise=False)
    same = [np.array_equal(x, y) for x, y in zip(_streams(a), _streams(b), strict=True)]
    assert all(same), f"{scenario}: seeds 0 and 1 differ in streams {same} with noise off"


def test_noise_off_rocks_still_depend_on_the_seed(sim):
    # the other side of the test above: the rock field is the seed's (from ~6 s)
    a = sim("rocks_slippery_trot", duration=10.0, seed=0, noise=False)
    b = sim("rocks_slippery_trot", duration=10.0, seed=1, noise=False)
    d = np.abs(a.groundtruth.position - b.groundtruth.position).max()
    assert d > 1e-3, f"rocks seeds 0 and 1 differ by {d:.2e} m only: the seed drew no terrain"


def test_options_override_rates_and_reject_unknown_names():
    # realism off (issue 16): the perfect clock, so the sample count is the rate's
    rec = simulate(
        "static", duration=2.0, imu_rate=500.0, camera=False, start_time_ns=10**9, realism="off"
    )
    assert len(rec.imu) == 1000 and rec.camera is None and rec.imu.t_ns[0] == 10**9
    with pytest.raises(ConfigError, match="unknown simulate option 'imu_rte'"):
        simulate("static", duration=1.0, imu_rte=500.0)
    with pytest.raises(ConfigError, match="imu_rate"):
        simulate("static", duration=1.0, imu_rate=-1.0)
    with pytest.raises(ConfigError, match=r"unknown scenario 'stairs'.*stairs_crawl"):
        simulate("stairs", duration=1.0)


def test_scenario_defaults_have_the_issue_lengths():
    lengths = {name: scenario_config(name).duration for name in SCENARIOS}
    assert lengths == {
        "static": 300.0,
        "flat_trot": 30.0,
        "stairs_crawl": 60.0,
        "rocks_slippery_trot": 60.0,
        "long_trot": 600.0,
    }
    assert all(scenario_config(n).gait.stand_time == 2.0 for n in SCENARIOS)
