"""The report-seed benchmark behind BENCHMARKS.md (issues 15, 17, 18, 19).

``python -m benchmarks report`` simulates each (scenario, report seed) recording once
(realism nominal, the simulator's default; every scenario ``DURATION_S`` = 30 s long unless
set) and runs every estimator on it in one go, camera on and camera off, through the one runner
(:func:`muse_graph.run.runner.run_estimators`) at the code's defaults. Each
(scenario, seed, condition) result is cached as JSON under ``benchmarks/figures/report/``
(``report_dev/`` for dev seeds), so an interrupted run resumes and the tables are redrawn
from the JSON with ``MUSE_BENCH_FROM_JSON=1``. The tables go to
``benchmarks/figures/report.md`` (``report_dev.md``), built by :mod:`benchmarks.report_tables`.

Rows of one recording and condition (``name@variant`` for the extra runs):
- camera, camera_smoothed (camera on only), filter, isam2, isam2_online, batch, fixed_lag,
  fixed_lag_online, and the GTSAM peers gtsam_ekf, gtsam_iekf, gtsam_fixed_lag,
  gtsam_combined_fixed_lag with the ``peers:`` section of the peer config (below);
- ``filter@paper``: the front end of ``configs/muse_paper.yaml`` (the paper's method), and
  ``filter@abl:KEY``: the default with one of the paper's front-end settings each (ablation);
- ``isam2@foothold``, ``isam2@both``: ``backend.leg.model`` foothold / both, on the same
  filter run as ``isam2`` (leg model velocity, the default);
- rocks, camera off: ``filter@slip_off``, ``isam2@slip_off``, ``filter@paper+slip_off``
  (every slip mechanism off as in ``configs/rocks_slippery_no_camera_no_slip.yaml``: the
  front end's slip detection and with it the slip inflation, and the back end's Cauchy kernel;
  still on: backend.leg.r1 scatter and the front end's per-leg velocity floor), and
  ``slip_events``: issue 18's per-event precision / recall from
  :func:`benchmarks.bench_slip_events.figures` on the same recording.

The peers never take the camera: with ``PEERS_CAMERA_ON`` false (the default) they run on the
camera-off condition only (their camera-on run would differ only through the filter's slip
flags, which the camera changes), and the camera-on columns leave them out. That is the one cut
made for time: they are about 40 % of a camera-off run.

Cost (measured at commit a0d3e44 on dev seed 1, 30 s, one worker, with the 2-core machine at
load average ~7): one job (one recording, both conditions) took 123 s on rocks, 102 s on
flat_trot, 59 s on stairs, 95 s on average, but only ~22 s of CPU each. The default run, 3
scenarios x 10 seeds = 30 jobs, is therefore ~24 min with 2 workers at that load (~6 min on an
idle machine); measured with 2 workers (dev seed 3, load ~6), 3 jobs took 199 s, i.e. ~33 min
for the 30. The peers also camera on would add ~35 %.

Environment: MUSE_BENCH_REPORT_SEEDS (default ``10``: the first 10 report seeds; ``dev:0,3``
runs dev seeds, for development only), MUSE_BENCH_REPORT_DURATION (s, default 30),
MUSE_BENCH_REPORT_SCENARIOS (comma list, default flat_trot,stairs_crawl,rocks_slippery_trot),
MUSE_BENCH_WORKERS (processes over recordings, default 1), MUSE_BENCH_PEER_CONFIG (a YAML
config whose ``peers:`` section overrides the peers' settings; unset or ``none``: the
``peers.gtsam_<kind>`` defaults, the frozen sweep choice of issue 15),
MUSE_BENCH_PEERS_CAMERA_ON (1: also run the peers camera on), MUSE_BENCH_FROM_JSON (1: only
redraw the tables from the cached JSON).
"""

from __future__ import annotations

import json
import os
import re
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import dataclass
from datetime import UTC, datetime
from multiprocessing import get_context
from pathlib import Path
from typing import Any

from benchmarks import report_tables as rt
from benchmarks.harness import commit_label
from benchmarks.seeds import DEV_SEEDS, REPORT_SEEDS
from muse_graph.config import set_dotted
from muse_graph.errors import RobotError

