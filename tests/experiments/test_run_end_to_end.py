"""`run` end to end on a short simulated trot: folder layout, metrics.json keys, evo agreement,
figures and what they drew, a run without ground truth, and an interrupted run."""

from __future__ import annotations

import json
import re
import subprocess
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from matplotlib.collections import PolyCollection

from muse_graph.config import config_from_dict, load_config
from muse_graph.metrics import Trajectory
from muse_graph.plots import label_of, paper_style
from muse_graph.run.experiment import NO_GT_WARNING, RunResult, run_experiment
from muse_graph.run.figures import build_run_figures

ROOT = Path(__file__).resolve().parents[2]
BIN = ROOT / ".venv" / "bin"
ALL = ["camera", "filter", "isam2", "isam2_online", "batch", "fixed_lag"]
DOCUMENTED_KEYS = {
    "ate_trans_rmse_m", "ate_rot_rmse_deg", "ate_posyaw_trans_rmse_m", "ate_z_rmse_m",
    "rpe_trans_rmse_m", "rpe_rot_rmse_deg", "rpe1s_trans_rmse_m", "drift_pct", "vel_rmse_mps",
    "nees_mean", "runtime_s", "realtime_factor", "compile_s",
}  # fmt: skip


def _cfg(**extra: Any) -> Any:
    # A dataset key only: the run gets the fixture's recording itself.
    data = {
        "dataset": {"simulate": {"scenario": "flat_trot", "duration": 10.0, "realism": "off"}},
        "estimators": ALL,
        "outputs": {"dpi": 80},
    }
    data.update(extra)
    return config_from_dict(data)


@pytest.fixture(scope="module")
def run(sim: Callable[..., Any], tmp_path_factory: pytest.TempPathFactory) -> RunResult:
    # realism nominal (the default). Before backend.fixed_lag_relinearize_threshold_pose the
    # fixed-lag smoother's attitude RMSE was 6.0 deg here (raw tilt 3.8 deg), which pinned this
    # run to realism "model": BENCHMARKS.md issue 19 (timing19)
    rec = sim("flat_trot", duration=10.0)
    out = tmp_path_factory.mktemp("e2e") / "run"
    return run_experiment(_cfg(), out=out, recording=rec, quiet=True)


def test_folder_layout(run: RunResult) -> None:
    out = run.out_dir
    names = {p.name for p in out.iterdir()}
    assert names == {"config.yaml", "trajectories", "metrics.json", "metrics.csv", "figures"}
    tums = sorted(p.stem for p in (out / "trajectories").glob("*.tum"))
    assert tums == sorted(["groundtruth", *ALL]), f"one TUM per estimator plus ground truth: {tums}"
    figs = sorted(p.name for p in (out / "figures").iterdir())
    stems = ["contacts", "error_time", "fig2_xyz", "metric_bars", "topdown"]
    assert figs == sorted(f"{s}.{e}" for s in stems for e in ("pdf", "png")), figs
    assert not list(out.parent.glob(".run.tmp-*")), "temporary folder renamed away"


def test_metrics_json_has_exactly_the_documented_keys(run: RunResult) -> None:
    doc = json.loads((run.out_dir / "metrics.json").read_text())
    assert set(doc) == {"sequence", "duration_s", "settings", "warnings", "estimators", "failures"}
    assert doc["failures"] == {}, "a complete run records no failed estimator"
    assert doc["duration_s"] == pytest.approx(10.0, abs=0.01), "IMU span of the 10 s recording"
    assert list(doc["estimators"]) == ALL, "configured estimators in docs/interfaces.md §4.1 order"
    for name, m in doc["estimators"].items():
        assert set(m) == DOCUMENTED_KEYS, f"{name}: keys {sorted(set(m) ^ DOCUMENTED_KEYS)} differ"
        assert m["realtime_factor"] == pytest.approx(doc["duration_s"] / m["runtime_s"])
    st = doc["settings"]
    assert (st["alignment"], st["max_diff_s"], st["rpe_delta_m"], st["rpe_delta_s"]) == (
        "se3",
        0.01,
        1.0,
        1.0,
    ), "docs/interfaces.md §5 settings"
    assert isinstance(doc["warnings"], list)


