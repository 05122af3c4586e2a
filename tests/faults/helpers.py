"""Shared tools of the fault-injection suite: run ``muse-graph`` in-process, check the two
outcomes the issue defines, inject faults into Recordings and CSV files, measure drift.

"Completes": exit 0, the results folder written, the warning in metrics.json ``warnings`` and
on a stderr line. "Exit 2": exit code 2, one stderr line, no traceback, no results folder.
"""

from __future__ import annotations

import dataclasses
import json
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml

from muse_graph.geometry import quat_to_rot
from muse_graph.metrics import Trajectory
from muse_graph.recording import Recording

FAST = {"outputs": {"figures": False, "progress": False}}


@dataclass
class Outcome:
    """What one ``muse-graph`` invocation did."""

    code: int
    out: str
    err: str

    @property
    def err_lines(self) -> list[str]:
        return [ln for ln in self.err.splitlines() if ln.strip()]


def run_cli(args: list[str], capsys: pytest.CaptureFixture[str]) -> Outcome:
    """``muse-graph ARGS`` through the real entry point (typer app + main()), in this process.

    An exception that main() does not turn into an exit code propagates, failing the test with
    its traceback (exactly what a user would have seen).
    """
    from muse_graph.cli import main

    capsys.readouterr()
    old = sys.argv
    sys.argv = ["muse-graph", *args]
    try:
        main()
        code = 0
    except SystemExit as exc:
        code = exc.code if isinstance(exc.code, int) else (0 if exc.code is None else 1)
    finally:
        sys.argv = old
    got = capsys.readouterr()
    return Outcome(code, got.out, got.err)


def write_config(folder: Path, estimators: list[str], **sections: Any) -> Path:
    """A run config YAML in ``folder`` with the given estimators, no figures, no progress bars."""
    doc: dict[str, Any] = {"estimators": estimators, **FAST}
    for key, value in sections.items():
        doc[key] = value
    path = folder / f"cfg_{len(list(folder.glob('cfg_*.yaml')))}.yaml"
    path.write_text(yaml.safe_dump(doc))
    return path


def assert_completes(res: Outcome, out: Path, *warnings: str) -> dict[str, Any]:
    """The run finished, wrote its folder, and reports each warning fragment in metrics.json and
    on a stderr line. Returns the metrics.json document."""
    assert res.code == 0, f"exit code {res.code}; stderr: {res.err}"
    assert "Traceback" not in res.err, f"traceback on stderr: {res.err}"
    assert (out / "metrics.json").is_file(), f"no metrics.json in {out}"
    assert (out / "config.yaml").is_file(), "no config.yaml"
    assert list((out / "trajectories").glob("*.tum")), "no trajectories written"
    doc = json.loads((out / "metrics.json").read_text())
    for w in warnings:
        hits = [x for x in doc["warnings"] if w in x]
        assert hits, f"metrics.json warnings lack {w!r}: {doc['warnings']}"
        lines = [ln for ln in res.err_lines if ln.startswith("warning:") and w in ln]
        assert lines, f"no stderr warning line with {w!r}; stderr: {res.err!r}"
    return doc


def assert_exit2(res: Outcome, out: Path, *fragments: str) -> str:
    """Exit 2 with one clear stderr line holding every fragment, no traceback and no results
    folder (nor a temporary one) next to ``out``. Returns the line."""
    assert res.code == 2, f"exit code {res.code}, expected 2; stderr: {res.err!r}"
    assert "Traceback" not in res.err + res.out, "a traceback was printed"
    assert len(res.err_lines) == 1, f"expected one stderr line, got {res.err_lines}"
    line = res.err_lines[0]
    assert line.startswith("error: "), f"not an error line: {line!r}"
    for f in fragments:
        assert f in line, f"error line lacks {f!r}: {line!r}"
    assert not out.exists(), f"results folder {out} was created"
    if out.parent.exists():
        left = [p.name for p in out.parent.iterdir() if p.name.startswith(f".{out.name}")]
        assert not left, f"temporary results left behind: {left}"
    return line


# ---- fault injection on Recordings ---------------------------------------------------------


def _seconds(rec: Recording, t_ns: np.ndarray) -> np.ndarray:
    return (t_ns - rec.imu.t_ns[0]) * 1e-9


def imu_gap(rec: Recording, start_s: float, length_s: float) -> Recording:
    """``rec`` without the IMU samples strictly inside (start_s, start_s + length_s)."""
    t = _seconds(rec, rec.imu.t_ns)
    keep = np.flatnonzero((t <= start_s + 1e-9) | (t >= start_s + length_s - 1e-9))
    return rec.replace(imu=rec.imu._take(keep))


def lift_robot(rec: Recording, start_s: float, end_s: float) -> Recording:
    """All feet in the air over [start_s, end_s): zero foot forces, labels no contact/slip."""
    f = rec.feet
    assert f is not None and f.force is not None
    air = (_seconds(rec, f.t_ns) >= start_s) & (_seconds(rec, f.t_ns) < end_s)
    force = f.force.copy()
    force[air] = 0.0
    labels = {}
    for name in ("gt_contact", "gt_slip"):
        v = getattr(f, name)
        if v is not None:
            v = v.copy()
            v[air] = False
            labels[name] = v
    return rec.replace(feet=dataclasses.replace(f, force=force, **labels))


# ---- drift over a window -------------------------------------------------------------------


def window_drift(est: Trajectory, gt: Trajectory, t0_s: float, t1_s: float, origin: int) -> float:
    """Largest translation error over [t0_s, t1_s] (s after ``origin`` ns) of the motion since
    t0_s: |R_est(t0)^T (p_est(t) − p_est(t0)) − R_gt(t0)^T (p_gt(t) − p_gt(t0))|, m.

    Each trajectory is expressed in its own frame at t0 (an RPE from t0), so the two worlds
    need no alignment and error made before the window does not count.
    """
    te = (est.t_ns - origin) * 1e-9
    sel = np.flatnonzero((te >= t0_s) & (te <= t1_s))
    assert sel.size > 10, f"estimate has {sel.size} samples in [{t0_s}, {t1_s}] s"
    j = np.clip(np.searchsorted(gt.t_ns, est.t_ns[sel]), 1, len(gt.t_ns) - 1)
    j = np.where(
        np.abs(gt.t_ns[j - 1] - est.t_ns[sel]) < np.abs(gt.t_ns[j] - est.t_ns[sel]), j - 1, j
    )
    assert np.abs(gt.t_ns[j] - est.t_ns[sel]).max() < 5_000_000, "no ground truth within 5 ms"
    pe, pg = est.positions[sel], gt.positions[j]
    de = (pe - pe[0]) @ quat_to_rot(est.quats[sel[0]])
    dg = (pg - pg[0]) @ quat_to_rot(gt.quats[j[0]])
    return float(np.linalg.norm(de - dg, axis=1).max())


def run_drift(out: Path, name: str, t0_s: float, t1_s: float, origin: int) -> float:
    """window_drift of a run folder's ``trajectories/<name>.tum`` against its groundtruth.tum."""
    est = Trajectory.from_tum(out / "trajectories" / f"{name}.tum")
    gt = Trajectory.from_tum(out / "trajectories" / "groundtruth.tum")
    return window_drift(est, gt, t0_s, t1_s, origin)
