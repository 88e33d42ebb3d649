"""Monte-Carlo sweep: seeded random disturbances, each run with several controllers, resumable.

The scenarios, their draws and their bounds: `diagrams/sweep_scenarios.py`. Each scenario is one
force term ``d_s + A sin(2 pi f t + phi)`` at the base scenario's disturbance point (it replaces
the base's terms), a single command segment at that speed for the whole duration (15 s by
default), and is run once with each controller (baseline, static, periodic by default). Everything else comes from the base Scenario (`--scenario FILE`).

The runs go to any `concurrent.futures.Executor` (a local process pool by default, or a Dask
cluster through `dask_executor`); each worker returns a small dict of figures, not the logs. Each
run's row goes into the sweep's store (`diagrams/sweep_store.py`: SQLite, one transaction per row,
``UNIQUE(index, controller)``, the sweep's fingerprint checked on every open) as it finishes, with
the columns of `COLUMNS` (`diagrams/sweep_results.py`, which also reads stores back, exports them
to CSV or Parquet and summarises them): the scenario (index, seed, amplitude N, frequency Hz,
offset N, phase rad, direction_deg, speed m/s, duration s), 1000 × MSE of heading-frame vx, vy and
yaw rate over [METRIC_START, duration] (the run has a single command segment, so there are no
per-segment figures), whether and when the robot fell, whether any logged state was non-finite
(`nan`), the failed MPC solves, wall time and real-time factor, and `error` (empty, or the
exception of a run that raised).

Resuming: when the store exists, the (index, controller) pairs already in it are skipped, but for
runs that raised, which run again. A store holds one sweep (base scenario, seed, duration); other
settings are refused. Two sweeps may share one store: each pair is stored once, the first to
finish kept. SIGINT or SIGTERM stops the workers; the rows stored so far stay, whole.

The scenarios are drawn as they are submitted, a few per worker ahead, so that a large sweep
starts at once and its queue stays small.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import math
import sys
import time
from collections.abc import Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed
from tqdm import tqdm
from tqdm.contrib.logging import logging_redirect_tqdm

from drake_a1.config import CONTROLLERS, CommandSegment, ForceTerm, Scenario
from drake_a1.estimator_config import with_controller
from drake_a1.validation import validate_scenario
from drake_a1._kernels import compile_kernels
from drake_a1.diagrams._pool import MAX_WORKERS, local_pool, pool_size, signals_interrupt
from drake_a1.diagrams.sweep_results import COLUMNS, EXPORT_FORMATS, SweepSummary, export_sweep, read_sweep, summarize_sweep
from drake_a1.diagrams.sweep_scenarios import (AMPLITUDE_RANGE, FREQUENCY_RANGE, MAX_SCENARIOS, MAX_SEED, OFFSET_RANGE,
                                               SPEEDS, DrawnScenarios, SweepScenario, check_count_and_seed, check_whole,
                                               sweep_scenario, sweep_scenarios)
from drake_a1.diagrams.sweep_store import STORE_SUFFIXES, SweepStore, sweep_fingerprint

__all__ = ["AMPLITUDE_RANGE", "COLUMNS", "DEFAULT_DURATION", "EXPORT_FORMATS", "FREQUENCY_RANGE", "MAX_SCENARIOS",
           "MAX_SEED", "OFFSET_RANGE", "SPEEDS", "STORE_SUFFIXES", "SWEEP_CONTROLLERS", "SweepReport", "SweepScenario", "SweepSummary",
           "check_count_and_seed", "dask_executor", "export_sweep", "read_sweep", "run_sweep", "summarize_sweep", "sweep_run_scenario",
           "sweep_scenario", "sweep_scenarios"]

_log = logging.getLogger(__name__)

SWEEP_CONTROLLERS = ("baseline", "static", "periodic", "observer", "adaptive")
DEFAULT_DURATION = 15.0  # s
_AHEAD_PER_WORKER = 2  # runs submitted ahead of the results, per local worker
_AHEAD_ELSEWHERE = 10_000  # runs submitted ahead to an executor of unknown size (a Dask cluster)

def sweep_run_scenario(case: SweepScenario, controller: str, duration: float = DEFAULT_DURATION,
                       base: Scenario | None = None) -> Scenario:
    """The Scenario of one run: `base` (default: `Scenario()`) with the case's force term, its
    speed held for `duration` s, and `controller`."""
    scenario = with_controller(Scenario() if base is None else base, controller)
    scenario.duration = duration
    scenario.random_seed = case.random_seed
    scenario.command.segments = [CommandSegment(duration=duration, vx=case.speed)]
    scenario.disturbance.terms = [ForceTerm(kind="force", offset=case.offset, amplitude=case.amplitude,
                                            frequency=case.frequency, phase=case.phase,
                                            direction=case.direction)]
    return scenario


@dataclass
class SweepReport:
    """What `run_sweep` did."""

    output: Path
    runs: int  # in the sweep
    skipped: int  # already in the store
    completed: int  # run now
    wall_time: float  # s
    errors: int = 0  # of the runs now, those that raised
    first_error: str = ""  # the message of one of them


def run_sweep(scenarios: int | Sequence[SweepScenario], output: str | Path, *, seed: int = 0,
              duration: float = DEFAULT_DURATION, base: Scenario | None = None,
              controllers: Sequence[str] = SWEEP_CONTROLLERS, executor: Executor | None = None,
              workers: int | None = None, progress: bool | None = None) -> SweepReport:
    """Runs every scenario × controller not yet in `output`, appending a row as each finishes.

    Args:
        scenarios: a count (scenarios 0 … n − 1 of the sweep with `seed`) or the scenarios.
        output: the sweep's store, a ``.sqlite`` or ``.db`` file; created if missing, resumed if not
            (`export_sweep` writes its rows to CSV or Parquet).
        seed: the sweep's seed (used when `scenarios` is a count).
        duration: simulated time of each run, s.
        base: everything but the disturbance terms, the command, the controller, the duration and
            the random seed (default: `Scenario()`).
        controllers: the controllers each scenario is run with.
        executor: where to run; default a ProcessPoolExecutor of `workers` processes (default one
            per core), shut down at the end.
        progress: show a tqdm bar; None shows it when stderr is a terminal.

    Raises:
        ValueError: a bad count, worker count, duration, controller, output extension, base
            scenario, or an output that is not a sweep store or holds another sweep.
        KeyboardInterrupt: SIGINT or SIGTERM (the workers stopped, the store consistent).
    """
    cases = list(scenarios) if isinstance(scenarios, Sequence) else DrawnScenarios(scenarios, seed)
    if cases:
        check_count_and_seed(1, cases[0].seed)
    base = Scenario() if base is None else base
    _check_sweep(cases, controllers, duration, base, workers)
    output = Path(output)
    base_yaml = yaml_dump_typed(base)  # pydrake's configs do not pickle; YAML round-trips exactly
    store = SweepStore(output, COLUMNS, sweep_fingerprint(base_yaml, cases[0].seed, duration))
    try:
        store.describe(seed=cases[0].seed, duration=duration, base=base_yaml)
        done = _done_runs(output, store.rows(), cases, controllers)
        report = _run_planned(store, done, cases, controllers, duration, base_yaml, executor, workers, progress)
    finally:
        store.close()
    return report


def _run_planned(store: SweepStore, done: set, cases: Sequence[SweepScenario], controllers: Sequence[str],
                 duration: float, base_yaml: str, executor: Executor | None, workers: int | None,
                 progress: bool | None) -> SweepReport:
    output = store.path
    total = len(cases) * len(controllers)
    skipped = len(done)
    to_run = total - skipped
    _log.info("sweep: %d runs (%d scenarios × %d controllers, %g s each) into %s; skipping %d done, %d to run",
              total, len(cases), len(controllers), duration, output, skipped, to_run)
    jobs = _pending_runs(cases, controllers, done)

    start = time.perf_counter()
    own = executor is None and to_run > 0
    size = pool_size(workers, to_run) if own else None
    errors: list[str] = []
    with signals_interrupt():
        if own:
            compile_kernels(controllers)  # once, here, rather than in every worker
        with local_pool(size) if own else contextlib.nullcontext(executor) as pool:
            ahead = _AHEAD_PER_WORKER * size if own else _AHEAD_ELSEWHERE
            _run_jobs(pool, jobs, ahead, duration, base_yaml, store, total, skipped, progress, errors)
    report = SweepReport(output=output, runs=total, skipped=skipped, completed=to_run,
                         wall_time=time.perf_counter() - start, errors=len(errors),
                         first_error=errors[0] if errors else "")
    _log.info("sweep: ran %d (%d raised), skipped %d already done; all %d runs in %s (%.0f s)", report.completed,
              report.errors, report.skipped, total, output, report.wall_time)
    return report


def _pending_runs(cases: Sequence[SweepScenario], controllers: Sequence[str], done: set) -> Iterator[tuple]:
    """The (case, controller) runs not done yet, each scenario drawn only when one of its runs is."""
    drawn = isinstance(cases, DrawnScenarios)
    for position in range(len(cases)):
        index = position if drawn else cases[position].index
        missing = [controller for controller in controllers if (index, controller) not in done]
        if missing:
            case = cases[position]
            yield from ((case, controller) for controller in missing)


def _check_sweep(cases: Sequence[SweepScenario], controllers: Sequence[str], duration: float, base: Scenario,
                 workers: int | None) -> None:
    """ValueError for a sweep that cannot run (checked before any run)."""
    if not cases:
        raise ValueError("scenarios = []: needs at least one scenario")
    if not isinstance(cases, DrawnScenarios) and len({case.index for case in cases}) != len(cases):
        raise ValueError("scenarios: the indices must be distinct")
    if workers is not None:
        check_whole("workers", workers, 1, MAX_WORKERS, "worker processes")
    if not controllers:
        raise ValueError("controllers = []: needs at least one controller")
    for controller in controllers:
        if controller not in CONTROLLERS:
            raise ValueError(f"controller = {controller!r}: must be one of {', '.join(CONTROLLERS)}")
    if not (isinstance(duration, (int, float)) and math.isfinite(duration) and duration > 0):
        raise ValueError(f"duration = {duration!r}: must be a finite number > 0")
    validate_scenario(sweep_run_scenario(cases[0], controllers[0], duration, base))


def _run_jobs(executor: Executor, jobs: Iterable, ahead: int, duration: float, base_yaml: str, store: SweepStore,
              total: int, skipped: int, progress: bool | None, errors: list[str]) -> None:
    """Submits the (case, controller) jobs, at most `ahead` of them waiting at a time, and stores
    each row as it finishes (the messages of the runs that raised go to `errors`)."""
    start = time.perf_counter()
    jobs = iter(jobs)
    pending: set[Future] = set()
    finished = 0
    try:
        with _progress_bar(total, skipped, progress) as bar:
            while True:
                for case, controller in itertools.islice(jobs, max(ahead - len(pending), 0)):
                    pending.add(executor.submit(_run_case, case, controller, duration, base_yaml))
                if not pending:
                    break
                completed, pending = wait(pending, return_when=FIRST_COMPLETED)
                for future in completed:
                    row = future.result()
                    store.record(row)
                    if row["error"]:
                        errors.append(row["error"])
                    finished += 1
                    bar.update(1)
                    _log.info("[%d/%d] %s  (%.1f s; %.0f s elapsed)", skipped + finished, total, _describe(row),
                              row["wall_time"], time.perf_counter() - start)
    except BaseException:
        for future in pending:
            future.cancel()
        raise


def _done_runs(output: Path, rows: list[dict], cases: Sequence[SweepScenario],
               controllers: Sequence[str]) -> set[tuple[int, str]]:
    """The (index, controller) pairs of `cases` × `controllers` done in `rows` (stored without an
    error); the rows of a scenario must be of that very scenario (the store's fingerprint covers the
    rest)."""
    by_index = cases if isinstance(cases, DrawnScenarios) else {case.index: case for case in cases}
    done = set()
    for row in rows:
        case = by_index.get(row["index"])
        if case is None:
            continue  # a scenario of a larger sweep with the same seed: kept, not ours to run
        drawn = (case.amplitude, case.frequency, case.offset, case.phase, case.speed)
        stored = (row["amplitude"], row["frequency"], row["offset"], row["phase"], row["speed"])
        if not np.allclose(drawn, stored, rtol=1e-12, atol=0.0):
            raise ValueError(f"{output}: scenario {case.index} in the store is another disturbance "
                             f"(A {row['amplitude']:.3f} N, f {row['frequency']:.3f} Hz): use another store")
        if not row["error"] and row["controller"] in controllers:
            done.add((row["index"], row["controller"]))
    return done


# The figures of a run that raised: nothing measured.
_FAILED_RUN = {"mse_vx_x1000": math.nan, "mse_vy_x1000": math.nan, "mse_yaw_rate_x1000": math.nan,
               "mse_planar_x1000": math.nan,
               "fell": False, "fell_at": None, "nan": False, "mpc_failures": 0, "wall_time": math.nan,
               "realtime_factor": math.nan}


def _run_case(case: SweepScenario, controller: str, duration: float, base_yaml: str) -> dict:
    """Worker: simulates one run and returns its row (plain values only: it is pickled back)."""
    from drake_a1.diagrams.simulation import run_scenario

    base = yaml_load_typed(schema=Scenario, data=base_yaml)
    row = {"index": case.index, "controller": controller, "seed": case.seed, "amplitude": case.amplitude,
           "frequency": case.frequency, "offset": case.offset, "phase": case.phase,
           "direction_deg": math.degrees(case.direction_angle), "speed": case.speed, "duration": duration}
    try:
        result = run_scenario(sweep_run_scenario(case, controller, duration, base), progress_interval=0)
    except Exception as error:  # a run that raises is a result of the sweep, not the sweep's end
        _log.warning("scenario %d %s raised: %s", case.index, controller, error)
        return row | _FAILED_RUN | {"error": " ".join(f"{type(error).__name__}: {error}".split())}
    summary = result.summary
    finite = summary.diverged_at is None and all(np.all(np.isfinite(states)) for states in (
        result.plant_states, result.trunk_state, result.body_state))
    return row | {"mse_vx_x1000": summary.mse_vx_x1000, "mse_vy_x1000": summary.mse_vy_x1000,
                  "mse_yaw_rate_x1000": summary.mse_yaw_rate_x1000, "mse_planar_x1000": summary.mse_planar_x1000,
                  "fell": summary.fell,
                  "fell_at": summary.fell_at, "nan": not finite, "mpc_failures": int(summary.mpc_failures),
                  "wall_time": summary.wall_time, "realtime_factor": summary.realtime_factor, "error": ""}


def _describe(row: dict) -> str:
    if row["error"]:
        outcome = f"error: {row['error']}"
    elif row["fell"]:
        outcome = f"fell at {row['fell_at']:.2f} s"
    else:
        outcome = (f"1000xMSE vx {row['mse_vx_x1000']:.3f}, planar {row['mse_planar_x1000']:.3f}"
                   + ("  NaN state" if row["nan"] else ""))
    return (f"scenario {row['index']} (A {row['amplitude']:.1f} N, f {row['frequency']:.2f} Hz, "
            f"d_s {row['offset']:.1f} N, {row['direction_deg']:.0f} deg, {row['speed']:g} m/s) "
            f"{row['controller']}: {outcome}")


@contextlib.contextmanager
def _progress_bar(total: int, initial: int, show: bool | None) -> Iterator[tqdm]:
    """A tqdm bar that log lines go around; a disabled one (`update` does nothing) when hidden."""
    show = sys.stderr.isatty() if show is None else show
    with tqdm(total=total, initial=initial, unit="run", desc="sweep", disable=not show) as bar:
        with logging_redirect_tqdm() if show else contextlib.nullcontext():
            yield bar


@contextlib.contextmanager
def dask_executor(address: str) -> Iterator[Executor]:
    """An Executor on the Dask distributed scheduler at `address` (its workers need drake-a1).

    Raises:
        ImportError: dask.distributed is not installed.
        OSError: the scheduler cannot be reached.
    """
    try:
        from dask.distributed import Client
    except ImportError as error:
        raise ImportError("a Dask scheduler needs dask.distributed: pip install 'drake-a1[dask]'") from error
    with Client(address) as client:
        yield client.get_executor()
