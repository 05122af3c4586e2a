"""Issue 8 accuracy table: scenario × estimator over several seeds, mean ± std.

``python -m benchmarks accuracy`` runs every variant of :data:`benchmarks.harness.VARIANTS`
(a shipped config each) on seeds 0..4, prints one markdown table per variant plus the issue's
goals, and writes ``benchmarks/figures/accuracy.png`` and ``accuracy.json`` (every per-seed
number, so the tables can be redrawn with ``MUSE_BENCH_FROM_JSON=1``).

Environment: MUSE_BENCH_SEEDS (default 5), MUSE_BENCH_DURATION (s; default: each scenario's
own length), MUSE_BENCH_WORKERS (processes across recordings, default 2; the accuracy numbers
do not depend on it, timings are measured apart by bench_speed).
"""

from __future__ import annotations

import json
import math
import os
import platform
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from datetime import UTC, datetime
from multiprocessing import get_context
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness import (
    PEERS,
    VARIANTS,
    commit_label,
    run_variant,
    score_outcome,
    style,
    variant_config,
)

FIG_DIR = Path(__file__).parent / "figures"

# metrics.json key, table header
COLUMNS = (
    ("ate_trans_rmse_m", "ATE se3 [m]"),
    ("ate_posyaw_trans_rmse_m", "ATE posyaw [m]"),
    ("ate_rot_rmse_deg", "ATE rot [°]"),
    ("rpe1s_trans_rmse_m", "RPE 1 s [m]"),
    ("rpe_trans_rmse_m", "RPE 1 m [m]"),
    ("drift_pct", "drift [%]"),
    ("vel_rmse_mps", "vel RMSE [m/s]"),
)
ROWS = (
    "camera",
    "filter",
    "isam2",
    "isam2_online",
    "batch",
    "fixed_lag",
    *(p.name for p in PEERS),
)
SMOOTHERS = ("isam2", "batch", "fixed_lag")
FIGURE_ROWS = (
    "camera",
    "filter",
    "isam2",
    "batch",
    "fixed_lag",
    *(p.name for p in PEERS if p.rest_bias_s > 0),
)

# per-seed result: variant -> estimator -> metric -> value
SeedScores = dict[str, dict[str, dict[str, float | None]]]


def _job(scenario: str, seed: int, duration: float | None) -> dict[str, Any]:
    """Simulate one recording and run every variant of its scenario on it."""
    from muse_graph.simulate import simulate

    t0 = time.perf_counter()
    rec = simulate(scenario, duration=duration, seed=seed, noise=True)
    scores: SeedScores = {}
    failures: dict[str, dict[str, str]] = {}
    for v in VARIANTS:
        if v.scenario != scenario:
            continue
        cfg = variant_config(v, seed=seed, duration=duration)
        out = run_variant(v, rec, cfg)
        scores[v.name] = score_outcome(rec, cfg, out)
        failures[v.name] = out.failures
    return {
        "scenario": scenario,
        "seed": seed,
        "duration_s": rec.duration_s,
        "scores": scores,
        "failures": failures,
        "wall_s": time.perf_counter() - t0,
    }


def run_all(seeds: Sequence[int], duration: float | None, workers: int) -> list[dict[str, Any]]:
    """Every (scenario, seed) job, longest scenarios first; results in submission order."""
    scenarios = list(dict.fromkeys(v.scenario for v in VARIANTS))
    # rocks runs three variants: start those first so the workers finish together
    scenarios.sort(key=lambda s: -sum(v.scenario == s for v in VARIANTS))
    jobs = [(s, seed) for s in scenarios for seed in seeds]
    if workers <= 1:
        return [_job(s, seed, duration) for s, seed in jobs]
    with ProcessPoolExecutor(workers, mp_context=get_context("spawn")) as pool:
        futs = [pool.submit(_job, s, seed, duration) for s, seed in jobs]
        return [f.result() for f in futs]