ROOT = Path(__file__).resolve().parents[1]
FIG_DIR = Path(__file__).parent / "figures"
SCENARIOS = ("flat_trot", "stairs_crawl", "rocks_slippery_trot")
DURATION_S = 30.0
N_SEEDS = 10
PAPER_CONFIG = ROOT / "configs" / "muse_paper.yaml"
PEERS = ("gtsam_ekf", "gtsam_iekf", "gtsam_fixed_lag", "gtsam_combined_fixed_lag")
OURS = ("filter", "isam2", "isam2_online", "batch", "fixed_lag", "fixed_lag_online")
CAMERA = ("camera", "camera_smoothed")
PEERS_CAMERA_ON = os.environ.get("MUSE_BENCH_PEERS_CAMERA_ON", "0") == "1"
SLIP_OFF = {"frontend": {"slip": {"enabled": False}}, "backend": {"leg": {"kernel": "none"}}}
_RESETS = re.compile(r"XKF reset to the NLO on (\d+) step\(s\) in (\d+) episode")


def parse_seeds(text: str) -> list[int]:
    """``N`` (the first N report seeds), ``dev:a,b`` (dev seeds) or ``a,b`` (report seeds)."""
    dev = text.startswith("dev:")
    body = text[4:] if dev else text
    if not dev and "," not in body and int(body) <= len(REPORT_SEEDS):
        return list(REPORT_SEEDS[: int(body)])
    seeds = [int(s) for s in body.split(",") if s.strip()]
    pool = DEV_SEEDS if dev else REPORT_SEEDS
    bad = [s for s in seeds if s not in pool]
    if bad:
        raise ValueError(f"seeds {bad} are not {'dev' if dev else 'report'} seeds")
    return seeds


def peer_overlay(path: Path | None) -> dict[str, Any]:
    """The ``peers:`` section of the peer config (empty: the code's defaults)."""
    if path is None:
        return {}
    from muse_graph.config import yaml_load

    doc = yaml_load(path.read_text()) or {}
    if "peers" not in doc:
        raise ValueError(f"{path} has no peers: section")
    return dict(doc["peers"])


def paper_frontend() -> dict[str, Any]:
    """The ``frontend:`` section of configs/muse_paper.yaml."""
    from muse_graph.config import yaml_load

    return dict(yaml_load(PAPER_CONFIG.read_text())["frontend"])