def test_estimates_are_physically_plausible(run: RunResult) -> None:
    m = run.metrics["estimators"]
    for name in ("filter", "isam2", "batch", "fixed_lag"):
        assert m[name]["ate_trans_rmse_m"] < 0.1, f"{name}: ATE above 10 cm on a 10 s trot"
        assert m[name]["ate_rot_rmse_deg"] < 3.0, f"{name}: attitude error above 3 deg"
        assert m[name]["vel_rmse_mps"] < 0.1, f"{name}: velocity error above 0.1 m/s"
    # 0.38 deg measured (isam2 0.85); 6.0 with the poses relinearized at 1e-3 in the window
    assert m["fixed_lag"]["ate_rot_rmse_deg"] < 1.0, "fixed_lag attitude error above 1 deg"
    assert m["filter"]["nees_mean"] is not None, "the filter reports a position covariance"
    assert m["batch"]["nees_mean"] is not None, "batch NEES from keyframe marginals"
    assert m["camera"]["nees_mean"] is None, "the camera reports no covariance"
    assert m["filter"]["realtime_factor"] > 1.0, "the filter runs faster than real time"


def _evo_rmse(tool: str, *args: str) -> float:
    res = subprocess.run([str(BIN / tool), *args], capture_output=True, text=True, timeout=120)
    assert res.returncode == 0, res.stderr
    match = re.search(r"^\s*rmse\s+([0-9.eE+-]+)\s*$", res.stdout, re.M)
    assert match, f"no rmse in {tool} output:\n{res.stdout}"
    return float(match.group(1))


@pytest.mark.parametrize("name", ["filter", "isam2", "batch", "fixed_lag", "camera"])
def test_tum_files_give_evo_ape_of_metrics_json(run: RunResult, name: str) -> None:
    traj = run.out_dir / "trajectories"
    got = _evo_rmse(
        "evo_ape", "tum", str(traj / "groundtruth.tum"), str(traj / f"{name}.tum"), "-a",
        "--t_max_diff", "0.01",
    )  # fmt: skip
    want = run.metrics["estimators"][name]["ate_trans_rmse_m"]
    # evo prints 6 significant decimals.
    assert got == pytest.approx(want, abs=1e-6), f"{name}: evo_ape rmse {got} vs metrics {want}"


def test_tum_files_give_evo_rpe_of_metrics_json(run: RunResult) -> None:
    traj = run.out_dir / "trajectories"
    got = _evo_rmse(
        "evo_rpe", "tum", str(traj / "groundtruth.tum"), str(traj / "filter.tum"),
        "--delta", "1", "--delta_unit", "m", "--t_max_diff", "0.01",
    )  # fmt: skip
    want = run.metrics["estimators"]["filter"]["rpe_trans_rmse_m"]
    assert got == pytest.approx(want, abs=1e-6), f"evo_rpe 1 m rmse {got} vs metrics {want}"


def test_tum_round_trip_and_resolved_config(run: RunResult) -> None:
    for name, traj in run.trajectories.items():
        back = Trajectory.from_tum(run.out_dir / "trajectories" / f"{name}.tum")
        assert np.array_equal(back.t_ns, traj.t_ns), f"{name}: TUM stamps exact to the ns"
        np.testing.assert_allclose(back.positions, traj.positions, rtol=0, atol=1e-12)
    cfg = load_config(run.out_dir / "config.yaml")
    assert cfg.robot.model == "aliengo" and set(cfg.robot.legs or {}) == {"FL", "FR", "RL", "RR"}
    assert isinstance(cfg.robot.T_b_imu, list) and len(cfg.robot.T_b_imu) == 7, "extrinsics filled"
    assert cfg.estimators == ALL and cfg.outputs.dpi == 80, "the run's own settings"