def collect(results: Sequence[Mapping[str, Any]]) -> dict[str, dict[str, dict[str, list[float]]]]:
    """variant -> estimator -> metric -> per-seed values (None and NaN dropped)."""
    out: dict[str, dict[str, dict[str, list[float]]]] = {}
    for r in results:
        for variant, per in r["scores"].items():
            for est, values in per.items():
                for key, val in values.items():
                    if val is None or not math.isfinite(val):
                        continue
                    cell = out.setdefault(variant, {}).setdefault(est, {})
                    cell.setdefault(key, []).append(float(val))
    return out


def mean_std(values: Sequence[float]) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof 1; 0 for a single value)."""
    a = np.asarray(values, dtype=float)
    if a.size == 0:
        return float("nan"), float("nan")
    return float(a.mean()), float(a.std(ddof=1)) if a.size > 1 else 0.0


def _fmt(vals: Sequence[float] | None, key: str, n_seeds: int) -> str:
    if not vals:
        return "—"
    m, s = mean_std(vals)
    digits = 2 if key in ("ate_rot_rmse_deg", "drift_pct") else 3
    if key.endswith("_m") and m < 0.01:
        digits = 4
    txt = f"{m:.{digits}f} ± {s:.{digits}f}"
    return txt if len(vals) == n_seeds else f"{txt} ({len(vals)}/{n_seeds})"


def tables(
    cells: Mapping[str, Mapping[str, Mapping[str, list[float]]]],
    failures: Mapping[str, Mapping[str, list[str]]],
    n_seeds: int,
) -> str:
    """One markdown table per variant (estimators as rows, COLUMNS as columns)."""
    lines: list[str] = []
    for v in VARIANTS:
        per = cells.get(v.name, {})
        lines.append(f"\n#### {v.name}\n")
        lines.append("| estimator | " + " | ".join(h for _, h in COLUMNS) + " |")
        lines.append("|---|" + "---:|" * len(COLUMNS))
        for est in ROWS:
            if est not in per and not failures.get(v.name, {}).get(est):
                continue
            row = [_fmt(per.get(est, {}).get(k), k, n_seeds) for k, _ in COLUMNS]
            lines.append(f"| {est} | " + " | ".join(row) + " |")
        for est, msgs in failures.get(v.name, {}).items():
            if msgs:
                lines.append(f"\n{est} failed on {len(msgs)} seed(s): {msgs[0]}")
    return "\n".join(lines)


def goals(cells: Mapping[str, Mapping[str, Mapping[str, list[float]]]]) -> list[str]:
    """The issue's accuracy goals, each as one line with the measured ratio."""
    key = "ate_trans_rmse_m"
    out = []
    for v in VARIANTS:
        per = cells.get(v.name, {})
        ours = {n: mean_std(per[n][key])[0] for n in SMOOTHERS if per.get(n, {}).get(key)}
        peers = {
            p.name: mean_std(per[p.name][key])[0] for p in PEERS if per.get(p.name, {}).get(key)
        }
        if not ours or not peers:
            out.append(f"{v.name}: not measurable (ours {sorted(ours)}, peers {sorted(peers)})")
            continue
        best = min(ours, key=ours.__getitem__)
        peer = min(peers, key=peers.__getitem__)
        ok = ours[best] < peers[peer]
        out.append(
            f"{v.name}: best smoother {best} {ours[best]:.4f} m vs best peer {peer} "
            f"{peers[peer]:.4f} m -> ratio {ours[best] / peers[peer]:.2f} "
            f"({'MET' if ok else 'NOT MET'})"
        )
    st = cells.get("stairs_crawl", {})
    if st.get("camera", {}).get(key) and st.get("filter", {}).get(key):
        cam, fil = mean_std(st["camera"][key])[0], mean_std(st["filter"][key])[0]
        out.append(
            f"stairs_crawl: camera {cam:.4f} m / filter {fil:.4f} m = {cam / fil:.2f}x "
            f"(goal >= 2x: {'MET' if cam / fil >= 2 else 'NOT MET'})"
        )
    return out


