"""Issue 8 speed table: every estimator on one core, one subprocess each, against GTSAM's peers.

``python -m benchmarks speed``:
1. rocks_slippery_trot, 60 s, seed 0, ``configs/rocks_slippery.yaml`` (camera, slip; every
   factor type): real-time factor (sequence duration / runtime) by wall and by CPU time, µs per
   IMU sample, ms per keyframe (smoothers) or per contact update (GTSAM smoothers), peak RSS,
   and ratios against the GTSAM legged peers measured in the same run;
2. long_trot 1, 5 and 10 min (defaults): the same per length, to show how cost grows;
3. fixed-lag flatness: median update time over the first and the last minute of 10 min.

Each estimator runs in a fresh ``benchmarks.speed_child`` process pinned to one core
(MUSE_BENCH_CORE, default 0), serially; the filter's result is computed once in this process
and handed to the children, so a smoother's or peer's time excludes the front end (the table
also shows it with the front end added). Writes ``benchmarks/figures/speed.png`` and
``speed.json``. MUSE_BENCH_LENGTHS (default "60,300,600") and MUSE_BENCH_SPEED_DURATION
(rocks length, default 60) shorten the run, MUSE_BENCH_CHILD_TIMEOUT (default 600 s wall) bounds
each child; MUSE_BENCH_FROM_JSON=1 redraws from speed.json.
"""

from __future__ import annotations

import json
import os
import pickle
import platform
import subprocess
import sys
import tempfile
import time
from collections.abc import Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

from benchmarks.harness import ROOT, commit_label, style

FIG_DIR = Path(__file__).parent / "figures"
ESTIMATORS = (
    "baseline",
    "camera",
    "filter",
    "isam2",
    "batch",
    "fixed_lag",
    "gtsam_ekf",
    "gtsam_iekf",
    "gtsam_fixed_lag",
)
SMOOTHERS = ("isam2", "batch", "fixed_lag")
GTSAM_SMOOTHERS = ("gtsam_fixed_lag",)
# Wall budget of one child, s: iSAM2 and batch grow superlinearly on long_trot, and a 10-min
# batch solve on a shared machine takes most of an hour.
CHILD_TIMEOUT_S = float(os.environ.get("MUSE_BENCH_CHILD_TIMEOUT", "600"))
# One core: no BLAS/OpenMP thread pools competing for it (GTSAM's wheel has no TBB).
ONE_THREAD = {
    "MPLBACKEND": "Agg",
    "OMP_NUM_THREADS": "1",
    "OPENBLAS_NUM_THREADS": "1",
    "MKL_NUM_THREADS": "1",
    "NUMBA_NUM_THREADS": "1",
}


def prepare(workdir: Path, scenario: str, duration: float, config: str) -> float:
    """Simulate (through the user cache), run the filter once, pickle both; returns the
    sequence duration, s."""
    from benchmarks.harness import run_filter
    from muse_graph.config import Config, load_config
    from muse_graph.run.experiment import resolve_robot
    from muse_graph.simulate.cache import cached_simulate

    cfg = load_config(ROOT / "configs" / config) if config != "default" else Config()
    rec = cached_simulate(scenario, duration=duration, seed=0, noise=True)
    robot, rec_r = resolve_robot(cfg, rec)
    fr = run_filter(cfg, rec_r, robot)
    workdir.mkdir(parents=True, exist_ok=True)
    with open(workdir / "rec.pkl", "wb") as f:
        pickle.dump(rec, f, protocol=pickle.HIGHEST_PROTOCOL)
    with open(workdir / "filter.pkl", "wb") as f:
        pickle.dump(fr, f, protocol=pickle.HIGHEST_PROTOCOL)
    return rec.duration_s


def run_child(workdir: Path, estimator: str, config: str, core: int) -> dict[str, Any]:
    """One ``speed_child`` process; a failure comes back as {"error": last stderr line}."""
    cmd = [sys.executable, "-m", "benchmarks.speed_child", str(workdir), estimator, config]
    try:
        p = subprocess.run(
            [*cmd, str(core)], capture_output=True, text=True, timeout=CHILD_TIMEOUT_S,
            cwd=ROOT, env={**os.environ, **ONE_THREAD},
        )  # fmt: skip
    except subprocess.TimeoutExpired:
        return {"estimator": estimator, "error": f"timeout after {CHILD_TIMEOUT_S:.0f} s wall"}
    if p.returncode != 0:
        err = [ln for ln in p.stderr.strip().splitlines() if ln.strip()]
        return {"estimator": estimator, "error": err[-1] if err else f"exit {p.returncode}"}
    return dict(json.loads(p.stdout.strip().splitlines()[-1]))


