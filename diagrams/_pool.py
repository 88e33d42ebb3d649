"""The local process pool of `drake-a1 table1`, `cases` and `sweep`: its workers never outlive an
interruption of the parent.

Without this, SIGTERM (a cluster's time limit, `kill`) ended the parent and left its workers
running their jobs, and the queued ones, as orphans. Inside `local_pool` SIGTERM raises
KeyboardInterrupt as SIGINT does (main thread only); on that or any other exception the queued
jobs are cancelled and the workers terminated, not waited for. In the workers SIGTERM keeps its
default (it ends them) and SIGINT is ignored (Ctrl+C reaches the whole process group; the parent
stops them).

A pool is never larger than its jobs (`pool_size`): on Linux the pool forks all its workers at the
first job, and a worker without a job only holds memory (a Drake process is a few hundred MB). Nor
larger than `MAX_WORKERS`.
"""

from __future__ import annotations

import contextlib
import os
import signal
import threading
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor


# The most worker processes of one local pool: 256 × a few hundred MB is what a large workstation
# holds; more processes than that are a cluster's (`drake-a1 sweep --scheduler`).
MAX_WORKERS = 256


def pool_size(workers: int | None, jobs: int | None = None) -> int:
    """The processes of a pool for `jobs` jobs when `workers` are asked for (None: one per core):
    at least 1, at most `jobs` and `MAX_WORKERS`."""
    size = workers or os.cpu_count() or 1
    if jobs is not None:
        size = min(size, jobs)
    return max(1, min(size, MAX_WORKERS))


@contextlib.contextmanager
def local_pool(workers: int, jobs: int | None = None) -> Iterator[ProcessPoolExecutor]:
    """A ProcessPoolExecutor of `pool_size(workers, jobs)` processes, shut down at the end: waited
    for if the body finished, stopped if it raised (or was interrupted)."""
    with signals_interrupt():
        executor = ProcessPoolExecutor(max_workers=pool_size(workers, jobs), initializer=_worker_signals)
        stopped = True
        try:
            yield executor
            stopped = False
        finally:
            shut_down(executor, stop_workers=stopped)


@contextlib.contextmanager
def signals_interrupt() -> Iterator[None]:
    """SIGTERM raises KeyboardInterrupt, as SIGINT does, for the duration (main thread only)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(signum, frame):
        raise KeyboardInterrupt(f"signal {signum}")

    previous = signal.signal(signal.SIGTERM, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def _worker_signals() -> None:
    """In each worker: SIGTERM kills it (not the parent's KeyboardInterrupt, which the pool would
    catch as a job's error and carry on), SIGINT is the parent's to handle."""
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def shut_down(executor: ProcessPoolExecutor, stop_workers: bool) -> None:
    """Shuts the pool down; with `stop_workers` its queued jobs are cancelled and its worker
    processes terminated (killed after 5 s), not waited for."""
    processes = list((getattr(executor, "_processes", None) or {}).values())
    executor.shutdown(wait=not stop_workers, cancel_futures=True)
    if stop_workers:
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=5)
            if process.is_alive():
                process.kill()
                process.join(timeout=5)
