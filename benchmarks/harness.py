"""Run every estimator of the issue-8 benchmark on one Recording with the same contact decisions.

Ours (camera alone, the MUSE filter, the GTSAM smoothers) run from a shipped config exactly as
``muse-graph run`` would; the GTSAM 4.3 legged peers get the filter's contact flags (and, when
the config detects slip, its slip flags) through :func:`muse_graph.peers.run_gtsam_legged`.
Every number is :func:`muse_graph.evaluation.score`, i.e. the documented metrics.json values.
"""

from __future__ import annotations

import os
import subprocess
import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from muse_graph.config import Config, load_config
from muse_graph.errors import MuseGraphError
from muse_graph.evaluation import score
from muse_graph.experiment import resolve_robot
from muse_graph.frontend import FilterPipeline, FilterResult
from muse_graph.metrics import Trajectory
from muse_graph.recording import Recording

ROOT = Path(__file__).resolve().parents[1]

OURS = ("camera", "filter", "isam2", "isam2_online", "batch", "fixed_lag")
SOLVERS = ("isam2", "batch", "fixed_lag")


@dataclass(frozen=True)
class Peer:
    """A GTSAM legged peer row: ``kind`` for run_gtsam_legged, and whether the constant IMU
    bias of the initial standstill is removed (rest_bias_s 1 s) or not (0: as GTSAM ships)."""

    name: str
    kind: str
    rest_bias_s: float


PEERS = (
    Peer("gtsam_ekf", "ekf", 1.0),
    Peer("gtsam_iekf", "iekf", 1.0),
    Peer("gtsam_fixed_lag", "fixed_lag", 1.0),
    Peer("gtsam_ekf_nobias", "ekf", 0.0),
    Peer("gtsam_iekf_nobias", "iekf", 0.0),
    Peer("gtsam_fixed_lag_nobias", "fixed_lag", 0.0),
)
PEER_BY_NAME = {p.name: p for p in PEERS}
_PEER_COLORS = {
    "gtsam_ekf": "tab:brown",
    "gtsam_iekf": "tab:pink",
    "gtsam_fixed_lag": "tab:gray",
    "gtsam_ekf_nobias": "rosybrown",
    "gtsam_iekf_nobias": "plum",
    "gtsam_fixed_lag_nobias": "silver",
}


def style(name: str) -> dict[str, Any]:
    """Plot style (label, color, linestyle) of an estimator row, the same in every figure."""
    from muse_graph.plots.style import style_of

    if name in _PEER_COLORS:
        return {"label": name, "color": _PEER_COLORS[name], "linestyle": "-"}
    return style_of(name)


@dataclass(frozen=True)
class Variant:
    """One scenario column of the accuracy table: a shipped config on a simulated scenario."""

    name: str
    config: str  # file name in configs/
    scenario: str
    camera: bool
    slip: bool


VARIANTS = (
    Variant("stairs_crawl", "stairs.yaml", "stairs_crawl", True, True),
    Variant("rocks (camera on)", "rocks_slippery.yaml", "rocks_slippery_trot", True, True),
    Variant(
        "rocks (camera off, slip on)",
        "rocks_slippery_no_camera.yaml",
        "rocks_slippery_trot",
        False,
        True,
    ),
    Variant(
        "rocks (camera off, slip off)",
        "rocks_slippery_no_camera_no_slip.yaml",
        "rocks_slippery_trot",
        False,
        False,
    ),
    Variant("flat_trot", "flat_trot.yaml", "flat_trot", True, True),
)


def variant_config(v: Variant, seed: int = 0, duration: float | None = None) -> Config:
    """The variant's shipped config with ``seed``/``duration`` set and every estimator listed
    (camera only where the config uses the camera)."""
    est = [n for n in OURS if v.camera or n != "camera"]
    sets = [f"dataset.simulate.seed={seed}", f"estimators=[{', '.join(est)}]"]
    if duration is not None:
        sets.append(f"dataset.simulate.duration={duration}")
    cfg = load_config(ROOT / "configs" / v.config, sets)
    sim = cfg.dataset.simulate
    if sim is None or sim.scenario != v.scenario:
        raise ValueError(f"{v.config} does not simulate {v.scenario}")
    if cfg.frontend.camera != v.camera or cfg.frontend.slip.enabled != v.slip:
        raise ValueError(f"{v.config}: camera/slip differ from the variant {v.name!r}")
    return cfg


@dataclass
class Outcome:
    """Estimates of one variant on one recording.

    trajectories: name -> trajectory (own world frame); keyframes: name -> covariance-carrying
    keyframe trajectory (smoothers); runtime_s: name -> s; failures: name -> error message;
    filter: the FilterResult whose contact (and slip) flags every other estimator used.
    """

    trajectories: dict[str, Trajectory] = field(default_factory=dict)
    keyframes: dict[str, Trajectory] = field(default_factory=dict)
    runtime_s: dict[str, float] = field(default_factory=dict)
    failures: dict[str, str] = field(default_factory=dict)
    warnings: list[str] = field(default_factory=list)
    filter: FilterResult | None = None