def per_unit(r: Mapping[str, Any], key: str = "runtime_s") -> tuple[float, str]:
    """The row's unit cost: ms per keyframe (smoothers), ms per contact update (GTSAM smoothers)
    or µs per IMU sample (everything else), from its ``key`` time (runtime_s or cpu_s)."""
    if "n_keyframes" in r:
        return 1e3 * r[key] / r["n_keyframes"], "ms/kf"
    if r["estimator"] in GTSAM_SMOOTHERS:
        return 1e3 * r[key] / max(r["n_events"], 1), "ms/upd"
    return 1e6 * r[key] / r["n_imu"], "µs/sample"


def _finished(
    runs: Mapping[float, Sequence[Mapping[str, Any]]], name: str
) -> list[tuple[float, Mapping[str, Any]]]:
    """(length, row) of every run of ``name`` that finished, shortest first."""
    out = []
    for L in sorted(runs):
        r = next((x for x in runs[L] if x["estimator"] == name), None)
        if r is not None and "error" not in r:
            out.append((L, r))
    return out


def _len(seconds: float) -> str:
    """A sequence length for headers: whole minutes as "5 min", else seconds."""
    return f"{seconds / 60:.0f} min" if seconds % 60 == 0 else f"{seconds:g} s"


def _rtf(dur: float, s: float) -> float:
    return dur / s if s > 0 else float("inf")


def front_end_s(rows: Sequence[Mapping[str, Any]], fallback: float) -> float:
    """The pinned filter child's runtime (what a smoother needs first), else ``fallback``."""
    f = next((r for r in rows if r["estimator"] == "filter" and "error" not in r), None)
    return float(f["runtime_s"]) if f else fallback


def main_table(rows: Sequence[Mapping[str, Any]], front_s: float) -> str:
    """Markdown table of one recording's rows (see the module docstring); ``front_s``: the
    front end's runtime added in the "with front end" column."""
    by = {r["estimator"]: r for r in rows if "error" not in r}
    ekf = by.get("gtsam_ekf")
    fl = by.get("gtsam_fixed_lag")
    lines = [
        "| estimator | runtime [s] | RTF (wall) | RTF (CPU) | RTF with front end | unit cost "
        "| peak RSS [MB] | own RSS [MB] | RTF / gtsam_ekf | RTF / gtsam_fixed_lag |",
        "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|",
    ]
    for r in rows:
        name = r["estimator"]
        if "error" in r:
            lines.append(f"| {name} | failed: {r['error']} |" + " |" * 9)
            continue
        dur = r["duration_s"]
        peak, own = r["peak_rss_mb"], r["peak_rss_mb"] - r["rss_before_mb"]
        if name == "baseline":
            lines.append(f"| {name} (imports + inputs) | | | | | | {peak:.0f} | | | |")
            continue
        rt = r["runtime_s"]
        rtf = _rtf(dur, rt)
        cpu = r["cpu_s"]
        with_front = _rtf(dur, rt + front_s) if name in SMOOTHERS else None
        cost, unit = per_unit(r)
        ratio_e = rtf / _rtf(dur, ekf["runtime_s"]) if ekf else float("nan")
        ratio_f = rtf / _rtf(dur, fl["runtime_s"]) if fl else float("nan")
        wf = f"{with_front:.1f}" if with_front is not None else ""
        lines.append(
            f"| {name} | {rt:.2f} | {rtf:.1f} | {_rtf(dur, cpu):.1f} | {wf} | {cost:.3g} {unit} "
            f"| {peak:.0f} | {own:.0f} | {ratio_e:.2f} | {ratio_f:.2f} |"
        )
    return "\n".join(lines)


def scaling_table(runs: Mapping[float, Sequence[Mapping[str, Any]]]) -> str:
    """Wall runtime, CPU time, unit cost by CPU time and peak RSS per estimator for each
    long_trot length, and the CPU unit-cost ratio longest / shortest finished run (1.0 = linear
    growth; CPU time because other jobs share the machine)."""
    lengths = sorted(runs)
    head = " | ".join(f"{_len(L)}: wall s / CPU s / cost (CPU) / RSS MB" for L in lengths)
    lines = [
        f"| estimator | {head} | cost ratio, longest / {_len(lengths[0])} |",
        "|---|" + "---:|" * (len(lengths) + 1),
    ]
    base = [next((x for x in runs[L] if x["estimator"] == "baseline"), {}) for L in lengths]
    lines.append(
        "| baseline | " + " | ".join(f"RSS {b.get('peak_rss_mb', float('nan')):.0f}" for b in base)
        + " | |"
    )  # fmt: skip
    for name in ESTIMATORS[1:]:
        cells = []
        for L in lengths:
            r = next((x for x in runs[L] if x["estimator"] == name), None)
            if r is None or "error" in r:
                cells.append("failed" + (f": {r['error'][:80]}" if r else ""))
                continue
            cost, unit = per_unit(r, "cpu_s")
            cells.append(
                f"{r['runtime_s']:.1f} / {r['cpu_s']:.1f} / {cost:.3g} {unit} / "
                f"{r['peak_rss_mb']:.0f}"
            )
        done = _finished(runs, name)
        ratio = ""
        if len(done) > 1 and done[0][0] == lengths[0]:
            c = per_unit(done[-1][1], "cpu_s")[0] / per_unit(done[0][1], "cpu_s")[0]
            ratio = f"{c:.2f} ({_len(done[-1][0])})"
        lines.append(f"| {name} | " + " | ".join(cells) + f" | {ratio} |")
    return "\n".join(lines)


