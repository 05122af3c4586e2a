"""A run folder (docs/interfaces.md §4): atomic creation, ``metrics.json``, ``metrics.csv``, config.

The folder is built in a temporary sibling and renamed into place only when everything is
written, so a failed or interrupted run (Ctrl-C included) leaves no half-written folder.
"""

from __future__ import annotations

import contextlib
import csv
import datetime as _dt
import json
import math
import os
import shutil
import tempfile
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

import yaml

from muse_graph.errors import ConfigError

# Per-estimator keys of metrics.json, in docs/interfaces.md §5 order (names never change meaning).
ESTIMATOR_METRIC_KEYS: tuple[str, ...] = (
    "ate_trans_rmse_m",
    "ate_rot_rmse_deg",
    "ate_posyaw_trans_rmse_m",
    "ate_z_rmse_m",
    "rpe_trans_rmse_m",
    "rpe_rot_rmse_deg",
    "rpe1s_trans_rmse_m",
    "drift_pct",
    "vel_rmse_mps",
    "nees_mean",
    "runtime_s",
    "realtime_factor",
    "compile_s",
)
TOP_LEVEL_KEYS: tuple[str, ...] = (
    "sequence",
    "duration_s",
    "settings",
    "warnings",
    "estimators",
    "failures",
)


def default_out_dir(config_path: Path | None, now: _dt.datetime | None = None) -> Path:
    """``results/<config stem>_<YYYYmmdd-HHMMSS>`` relative to the working directory."""
    stem = Path(config_path).stem if config_path is not None else "run"
    stamp = (now or _dt.datetime.now()).strftime("%Y%m%d-%H%M%S")
    return Path("results") / f"{stem}_{stamp}"


def check_out_dir(out: Path, force: bool) -> None:
    """Refuse an existing ``out`` unless ``force``; it must never be a file."""
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise ConfigError(f"output path {out} exists and is not a folder")
    if out.exists() and not force:
        raise ConfigError(f"output folder {out} exists; pass --force to replace it")


@contextlib.contextmanager
def atomic_run_dir(out: Path, force: bool = False) -> Iterator[Path]:
    """Yield a temporary folder that becomes ``out`` when the block finishes without error.

    On any exception, KeyboardInterrupt included, the temporary folder is removed, parent folders
    this function created are removed again, and an existing ``out`` (``force``) stays untouched.
    """
    out = Path(out)
    check_out_dir(out, force)
    created: list[Path] = []
    parent = out.parent.absolute()
    while not parent.exists():
        created.append(parent)
        parent = parent.parent
    out.parent.mkdir(parents=True, exist_ok=True)
    tmp = Path(tempfile.mkdtemp(prefix=f".{out.name}.tmp-", dir=out.parent))
    try:
        yield tmp
        check_out_dir(out, force)  # someone may have created it meanwhile
        if out.exists():
            old = out.with_name(f".{out.name}.old-{os.getpid()}")
            out.rename(old)
            tmp.rename(out)
            shutil.rmtree(old, ignore_errors=True)
        else:
            tmp.rename(out)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        for d in created:  # innermost first
            with contextlib.suppress(OSError):
                d.rmdir()
        raise


def _clean(value: Any) -> Any:
    """JSON-safe copy: NaN and inf become null, numpy scalars become Python numbers."""
    if isinstance(value, Mapping):
        return {str(k): _clean(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_clean(v) for v in value]
    if hasattr(value, "item") and callable(value.item):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def metrics_document(
    sequence: str,
    duration_s: float,
    settings: Mapping[str, Any],
    warnings: Sequence[str],
    estimators: Mapping[str, Mapping[str, float | None]],
    failures: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The ``metrics.json`` document, with every documented per-estimator key (null if unknown)
    and ``failures``: estimator name -> one-line reason of each estimator that failed while
    others succeeded (a partial run, exit code 3; empty for a complete run).

    Raises ValueError for a per-estimator key that is not documented (a programming error).
    """
    per: dict[str, dict[str, float | None]] = {}
    for name, values in estimators.items():
        extra = set(values) - set(ESTIMATOR_METRIC_KEYS)
        if extra:
            raise ValueError(f"undocumented metrics.json keys for {name}: {sorted(extra)}")
        per[name] = {k: values.get(k) for k in ESTIMATOR_METRIC_KEYS}
    doc = {
        "sequence": sequence,
        "duration_s": float(duration_s),
        "settings": dict(settings),
        "warnings": list(warnings),
        "estimators": per,
        "failures": dict(failures or {}),
    }
    return dict(_clean(doc))


def write_metrics(folder: Path, doc: Mapping[str, Any]) -> None:
    """Write ``metrics.json`` and ``metrics.csv`` (one row per estimator) into ``folder``."""
    folder = Path(folder)
    (folder / "metrics.json").write_text(json.dumps(doc, indent=2) + "\n")
    with (folder / "metrics.csv").open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["sequence", "estimator", *ESTIMATOR_METRIC_KEYS])
        for name, values in doc["estimators"].items():
            row = [values.get(k) for k in ESTIMATOR_METRIC_KEYS]
            w.writerow([doc["sequence"], name, *("" if v is None else repr(v) for v in row)])


def read_metrics(folder: Path) -> dict[str, Any]:
    """Load a run folder's ``metrics.json``; ConfigError when the folder is not a run folder."""
    path = Path(folder) / "metrics.json"
    try:
        doc = json.loads(path.read_text())
    except FileNotFoundError:
        raise ConfigError(f"{folder} is not a run folder (no metrics.json)") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"{path} is not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or not isinstance(doc.get("estimators"), dict):
        raise ConfigError(f"{path} has no 'estimators' map")
    return doc


def write_config(folder: Path, resolved: Mapping[str, Any]) -> None:
    """Write the fully resolved config as ``config.yaml`` (keys in model order)."""
    text = yaml.safe_dump(_clean(resolved), sort_keys=False, default_flow_style=None)
    (Path(folder) / "config.yaml").write_text(text)