def run_filter(cfg: Config, rec: Recording, robot: Any) -> FilterResult:
    """The MUSE filter with the config's front-end settings."""
    return FilterPipeline(robot, cfg.frontend).run(rec)


def run_smoother_output(
    cfg: Config, rec: Recording, robot: Any, fr: FilterResult, solver: str
) -> dict[str, Any]:
    """The back end's results of one solver (isam2 gives isam2 and isam2_online)."""
    from muse_graph.backend import run_smoother

    front: Any = fr  # the back end's LegOdometry protocol only reads FilterResult fields
    return run_smoother(rec, front, robot, cfg.backend, solver=solver)


def run_peer(
    peer: Peer,
    rec: Recording,
    robot: Any,
    fr: FilterResult,
    use_slip: bool,
    params: dict[str, Any] | None = None,
) -> Any:
    """One GTSAM legged peer on the filter's contact flags (and slip flags when ``use_slip``);
    ``params``: further LeggedPeerConfig settings."""
    from muse_graph.peers import run_gtsam_legged

    # the filter also steps on joint stamps inside IMU gaps; the peers take one flag per IMU sample
    at_imu = np.isin(fr.t_ns, rec.imu.t_ns)
    return run_gtsam_legged(
        rec,
        robot,
        fr.contact[at_imu],
        peer.kind,  # type: ignore[arg-type]
        contact_legs=fr.legs,
        slip=fr.slip[at_imu] if use_slip else None,
        rest_bias_s=peer.rest_bias_s,
        **(params or {}),
    )


def run_variant(
    v: Variant,
    rec: Recording,
    cfg: Config,
    peers: Sequence[Peer] = PEERS,
    solvers: Sequence[str] = SOLVERS,
    peer_params: dict[str, Any] | None = None,
) -> Outcome:
    """Every estimator of the variant on ``rec``; a failing estimator is recorded, not raised."""
    robot, rec = resolve_robot(cfg, rec)
    out = Outcome()
    if v.camera and rec.camera is not None and len(rec.camera) > 1:
        t = time.perf_counter()
        out.trajectories["camera"] = Trajectory.from_camera(rec, T_b_c=np.asarray(rec.meta.T_b_c))
        out.runtime_s["camera"] = time.perf_counter() - t
    fr = run_filter(cfg, rec, robot)
    out.filter = fr
    out.warnings.extend(fr.warnings)
    out.trajectories["filter"] = Trajectory(
        fr.t_ns, fr.position, fr.quat, fr.velocity, fr.cov_p, name="filter"
    )
    out.runtime_s["filter"] = fr.runtime_s
    for solver in solvers:
        try:
            results = run_smoother_output(cfg, rec, robot, fr, solver)
        except (RuntimeError, MuseGraphError) as exc:  # a failure is a table entry, not a crash
            names = ("isam2", "isam2_online") if solver == "isam2" else (solver,)
            for n in names:
                out.failures[n] = _one_line(exc)
            continue
        for name, res in results.items():
            out.trajectories[name] = res.to_trajectory()
            if res.keyframes.cov_pose is not None:
                out.keyframes[name] = res.to_trajectory(keyframes_only=True)
            out.runtime_s[name] = res.runtime_s
            out.warnings.extend(w for w in res.warnings if w not in out.warnings)
    for peer in peers:
        try:
            res = run_peer(peer, rec, robot, fr, use_slip=v.slip, params=peer_params)
        except (RuntimeError, MuseGraphError) as exc:
            out.failures[peer.name] = _one_line(exc)
            continue
        out.trajectories[peer.name] = res.to_trajectory()
        out.runtime_s[peer.name] = res.runtime_s
    return out


def score_outcome(rec: Recording, cfg: Config, out: Outcome) -> dict[str, dict[str, float | None]]:
    """metrics.json values of every estimate in ``out`` against the recording's ground truth."""
    gt = Trajectory.from_groundtruth(rec)
    scores: dict[str, dict[str, float | None]] = {}
    for name, traj in out.trajectories.items():
        s = score(gt, traj, cfg.evaluation, covariances=out.keyframes.get(name))
        if not s.values:
            out.failures[name] = f"not scored: {s.reason}"
            continue
        scores[name] = dict(s.values)
    return scores


def commit_label() -> str:
    """The measured commit: $MUSE_BENCH_COMMIT (for runs from a clean ``git archive`` copy),
    else ``git log -1`` of this tree, marked "+ uncommitted changes" when the tree is dirty."""
    env = os.environ.get("MUSE_BENCH_COMMIT")
    if env:
        return env
    try:
        git = ["git", "-C", str(ROOT)]
        head = subprocess.run(
            [*git, "log", "-1", "--format=%h %s"], capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            [*git, "status", "--porcelain", "--untracked-files=no"],
            capture_output=True, text=True, check=True,
        ).stdout.strip()  # fmt: skip
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return f"{head} + uncommitted changes" if dirty else head


def _one_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0] if text else ''}"[:200]
