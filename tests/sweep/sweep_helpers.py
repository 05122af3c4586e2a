"""A small sweep on very short simulated recordings (filter only), for the run tests."""

from __future__ import annotations

import csv
import io
from pathlib import Path

ACC_KEY = "frontend.fusion.acc_noise_density"
RUNTIME_COLUMNS = ("runtime_s", "realtime_factor", "compile_s")


def write_sweep(folder: Path, values: list[float], duration: float = 5.0, name: str = "s") -> Path:
    """A grid of ``values`` x 1 seed over a flat trot of ``duration`` s; returns the file."""
    folder.mkdir(parents=True, exist_ok=True)
    path = folder / f"{name}.yaml"
    path.write_text(
        "set:\n  estimators: [filter]\n"
        f"grid:\n  {ACC_KEY}: [{', '.join(map(str, values))}]\n"
        "recordings:\n"
        f"  - simulate: {{scenario: flat_trot, duration: {duration}}}\n    seeds: [0]\n"
        "metrics: [ate_trans_rmse_m, rpe_trans_rmse_m, vel_rmse_mps, runtime_s]\n"
    )
    return path


def without_runtime(text: str) -> list[list[str]]:
    """CSV rows without the columns that hold timings (they differ from run to run)."""
    rows = list(csv.reader(io.StringIO(text)))
    keep = [i for i, h in enumerate(rows[0]) if not h.startswith(RUNTIME_COLUMNS)]
    return [[r[i] for i in keep] for r in rows]
