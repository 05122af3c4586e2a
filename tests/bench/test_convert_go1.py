"""benchmarks/convert_go1.py on a hand-made file with SEROW's header (never the GPL log)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from benchmarks import convert_go1
from muse_graph.io import load_recording

LOG_LEGS = ("FR", "FL", "RR", "RL")
HEADER = (
    ["Time(s)", *(f"{leg}_Force" for leg in LOG_LEGS)]
    + [f"Base{a}{x}" for a in "AW" for x in "xyz"]
    + [f"JointPos{leg}_{s}" for leg in LOG_LEGS for s in ("hip", "thigh", "calf")]
)


def _write_log(path: Path, times: list[str]) -> dict[str, np.ndarray]:
    """A small go1.csv: every column gets distinct values so a mix-up shows."""
    n = len(times)
    cols = {h: np.arange(n) + 100.0 * k for k, h in enumerate(HEADER[1:], start=1)}
    lines = [",".join(HEADER)]
    for i, t in enumerate(times):
        lines.append(",".join([t, *(repr(float(cols[h][i])) for h in HEADER[1:])]))
    path.write_text("\n".join(lines) + "\n")
    return cols


def test_columns_map_to_our_contract(tmp_path: Path) -> None:
    src = tmp_path / "go1.csv"
    times = ["42.5811", "42.5836", "42.5861", "42.5886"]
    cols = _write_log(src, times)
    out = tmp_path / "go1_csv"
    assert convert_go1.main([str(out), "--src", str(src)]) == 0
    rec = load_recording(out)
    # 0.1-ms stamps become exact ns: 42.5811 s = 42 581 100 000 ns.
    assert rec.imu.t_ns.tolist() == [42_581_100_000, 42_583_600_000, 42_586_100_000, 42_588_600_000]
    assert rec.meta.robot == "go1" and tuple(rec.meta.legs) == ("FL", "FR", "RL", "RR")
    assert rec.meta.legs["RL"] == "RL_foot"
    assert rec.feet is not None and rec.feet.normal_force is not None and rec.feet.force is None
    for k, leg in enumerate(rec.feet.legs):  # raw counts, per leg, reordered by name
        assert np.array_equal(rec.feet.normal_force[:, k], cols[f"{leg}_Force"]), leg
    assert np.array_equal(rec.imu.acc[:, 2], cols["BaseAz"]) and np.array_equal(
        rec.imu.gyro[:, 0], cols["BaseWx"]
    )
    assert rec.joints.dq is None and rec.joints.tau is None, "the log has no dq, no torque"
    j = rec.joints.names.index("RR_calf_joint")
    assert np.array_equal(rec.joints.q[:, j], cols["JointPosRR_calf"])
    assert np.array_equal(np.asarray(rec.meta.T_b_imu), np.eye(4)), "IMU in the base frame"
    assert rec.groundtruth is None and rec.camera is None


def test_refuses_to_write_into_the_repository(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    src = tmp_path / "go1.csv"
    _write_log(src, ["1.0", "1.0025"])
    target = convert_go1.ROOT / "data" / "go1_must_not_exist"
    assert convert_go1.main([str(target), "--src", str(src)]) == 2
    assert not target.exists(), "nothing written into the repository"
    assert "inside the repository" in capsys.readouterr().err


def test_skips_cleanly_without_the_log(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "out"
    assert convert_go1.main([str(out), "--src", str(tmp_path / "absent.csv")]) == 0
    assert not out.exists()
    assert capsys.readouterr().out.startswith("skipped:")


def test_default_source_is_none_without_shared(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setenv("MUSE_GRAPH_SHARED", str(tmp_path))
    assert convert_go1.default_source() is None
    log = tmp_path / "real" / "serow_go1" / "go1.csv"
    log.parent.mkdir(parents=True)
    _write_log(log, ["1.0", "1.0025"])
    assert convert_go1.default_source() == log