def flatness(r: Mapping[str, Any], window_s: float = 60.0) -> str | None:
    """Median update time over the first and the last ``window_s`` of a run, ms."""
    if "error" in r or not r.get("update_s"):
        return None
    u = np.asarray(r["update_s"]) * 1e3
    t = np.asarray(r["kf_t_s"])
    if u.size != t.size:
        return None
    first, last = u[t <= window_s], u[t >= t[-1] - window_s]
    return (
        f"{r['estimator']}: median update {np.median(first):.2f} ms in the first minute, "
        f"{np.median(last):.2f} ms in the last (ratio {np.median(last) / np.median(first):.2f})"
    )


def goals(
    rows: Sequence[Mapping[str, Any]], runs: Mapping[float, Sequence[Mapping[str, Any]]]
) -> list[str]:
    """The issue's speed goals, each with the measured value."""
    by = {r["estimator"]: r for r in rows if "error" not in r}
    out = []
    for name, goal in (("filter", 100.0), ("isam2", 20.0)):
        if name in by:
            rtf = _rtf(by[name]["duration_s"], by[name]["runtime_s"])
            verdict = "MET" if rtf >= goal else f"NOT MET ({rtf / goal:.2f} of the goal)"
            out.append(f"{name}: {rtf:.1f}x real time (goal >= {goal:.0f}x): {verdict}")
    if runs:
        lengths = sorted(runs)
        for name in ("filter", "isam2", "batch", "fixed_lag"):
            done = _finished(runs, name)
            if len(done) < 2 or done[0][0] != lengths[0]:
                out.append(f"{name}: linear growth not measurable (runs failed)")
                continue
            ratio = per_unit(done[-1][1], "cpu_s")[0] / per_unit(done[0][1], "cpu_s")[0]
            span = f"{_len(done[-1][0])} / {_len(done[0][0])}"
            verdict = "MET" if ratio <= 1.3 and done[-1][0] == lengths[-1] else "NOT MET"
            missing = [_len(L) for L in lengths if L not in dict(done)]
            note = f"; {', '.join(missing)} did not finish" if missing else ""
            out.append(
                f"{name}: CPU cost per unit {span} = {ratio:.2f} (linear = 1; goal <= 1.3)"
                f"{note}: {verdict}"
            )
    return out


def figure(
    rows: Sequence[Mapping[str, Any]],
    runs: Mapping[float, Sequence[Mapping[str, Any]]],
    path: Path,
    title: str,
) -> None:
    """(a) real-time factor per estimator on the main recording (bars: wall time, the issue's
    definition; marks: CPU time, what the shared machine does not distort); (b) CPU time vs
    long_trot length (CPU because the machine's load changed between lengths)."""
    from matplotlib.ticker import NullFormatter

    from muse_graph.plots.style import DOUBLE_WIDTH_IN, new_figure, paper_style

    with paper_style():
        fig = new_figure(DOUBLE_WIDTH_IN, 2.6)
        ax1, ax2 = fig.subplots(1, 2)
        ok = [r for r in rows if "error" not in r and r["estimator"] != "baseline"]
        names = [r["estimator"] for r in ok]
        rtf = [_rtf(r["duration_s"], r["runtime_s"]) for r in ok]
        colors = [style(n)["color"] for n in names]
        ax1.bar(range(len(ok)), rtf, color=colors, label="wall time")
        cpu = [_rtf(r["duration_s"], r["cpu_s"]) for r in ok]
        ax1.plot(range(len(ok)), cpu, "k_", ms=9, mew=1.2, ls="none", label="CPU time")
        ax1.legend(frameon=False, loc="upper right")
        ax1.set_yscale("log")
        ax1.axhline(1.0, color="k", lw=0.6)
        ax1.set_xticks(range(len(ok)), names, rotation=30, ha="right")
        ax1.set_ylabel("real-time factor (log)")
        ax1.set_title(title)
        ax1.grid(True, axis="y", which="both")
        ax1.set_axisbelow(True)
        lengths = sorted(runs)
        for name in ESTIMATORS[2:]:
            xs, ys = [], []
            for L in lengths:
                r = next((x for x in runs[L] if x["estimator"] == name), None)
                if r is not None and "error" not in r:
                    xs.append(L / 60)
                    ys.append(r["cpu_s"])
            st = style(name)
            ax2.plot(
                xs, ys, marker="o", ms=3, label=st["label"], color=st["color"], ls=st["linestyle"]
            )
        if lengths:
            x = np.array([lengths[0], lengths[-1]]) / 60
            ax2.plot(x, x * 60, color="0.6", lw=0.6, ls=":", label="real time")
        ax2.set_xscale("log")
        ax2.set_yscale("log")
        ax2.set_xticks([L / 60 for L in lengths], [f"{L / 60:g}" for L in lengths])
        ax2.xaxis.set_minor_formatter(NullFormatter())
        ax2.set_xlabel("long_trot length [min]")
        ax2.set_ylabel("CPU time [s]")
        ax2.grid(True, which="both")
        ax2.legend(ncol=2, frameon=False, fontsize=5.5)
        FIG_DIR.mkdir(parents=True, exist_ok=True)
        fig.savefig(path, dpi=200)