def leaves(d: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested mapping -> {dotted key: value} of its leaves."""
    out: dict[str, Any] = {}
    for k, v in d.items():
        if isinstance(v, Mapping):
            out.update(leaves(v, f"{prefix}{k}."))
        else:
            out[f"{prefix}{k}"] = v
    return out


def merged(base: Mapping[str, Any], over: Mapping[str, Any]) -> dict[str, Any]:
    """Deep merge of two nested dicts (``over`` wins)."""
    out = dict(base)
    for k, v in over.items():
        out[k] = (
            merged(out[k], v) if isinstance(v, Mapping) and isinstance(out.get(k), Mapping) else v
        )
    return out


def base_dict(
    scenario: str, seed: int, duration: float, camera: bool, peers: Mapping[str, Any]
) -> dict[str, Any]:
    """The config of one (scenario, seed, condition) at the code's defaults, as a dict."""
    return {
        "dataset": {
            "simulate": {
                "scenario": scenario, "seed": seed, "duration": duration,
                "realism": "nominal", "cache": False,
            }
        },
        "frontend": {"camera": camera},
        "backend": {"camera": {"mode": "anchor" if camera else "off"}},
        "peers": dict(peers),
    }  # fmt: skip


def _score_runs(rec: Any, cfg: Any, est: Any, rename: Mapping[str, str]) -> dict[str, Any]:
    """metrics.json values of every run in ``est`` (keys renamed by ``rename``), the keyframe
    pose NEES (6 dof, same alignment) of the smoothers, both NEES again with the first poses
    aligned (``nees_origin``, ``pose_nees6_origin``), and the XKF reset counts of the filter."""
    from muse_graph.metrics import MetricsError, Trajectory, nees
    from muse_graph.run.evaluation import score

    gt = Trajectory.from_groundtruth(rec)
    ev = cfg.evaluation
    out: dict[str, Any] = {}
    for name, run in est.runs.items():
        s = score(gt, run.trajectory, ev, covariances=run.keyframes)
        if not s.values:
            est.failures[name] = f"not scored: {s.reason}"
            continue
        vals = dict(s.values)
        vals["runtime_s"] = run.runtime_s
        # Also in the estimator's own frame (first poses aligned): its covariance grows from
        # the first pose, which the se3 alignment moves by the truth's fit.
        own = run.keyframes if run.keyframes is not None else run.trajectory
        if own.covariances is not None:
            try:
                r = nees(gt, own, kind="position", align="origin", max_diff=ev.max_diff)
                vals["nees_origin"] = r.mean
            except MetricsError:
                vals["nees_origin"] = None
        if run.keyframes is not None and run.keyframes.covariances is not None:
            for key, align in (("pose_nees6", ev.alignment), ("pose_nees6_origin", "origin")):
                try:
                    r = nees(gt, run.keyframes, kind="pose", align=align, max_diff=ev.max_diff)
                    vals[key] = r.mean
                except MetricsError:
                    vals[key] = None
        if name == "filter" and est.filter is not None:
            steps = episodes = 0
            for w in est.filter.warnings:
                m = _RESETS.search(w)
                if m:
                    steps, episodes = int(m.group(1)), int(m.group(2))
            vals["xkf_reset_steps"], vals["xkf_reset_episodes"] = steps, episodes
        out[rename.get(name, name)] = vals
    return out


@dataclass(frozen=True)
class Variant:
    """An extra run on the same recording: config changes ``over`` (nested dict) on top of
    the condition's config, the estimators ``names`` (rows ``name + suffix``), and whether it
    reuses the default filter run (only when ``over`` leaves the front end alone)."""

    suffix: str
    over: dict[str, Any]
    names: tuple[str, ...]
    same_front_end: bool = False


def variants(scenario: str, camera: bool) -> list[Variant]:
    """The extra runs of one (scenario, condition), in run order (module docstring)."""
    paper = {"frontend": paper_frontend()}
    out = [
        Variant(f"@{m}", {"backend": {"leg": {"model": m}}}, ("isam2",), True)
        for m in ("foothold", "both")
    ]
    out.append(Variant("@paper", paper, ("filter",)))
    out += [
        Variant(f"@abl:{key}", {"frontend": set_dotted({}, key, value)}, ("filter",))
        for key, value in leaves(paper["frontend"]).items()
    ]
    if scenario == "rocks_slippery_trot" and not camera:
        out.append(Variant("@slip_off", SLIP_OFF, ("filter", "isam2")))
        out.append(Variant("@paper+slip_off", merged(paper, SLIP_OFF), ("filter",)))
    return out


def run_condition(
    rec: Any, robot: Any, scenario: str, seed: int, duration: float, camera: bool,
    peers: Mapping[str, Any],
) -> dict[str, Any]:  # fmt: skip
    """Every row of one recording and camera condition (module docstring): the result
    document ``{scores: {row: {metric: value}}, failures: {row: reason}, ...}``."""
    from muse_graph.config import config_from_dict
    from muse_graph.run.runner import one_line, run_estimators

    t0 = time.perf_counter()
    base = base_dict(scenario, seed, duration, camera, peers)
    scores: dict[str, Any] = {}
    failures: dict[str, str] = {}
    wall: dict[str, float] = {}

    def go(
        over: Mapping[str, Any], names: Sequence[str], suffix: str = "", front: Any = None
    ) -> Any:
        label = f"{names[0]}{suffix}" if len(names) == 1 else f"main{suffix}"
        t = time.perf_counter()
        try:
            cfg = config_from_dict(merged(base, over))
            est = run_estimators(rec, cfg, names, robot=robot, front=front, keep_going=True)
        except Exception as exc:  # a failed row is reported, the others still run
            for n in names:
                failures[f"{n}{suffix}"] = one_line(exc)
            return None
        scores.update(_score_runs(rec, cfg, est, {n: f"{n}{suffix}" for n in names}))
        failures.update({f"{n}{suffix}": msg for n, msg in est.failures.items()})
        wall[label] = time.perf_counter() - t
        return est

    names = [
        *(CAMERA if camera else ()),
        *OURS,
        *(PEERS if (PEERS_CAMERA_ON or not camera) else ()),
    ]
    main = go({}, names)
    front = main.filter if main is not None else None
    for v in variants(scenario, camera):
        go(v.over, v.names, v.suffix, front if v.same_front_end else None)
    if scenario == "rocks_slippery_trot" and not camera:
        t = time.perf_counter()
        try:
            from benchmarks.bench_slip_events import figures

            scores["slip_events"] = figures(rec.replace(camera=None), robot)
        except Exception as exc:
            failures["slip_events"] = one_line(exc)
        wall["slip_events"] = time.perf_counter() - t
    return {
        "scenario": scenario,
        "seed": seed,
        "condition": "camera_on" if camera else "camera_off",
        "scores": scores,
        "failures": failures,
        "wall_s": time.perf_counter() - t0,
        "wall_by_run_s": wall,
    }


def cache_path(scenario: str, seed: int, condition: str, dev: bool) -> Path:
    return FIG_DIR / ("report_dev" if dev else "report") / f"{scenario}_{seed}_{condition}.json"


def peer_label(peer_path: Path | None) -> str | None:
    """The peer config's path relative to the repository (absolute when outside it)."""
    if peer_path is None:
        return None
    p = peer_path.resolve()
    return str(p.relative_to(ROOT)) if p.is_relative_to(ROOT) else str(p)


def cache_key(duration: float, peer_path: Path | None, peers: Mapping[str, Any]) -> dict[str, Any]:
    """What a cached result must match to be reused."""
    name = peer_label(peer_path)
    return {"duration_s": duration, "peer_config": name, "peers": dict(peers),
            "peers_camera_on": PEERS_CAMERA_ON}  # fmt: skip


def _load_cached(path: Path, key: Mapping[str, Any]) -> dict[str, Any] | None:
    try:
        doc = json.loads(path.read_text())
    except (OSError, ValueError):
        return None
    return doc if doc.get("key") == dict(key) else None


def job(
    scenario: str, seed: int, duration: float, peer_path: str | None, dev: bool
) -> dict[str, Any]:
    """Simulate one recording (unless both conditions are cached) and run both conditions;
    each result is written to its cache file as soon as it is done."""
    pp = Path(peer_path) if peer_path else None
    peers = peer_overlay(pp)
    key = cache_key(duration, pp, peers)
    t0 = time.perf_counter()
    todo = [c for c in (True, False)
            if _load_cached(cache_path(scenario, seed, _cond(c), dev), key) is None]  # fmt: skip
    if todo:
        from muse_graph.config import config_from_dict
        from muse_graph.run.runner import resolve_robot
        from muse_graph.simulate import simulate

        try:
            rec = simulate(scenario, duration=duration, seed=seed, noise=True, realism="nominal")
        except RobotError as e:  # a draw the legs cannot follow: that recording is left out
            skip = cache_path(scenario, seed, "skipped", dev)
            skip.parent.mkdir(parents=True, exist_ok=True)
            skip.write_text(json.dumps({"scenario": scenario, "seed": seed, "reason": str(e)}))
            return {"scenario": scenario, "seed": seed, "ran": 0, "skipped": str(e),
                    "wall_s": time.perf_counter() - t0}  # fmt: skip
        robot, rec = resolve_robot(config_from_dict({}), rec)
        for camera in todo:
            doc = run_condition(rec, robot, scenario, seed, duration, camera, peers)
            doc.update(key=key, commit=commit_label(), date=_now())
            path = cache_path(scenario, seed, doc["condition"], dev)
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = path.with_suffix(".tmp")
            tmp.write_text(json.dumps(doc, indent=1, default=_json_default))
            tmp.replace(path)
    return {"scenario": scenario, "seed": seed, "ran": len(todo),
            "wall_s": time.perf_counter() - t0}  # fmt: skip


def _cond(camera: bool) -> str:
    return "camera_on" if camera else "camera_off"


def _now() -> str:
    return datetime.now(UTC).isoformat(timespec="seconds")


def _json_default(o: Any) -> Any:
    if hasattr(o, "item"):
        return o.item()
    raise TypeError(f"not JSON serialisable: {type(o).__name__}")


def run_jobs(
    scenarios: Sequence[str], seeds: Sequence[int], duration: float, peer_path: Path | None,
    dev: bool, workers: int,
) -> float:  # fmt: skip
    """Every (scenario, seed) job, rocks first (it has the most rows); prints each job's time
    and the extrapolated total. Returns the wall time, s."""
    order = sorted(scenarios, key=lambda s: s != "rocks_slippery_trot")
    jobs = [(s, seed) for s in order for seed in seeds]
    pp = str(peer_path) if peer_path else None
    t0 = time.perf_counter()
    done: list[float] = []
    finished = [0]

    def note(r: Mapping[str, Any]) -> None:
        finished[0] += 1
        if r["ran"]:
            done.append(r["wall_s"])
        left = len(jobs) - finished[0]
        mean = sum(done) / len(done) if done else 0.0
        print(
            f"  {r['scenario']} seed {r['seed']}: {r['wall_s']:.0f} s"
            f"{' (left out: ' + r['skipped'] + ')' if r.get('skipped') else ''}"
            f"{'' if r['ran'] or r.get('skipped') else ' (cached)'}; "
            f"mean job {mean:.0f} s -> about "
            f"{mean * left / max(workers, 1) / 60:.1f} min left with {workers} worker(s)",
            flush=True,
        )

    if workers <= 1:
        for s, seed in jobs:
            note(job(s, seed, duration, pp, dev))
    else:
        with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
            futs = [pool.submit(job, s, seed, duration, pp, dev) for s, seed in jobs]
            for f in as_completed(futs):
                note(f.result())
    return time.perf_counter() - t0


def skipped_lines(scenarios: Sequence[str], seeds: Sequence[int], dev: bool) -> list[str]:
    """One line per recording the simulator could not produce (left out of every table)."""
    out = []
    for s in scenarios:
        for seed in seeds:
            p = cache_path(s, seed, "skipped", dev)
            if p.exists():
                out.append(f"- Left out: {s} seed {seed}: {json.loads(p.read_text())['reason']}")
    return out


def load_docs(scenarios: Sequence[str], seeds: Sequence[int], dev: bool) -> list[dict[str, Any]]:
    """The cached result documents of the requested runs (missing ones skipped)."""
    docs = []
    for s in scenarios:
        for seed in seeds:
            for c in ("camera_on", "camera_off"):
                p = cache_path(s, seed, c, dev)
                if p.exists():
                    docs.append(json.loads(p.read_text()))
    return docs


FROZEN = "the `peers.gtsam_<kind>` defaults (the frozen sweep choice, issue 15)"


def report(
    docs: Sequence[Mapping[str, Any]], scenarios: Sequence[str], seeds: Sequence[int],
    duration: float, wall_s: float | None, left_out: Sequence[str] = (),
) -> str:  # fmt: skip
    """The markdown of every table and claim line; left_out: lines naming the recordings the
    simulator could not produce."""
    cells = rt.collect(docs)
    commits = sorted({_short(d.get("commit", "?")) for d in docs})
    diffs = list(leaves(paper_frontend()))
    # The peer settings the cached results were run with (they are part of the cache key).
    keys = {
        json.dumps(d.get("key", {}).get("peers"), sort_keys=True): d.get("key", {}) for d in docs
    }
    peer_lines = [
        f"Peer settings: {k.get('peer_config') or FROZEN} (`peers:` {txt})."
        for txt, k in sorted(keys.items())
    ]
    lines = [
        "## Report-seed tables (`python -m benchmarks report`)",
        "",
        f"Seeds {', '.join(map(str, seeds))} ({len(seeds)}); every scenario {duration:g} s, "
        f"realism nominal, code defaults; commit(s) {'; '.join(commits)}; "
        f"{len(docs)} (scenario, seed, condition) results"
        + (f"; wall {wall_s / 60:.1f} min" if wall_s is not None else "")
        + ".",
        *peer_lines,
        "Every cell: median [95 % bootstrap interval] over the seeds; ratios are formed per seed, "
        "then summarised; (n=k): only k seeds gave a value. ATE: se3-aligned translation RMSE, "
        "mm. The GTSAM peers never get the camera"
        + (
            ""
            if PEERS_CAMERA_ON
            else " (they run camera off only; compare with our camera-off columns)"
        )
        + ".",
        *left_out,
        "",
        "### Causal outputs (ATE, mm)",
        "",
        "filter, isam2_online and fixed_lag_online are causal: each state is estimated by "
        "updates with data up to its time. Two values are calibrated from the log before any "
        "estimator runs and so see later samples: the front end's per-leg contact thresholds "
        "(from the `frontend.calibration.gait_window_s` = 4 s after the first rest) and the back "
        "end's leg-R1 scale (`backend.leg.r1: scatter`, over the whole log). The peers' outputs "
        "are all their current estimates, also gtsam_fixed_lag's and gtsam_combined_fixed_lag's "
        "(GTSAM's legged fixed-lag API exposes only the current state).",
        "",
        *rt.causal_table(cells, scenarios),
        "",
        "### Smoothed outputs (ATE, mm)",
        "",
        "isam2 and batch smooth over the whole log, fixed_lag over its 2-s window (each state as "
        "it leaves it); camera_smoothed is a centred 0.2-s moving average (non-causal). No GTSAM "
        "legged peer gives a smoothed output, so the best peer row is its best current estimate.",
        "",
        *rt.smoothed_table(cells, scenarios),
        "",
        "### Claims",
        "",
        *rt.claims(cells, scenarios),
        *rt.slip_event_lines(cells),
        "",
        "Slip off = the front end's slip detection (with it the slip inflation) and the back "
        "end's Cauchy kernel off; still on: backend.leg.r1 scatter and the per-leg velocity "
        "floor. Pose NEES: keyframe marginals, same se3 alignment as the ATE.",
        "",
        "### Height (z RMSE after position-and-yaw alignment, mm)",
        "",
        *rt.height_table(cells, scenarios),
        "",
        *(
            [
                "### Slip on / off (ATE, mm; slip off is run camera off only)",
                "",
                *rt.slip_table(cells),
                "",
            ]
            if "rocks_slippery_trot" in scenarios
            else []
        ),
        "### XKF resets to the NLO (episodes per run: median [interval], max)",
        "",
        *rt.reset_lines(cells, scenarios),
        "",
        "### Leg model (isam2 ATE, mm)",
        "",
        *rt.leg_model_table(cells, scenarios),
        "",
        "### Ablation: paper mode (`configs/muse_paper.yaml`) vs default (filter ATE, mm)",
        "",
        *rt.ablation_table(cells, scenarios, diffs),
        "",
        *_failure_lines(docs),
    ]
    return "\n".join(lines) + "\n"


def _short(label: str) -> str:
    """A commit label (``hash subject [+ uncommitted changes]``) as ``hash[+dirty]``."""
    head = label.split()[0] if label.split() else "?"
    return f"{head}+dirty" if label.endswith("uncommitted changes") else head


def _failure_lines(docs: Sequence[Mapping[str, Any]]) -> list[str]:
    fails: dict[str, list[str]] = {}
    for d in docs:
        for row, msg in d.get("failures", {}).items():
            fails.setdefault(f"{d['scenario']}, {d['condition']}, {row}", []).append(
                f"seed {d['seed']}: {msg}"
            )
    if not fails:
        return ["No row failed on any seed."]
    return ["### Failures", ""] + [
        f"- {k}: {len(v)} seed(s); {v[0]}" for k, v in sorted(fails.items())
    ]


def main() -> None:
    seeds_txt = os.environ.get("MUSE_BENCH_REPORT_SEEDS", str(N_SEEDS))
    dev = seeds_txt.startswith("dev:")
    seeds = parse_seeds(seeds_txt)
    duration = float(os.environ.get("MUSE_BENCH_REPORT_DURATION", DURATION_S))
    scen_env = os.environ.get("MUSE_BENCH_REPORT_SCENARIOS")
    scenarios = tuple(s.strip() for s in scen_env.split(",")) if scen_env else SCENARIOS
    workers = int(os.environ.get("MUSE_BENCH_WORKERS", "1"))
    peer_env = os.environ.get("MUSE_BENCH_PEER_CONFIG")
    peer_path = Path(peer_env).resolve() if peer_env and peer_env != "none" else None
    if peer_path is None:
        print("peers: the peers.gtsam_<kind> defaults (the frozen sweep choice, issue 15)")
    try:
        from muse_graph.config import config_from_dict

        config_from_dict({"peers": peer_overlay(peer_path)})  # a bad file fails here, once
    except Exception as exc:
        raise SystemExit(f"error: peer config {peer_path}: {exc}") from None
    wall = None
    if not os.environ.get("MUSE_BENCH_FROM_JSON"):
        print(f"report: {len(scenarios)} scenario(s) x {len(seeds)} seed(s), {duration:g} s, "
              f"{workers} worker(s)", flush=True)  # fmt: skip
        wall = run_jobs(scenarios, seeds, duration, peer_path, dev, workers)
    docs = load_docs(scenarios, seeds, dev)
    text = report(docs, scenarios, seeds, duration, wall, skipped_lines(scenarios, seeds, dev))
    out = FIG_DIR / ("report_dev.md" if dev else "report.md")
    out.write_text(text)
    print(text)
    print(f"written: {out}")


if __name__ == "__main__":
    main()
