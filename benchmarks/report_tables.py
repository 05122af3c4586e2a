"""Tables and claim lines of the report-seed benchmark (``benchmarks/bench_report.py``).

Pure functions of per-seed numbers, so they can be tested on synthetic values and redrawn from
the cached JSON. Every figure is a median over the seeds with its 95 % percentile-bootstrap
interval (:mod:`benchmarks.stats`); every ratio is formed per seed, then summarised. A row that
failed or was not run on a seed is left out of that seed, and the cell says ``n=`` how many
seeds it has.

Cells: ``cells[condition][scenario][row][metric] -> {seed: value}``; condition is
``camera_on`` or ``camera_off``; a row is an estimator name or ``name@variant`` (see
bench_report.py for the variants).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

from benchmarks.stats import Summary, median_ci

Cells = dict[str, dict[str, dict[str, dict[str, dict[int, float]]]]]
PerSeed = Mapping[int, float]

ATE = "ate_trans_rmse_m"
ZRMSE = "ate_z_rmse_m"
CONDITIONS = ("camera_on", "camera_off")
COND_LABEL = {"camera_on": "camera on", "camera_off": "camera off"}
CAUSAL_OURS = ("filter", "isam2_online", "fixed_lag_online")
CAUSAL_PEERS = ("gtsam_ekf", "gtsam_iekf", "gtsam_fixed_lag", "gtsam_combined_fixed_lag")
EKF_PEERS = ("gtsam_ekf", "gtsam_iekf")
SMOOTHER_PEERS = ("gtsam_fixed_lag", "gtsam_combined_fixed_lag")
SMOOTHED_OURS = ("isam2", "batch", "fixed_lag")
CAMERA_ROWS = ("camera", "camera_smoothed")
PAPER = "@paper"
SLIP_OFF = "@slip_off"
LEG_MODELS = ("velocity", "foothold", "both")


def collect(docs: Iterable[Mapping[str, Any]]) -> Cells:
    """Per-(scenario, seed, condition) result documents -> cells (None and NaN dropped)."""
    out: Cells = {}
    for d in docs:
        per = out.setdefault(d["condition"], {}).setdefault(d["scenario"], {})
        for row, values in d["scores"].items():
            for key, val in values.items():
                if val is None or not math.isfinite(float(val)):
                    continue
                per.setdefault(row, {}).setdefault(key, {})[int(d["seed"])] = float(val)
    return out


def values(cells: Cells, cond: str, scen: str, row: str, key: str = ATE) -> dict[int, float]:
    """{seed: value} of one cell ({} when absent)."""
    return dict(cells.get(cond, {}).get(scen, {}).get(row, {}).get(key, {}))


def summary(v: PerSeed) -> Summary | None:
    """Median and interval of the per-seed values, None without any."""
    return median_ci(list(v.values())) if v else None


def ratios(num: PerSeed, den: PerSeed) -> dict[int, float]:
    """num[s] / den[s] on the seeds both have (a seed only one has is left out)."""
    return {s: num[s] / den[s] for s in sorted(set(num) & set(den)) if den[s] != 0}


def fmt(s: Summary | None, scale: float = 1.0, digits: int = 1) -> str:
    """``median [lo, hi]`` times ``scale``, or an em dash."""
    if s is None:
        return "—"
    f = f"{{:.{digits}f}}"
    return f"{f.format(s.median * scale)} [{f.format(s.lo * scale)}, {f.format(s.hi * scale)}]"


def fmt_n(s: Summary | None, scale: float = 1.0, digits: int = 1, n_all: int = 0) -> str:
    """:func:`fmt` plus ``(n=k)`` when fewer than ``n_all`` seeds gave a value."""
    txt = fmt(s, scale, digits)
    return f"{txt} (n={s.n})" if s is not None and s.n < n_all else txt


def best_by_median(
    cells: Cells, cond: str, scen: str, rows: Sequence[str], key: str = ATE
) -> str | None:
    """The row among ``rows`` with the lowest median of ``key`` (None if none has values).
    The pair compared in a claim is chosen by median, then its ratio formed per seed."""
    meds = {r: summary(values(cells, cond, scen, r, key)) for r in rows}
    have = {r: s.median for r, s in meds.items() if s is not None}
    return min(have, key=have.__getitem__) if have else None


def n_seeds(cells: Cells) -> int:
    """Largest number of seeds any cell has (the run's seed count)."""
    n = 0
    for per_s in cells.values():
        for per_r in per_s.values():
            for per_k in per_r.values():
                for v in per_k.values():
                    n = max(n, len(v))
    return n


def columns(scenarios: Sequence[str]) -> list[tuple[str, str]]:
    """(condition, scenario) column order: every scenario camera on, then camera off."""
    return [(c, s) for c in CONDITIONS for s in scenarios]


def _header(scenarios: Sequence[str], first: str) -> list[str]:
    cols = columns(scenarios)
    head = f"| {first} | " + " | ".join(f"{s}, {COND_LABEL[c]}" for c, s in cols) + " |"
    return [head, "|---|" + "---:|" * len(cols)]


def metric_table(
    cells: Cells,
    scenarios: Sequence[str],
    rows: Sequence[tuple[str, str]],
    key: str = ATE,
    scale: float = 1e3,
    first: str = "estimator",
) -> list[str]:
    """Markdown table: one line per (label, row), one column per (condition, scenario); each
    cell the median [95 % interval] of ``key`` times ``scale``."""
    n_all = n_seeds(cells)
    lines = _header(scenarios, first)
    for label, row in rows:
        cells_txt = [
            fmt_n(summary(values(cells, c, s, row, key)), scale, n_all=n_all)
            for c, s in columns(scenarios)
        ]
        if all(t == "—" for t in cells_txt):
            continue
        lines.append(f"| {label} | " + " | ".join(cells_txt) + " |")
    return lines


def ratio_row(
    cells: Cells, scenarios: Sequence[str], label: str, num: Sequence[str], den: Sequence[str]
) -> str:
    """A table line of per-seed ratios best(num) / best(den) in each column, each side the
    row with the lowest median there (named in the cell)."""
    out = []
    for c, s in columns(scenarios):
        a, b = best_by_median(cells, c, s, num), best_by_median(cells, c, s, den)
        if a is None or b is None:
            out.append("—")
            continue
        r = summary(ratios(values(cells, c, s, a), values(cells, c, s, b)))
        names = f" ({a}/{b})" if len(num) > 1 or len(den) > 1 else ""
        out.append(fmt(r, 1.0, 2) + names)
    return f"| {label} | " + " | ".join(out) + " |"


def causal_table(cells: Cells, scenarios: Sequence[str]) -> list[str]:
    """Causal outputs: ours (filter, isam2_online, fixed_lag_online) against GTSAM's EKF, IEKF
    and the two fixed-lag smoothers' current estimates; ATE se3 in mm."""
    rows = [(r, r) for r in (*CAUSAL_OURS, *CAUSAL_PEERS)]
    lines = metric_table(cells, scenarios, rows)
    lines.append(ratio_row(cells, scenarios, "best ours / best peer", CAUSAL_OURS, CAUSAL_PEERS))
    return lines


def smoothed_table(cells: Cells, scenarios: Sequence[str]) -> list[str]:
    """Smoothed outputs (isam2, batch, fixed_lag) and the camera baselines against the best
    output a peer gives (its current estimate: no GTSAM legged peer has a smoothed one)."""
    rows = [(r, r) for r in (*CAMERA_ROWS, *SMOOTHED_OURS, *CAUSAL_PEERS)]
    lines = metric_table(cells, scenarios, rows)
    lines.append(ratio_row(cells, scenarios, "best ours / best peer", SMOOTHED_OURS, CAUSAL_PEERS))
    return lines


def leg_model_table(cells: Cells, scenarios: Sequence[str]) -> list[str]:
    """isam2 ATE with ``backend.leg.model`` velocity (the default rows), foothold and both."""
    rows = [("velocity", "isam2"), ("foothold", "isam2@foothold"), ("both", "isam2@both")]
    lines = metric_table(cells, scenarios, rows, first="leg model (isam2)")
    for m in ("foothold", "both"):
        lines.append(ratio_row(cells, scenarios, f"{m} / velocity", [f"isam2@{m}"], ["isam2"]))
    return lines


def height_table(cells: Cells, scenarios: Sequence[str]) -> list[str]:
    """z RMSE (posyaw alignment) of the camera baselines, the filter in both modes and isam2:
    the filter should not follow the camera's vertical drift (issue 17)."""
    rows = [(r, r) for r in (*CAMERA_ROWS, "filter", f"filter{PAPER}", "isam2")]
    return metric_table(cells, scenarios, rows, key=ZRMSE)


def slip_table(cells: Cells) -> list[str]:
    """Rocks: ATE with every slip mechanism on (the default rows) and off, both front ends."""
    rows = [
        ("filter, slip on", "filter"),
        ("filter, slip off", f"filter{SLIP_OFF}"),
        ("filter paper mode, slip on", f"filter{PAPER}"),
        ("filter paper mode, slip off", f"filter{PAPER}+slip_off"),
        ("isam2, slip on", "isam2"),
        ("isam2, slip off", f"isam2{SLIP_OFF}"),
    ]
    return metric_table(cells, ["rocks_slippery_trot"], rows, first="rocks_slippery_trot")


def ablation_table(cells: Cells, scenarios: Sequence[str], differences: Sequence[str]) -> list[str]:
    """Filter ATE in paper mode, the default, and the default with one paper setting each."""
    rows = [("default", "filter"), ("paper mode", f"filter{PAPER}")]
    rows += [(f"default + paper `{d}`", f"filter@abl:{d}") for d in differences]
    return metric_table(cells, scenarios, rows, first="front end")


# ---- claims ------------------------------------------------------------------------------------


def verdict(ok: bool | None) -> str:
    return "n/a" if ok is None else ("PASS" if ok else "MISS")


def ratio_claim(
    cells: Cells,
    cond: str,
    scen: str,
    num: str,
    den: str,
    limit: float,
    what: str,
) -> str:
    """``what``: PASS when the median of the per-seed num/den ATE ratios is ≤ limit."""
    r = summary(ratios(values(cells, cond, scen, num), values(cells, cond, scen, den)))
    if r is None:
        return f"- n/a: {what}: no seed has both {num} and {den}"
    return (
        f"- {verdict(r.median <= limit)}: {what}: {num}/{den} ATE median {fmt(r, 1.0, 2)} "
        f"(≤ {limit:g}; n={r.n})"
    )


def stairs_claim(cells: Cells, filt: str, cam: str, mode: str) -> str:
    """Stairs, camera on: filter/camera ATE median ≤ 0.5 and the filter's z RMSE ≤ the
    camera's on ≥ 90 % of the seeds."""
    c, s = "camera_on", "stairs_crawl"
    r = summary(ratios(values(cells, c, s, filt), values(cells, c, s, cam)))
    zf, zc = values(cells, c, s, filt, ZRMSE), values(cells, c, s, cam, ZRMSE)
    common = sorted(set(zf) & set(zc))
    if r is None or not common:
        return f"- n/a: stairs ({mode}) vs {cam}: no seed has both"
    share = sum(zf[k] <= zc[k] for k in common) / len(common)
    ok = r.median <= 0.5 and share >= 0.9
    return (
        f"- {verdict(ok)}: stairs, camera on, {mode}: filter/{cam} ATE median "
        f"{fmt(r, 1.0, 2)} (≤ 0.5) and filter z RMSE ≤ {cam}'s on {share:.0%} of "
        f"{len(common)} seeds (≥ 90 %)"
    )


def best_pair_claim(
    cells: Cells,
    cond: str,
    scen: str,
    ours: Sequence[str],
    peers: Sequence[str],
    what: str,
) -> str:
    """best(ours)/best(peers) ≤ 1, each side the row with the lowest median."""
    a, b = best_by_median(cells, cond, scen, ours), best_by_median(cells, cond, scen, peers)
    if a is None or b is None:
        return f"- n/a: {what}: ours {a}, peer {b}"
    return ratio_claim(cells, cond, scen, a, b, 1.0, what)


def band_claim(
    cells: Cells, cond: str, scen: str, row: str, key: str, lo: float, hi: float, what: str
) -> str:
    """The median of ``key`` lies in [lo, hi]."""
    s = summary(values(cells, cond, scen, row, key))
    if s is None:
        return f"- n/a: {what}: no {key} for {row}"
    ok = lo <= s.median <= hi
    return f"- {verdict(ok)}: {what}: median {fmt(s, 1.0, 2)} (in [{lo:g}, {hi:g}]; n={s.n})"


def claims(cells: Cells, scenarios: Sequence[str]) -> list[str]:
    """Every claim line of issues 15, 17, 18 and 19 that these runs can decide."""
    out: list[str] = []
    if "stairs_crawl" in scenarios:
        for mode, filt in (("default", "filter"), ("paper mode", f"filter{PAPER}")):
            for cam in CAMERA_ROWS:
                out.append(stairs_claim(cells, filt, cam, mode))
    if "rocks_slippery_trot" in scenarios:
        for mode, on, off in (
            ("default", "filter", f"filter{SLIP_OFF}"),
            ("paper mode", f"filter{PAPER}", f"filter{PAPER}+slip_off"),
        ):
            what = f"rocks, camera off, {mode}: slip on ≤ 0.7× slip off"
            out.append(ratio_claim(cells, "camera_off", "rocks_slippery_trot", on, off, 0.7, what))
    for c, s in columns(scenarios):
        where = f"{s}, {COND_LABEL[c]}"
        out.append(
            ratio_claim(cells, c, s, "isam2", "filter", 0.7, f"{where}: isam2 ≤ 0.7× filter")
        )
        out.append(
            ratio_claim(cells, c, s, "batch", "isam2", 1.05, f"{where}: batch ≤ 1.05× isam2")
        )
    for s in scenarios:
        where = f"{s}, camera off"
        out.append(
            best_pair_claim(
                cells, "camera_off", s, SMOOTHED_OURS, SMOOTHER_PEERS,
                f"{where}: best smoother ≤ best tuned smoother-type peer",
            )
        )  # fmt: skip
        out.append(
            best_pair_claim(
                cells, "camera_off", s, ["isam2_online"], EKF_PEERS,
                f"{where}: isam2_online ≤ best tuned EKF/IEKF",
            )
        )  # fmt: skip
    for c, s in columns(scenarios):
        where = f"{s}, {COND_LABEL[c]}"
        out.append(
            band_claim(cells, c, s, "filter", "nees_mean", 1.5, 6.0,
                       f"{where}: filter position NEES (3 dof) in [0.5, 2]×3")
        )  # fmt: skip
        out.append(
            band_claim(cells, c, s, "filter", "nees_origin", 1.5, 6.0,
                       f"{where}: filter position NEES (3 dof), first pose aligned, in [0.5, 2]×3")
        )  # fmt: skip
        out.append(
            band_claim(cells, c, s, "batch", "pose_nees6", 3.0, 12.0,
                       f"{where}: batch keyframe pose NEES (6 dof) in [0.5, 2]×6")
        )  # fmt: skip
        out.append(
            band_claim(cells, c, s, "batch", "pose_nees6_origin", 3.0, 12.0,
                       f"{where}: batch keyframe pose NEES (6 dof), first pose aligned, in "
                       "[0.5, 2]×6")
        )  # fmt: skip
    return out


def reset_lines(cells: Cells, scenarios: Sequence[str]) -> list[str]:
    """XKF resets to the NLO per run (episodes; steps), median [interval] and max over seeds."""
    lines = ["| front end | " + " | ".join(f"{s}, {COND_LABEL[c]}" for c, s in columns(scenarios))
             + " |", "|---|" + "---:|" * len(columns(scenarios))]  # fmt: skip
    for label, row in (("default", "filter"), ("paper mode", f"filter{PAPER}")):
        cols = []
        for c, s in columns(scenarios):
            ep = values(cells, c, s, row, "xkf_reset_episodes")
            st = values(cells, c, s, row, "xkf_reset_steps")
            if not ep:
                cols.append("—")
                continue
            cols.append(
                f"{fmt(summary(ep), 1.0, 0)}, max {max(ep.values()):.0f}; "
                f"steps max {max(st.values(), default=0):.0f}"
            )
        lines.append(f"| {label} | " + " | ".join(cols) + " |")
    return lines


def slip_event_lines(cells: Cells) -> list[str]:
    """Issue 18's per-event slip precision / recall (bench_slip_events.figures) on rocks."""
    out = []
    for key, goal, what in (("event_p", 0.9, "precision"), ("event_r", 0.8, "recall")):
        s = summary(values(cells, "camera_off", "rocks_slippery_trot", "slip_events", key))
        if s is None:
            out.append(f"- n/a: slip events {what}: not measured")
            continue
        out.append(
            f"- {verdict(s.median >= goal)}: rocks slippery sheet, per-event slip {what} "
            f"median {fmt(s, 1.0, 2)} (≥ {goal:g}; n={s.n})"
        )
    return out
