"""``muse-graph inspect`` and ``convert`` through the real CLI (CliRunner and the script)."""

from __future__ import annotations

import subprocess
import sys
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from iohelpers import assert_same_recording
from typer.testing import CliRunner

from muse_graph.cli import app
from muse_graph.io import load_recording, save_recording
from muse_graph.io.summary import timing
from muse_graph.recording import Recording

EXE = Path(sys.executable).with_name("muse-graph")
runner = CliRunner()


def _cli(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(EXE), *args], capture_output=True, text=True, timeout=120)


@pytest.fixture(scope="module")
def nocam_bag(tmp_path_factory: pytest.TempPathFactory, make_rec: Callable[..., Recording]) -> Path:
    out = tmp_path_factory.mktemp("cli") / "nocam.bag"
    save_recording(make_rec(camera=False), out, "ros1")
    return out


def _row(output: str, stream: str) -> str:
    rows = [
        line
        for line in output.splitlines()
        if line.startswith("│") and line.strip("│ ").startswith(stream + " ")
    ]
    assert len(rows) == 1, f"one table row for {stream} in:\n{output}"
    return rows[0]


def test_inspect_reports_camera_absent(nocam_bag: Path) -> None:
    res = runner.invoke(app, ["inspect", str(nocam_bag)])
    assert res.exit_code == 0, res.output
    row = _row(res.output, "camera")
    assert "absent" in row and "/camera/odom" in row, f"camera row: {row}"
    imu = _row(res.output, "imu")
    assert "/imu" in imu and " 300 " in imu, f"imu row gives topic and count: {imu}"
    assert "/feet/{FL,FR,RL,RR}/wrench" in _row(res.output, "feet"), "feet topics named"


def test_explicit_missing_camera_exits_2_listing_topics(nocam_bag: Path) -> None:
    res = _cli("inspect", str(nocam_bag), "--topic", "camera=/t265/odom")
    assert res.returncode == 2, f"exit {res.returncode}: {res.stderr}"
    assert "Traceback" not in res.stderr, "no traceback"
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), f"one error line: {res.stderr}"
    for t in ("/t265/odom", "/imu", "/joint_states", "/groundtruth/pose", "/muse_graph/meta"):
        assert t in lines[0], f"{t} in the message: {lines[0]}"


def test_unknown_topic_stream_names_allowed_ones(nocam_bag: Path) -> None:
    res = _cli("inspect", str(nocam_bag), "--topic", "cam=/x")
    assert res.returncode == 2 and "allowed: imu, joint_states" in res.stderr, res.stderr


def test_inspect_numbers_on_the_demo_data() -> None:
    folder = Path(__file__).resolve().parents[2] / "data" / "standing_still"
    res = _cli("inspect", str(folder))
    assert res.returncode == 0, res.stderr
    imu = _row(res.stdout, "imu")
    # 1250 samples at exactly 4 ms: 250.00 Hz over 4.996 s, largest step 4 ms, no gaps.
    for cell in ("imu.csv", "1250", "250.00", "4.996", "0.0040"):
        assert cell in imu, f"{cell} in imu row: {imu}"
    assert imu.split("│")[8].strip() == "0", f"no gaps: {imu}"
    assert imu.split("│")[5].strip() == "0.000", f"exact 4 ms steps have no jitter: {imu}"
    assert "200.00" in _row(res.stdout, "camera"), "camera at 200 Hz"


def test_timing_counts_gaps_by_construction() -> None:
    t = np.arange(101, dtype=np.int64) * 4_000_000
    t[60:] += 16_000_000  # one step of 20 ms instead of 4 ms
    t[90:] += 4_000_000  # one step of 8 ms: exactly 2x the median, not counted (strictly >)
    rate, duration, gap, n_gaps = timing(t)
    assert duration == pytest.approx(0.42, abs=1e-12), duration
    assert rate == pytest.approx(100 / 0.42, rel=1e-12), rate
    assert gap == pytest.approx(0.020, abs=1e-12) and n_gaps == 1, (gap, n_gaps)


def test_convert_round_trip_and_refusal(tmp_path: Path, make_rec: Callable[..., Recording]) -> None:
    rec = make_rec()
    src = tmp_path / "src"
    save_recording(rec, src, "csv")
    bag = tmp_path / "out.bag"
    res = runner.invoke(app, ["convert", str(src), str(bag)])  # format guessed from .bag
    assert res.exit_code == 0, res.output
    ros2 = tmp_path / "out_ros2"
    res = runner.invoke(app, ["convert", str(bag), str(ros2), "--format", "ros2", "--storage",
                              "sqlite3"])  # fmt: skip
    assert res.exit_code == 0, res.output
    assert (ros2 / "out_ros2.db3").is_file(), "sqlite3 storage chosen"
    assert_same_recording(rec, load_recording(ros2))

    before = bag.read_bytes()
    res2 = _cli("convert", str(src), str(bag))
    assert res2.returncode == 2 and "already exists" in res2.stderr, res2.stderr
    assert bag.read_bytes() == before, "existing output untouched"
    res3 = _cli("convert", str(src), str(tmp_path / "noformat"))
    assert res3.returncode == 2 and "pass --format ros1|ros2|csv" in res3.stderr, res3.stderr


def test_failed_convert_leaves_nothing(tmp_path: Path, make_rec: Callable[..., Recording]) -> None:
    src = tmp_path / "src"
    save_recording(make_rec(camera=False), src, "csv")
    imu = src / "imu.csv"
    lines = imu.read_text().splitlines()
    lines[1] = "-" + lines[1]  # a negative stamp: fine in CSV, impossible in a ROS 1 bag
    imu.write_text("\n".join(lines) + "\n")
    res = _cli("convert", str(src), str(tmp_path / "x.bag"))
    assert res.returncode == 2 and "ROS 1 time" in res.stderr, res.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["src"], "no output, no temp folder"
