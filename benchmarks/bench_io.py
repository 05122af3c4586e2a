"""Write and read speed of every recording format on a 60-s, all-streams recording.

Run with ``python -m benchmarks io``. The recording has the simulator's rates: IMU, joints (12),
feet (4 legs, forces plus contact and label flags) and ground truth at 250 Hz, camera at 200 Hz.
That is 147 000 bag messages. Each figure is the best of 2 runs; "x real time" is the
recording's duration divided by the wall time.
"""

from __future__ import annotations

import shutil
import tempfile
import time
from pathlib import Path

import numpy as np

from muse_graph.geometry import quat_normalize
from muse_graph.io import load_recording, save_recording
from muse_graph.recording import (
    CameraStream,
    FeetStream,
    GroundTruthStream,
    ImuStream,
    JointStream,
    Meta,
    Recording,
)

DURATION_S = 60.0
LEGS = ("FL", "FR", "RL", "RR")
TARGETS = [
    ("csv", "mcap", "rec_csv"),
    ("ros1", "mcap", "rec.bag"),
    ("ros2", "mcap", "rec_mcap"),
    ("ros2", "sqlite3", "rec_sqlite3"),
]


def _recording(duration_s: float, seed: int = 0) -> Recording:
    rng = np.random.default_rng(seed)
    n, m = int(duration_s * 250), int(duration_s * 200)
    t0 = 1_700_000_000_000_000_000
    t = t0 + np.arange(n, dtype=np.int64) * 4_000_000
    tc = t0 + np.arange(m, dtype=np.int64) * 5_000_000
    names = tuple(f"{leg}_{j}_joint" for leg in LEGS for j in ("hip", "thigh", "calf"))

    def flags() -> np.ndarray:
        return rng.random((n, len(LEGS))) < 0.5

    return Recording(
        meta=Meta(legs={leg: f"{leg}_foot" for leg in LEGS}),
        imu=ImuStream(t_ns=t, acc=rng.normal(size=(n, 3)), gyro=rng.normal(size=(n, 3))),
        joints=JointStream(
            t_ns=t,
            names=names,
            q=rng.normal(size=(n, 12)),
            dq=rng.normal(size=(n, 12)),
            tau=rng.normal(size=(n, 12)),
        ),
        feet=FeetStream(
            t_ns=t,
            legs=LEGS,
            force=rng.normal(size=(n, 4, 3)),
            contact=flags(),
            gt_contact=flags(),
            gt_slip=flags(),
        ),
        camera=CameraStream(
            t_ns=tc,
            position=rng.normal(size=(m, 3)),
            quat=quat_normalize(rng.normal(size=(m, 4))),
            lin_vel=rng.normal(size=(m, 3)),
            ang_vel=rng.normal(size=(m, 3)),
            pose_var=rng.random((m, 6)),
        ),
        groundtruth=GroundTruthStream(
            t_ns=t,
            position=rng.normal(size=(n, 3)),
            quat=quat_normalize(rng.normal(size=(n, 4))),
            velocity=rng.normal(size=(n, 3)),
        ),
    )


def _size(path: Path) -> int:
    if path.is_file():
        return path.stat().st_size
    return sum(p.stat().st_size for p in path.rglob("*") if p.is_file())


def main() -> None:
    rec = _recording(DURATION_S)
    print(f"recording: {DURATION_S:.0f} s, all streams (147k bag messages); best of 2 runs")
    print(f"{'format':<16}{'write s':>9}{'x real time':>13}{'read s':>9}{'x real time':>13}"
          f"{'size MB':>9}")  # fmt: skip
    with tempfile.TemporaryDirectory() as tmp:
        for fmt, storage, name in TARGETS:
            out = Path(tmp) / name
            w, r = [], []
            for _ in range(2):
                if out.exists():
                    shutil.rmtree(out) if out.is_dir() else out.unlink()
                t0 = time.perf_counter()
                save_recording(rec, out, fmt, storage)
                t1 = time.perf_counter()
                load_recording(out)
                t2 = time.perf_counter()
                w.append(t1 - t0)
                r.append(t2 - t1)
            label = fmt if fmt != "ros2" else f"ros2 {storage}"
            print(
                f"{label:<16}{min(w):>9.2f}{DURATION_S / min(w):>13.0f}{min(r):>9.2f}"
                f"{DURATION_S / min(r):>13.0f}{_size(out) / 1e6:>9.1f}"
            )


if __name__ == "__main__":
    main()
