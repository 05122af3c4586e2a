"""The built-in recordings: simulated on first use, then kept as CSV folders in a user cache.

The cache lives in ``$MUSE_GRAPH_CACHE``, else ``$XDG_CACHE_HOME/muse-graph``, else
``~/.cache/muse-graph``. An entry's name carries a digest of the simulation arguments and of the
simulator's own source, so a changed simulator never serves a stale recording. The CSV round
trip is exact (io's tests), so a cached recording equals a freshly simulated one bit for bit.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
from pathlib import Path
from typing import Any

from muse_graph.errors import DataError
from muse_graph.recording import Recording


def cache_root() -> Path:
    """Folder of the cached recordings (not created here)."""
    env = os.environ.get("MUSE_GRAPH_CACHE")
    if env:
        return Path(env)
    xdg = os.environ.get("XDG_CACHE_HOME")
    return (Path(xdg) if xdg else Path.home() / ".cache") / "muse-graph"


def _source_digest() -> str:
    h = hashlib.sha256()
    for f in sorted(Path(__file__).parent.glob("*.py")):
        h.update(f.name.encode())
        h.update(f.read_bytes())
    return h.hexdigest()


def cache_path(
    scenario: str, *, duration: float | None, seed: int, noise: bool, options: dict[str, Any]
) -> Path:
    """Where the recording of these simulation arguments is (or would be) cached."""
    key = json.dumps(
        {
            "scenario": scenario,
            "duration": duration,
            "seed": seed,
            "noise": noise,
            "options": options,
            "source": _source_digest(),
        },
        sort_keys=True,
        default=repr,
    )
    digest = hashlib.sha256(key.encode()).hexdigest()[:16]
    return cache_root() / "recordings" / f"{scenario}_seed{seed}_{digest}"


def cached_simulate(
    scenario: str,
    *,
    duration: float | None = None,
    seed: int = 0,
    noise: bool = True,
    **options: Any,
) -> Recording:
    """``simulate(...)`` through the cache: load the CSV folder when present, else simulate and
    store it (atomically, by io's writer) and return what was stored, read back, so the first and
    every later run see identical bits (meta transforms pass through their 7-vector form). An
    unreadable entry is replaced; a cache that cannot be written only costs the reuse."""
    from muse_graph.io import load_recording, save_recording
    from muse_graph.simulate.core import simulate

    path = cache_path(scenario, duration=duration, seed=seed, noise=noise, options=options)
    if path.is_dir():
        try:
            return load_recording(path, format="csv")
        except DataError:
            shutil.rmtree(path, ignore_errors=True)
    rec = simulate(scenario, duration=duration, seed=seed, noise=noise, **options)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        save_recording(rec, path, format="csv")
    except (OSError, DataError):
        pass  # read-only or full cache, or another process stored the same entry first
    if path.is_dir():
        try:
            return load_recording(path, format="csv")
        except DataError:
            pass
    return rec
