"""Where a sweep's runs execute: local processes, or a Dask cluster through ``distributed.Client``.

Both are :class:`concurrent.futures.Executor` objects, so the sweep loop is the same: a
``ProcessPoolExecutor`` (spawned workers: no fork of a process that already runs threads), or the
``concurrent.futures`` interface of a Dask client (``client.get_executor()``). Dask is optional
(``pip install muse-graph[dask]``) and imported only when asked for.

With a remote scheduler every worker needs muse-graph installed and must see the sweep folder at
the same path (a shared file system): each worker writes its run's folder itself.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
from collections.abc import Iterator
from dataclasses import dataclass
from typing import Any

from muse_graph.errors import ConfigError
from muse_graph.sweep.errors import SweepError

DASK_HINT = "pip install muse-graph[dask]"
# One BLAS/OpenMP thread per worker, as Dask's nanny sets for its workers: the sweep runs in
# parallel at the run level, so more BLAS threads would only oversubscribe the cores.
WORKER_ENV = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


@dataclass
class ExecutorInfo:
    """An open executor and a one-line description of it for the user."""

    executor: cf.Executor
    description: str


def _import_distributed() -> Any:
    try:
        import distributed
    except ImportError:
        raise SweepError(
            f"the Dask executor needs the 'distributed' package: {DASK_HINT}"
        ) from None
    return distributed


@contextlib.contextmanager
def _worker_environment() -> Iterator[None]:
    """Set :data:`WORKER_ENV` for processes spawned inside the block (this process's own
    libraries are loaded already and keep their settings); restore the variables after."""
    saved = {k: os.environ.get(k) for k in WORKER_ENV}
    os.environ.update(WORKER_ENV)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextlib.contextmanager
def local_executor(workers: int) -> Iterator[ExecutorInfo]:
    """A pool of ``workers`` spawned processes with :data:`WORKER_ENV`; pending runs are
    cancelled when the block exits by an error (Ctrl-C included)."""
    if workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    plural = "es" if workers > 1 else ""
    ok = False
    # Workers are spawned on demand at submit time, so the variables stay set for the block.
    with _worker_environment():
        pool = cf.ProcessPoolExecutor(workers, mp_context=multiprocessing.get_context("spawn"))
        try:
            yield ExecutorInfo(pool, f"{workers} local process{plural}")
            ok = True
        finally:
            pool.shutdown(wait=ok, cancel_futures=not ok)


@contextlib.contextmanager
def dask_executor(
    scheduler: str | None = None, *, workers: int = 1, processes: bool = True
) -> Iterator[ExecutorInfo]:
    """A Dask executor: connect to ``scheduler`` (``tcp://HOST:PORT``), or with ``None`` start a
    LocalCluster on loopback with ``workers`` single-threaded workers (``processes=False`` runs
    them as threads of this process: lighter, for tests)."""
    distributed = _import_distributed()
    if scheduler is None and workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    with contextlib.ExitStack() as stack:
        if scheduler is None:
            cluster = stack.enter_context(
                distributed.LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=processes,
                    host="127.0.0.1",
                    protocol="tcp://",  # loopback TCP for threads too (not the in-process comm)
                    dashboard_address=None,
                )
            )
            client = stack.enter_context(distributed.Client(cluster))
            kind = "processes" if processes else "threads"
            desc = f"Dask LocalCluster on loopback ({workers} worker {kind})"
        else:
            try:
                client = stack.enter_context(distributed.Client(scheduler, timeout="10s"))
            except (OSError, TimeoutError) as exc:
                raise SweepError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
            n = len(client.scheduler_info().get("workers", {}))
            desc = f"Dask scheduler {scheduler} ({n} workers)"
        # pure=False: a run writes files, so Dask must never reuse a result by key.
        executor = client.get_executor(pure=False)
        ok = False
        try:
            yield ExecutorInfo(executor, desc)
            ok = True
        finally:
            executor.shutdown(wait=ok)


def open_executor(
    workers: int = 1,
    scheduler: str | None = None,
    dask_local: bool = False,
    dask_processes: bool = True,
) -> contextlib.AbstractContextManager[ExecutorInfo]:
    """The executor the CLI options name: local processes unless --scheduler or --dask-local."""
    if scheduler is not None and dask_local:
        raise ConfigError("give either --scheduler or --dask-local, not both")
    if scheduler is not None:
        return dask_executor(scheduler)
    if dask_local:
        return dask_executor(None, workers=workers, processes=dask_processes)
    return local_executor(workers)
