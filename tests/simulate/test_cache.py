"""The built-in recording cache: a cached recording is the simulated one, bit for bit."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from muse_graph.simulate import simulate
from muse_graph.simulate.cache import cache_path, cache_root, cached_simulate


def test_cache_root_follows_environment(monkeypatch: pytest.MonkeyPatch, tmp_path: Path) -> None:
    monkeypatch.setenv("MUSE_GRAPH_CACHE", str(tmp_path / "c"))
    assert cache_root() == tmp_path / "c", "MUSE_GRAPH_CACHE must win"
    monkeypatch.delenv("MUSE_GRAPH_CACHE")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "x"))
    assert cache_root() == tmp_path / "x" / "muse-graph", "XDG_CACHE_HOME is the fallback"


def test_cached_recording_equals_fresh_simulation(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("MUSE_GRAPH_CACHE", str(tmp_path))
    args = {"duration": 3.0, "seed": 4, "noise": True}
    path = cache_path("flat_trot", options={}, **args)  # type: ignore[arg-type]
    assert not path.exists(), "the cache starts empty"
    first = cached_simulate("flat_trot", **args)  # type: ignore[arg-type]
    assert (path / "imu.csv").is_file(), "the first call must store a CSV folder"
    mtime = os.path.getmtime(path / "imu.csv")
    again = cached_simulate("flat_trot", **args)  # type: ignore[arg-type]
    assert os.path.getmtime(path / "imu.csv") == mtime, "the second call must reuse the entry"
    fresh = simulate("flat_trot", **args)  # type: ignore[arg-type]
    assert np.array_equal(first.meta.T_b_c, again.meta.T_b_c), (
        "first and later runs must see the same extrinsics, bit for bit"
    )
    for rec in (first, again):
        assert np.array_equal(rec.imu.acc, fresh.imu.acc), "cached IMU differs from simulation"
        assert rec.groundtruth is not None and fresh.groundtruth is not None
        assert np.array_equal(rec.groundtruth.position, fresh.groundtruth.position), (
            "cached ground truth differs from simulation"
        )
        assert rec.feet is not None and fresh.feet is not None and rec.feet.gt_slip is not None
        assert np.array_equal(rec.feet.gt_slip, fresh.feet.gt_slip), "slip labels differ"
        assert (
            rec.meta.extra["simulation"]["imu_noise"] == fresh.meta.extra["simulation"]["imu_noise"]
        ), "noise specs lost"


def test_cache_key_separates_arguments_and_replaces_bad_entries(
    monkeypatch: pytest.MonkeyPatch, tmp_path: Path
) -> None:
    monkeypatch.setenv("MUSE_GRAPH_CACHE", str(tmp_path))
    a = cache_path("flat_trot", duration=3.0, seed=0, noise=True, options={})
    b = cache_path("flat_trot", duration=3.0, seed=1, noise=True, options={})
    c = cache_path("flat_trot", duration=3.0, seed=0, noise=True, options={"camera": False})
    assert len({a, b, c}) == 3, "seed and options must give distinct cache entries"
    a.mkdir(parents=True)
    (a / "imu.csv").write_text("garbage\n")
    rec = cached_simulate("flat_trot", duration=3.0, seed=0, noise=True)
    assert len(rec.imu) > 100, "an unreadable entry must be replaced by a fresh simulation"
    assert (a / "joints.csv").is_file(), "the replaced entry is a complete CSV folder"