def figure(cells: Mapping[str, Mapping[str, Mapping[str, list[float]]]], path: Path) -> None:
    """Grouped bars (variant groups, one bar per estimator) of ATE se3 and RPE 1 m, mean ± std,
    log scale because the peers' errors are up to ~100x ours."""
    from muse_graph.plots.style import DOUBLE_WIDTH_IN, new_figure, paper_style

    panels = (("ate_trans_rmse_m", "ATE translation, se3 [m]"), ("rpe_trans_rmse_m", "RPE 1 m [m]"))
    groups = [v.name for v in VARIANTS]
    with paper_style():
        fig = new_figure(DOUBLE_WIDTH_IN, 4.6)
        axes = fig.subplots(len(panels), 1, sharex=True)
        width = 0.84 / len(FIGURE_ROWS)
        x = np.arange(len(groups), dtype=float)
        for ax, (key, label) in zip(axes, panels, strict=True):
            for j, est in enumerate(FIGURE_ROWS):
                xs, hs, es = [], [], []
                for g, name in enumerate(groups):
                    vals = cells.get(name, {}).get(est, {}).get(key)
                    if vals:
                        m, s = mean_std(vals)
                        xs.append(x[g] - 0.42 + width * (j + 0.5))
                        hs.append(m)
                        es.append(s)
                st = style(est)
                ax.bar(
                    xs, hs, width * 0.92, yerr=es, color=st["color"], label=st["label"],
                    error_kw={"elinewidth": 0.6, "capsize": 1.2},
                )  # fmt: skip
            ax.set_yscale("log")
            ax.set_ylabel(label)
            ax.grid(True, axis="y", which="both")
            ax.set_axisbelow(True)
        axes[0].legend(loc="lower left", bbox_to_anchor=(0.0, 1.01), ncol=4, frameon=False)
        axes[-1].set_xticks(x, groups)
        FIG_DIR.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=200)


def main() -> None:
    n_seeds = int(os.environ.get("MUSE_BENCH_SEEDS", "5"))
    dur_env = os.environ.get("MUSE_BENCH_DURATION")
    duration = float(dur_env) if dur_env else None
    workers = int(os.environ.get("MUSE_BENCH_WORKERS", "2"))
    json_path = FIG_DIR / "accuracy.json"
    if os.environ.get("MUSE_BENCH_FROM_JSON"):
        doc = json.loads(json_path.read_text())
    else:
        load0 = os.getloadavg()
        t0 = time.perf_counter()
        results = run_all(range(n_seeds), duration, workers)
        doc = {
            "date": datetime.now(UTC).isoformat(timespec="seconds"),
            "commit": commit_label(),
            "host": platform.node(),
            "cpus": os.cpu_count(),
            "workers": workers,
            "loadavg_start": load0,
            "loadavg_end": os.getloadavg(),
            "wall_s": time.perf_counter() - t0,
            "seeds": list(range(n_seeds)),
            "duration": duration,
            "results": results,
        }
        FIG_DIR.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(doc, indent=1))
    results = doc["results"]
    cells = collect(results)
    fails: dict[str, dict[str, list[str]]] = {}
    for r in results:
        for variant, per in r["failures"].items():
            for est, msg in per.items():
                fails.setdefault(variant, {}).setdefault(est, []).append(f"seed {r['seed']}: {msg}")
    n = len(doc["seeds"])
    print(
        f"accuracy: {n} seeds, duration {doc['duration'] or 'scenario default'}, "
        f"{doc['workers']} worker(s); {doc['date']}, commit {doc['commit']}; "
        f"load average {doc['loadavg_start'][0]:.2f} -> {doc['loadavg_end'][0]:.2f}; "
        f"wall {doc['wall_s']:.0f} s"
    )
    print("mean ± std over seeds; '(k/n)': only k seeds gave a value; contact flags: the filter's")
    print(tables(cells, fails, n))
    print("\ngoals:")
    for line in goals(cells):
        print("- " + line)
    figure(cells, FIG_DIR / "accuracy.png")
    print(f"\nfigure: {FIG_DIR / 'accuracy.png'}")


if __name__ == "__main__":
    main()
