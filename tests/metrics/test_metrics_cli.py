"""``muse-graph eval`` against evo's command-line tools and Python API."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from evo.tools import file_interface
from metrics_helpers import (
    evo_ape,
    evo_associated_aligned,
    evo_rpe,
    noisy_copy,
    smooth_trajectory,
)
from typer.testing import CliRunner

from muse_graph.cli import app
from muse_graph.metrics import STAT_NAMES, MetricsError, Trajectory, statistics

BIN = Path(sys.executable).parent
KEYS = ["ate_trans_m", "ate_rot_deg", "rpe_trans_m", "rpe_rot_deg"]
Pair = tuple[Path, Path, Trajectory, Trajectory]


@pytest.fixture(scope="module")
def tum_pair(tmp_path_factory: pytest.TempPathFactory) -> Pair:
    d = tmp_path_factory.mktemp("eval")
    ref = smooth_trajectory(1200, t0=1_700_000_000.0)  # Unix-epoch stamps, 6 m of path
    est = noisy_copy(ref, np.random.default_rng(9))
    ref.to_tum(d / "ref.tum")
    est.to_tum(d / "est.tum")
    return d / "ref.tum", d / "est.tum", ref, est


def _eval_json(ref: Path, est: Path, *args: str) -> dict[str, dict[str, float]]:
    out = CliRunner().invoke(app, ["eval", str(ref), str(est), "--json", *args])
    assert out.exit_code == 0, f"eval failed: {out.output}"
    return json.loads(out.stdout)


@pytest.mark.parametrize("align", ["none", "se3", "sim3"])
def test_eval_json_matches_evo_api(tum_pair: Pair, align: str) -> None:
    ref_p, est_p, _, _ = tum_pair
    res = _eval_json(ref_p, est_p, "--align", align, "--delta", "10", "--delta-unit", "f")
    assert list(res) == KEYS, f"JSON keys {list(res)}"
    assert all(list(v) == list(STAT_NAMES) for v in res.values()), "each holds the six stats"
    # evo on the same files (its float-second stamps associate identically here).
    ref_e = Trajectory.from_tum(ref_p)
    est_e = Trajectory.from_tum(est_p)
    r, e = evo_associated_aligned(ref_e, est_e, align)
    trans, rot = evo_ape(r, e)
    rtrans, rrot, _ = evo_rpe(r, e, 10, "f", False)
    for key, arr in zip(KEYS, (trans, rot, rtrans, rrot), strict=True):
        want = statistics(arr)
        for s in STAT_NAMES:
            assert abs(res[key][s] - want[s]) < 1e-9, f"{align}: {key}.{s} {res[key][s]} vs evo"


def _evo_cli(tool: str, *args: str, out: Path) -> dict[str, float]:
    cmd = [str(BIN / tool), "tum", *args, "--save_results", str(out), "--no_warnings"]
    proc = subprocess.run(cmd, capture_output=True, text=True, check=True)
    stats = file_interface.load_res_file(str(out)).stats
    printed = float(next(ln.split()[1] for ln in proc.stdout.splitlines() if "rmse" in ln))
    assert abs(printed - stats["rmse"]) < 1e-6, "evo's printed rmse matches its saved one"
    return stats


def test_eval_matches_evo_cli(tum_pair: Pair, tmp_path: Path) -> None:
    ref_p, est_p, _, _ = tum_pair
    ours = _eval_json(ref_p, est_p)  # defaults: se3, delta 1 m, max_diff 10 ms
    files = (str(ref_p), str(est_p))
    ape_t = _evo_cli("evo_ape", *files, "-a", out=tmp_path / "a.zip")
    ape_r = _evo_cli("evo_ape", *files, "-a", "-r", "angle_deg", out=tmp_path / "b.zip")
    rpe_t = _evo_cli(
        "evo_rpe", *files, "-a", "--delta", "1", "--delta_unit", "m", out=tmp_path / "c.zip"
    )
    for key, st in (("ate_trans_m", ape_t), ("ate_rot_deg", ape_r), ("rpe_trans_m", rpe_t)):
        for s in STAT_NAMES:
            assert abs(ours[key][s] - st[s]) < 1e-9, f"{key}.{s}: ours {ours[key][s]}, evo {st[s]}"


def test_eval_table_and_seconds_delta(tum_pair: Pair) -> None:
    ref_p, est_p, _, _ = tum_pair
    out = CliRunner().invoke(app, ["eval", str(ref_p), str(est_p), "--delta-unit", "s"])
    assert out.exit_code == 0, out.output
    lines = out.stdout.splitlines()
    assert lines[1].split() == ["metric", *STAT_NAMES], f"table header: {lines[1]!r}"
    assert [ln.split()[0] for ln in lines[2:]] == KEYS, "one row per metric"


def test_eval_bad_input_is_one_line_exit_2(tmp_path: Path) -> None:
    good = tmp_path / "g.tum"
    good.write_text("0.0 0 0 0 0 0 0 1\n0.1 1 0 0 0 0 0 1\n0.2 2 1 0 0 0 0 1\n")
    bad = tmp_path / "b.tum"
    bad.write_text("0.0 0 0 0 0 0 1\n")
    proc = subprocess.run(
        [str(BIN / "muse-graph"), "eval", str(good), str(bad)], capture_output=True, text=True
    )
    assert proc.returncode == 2, f"exit {proc.returncode}: {proc.stderr}"
    assert len(proc.stderr.strip().splitlines()) == 1, f"one line, got {proc.stderr!r}"
    assert proc.stderr.startswith("error: ") and "b.tum:1" in proc.stderr, proc.stderr
    out = CliRunner().invoke(app, ["eval", str(good), str(good), "--align", "sim4"])
    assert isinstance(out.exception, MetricsError), "a bad --align is a MetricsError (exit 2)"
    assert "none|se3|sim3|posyaw|origin" in str(out.exception), str(out.exception)
