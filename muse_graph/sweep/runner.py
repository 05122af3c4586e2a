"""The worker side of a sweep: run one config into its results folder, report what happened.

:func:`execute_run` is a plain top-level function of plain arguments, so a process pool or a
Dask worker can pickle it. It never raises for a failed run: the outcome carries the message,
and the run leaves no folder (results are written atomically), so a rerun retries it.
"""

from __future__ import annotations

import os
import socket
import threading
import time
import traceback
from collections import OrderedDict
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from muse_graph.errors import ConfigError, MuseGraphError
from muse_graph.sweep.plan import canonical_json

if TYPE_CHECKING:
    from muse_graph.recording import Recording

METRICS_FILE = "metrics.json"
# Recordings kept per worker process: consecutive runs on one recording reuse it.
CACHE_SIZE = 2

_cache: OrderedDict[str, Recording] = OrderedDict()
_cache_lock = threading.Lock()


@dataclass(frozen=True)
class RunOutcome:
    """What one run did. status: "done" (ran and wrote its folder), "skipped" (the folder was
    already finished) or "failed" (error holds one line). wall_s: wall time of the run, s.
    started/finished: Unix times, s. worker: "host:pid" of the process that ran it."""

    run_id: str
    status: str
    wall_s: float
    started: float
    finished: float
    worker: str
    error: str | None = None

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (one line of the sweep's log)."""
        return asdict(self)


def is_finished(run_dir: Path) -> bool:
    """A run is finished when its folder holds metrics.json (folders appear only when complete)."""
    return (Path(run_dir) / METRICS_FILE).is_file()


def _recording(config: Any) -> Recording:
    """The config's recording, from this process's small cache when a recent run used it."""
    from muse_graph.run.experiment import load_input

    key = canonical_json(config.dataset.model_dump(mode="json"))
    with _cache_lock:
        rec = _cache.get(key)
        if rec is not None:
            _cache.move_to_end(key)
            return rec
    rec = load_input(config)
    with _cache_lock:
        _cache[key] = rec
        while len(_cache) > CACHE_SIZE:
            _cache.popitem(last=False)
    return rec


def _one_line(exc: BaseException) -> str:
    """A failed run's message: the user error itself, or the bug's type, text and location."""
    if isinstance(exc, MuseGraphError):
        return str(exc)
    frames = traceback.extract_tb(exc.__traceback__)
    where = f" at {Path(frames[-1].filename).name}:{frames[-1].lineno}" if frames else ""
    return f"{type(exc).__name__}: {exc}{where}"


def execute_run(run_id: str, config: dict[str, Any], run_dir: str) -> RunOutcome:
    """Run ``config`` (a validated config dict) into ``run_dir`` unless it is already finished.

    Returns a :class:`RunOutcome`; exceptions of the run become a "failed" outcome.
    """
    from muse_graph.config import config_from_dict
    from muse_graph.run.experiment import run_experiment

    out = Path(run_dir)
    worker = f"{socket.gethostname()}:{os.getpid()}"
    start, t0 = time.time(), time.perf_counter()

    def outcome(status: str, error: str | None = None) -> RunOutcome:
        return RunOutcome(
            run_id, status, time.perf_counter() - t0, start, time.time(), worker, error
        )

    if is_finished(out):
        return outcome("skipped")
    try:
        cfg = config_from_dict(config)
        # A folder without metrics.json is no finished run (runs appear atomically): replace it.
        force = out.exists()
        res = run_experiment(cfg, out=out, quiet=True, force=force, recording=_recording(cfg))
    except ConfigError as exc:
        # Another process of a concurrent sweep finished the same run first: not a failure.
        if is_finished(out):
            return outcome("skipped")
        return outcome("failed", _one_line(exc))
    except Exception as exc:
        return outcome("failed", _one_line(exc))
    if res.failures:
        # A partial run (exit 3 from the CLI) counts as failed; its folder and metrics stay.
        reasons = "; ".join(f"{n}: {r}" for n, r in res.failures.items())
        return outcome("failed", f"partial run: {reasons}")
    return outcome("done")