def run_all(core: int, main_s: float, lengths: Sequence[float]) -> dict[str, Any]:
    """Every measurement, serially; see the module docstring."""
    doc: dict[str, Any] = {
        "date": datetime.now(UTC).isoformat(timespec="seconds"),
        "commit": commit_label(),
        "host": platform.node(),
        "cpus": os.cpu_count(),
        "core": core,
        "loadavg_start": os.getloadavg(),
    }
    t0 = time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="muse_speed_") as tmp:
        jobs = [("main", "rocks_slippery_trot", main_s, "rocks_slippery.yaml")]
        jobs += [(f"long_{L:.0f}", "long_trot", L, "default") for L in lengths]
        for key, scenario, dur, config in jobs:
            work = Path(tmp) / key
            t = time.perf_counter()
            prepare(work, scenario, dur, config)
            with open(work / "filter.pkl", "rb") as f:
                front_s = float(pickle.load(f).runtime_s)
            print(f"[{key}] inputs ready in {time.perf_counter() - t:.0f} s", flush=True)
            rows = []
            for est in ESTIMATORS:
                r = run_child(work, est, config, core)
                rows.append(r)
                msg = r.get("error") or f"{r['runtime_s']:.2f} s"
                print(f"[{key}] {est}: {msg}", flush=True)
            doc[key] = {"scenario": scenario, "duration": dur, "front_s": front_s, "rows": rows}
            (work / "rec.pkl").unlink()
            (work / "filter.pkl").unlink()
    doc["loadavg_end"] = os.getloadavg()
    doc["wall_s"] = time.perf_counter() - t0
    return doc


def main() -> None:
    core = int(os.environ.get("MUSE_BENCH_CORE", "0"))
    main_s = float(os.environ.get("MUSE_BENCH_SPEED_DURATION", "60"))
    lengths = [float(x) for x in os.environ.get("MUSE_BENCH_LENGTHS", "60,300,600").split(",") if x]
    json_path = FIG_DIR / "speed.json"
    if os.environ.get("MUSE_BENCH_FROM_JSON"):
        doc = json.loads(json_path.read_text())
    else:
        doc = run_all(core, main_s, lengths)
        FIG_DIR.mkdir(parents=True, exist_ok=True)
        json_path.write_text(json.dumps(doc))
    runs = {float(v["duration"]): v["rows"] for k, v in doc.items() if k.startswith("long_")}
    main_doc = doc["main"]
    front_s = front_end_s(main_doc["rows"], main_doc["front_s"])
    print(
        f"speed: one core (cpu {doc['core']}), one process per estimator; {doc['date']}, commit "
        f"{doc['commit']}; load average {doc['loadavg_start'][0]:.2f} -> "
        f"{doc['loadavg_end'][0]:.2f} on {doc['cpus']} CPUs; wall {doc['wall_s']:.0f} s"
    )
    print(
        f"\n{main_doc['scenario']} {main_doc['duration']:.0f} s (front end for the smoothers: "
        f"{front_s:.2f} s, the filter row)\n"
    )
    print(main_table(main_doc["rows"], front_s))
    if runs:
        print("\nlong_trot, cost vs length (baseline: imports + inputs only)\n")
        print(scaling_table(runs))
        longest = runs[max(runs)]
        print("\nflat per-update cost on the longest run:")
        for r in longest:
            if r["estimator"] in ("isam2", "fixed_lag", "gtsam_fixed_lag"):
                line = flatness(r)
                if line:
                    print("- " + line)
    print("\ngoals:")
    for line in goals(main_doc["rows"], runs):
        print("- " + line)
    title = f"{main_doc['scenario']} {main_doc['duration']:.0f} s, one core"
    figure(main_doc["rows"], runs, FIG_DIR / "speed.png", title)
    print(f"\nfigure: {FIG_DIR / 'speed.png'}")


if __name__ == "__main__":
    main()
