"""Development script: SEROW's real Unitree Go1 log -> a muse-graph CSV folder OUTSIDE the repo.

    .venv/bin/python benchmarks/convert_go1.py OUT [--src PATH/go1.csv]

The log (``shared/real/serow_go1/go1.csv``, from mrsp/serow at b2e0d0b) is **GPL-3.0**: it is
read from ``../shared`` at run time and never copied into the project, and neither is anything
made from it. OUT must lie outside the repository (e.g. a temp dir). Without the log the script
prints why and exits 0, so ``make bench`` works on a checkout without ``../shared``.

The conversion (``../shared/real/README.md`` gives the columns):

- ``Time(s)`` (s, rounded to 0.1 ms) -> int64 ns on the 0.1-ms grid, exactly; 400 Hz.
- ``BaseA*`` (specific force, m/s²) and ``BaseW*`` (rad/s) are in the base frame (identity
  mounting in SEROW's go1.json): ``T_b_imu`` = identity.
- ``JointPos{FR,FL,RR,RL}_{hip,thigh,calf}`` (rad) -> ``q_FR_hip_joint`` … (the URDF names). The
  log has no joint velocities and no torques, so ``joints.csv`` has q only.
- ``{FR,FL,RR,RL}_Force`` are raw foot-sensor counts (about −6 … 1136), **kept as counts** in
  ``fz_<leg>`` (normal-force-only feet): the estimators must cope (issue 18). SEROW maps them as
  f = clamp((c + 6)·m g / (m g + 24), 0, m g), m = 12 kg; we do not.
- ``robot: go1``: muse-graph's built-in example-robot-data model (BSD), never SEROW's GPL URDF;
  legs FL, FR, RL, RR with feet ``{leg}_foot``.
"""

from __future__ import annotations

import argparse
import os
import sys
from pathlib import Path

import numpy as np

from muse_graph.errors import MuseGraphError
from muse_graph.recording import FeetStream, ImuStream, JointStream, Meta, Recording

ROOT = Path(__file__).resolve().parents[1]
LEGS = ("FL", "FR", "RL", "RR")  # the built-in go1 model's order
LOG_LEGS = ("FR", "FL", "RR", "RL")  # the log's column order
SEGMENTS = ("hip", "thigh", "calf")
RELATIVE = Path("real") / "serow_go1" / "go1.csv"


def default_source() -> Path | None:
    """The Go1 log: $MUSE_GRAPH_SHARED/real/serow_go1/go1.csv, else ``shared/`` beside the
    checkout or one level up (a worktree under /work/wt sees /work/shared); None if absent."""
    env = os.environ.get("MUSE_GRAPH_SHARED")
    roots = [Path(env)] if env else [ROOT.parent / "shared", ROOT.parent.parent / "shared"]
    for r in roots:
        if (r / RELATIVE).is_file():
            return r / RELATIVE
    return None


def load_go1(src: Path) -> Recording:
    """Read SEROW's go1.csv into a Recording (in memory; see the module docstring).

    Returns imu (N, 3) base-frame specific force and rate, joints q (N, 12) in the go1 model's
    joint order, feet normal_force (N, 4) raw counts in LEGS order, no ground truth.
    """
    with open(src, encoding="utf-8") as fh:
        header = fh.readline().strip().split(",")
    data = np.loadtxt(src, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != len(header):
        raise MuseGraphError(f"{src}: {data.shape[1]} values per row, {len(header)} columns")
    col = {name: data[:, i] for i, name in enumerate(header)}
    need = ["Time(s)", *(f"Base{a}{x}" for a in "AW" for x in "xyz")]
    need += [f"{leg}_Force" for leg in LOG_LEGS]
    need += [f"JointPos{leg}_{s}" for leg in LOG_LEGS for s in SEGMENTS]
    missing = [c for c in need if c not in col]
    if missing:
        raise MuseGraphError(f"{src}: missing columns {missing}")
    t_ns = np.round(col["Time(s)"] * 1e4).astype(np.int64) * 100_000  # the 0.1-ms grid
    acc = np.column_stack([col[f"BaseA{x}"] for x in "xyz"])
    gyro = np.column_stack([col[f"BaseW{x}"] for x in "xyz"])
    names = tuple(f"{leg}_{s}_joint" for leg in LEGS for s in SEGMENTS)
    q = np.column_stack([col[f"JointPos{leg}_{s}"] for leg in LEGS for s in SEGMENTS])
    counts = np.column_stack([col[f"{leg}_Force"] for leg in LEGS])
    meta = Meta(
        sequence="serow_go1",
        robot="go1",
        legs={leg: f"{leg}_foot" for leg in LEGS},
        extra={
            "source": "mrsp/serow b2e0d0b evaluation/unit_tests/data/go1.csv (GPL-3.0)",
            "foot_force_units": "raw sensor counts, not N",
        },
    )
    return Recording(
        meta=meta,
        imu=ImuStream(t_ns=t_ns, acc=acc, gyro=gyro),
        joints=JointStream(t_ns=t_ns, names=names, q=q),
        feet=FeetStream(t_ns=t_ns, legs=LEGS, normal_force=counts),
    )


def _inside_repo(path: Path) -> bool:
    p = path.resolve()
    return p == ROOT or ROOT in p.parents


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("out", type=Path, help="new CSV folder, outside the repository")
    ap.add_argument("--src", type=Path, default=None, help="go1.csv (default: ../shared/...)")
    args = ap.parse_args(argv)
    src = args.src or default_source()
    if src is None or not src.is_file():
        print(f"skipped: the Go1 log is not there ({src or '../shared/' + str(RELATIVE)})")
        return 0
    if _inside_repo(args.out):
        print(f"error: {args.out} is inside the repository; the Go1 log is GPL-3", file=sys.stderr)
        return 2
    from muse_graph.io import save_recording

    try:
        rec = load_go1(src)
        save_recording(rec, args.out, "csv")
    except (MuseGraphError, OSError, ValueError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(f"wrote {args.out}: {len(rec.imu)} samples, {rec.duration_s:.1f} s, robot go1")
    return 0


if __name__ == "__main__":
    sys.exit(main())
