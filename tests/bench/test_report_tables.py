"""The report-seed tables and claims (benchmarks/report_tables.py) on synthetic per-seed
numbers whose medians and ratios are known by construction."""

from __future__ import annotations

from typing import Any

import pytest

from benchmarks import report_tables as rt
from benchmarks.bench_report import parse_seeds
from benchmarks.seeds import REPORT_SEEDS

SEEDS = list(range(1000, 1011))  # 11 seeds: the median is the 6th value


def _docs(rows: dict[tuple[str, str, str], dict[str, list[float]]]) -> list[dict[str, Any]]:
    """{(condition, scenario, row): {metric: 11 per-seed values}} -> result documents."""
    docs: dict[tuple[str, str, int], dict[str, Any]] = {}
    for (cond, scen, row), metrics in rows.items():
        for i, seed in enumerate(SEEDS):
            d = docs.setdefault(
                (cond, scen, seed),
                {"condition": cond, "scenario": scen, "seed": seed, "scores": {}},
            )
            d["scores"][row] = {k: v[i] for k, v in metrics.items()}
    return list(docs.values())


def _lin(a: float, step: float) -> list[float]:
    """11 values a, a+step, ..., whose median is a + 5 step (in shuffled seed order)."""
    v = [a + step * i for i in range(11)]
    return v[5:] + v[:5]


@pytest.fixture()
def cells() -> rt.Cells:
    cam = _lin(0.010, 0.001)  # camera ATE: median 15 mm
    rows: dict[tuple[str, str, str], dict[str, list[float]]] = {
        ("camera_on", "stairs_crawl", "camera"): {rt.ATE: cam, rt.ZRMSE: [0.01] * 11},
        # filter = 0.4 x camera on every seed; z better on 10 of 11 seeds (91 %)
        ("camera_on", "stairs_crawl", "filter"): {
            rt.ATE: [0.4 * c for c in cam],
            rt.ZRMSE: [0.005] * 10 + [0.02],
            "nees_mean": _lin(1.0, 0.5),  # median 3.5: inside [1.5, 6]
            "nees_origin": _lin(5.0, 0.5),  # median 7.5: outside [1.5, 6]
        },
        ("camera_on", "stairs_crawl", "camera_smoothed"): {
            rt.ATE: [0.6 * c for c in cam],  # filter / camera_smoothed = 0.667 > 0.5
            rt.ZRMSE: [0.01] * 11,
        },
        ("camera_on", "stairs_crawl", "isam2"): {rt.ATE: [0.3 * c for c in cam]},  # 0.75x filter
        ("camera_on", "stairs_crawl", "batch"): {
            rt.ATE: [0.3 * c * 1.04 for c in cam],
            "pose_nees6": _lin(10.0, 1.0),  # median 15: outside [3, 12]
            "pose_nees6_origin": _lin(1.0, 1.0),  # median 6: inside [3, 12]
        },
    }
    return rt.collect(_docs(rows))


def test_median_and_interval_of_known_values(cells: rt.Cells) -> None:
    s = rt.summary(rt.values(cells, "camera_on", "stairs_crawl", "camera"))
    assert s is not None and s.n == 11, "11 seeds"
    assert s.median == pytest.approx(0.015, abs=1e-12), f"median {s.median}"
    assert 0.010 <= s.lo <= s.median <= s.hi <= 0.020, f"interval [{s.lo}, {s.hi}]"


def test_ratio_is_per_seed(cells: rt.Cells) -> None:
    f = rt.values(cells, "camera_on", "stairs_crawl", "filter")
    c = rt.values(cells, "camera_on", "stairs_crawl", "camera")
    r = rt.summary(rt.ratios(f, c))
    assert r is not None and r.median == pytest.approx(0.4, abs=1e-12), "per-seed ratio 0.4"
    assert r.hi - r.lo < 1e-12, "a constant per-seed ratio has a zero-width interval"


def test_claim_verdicts(cells: rt.Cells) -> None:
    lines = rt.claims(cells, ["stairs_crawl"])

    def line(sub: str) -> str:
        hits = [ln for ln in lines if sub in ln]
        assert len(hits) == 1, f"{sub!r}: {hits}"
        return hits[0]

    stairs_cam = line("default: filter/camera ATE")
    assert stairs_cam.startswith("- PASS") and "91% of 11" in stairs_cam, stairs_cam
    stairs_sm = line("default: filter/camera_smoothed ATE")
    assert stairs_sm.startswith("- MISS") and "0.67" in stairs_sm, stairs_sm
    paper = line("stairs (paper mode) vs camera:")
    assert paper.startswith("- n/a"), f"no paper rows given, so n/a: {paper}"
    iso = line("camera on: isam2 ≤ 0.7× filter")
    assert iso.startswith("- MISS") and "0.75" in iso, iso
    bat = line("camera on: batch ≤ 1.05× isam2")
    assert bat.startswith("- PASS") and "1.04" in bat, bat
    nees = line("camera on: filter position NEES (3 dof) in")
    assert nees.startswith("- PASS") and "3.50" in nees, nees
    own = line("camera on: filter position NEES (3 dof), first pose aligned")
    assert own.startswith("- MISS") and "7.50" in own, own
    pose = line("camera on: batch keyframe pose NEES (6 dof) in")
    assert pose.startswith("- MISS") and "15.00" in pose, pose
    pose_own = line("camera on: batch keyframe pose NEES (6 dof), first pose aligned")
    assert pose_own.startswith("- PASS") and "6.00" in pose_own, pose_own
    peer = line("camera off: best smoother ≤ best tuned smoother-type peer")
    assert peer.startswith("- n/a"), f"no camera-off rows: {peer}"


def test_table_cells_and_missing_seeds(cells: rt.Cells) -> None:
    lines = rt.smoothed_table(cells, ["stairs_crawl"])
    cam = next(ln for ln in lines if ln.startswith("| camera |"))
    assert "15.0 [" in cam, f"camera median 15 mm: {cam}"
    assert not any(ln.startswith("| gtsam_ekf") for ln in lines), "rows without values are left out"
    docs = []
    for seed in SEEDS:
        scores: dict[str, Any] = {"filter": {rt.ATE: 0.01}}
        if seed < 1005:  # isam2 on 5 of the 11 seeds only
            scores["isam2"] = {rt.ATE: 0.005}
        docs.append({"condition": "camera_on", "scenario": "flat_trot", "seed": seed,
                     "scores": scores})  # fmt: skip
    c2 = rt.collect(docs)
    row = next(
        ln for ln in rt.metric_table(c2, ["flat_trot"], [("isam2", "isam2")]) if "isam2" in ln
    )
    assert "(n=5)" in row, f"5 of 11 seeds: {row}"
    r = rt.summary(rt.ratios(rt.values(c2, "camera_on", "flat_trot", "isam2"),
                             rt.values(c2, "camera_on", "flat_trot", "filter")))  # fmt: skip
    assert r is not None and r.n == 5 and r.median == pytest.approx(0.5), "ratio on common seeds"


def test_seed_spec() -> None:
    assert parse_seeds("10") == list(REPORT_SEEDS[:10]), "N: the first N report seeds"
    assert parse_seeds("dev:0,3") == [0, 3], "dev seeds"
    with pytest.raises(ValueError, match="not dev seeds"):
        parse_seeds("dev:1000")
    with pytest.raises(ValueError, match="not report seeds"):
        parse_seeds("3,4")