def test_run_figures_draw_every_estimator(run: RunResult) -> None:
    with paper_style():
        figs = build_run_figures(
            run.aligned, run.metrics["estimators"], run.t0_ns, run.bands, run.contacts
        )
    assert set(figs) == {"fig2_xyz", "topdown", "error_time", "contacts", "metric_bars"}
    names = ["groundtruth", *ALL]
    ax_x = figs["fig2_xyz"].axes[0]
    assert [len(ln.get_xdata()) for ln in ax_x.get_lines()] == [len(run.aligned[n]) for n in names]
    legend = [t.get_text() for t in ax_x.get_legend().get_texts()]
    assert legend == [label_of(n) for n in names], f"Fig. 2 legend {legend}"
    top = figs["topdown"].axes[0]
    assert len(top.get_lines()) == len(names) + 1, "one path per trajectory plus the start"
    err_axes = figs["error_time"].axes
    assert len(err_axes) == 3 and all(len(a.get_lines()) == 2 for a in err_axes), "filter+isam2"
    bands = [c for c in err_axes[0].collections if isinstance(c, PolyCollection)]
    assert len(bands) == 2, "both the filter and iSAM2 (keyframe marginals) get ±3σ bands"
    c_ax = figs["contacts"].axes[0]
    assert [t.get_text() for t in c_ax.get_yticklabels()] == ["RR", "RL", "FR", "FL"]
    n_stance = sum(len(p.get_paths()) for p in c_ax.collections[1::4])
    assert n_stance > 4 * 10, f"a 10 s trot has >10 stance phases per leg, drew {n_stance}"
    bars = figs["metric_bars"].axes[0]
    assert len(bars.patches) == 3 * len(ALL), "ATE, RPE 1 m and RPE 1 s bars per estimator"


def test_run_without_groundtruth_writes_trajectories_only(
    sim: Callable[..., Any], tmp_path: Path
) -> None:
    rec = sim("flat_trot", duration=10.0).replace(groundtruth=None)
    res = run_experiment(
        _cfg(estimators=["camera", "filter"]), out=tmp_path / "r", recording=rec, quiet=True
    )
    doc = res.metrics
    assert NO_GT_WARNING in doc["warnings"], "the run says that no metrics were computed"
    for name, m in doc["estimators"].items():
        assert m["ate_trans_rmse_m"] is None and m["runtime_s"] > 0, f"{name}: timing only"
    tums = sorted(p.stem for p in (tmp_path / "r" / "trajectories").glob("*.tum"))
    assert tums == ["camera", "filter"], f"trajectories still written: {tums}"
    figs = sorted(p.stem for p in (tmp_path / "r" / "figures").glob("*.png"))
    assert figs == ["contacts", "fig2_xyz", "topdown"], f"no error or metric figures: {figs}"


def test_interrupted_run_leaves_nothing(
    sim: Callable[..., Any], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    import muse_graph.run.figures as rf

    def interrupt(*_a: Any, **_k: Any) -> None:
        raise KeyboardInterrupt  # as if Ctrl-C arrived while the figures were being written

    monkeypatch.setattr(rf, "make_run_figures", interrupt)
    rec = sim("flat_trot", duration=10.0)
    with pytest.raises(KeyboardInterrupt):
        run_experiment(
            _cfg(estimators=["camera"]), out=tmp_path / "a" / "r", recording=rec, quiet=True
        )
    assert list(tmp_path.iterdir()) == [], "no half-written results folder, no parents"


def test_data_flag_reads_a_recording_from_disk(sim: Callable[..., Any], tmp_path: Path) -> None:
    from muse_graph.io import save_recording

    rec = sim("flat_trot", duration=10.0)
    save_recording(rec, tmp_path / "log", "csv")
    cfg = _cfg(estimators=["camera"], outputs={"figures": False})
    res = run_experiment(cfg, data=tmp_path / "log", out=tmp_path / "r", quiet=True)
    assert res.metrics["sequence"] == rec.meta.sequence, "the CSV recording was read"
    direct = run_experiment(cfg, out=tmp_path / "r2", recording=rec, quiet=True)
    a = res.metrics["estimators"]["camera"]["ate_trans_rmse_m"]
    b = direct.metrics["estimators"]["camera"]["ate_trans_rmse_m"]
    assert a == pytest.approx(b, rel=1e-9), "same numbers from disk as from memory"
    saved = load_config(tmp_path / "r" / "config.yaml")
    assert saved.dataset.path == tmp_path / "log" and saved.dataset.simulate is None, (
        "--data is recorded in the resolved config"
    )


def test_evaluation_estimators_limits_scoring(sim: Callable[..., Any], tmp_path: Path) -> None:
    rec = sim("flat_trot", duration=10.0)
    cfg = _cfg(
        estimators=["camera"], evaluation={"estimators": ["filter"]}, outputs={"figures": False}
    )
    res = run_experiment(cfg, out=tmp_path / "r", recording=rec, quiet=True)
    cam = res.metrics["estimators"]["camera"]
    assert cam["ate_trans_rmse_m"] is None, "camera ran but was not asked to be scored"
    assert cam["runtime_s"] > 0, "its timing is still reported"
    assert (tmp_path / "r" / "trajectories" / "camera.tum").exists(), "and its trajectory written"
