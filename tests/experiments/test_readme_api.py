"""Issue 20 item 10: the README's Python API example runs as printed, and what it says about the
output frame (origin at the start, yaw 0) and the TUM time base (absolute stamps) holds."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from muse_graph.metrics import Trajectory

ROOT = Path(__file__).resolve().parents[2]


def _api_block() -> str:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("### Python API") :]
    m = re.search(r"```python\n(.*?)```", section, re.S)
    assert m, "the README's Python API section holds a python block"
    return m.group(1)


def test_readme_api_example_runs_and_its_claims_hold(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.chdir(tmp_path)
    ns: dict[str, object] = {}
    exec(compile(_api_block(), "README.md", "exec"), ns)  # the example as a user pastes it
    res, rec, filt = ns["res"], ns["rec"], ns["filt"]
    assert isinstance(filt, Trajectory)
    np.testing.assert_allclose(filt.positions[0], 0.0, atol=1e-9, err_msg="origin at the start")
    w, x, y, z = filt.quats[0]
    yaw = math.atan2(2 * (w * z + x * y), 1 - 2 * (y * y + z * z))
    assert abs(yaw) < 1e-6, f"yaw 0 at the start, got {yaw} rad"
    t0 = rec.imu.t_ns[0]  # type: ignore[attr-defined]
    # Absolute stamps: the IMU clock starts at start_time_ns plus its realism clock offset
    # (issue 16: a few ms at nominal).
    assert abs(int(t0) - 1_700_000_000 * 10**9) < 5 * 10**7, f"absolute start stamp, got {t0}"
    tum = Trajectory.from_tum(tmp_path / "results" / "api_demo" / "trajectories" / "filter.tum")
    assert abs(int(tum.t_ns[0]) - int(t0)) < 10**7, "TUM stamps are the recording's own stamps"
    ate = res.metrics["estimators"]["isam2"]["ate_trans_rmse_m"]  # type: ignore[attr-defined]
    assert 0 < ate < 0.2, f"isam2 ATE on an 8 s trot: {ate} m"
