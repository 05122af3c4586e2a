"""`muse-graph run` runs the GTSAM legged peers like our estimators (names, peers: settings)."""

from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

from muse_graph.config import PEER_KINDS
from muse_graph.metrics import Trajectory

ROOT = Path(__file__).resolve().parents[2]
PEERS = list(PEER_KINDS)


def _run(args: list[str], cwd: Path) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    exe = ROOT / ".venv" / "bin" / "muse-graph"
    return subprocess.run(
        [str(exe), *args], capture_output=True, text=True, timeout=600, cwd=cwd, env=env
    )


@pytest.fixture(scope="module")
def peer_run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    tmp = tmp_path_factory.mktemp("peers")
    (tmp / "peers.yaml").write_text(
        "dataset: {simulate: {scenario: flat_trot, duration: 4.0}}\n"
        f"estimators: [filter, {', '.join(PEERS)}]\n"
        "outputs: {figures: false, progress: false}\n"
    )
    res = _run(["run", "peers.yaml", "--out", "r", "--set", "peers.lag_s=0.5"], tmp)
    assert res.returncode == 0, f"muse-graph run failed: {res.stderr[-2000:]}"
    return tmp / "r"


def test_run_scores_every_peer(peer_run: Path) -> None:
    doc = json.loads((peer_run / "metrics.json").read_text())
    assert list(doc["estimators"]) == ["filter", *PEERS], "peers listed after ours, in order"
    for name in PEERS:
        m = doc["estimators"][name]
        # A 4-s trot on flat ground on the filter's contacts: the legged EKF/IEKF and smoothers
        # stay within 2 cm (measured 4-5 mm; 20-s stairs: 2.4-7.9 mm, BENCHMARKS.md).
        assert m["ate_trans_rmse_m"] is not None and m["ate_trans_rmse_m"] < 0.02, (
            f"{name}: ATE {m['ate_trans_rmse_m']} m on a 4-s flat trot"
        )
        assert m["runtime_s"] > 0, f"{name}: runtime missing"


def test_peer_trajectories_and_settings_are_written(peer_run: Path) -> None:
    for name in PEERS:
        traj = Trajectory.from_tum(peer_run / "trajectories" / f"{name}.tum")
        assert len(traj) > 100 and np.isfinite(traj.positions).all(), f"{name}: TUM file"
    cfg = (peer_run / "config.yaml").read_text()
    assert "lag_s: 0.5" in cfg, "the --set peers.lag_s override is recorded in config.yaml"


def test_an_unknown_peer_name_is_a_one_line_error(tmp_path: Path) -> None:
    (tmp_path / "c.yaml").write_text("estimators: [gtsam_ukf]\n")
    res = _run(["run", "c.yaml", "--out", "r"], tmp_path)
    assert res.returncode == 2, f"exit code {res.returncode}"
    assert "gtsam_ukf" in res.stderr and "gtsam_ekf" in res.stderr, res.stderr
    assert "Traceback" not in res.stderr, "no traceback for a bad estimator name"
