"""Results folder: atomic creation, refusal of an existing folder, metrics.json/csv layout."""

from __future__ import annotations

import csv
import datetime as dt
import json
from pathlib import Path

import pytest

from muse_graph.errors import ConfigError
from muse_graph.run.results import (
    ESTIMATOR_METRIC_KEYS,
    TOP_LEVEL_KEYS,
    atomic_run_dir,
    default_out_dir,
    metrics_document,
    read_metrics,
    write_metrics,
)

# docs/interfaces.md §5 lists these names; they are typed here independently of the code's constant.
DOCUMENTED_KEYS = {
    "ate_trans_rmse_m", "ate_rot_rmse_deg", "ate_posyaw_trans_rmse_m", "ate_z_rmse_m",
    "rpe_trans_rmse_m", "rpe_rot_rmse_deg", "rpe1s_trans_rmse_m", "drift_pct", "vel_rmse_mps",
    "nees_mean", "runtime_s", "realtime_factor", "compile_s",
}  # fmt: skip


def test_metric_keys_are_design_keys() -> None:
    assert set(ESTIMATOR_METRIC_KEYS) == DOCUMENTED_KEYS, "keys as in docs/interfaces.md §5"
    assert set(TOP_LEVEL_KEYS) == {
        "sequence",
        "duration_s",
        "settings",
        "warnings",
        "estimators",
        "failures",
    }, "docs/interfaces.md keys plus failures (issue 19: partial runs)"


def test_default_out_dir_names_config_and_time() -> None:
    p = default_out_dir(Path("configs/stairs.yaml"), dt.datetime(2026, 3, 4, 5, 6, 7))
    assert p == Path("results/stairs_20260304-050607"), f"docs/interfaces.md §4 layout, got {p}"


def test_success_renames_the_temporary_folder(tmp_path: Path) -> None:
    out = tmp_path / "deep" / "run"
    with atomic_run_dir(out) as tmp:
        assert tmp != out and tmp.parent == out.parent, "work happens in a sibling folder"
        (tmp / "a.txt").write_text("x")
        assert not out.exists(), "the run folder appears only at the end"
    assert (out / "a.txt").read_text() == "x", "contents moved into place"
    assert sorted(p.name for p in out.parent.iterdir()) == ["run"], "no temporary leftovers"


@pytest.mark.parametrize("exc", [RuntimeError("boom"), KeyboardInterrupt()])
def test_failure_leaves_nothing(tmp_path: Path, exc: BaseException) -> None:
    out = tmp_path / "new_parent" / "run"
    with pytest.raises(type(exc)), atomic_run_dir(out) as tmp:
        (tmp / "half.json").write_text("{")
        raise exc
    assert not (tmp_path / "new_parent").exists(), "created parents are removed again"
    assert list(tmp_path.iterdir()) == [], "nothing at all is left behind"


def test_existing_folder_needs_force_and_survives_a_failed_forced_run(tmp_path: Path) -> None:
    out = tmp_path / "run"
    out.mkdir()
    (out / "old.txt").write_text("old")
    with pytest.raises(ConfigError, match="exists; pass --force"), atomic_run_dir(out):
        pass
    with pytest.raises(RuntimeError), atomic_run_dir(out, force=True) as tmp:
        (tmp / "new.txt").write_text("new")
        raise RuntimeError
    assert (out / "old.txt").exists(), "a failed forced run keeps the previous results"
    with atomic_run_dir(out, force=True) as tmp:
        (tmp / "new.txt").write_text("new")
    assert sorted(p.name for p in out.iterdir()) == ["new.txt"], "forced run replaces the folder"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"], "no old/tmp leftovers"


def test_metrics_document_fills_every_key_and_nulls_non_finite(tmp_path: Path) -> None:
    doc = metrics_document(
        "seq",
        12.5,
        {"alignment": "se3"},
        ["w1"],
        {"filter": {"ate_trans_rmse_m": 0.25, "nees_mean": float("nan"), "runtime_s": 0.5}},
    )
    assert list(doc) == ["sequence", "duration_s", "settings", "warnings", "estimators", "failures"]
    f = doc["estimators"]["filter"]
    assert set(f) == DOCUMENTED_KEYS, "every documented key, no other"
    assert f["ate_trans_rmse_m"] == 0.25 and f["nees_mean"] is None and f["drift_pct"] is None
    with pytest.raises(ValueError, match="undocumented"):
        metrics_document("s", 1.0, {}, [], {"filter": {"ate_rmse": 1.0}})
    write_metrics(tmp_path, doc)
    back = json.loads((tmp_path / "metrics.json").read_text())
    assert back == doc, "metrics.json round-trips (NaN written as null, valid JSON)"
    assert read_metrics(tmp_path) == doc
    rows = list(csv.DictReader((tmp_path / "metrics.csv").open()))
    assert len(rows) == 1 and rows[0]["estimator"] == "filter", "one CSV row per estimator"
    assert float(rows[0]["ate_trans_rmse_m"]) == 0.25 and rows[0]["nees_mean"] == "", rows[0]
    with pytest.raises(ConfigError, match="not a run folder"):
        read_metrics(tmp_path / "nothing")
