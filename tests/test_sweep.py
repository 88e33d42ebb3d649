"""The Monte-Carlo sweep: seeded scenarios, the store and its resume, exports, the summary, and the
same sweep on a Dask LocalCluster and a process pool; a killed sweep resumes to the rows of an
uninterrupted one, two sweeps on one store store each run once, SIGTERM leaves no process."""

import contextlib
import csv
import math
import os
import signal
import subprocess
import sys
import time
from concurrent.futures import Executor, Future, ProcessPoolExecutor
from types import SimpleNamespace

import numpy as np
import pytest

import drake_a1.diagrams.simulation
import drake_a1.diagrams.sweep
from drake_a1.diagrams.cli import main
from drake_a1.diagrams.sweep_results import SWEEP_METRIC
from drake_a1.diagrams.sweep import (AMPLITUDE_RANGE, COLUMNS, FREQUENCY_RANGE, OFFSET_RANGE, SPEEDS, dask_executor,
                            export_sweep, read_sweep, run_sweep, summarize_sweep, sweep_run_scenario, sweep_scenario,
                            sweep_scenarios)
from drake_a1.config import Scenario
from drake_a1.metrics import RunSummary
from drake_a1.validation import validate_scenario

# Short runs: the metrics start at 1 s, so 2 s gives a 1 s window (about 2 s of wall time per run).
SHORT = 2.0
TWO_CONTROLLERS = ("baseline", "periodic")
# Figures that depend on the machine's load, not on the simulation.
TIMING_COLUMNS = ("wall_time", "realtime_factor")


class ImmediateExecutor(Executor):
    """Runs each call at submit, in this process (for tests that stub out the simulation)."""

    def submit(self, fn, /, *args, **kwargs):
        future = Future()
        future.set_result(fn(*args, **kwargs))
        return future


def fake_run(calls):
    """A stand-in for the worker that records its calls and returns a plausible row."""

    def run(case, controller, duration, base_yaml):
        calls.append((case.index, controller))
        return {"index": case.index, "controller": controller, "seed": case.seed, "amplitude": case.amplitude,
                "frequency": case.frequency, "offset": case.offset, "phase": case.phase,
                "direction_deg": math.degrees(case.direction_angle), "speed": case.speed, "duration": duration,
                "mse_vx_x1000": 1.0 + case.index, "mse_vy_x1000": 0.5, "mse_yaw_rate_x1000": 0.25,
                "mse_planar_x1000": 1.5 + case.index,
                "fell": False, "fell_at": None, "nan": False, "mpc_failures": 0, "wall_time": 0.1,
                "realtime_factor": 10.0, "error": ""}

    return run


def test_scenarios_are_seeded_reproducible_and_in_range():
    scenarios = sweep_scenarios(200, seed=7)
    assert sweep_scenarios(5, seed=7) == scenarios[:5]  # scenario i does not depend on the count
    assert scenarios[42] == sweep_scenario(7, 42)
    assert sweep_scenarios(5, seed=8) != scenarios[:5]
    for case in scenarios:
        assert AMPLITUDE_RANGE[0] <= case.amplitude <= AMPLITUDE_RANGE[1]
        assert FREQUENCY_RANGE[0] <= case.frequency <= FREQUENCY_RANGE[1]
        assert OFFSET_RANGE[0] <= case.offset <= OFFSET_RANGE[1]
        assert 0.0 <= case.phase < 2 * np.pi and 0.0 <= case.direction_angle < 2 * np.pi
        assert case.speed in SPEEDS and case.seed == 7 and 0 <= case.random_seed < 2**31
        assert np.linalg.norm(case.direction) == pytest.approx(1.0) and case.direction[2] == 0.0
    # The draws cover their ranges: every speed, and force directions in all four quadrants.
    assert {case.speed for case in scenarios} == set(SPEEDS)
    assert len({int(case.direction_angle // (np.pi / 2)) for case in scenarios}) == 4
    assert len({case.random_seed for case in scenarios}) == len(scenarios)


def test_run_scenario_keeps_the_base_and_sets_the_disturbance_speed_and_controller():
    base = Scenario()
    base.mpc.horizon = 10
    base.disturbance.point = [0.05, 0.0, 0.0]
    case = sweep_scenario(0, 3)
    scenario = sweep_run_scenario(case, "static", 4.0, base)
    validate_scenario(scenario)
    assert scenario.mpc.horizon == 10 and scenario.disturbance.point == [0.05, 0.0, 0.0]
    assert scenario.duration == 4.0 and scenario.controller == "static"
    assert scenario.random_seed == case.random_seed
    [segment] = scenario.command.segments
    assert (segment.duration, segment.vx, segment.vy, segment.yaw_rate) == (4.0, case.speed, 0.0, 0.0)
    [term] = scenario.disturbance.terms
    assert (term.kind, term.offset, term.amplitude, term.frequency, term.phase) == (
        "force", case.offset, case.amplitude, case.frequency, case.phase)
    np.testing.assert_allclose(term.direction, [np.cos(case.direction_angle), np.sin(case.direction_angle), 0.0])
    assert base.duration == 10.0 and base.disturbance.terms == []  # the base is not changed


def test_resume_skips_done_runs_and_refuses_another_sweep(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", fake_run(calls))
    output = tmp_path / "sweep.sqlite"
    run_sweep(1, output, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert len(read_sweep(output)) == 2

    report = run_sweep(3, output, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert (report.runs, report.skipped, report.completed, report.errors) == (6, 2, 4, 0)
    assert calls == [(0, "baseline"), (0, "periodic"), (1, "baseline"), (1, "periodic"), (2, "baseline"),
                     (2, "periodic")]
    pairs = [(row["index"], row["controller"]) for row in read_sweep(output)]
    assert pairs == sorted(set(pairs)) and len(pairs) == 6

    assert run_sweep(3, output, duration=SHORT, controllers=TWO_CONTROLLERS,
                     executor=ImmediateExecutor()).completed == 0
    stored = output.read_bytes()
    other = Scenario()
    other.mpc.horizon = 10
    for kwargs in ({"seed": 1}, {"duration": 3.0}, {"base": other}):
        with pytest.raises(ValueError, match="holds a sweep with another base scenario, seed or duration"):
            run_sweep(3, output, **({"duration": SHORT} | kwargs), executor=ImmediateExecutor())
    moved = [sweep_scenario(0, 0)]
    moved[0] = type(moved[0])(**(vars(moved[0]) | {"amplitude": moved[0].amplitude + 1.0}))
    with pytest.raises(ValueError, match="scenario 0 in the store is another disturbance"):
        run_sweep(moved, output, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert output.read_bytes() == stored and len(calls) == 6  # nothing ran, nothing written


def test_a_file_that_is_not_a_store_or_an_export_is_refused_and_left_as_it_is(tmp_path, monkeypatch, capsys):
    calls = []
    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", fake_run(calls))
    for name, content in [("notes.sqlite", b"one line without a newline"), ("empty.sqlite", b""),
                          ("other.db", b"SQLite format 3\x00" + bytes(100))]:
        path = tmp_path / name
        path.write_bytes(content)
        with pytest.raises(ValueError, match="not a sweep store"):
            run_sweep(1, path, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
        assert path.read_bytes() == content
    import sqlite3
    foreign = tmp_path / "foreign.sqlite"
    with sqlite3.connect(foreign) as db:
        db.execute("CREATE TABLE results (x REAL)")
    before = foreign.read_bytes()
    with pytest.raises(ValueError, match="not a sweep store"):
        run_sweep(1, foreign, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert foreign.read_bytes() == before and calls == []

    store, export = tmp_path / "sweep.sqlite", tmp_path / "results.csv"
    export.write_text("a,b\n1,2")
    assert main(["sweep", "-n", "1", "--controllers", "baseline", "--duration", "2", "--no-progress",
                 "--output", str(store), "--export", str(export)]) == 2
    assert "exists and is not a sweep export; refusing to overwrite it" in capsys.readouterr().err
    assert export.read_text() == "a,b\n1,2" and not store.exists() and calls == []


def test_exports_hold_the_store_rows(tmp_path, monkeypatch):
    calls = []
    monkeypatch.setattr(drake_a1.diagrams.sweep, "_run_case", fake_run(calls))
    store = tmp_path / "sweep.sqlite"
    run_sweep(2, store, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    rows = read_sweep(store)
    assert [(row["index"], row["controller"]) for row in rows] == calls
    assert all(list(row) == list(COLUMNS) and row["fell_at"] is None for row in rows)
    assert {row["index"]: row["mse_vx_x1000"] for row in rows} == {0: 1.0, 1: 2.0}
    for name in ("sweep.csv", "sweep.parquet"):
        assert read_sweep(export_sweep(store, tmp_path / name)) == rows
        assert not (tmp_path / (name + ".tmp")).exists()
    run_sweep(3, store, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert len(read_sweep(export_sweep(store, tmp_path / "sweep.csv"))) == 6  # an export is replaced whole


def test_a_run_that_raises_is_recorded_and_run_again_on_resume(tmp_path, monkeypatch):
    failing = {"baseline"}

    def run_scenario(scenario, progress_interval):
        if scenario.controller in failing:
            raise RuntimeError("the solver gave up\n(second line)")
        states = np.zeros((12, 3))
        states[5, 2] = np.nan if scenario.controller == "periodic" else 0.0
        summary = RunSummary(duration=scenario.duration, wall_time=1.0, mse_vx_x1000=1.0, mse_vy_x1000=1.0,
                             mse_yaw_rate_x1000=1.0)
        return SimpleNamespace(summary=summary, plant_states=np.zeros((37, 3)), trunk_state=states,
                               body_state=np.zeros((12, 3)))

    monkeypatch.setattr(drake_a1.diagrams.simulation, "run_scenario", run_scenario)
    output = tmp_path / "sweep.sqlite"
    report = run_sweep(1, output, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert (report.completed, report.errors) == (2, 1)
    assert report.first_error == "RuntimeError: the solver gave up (second line)"
    baseline, periodic = read_sweep(output)
    assert baseline["error"] == "RuntimeError: the solver gave up (second line)"
    assert math.isnan(baseline["mse_vx_x1000"]) and not baseline["nan"]
    assert periodic["nan"] and periodic["error"] == "" and periodic["mse_vx_x1000"] == 1.0
    counts = {c.controller: c for c in summarize_sweep(output).counts}
    assert (counts["baseline"].errors, counts["periodic"].nans) == (1, 1)

    failing.clear()  # fixed: the resume runs the failed run again, and only it
    report = run_sweep(1, output, duration=SHORT, controllers=TWO_CONTROLLERS, executor=ImmediateExecutor())
    assert (report.skipped, report.completed, report.errors) == (1, 1, 0)
    baseline, periodic = read_sweep(output)
    assert baseline["error"] == "" and baseline["mse_vx_x1000"] == 1.0 and periodic["nan"]


def test_every_run_raising_exits_non_zero(tmp_path, monkeypatch, capsys):
    def run_scenario(scenario, progress_interval):
        raise RuntimeError("SAP's Hessian is not finite")

    monkeypatch.setattr(drake_a1.diagrams.simulation, "run_scenario", run_scenario)
    monkeypatch.setattr(drake_a1.diagrams.sweep, "local_pool", lambda workers: contextlib.nullcontext(ImmediateExecutor()))
    output = tmp_path / "sweep.sqlite"
    assert main(["sweep", "-n", "1", "--controllers", "baseline", "--duration", "2", "--no-progress",
                 "--output", str(output)]) == 1
    assert "error: all 1 runs raised, e.g. RuntimeError: SAP's Hessian is not finite" in capsys.readouterr().err
    assert [row["error"] for row in read_sweep(output)] == ["RuntimeError: SAP's Hessian is not finite"]


def write_rows(path, rows):
    with path.open("w", newline="") as file:
        writer = csv.DictWriter(file, fieldnames=list(COLUMNS), lineterminator="\n")
        writer.writeheader()
        for row in rows:
            writer.writerow({name: "" if row[name] is None else row[name] for name in COLUMNS})


def hand_made_rows():
    """Five scenarios: (A, baseline MSE, static MSE, periodic MSE); "fell" and "nan" mark invalid runs."""
    table = {0: (10.0, 4.0, 3.0, 1.0),  # periodic / baseline 0.25
             1: (20.0, 2.0, 2.0, 2.2),  # 1.1: worse than 1.05
             2: (3.0, 1.0, 1.0, 0.5),  # 0.5, but A < 5 N
             3: (8.0, "fell", 5.0, 2.0),  # only periodic valid: better, no ratio
             4: (12.0, 2.0, 2.0, "nan")}  # only baseline valid: worse, no ratio
    rows = []
    for index, (amplitude, *figures) in table.items():
        for controller, figure in zip(("baseline", "static", "periodic"), figures):
            row = dict.fromkeys(COLUMNS, 0.0) | {"index": index, "controller": controller, "seed": 0,
                                                 "amplitude": amplitude, "fell": figure == "fell",
                                                 "fell_at": 1.5 if figure == "fell" else None, "nan": figure == "nan",
                                                 "mpc_failures": 0, "error": ""}
            row[SWEEP_METRIC] = figure if isinstance(figure, float) else (50.0 if figure == "fell" else math.nan)
            rows.append(row)
    return rows


def test_summary_of_a_hand_made_file(tmp_path):
    path = tmp_path / "sweep.csv"
    write_rows(path, hand_made_rows())
    summary = summarize_sweep(path)
    counts = {c.controller: (c.runs, c.falls, c.nans, c.errors, c.median_mse_x1000) for c in summary.counts}
    assert counts == {"baseline": (5, 1, 0, 0, 2.0), "static": (5, 0, 0, 0, 2.0), "periodic": (5, 0, 1, 0, 1.5)}
    ratios = {r.controller: r for r in summary.ratios}
    periodic = ratios["periodic"]
    assert periodic.scenarios == 3
    np.testing.assert_allclose([periodic.minimum, periodic.median, periodic.p90, periodic.maximum],
                               [0.25, 0.5, 0.98, 1.1])  # p90 interpolates between 0.5 and 1.1
    assert ratios["static"].scenarios == 4 and ratios["static"].minimum == 0.75
    assert (summary.strong_scenarios, summary.periodic_better_strong) == (4, 2)  # scenarios 0, 1, 3, 4; 0 and 3
    assert summary.periodic_better_fraction == 0.5
    assert summary.compared_scenarios == 5 and summary.periodic_worse == [1, 4]
    assert not summary.periodic_within_tolerance
    assert (summary.largest_ratio, summary.largest_ratio_index) == (pytest.approx(1.1), 1)
    text = summary.markdown()
    assert "| periodic | 5 | 0 | 1 | 0 | 1.500 |" in text
    assert "| periodic / baseline | 3 | 0.250 | 0.500 | 0.980 | 1.100 |" in text
    assert "Periodic below baseline in 2 of 4 scenarios with A ≥ 5 N (50 %)." in text
    assert "no, not in scenario(s) 1, 4" in text

    kept = [row for row in hand_made_rows() if row["index"] not in (1, 4)]
    assert summarize_sweep(kept).periodic_within_tolerance


def test_summary_counts_adaptive_against_the_better_of_observer_and_periodic():
    # Per scenario (observer, periodic, adaptive): within 5 % of the lower, not, only one valid, fell.
    table = {0: (2.0, 1.0, 1.04), 1: (2.0, 1.0, 1.06), 2: ("nan", 3.0, 2.9), 3: (1.0, 1.0, "fell"),
             4: ("nan", "fell", 1.0)}
    rows = []
    for index, figures in table.items():
        for controller, figure in zip(("observer", "periodic", "adaptive"), figures):
            rows.append(dict.fromkeys(COLUMNS, 0.0) | {
                "index": index, "controller": controller, "amplitude": 10.0, "fell": figure == "fell",
                "nan": figure == "nan", "error": "",
                SWEEP_METRIC: figure if isinstance(figure, float) else math.nan})
    summary = summarize_sweep(rows)
    assert (summary.adaptive_compared, summary.adaptive_within) == (4, 2)  # 0 and 2; 4 has nothing to beat
    assert "Adaptive ≤ 1.05 × min(observer, periodic) in 2 of 4 scenarios (50 %)." in summary.markdown()


def test_bad_inputs_are_one_line_errors(tmp_path, capsys, monkeypatch):
    output = tmp_path / "sweep.sqlite"
    for kwargs, message in [({"scenarios": 0}, r"scenario count = 0: must be a whole number ≥ 1"),
                            ({"scenarios": 2.5}, r"scenario count = 2.5"),
                            ({"output": tmp_path / "sweep.csv"}, r"sweep.csv': a sweep store must end in .sqlite or .db"),
                            ({"workers": 0}, r"workers = 0: must be a whole number ≥ 1"),
                            ({"controllers": ("periodic", "magic")}, r"controller = 'magic': must be one of"),
                            ({"duration": 0.0}, r"duration = 0.0: must be a finite number > 0")]:
        arguments = {"scenarios": 2, "output": output} | kwargs
        with pytest.raises(ValueError, match=message):
            run_sweep(arguments.pop("scenarios"), arguments.pop("output"), **arguments)
    assert not output.exists()
    export = tmp_path / "sweep.csv"
    export.write_text("index,controller\n0,baseline\n")
    with pytest.raises(ValueError, match="not a sweep export"):
        read_sweep(export)

    monkeypatch.setitem(sys.modules, "dask.distributed", None)  # as if dask were not installed
    with pytest.raises(ImportError, match=r"pip install 'drake-a1\[dask\]'"):
        with dask_executor("tcp://127.0.0.1:8786"):
            pass

    capsys.readouterr()
    assert main(["sweep", "-n", "0", "--output", str(tmp_path / "cli.sqlite")]) == 2
    assert capsys.readouterr().err == "error: scenario count = 0: must be a whole number ≥ 1\n"
    assert main(["sweep", "--summary-only", str(tmp_path / "sweep.json")]) == 2
    assert capsys.readouterr().err.count("\n") == 1


def comparable(rows):
    """Rows in (index, controller) order, without the timing columns."""
    return [{name: value for name, value in row.items() if name not in TIMING_COLUMNS}
            for row in sorted(rows, key=lambda row: (row["index"], row["controller"]))]


@pytest.fixture(scope="module")
def uninterrupted(tmp_path_factory):
    """The rows of a sweep of 3 scenarios × TWO_CONTROLLERS on a process pool, run in one go."""
    output = tmp_path_factory.mktemp("uninterrupted") / "sweep.sqlite"
    with ProcessPoolExecutor(max_workers=2) as executor:
        run_sweep(3, output, duration=SHORT, controllers=TWO_CONTROLLERS, executor=executor, progress=False)
    return read_sweep(output)


def assert_same_rows(rows, expected):
    """The same (index, controller) runs once each, with the same figures (separate processes agree
    to rounding, about 1e-12 relative, not bit for bit)."""
    rows, expected = comparable(rows), comparable(expected)
    assert [(r["index"], r["controller"]) for r in rows] == [(r["index"], r["controller"]) for r in expected]
    for row, other in zip(rows, expected, strict=True):
        for name, value in other.items():
            if COLUMNS[name] in ("float", "optional") and value is not None:
                assert row[name] == pytest.approx(value, rel=1e-9, nan_ok=True), name
            else:
                assert row[name] == value, name


def test_dask_local_cluster_and_process_pool_give_the_same_rows(tmp_path, uninterrupted):
    from dask.distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address=None) as cluster, Client(cluster) as client:
        run_sweep(3, tmp_path / "dask.sqlite", duration=SHORT, controllers=TWO_CONTROLLERS,
                  executor=client.get_executor(), progress=False)
    on_dask = read_sweep(tmp_path / "dask.sqlite")
    assert [(row["index"], row["controller"]) for row in on_dask] == [
        (index, controller) for index in range(3) for controller in sorted(TWO_CONTROLLERS)]
    assert_same_rows(on_dask, uninterrupted)
    assert all(row["error"] == "" and not row["nan"] for row in on_dask)


def sweep_command(output, workers=2, duration=SHORT):
    return [sys.executable, "-m", "drake_a1.diagrams.cli", "sweep", "-n", "3", "--controllers", *TWO_CONTROLLERS,
            "--duration", str(duration), "--workers", str(workers), "--no-progress", "--output", str(output)]


def wait_for_rows(process, output, count, timeout=300):
    deadline = time.monotonic() + timeout
    while not (output.exists() and len(read_sweep(output)) >= count):
        assert process.poll() is None and time.monotonic() < deadline, f"the sweep ended before {count} rows"
        time.sleep(0.2)


def test_a_killed_sweep_resumes_to_the_rows_of_an_uninterrupted_one(tmp_path, uninterrupted):
    output = tmp_path / "sweep.sqlite"
    # A session of its own, so that the kill takes the worker processes with it.
    sweep = subprocess.Popen(sweep_command(output), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                             start_new_session=True)
    try:
        wait_for_rows(sweep, output, 2)
    finally:
        with contextlib.suppress(ProcessLookupError):  # already gone if the sweep failed
            os.killpg(sweep.pid, signal.SIGKILL)
        sweep.wait()
    before = read_sweep(output)
    assert 2 <= len(before) < 6

    resumed = subprocess.run(sweep_command(output), capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0, resumed.stderr
    assert f"skipping {len(before)} done, {6 - len(before)} to run" in resumed.stderr
    assert "| controller | runs | falls | NaN | errors |" in resumed.stdout  # the summary
    rows = read_sweep(output)
    assert [row for row in rows if (row["index"], row["controller"]) in
            {(r["index"], r["controller"]) for r in before}] == before  # the rows from before the kill are kept
    assert_same_rows(rows, uninterrupted)


def test_two_sweeps_on_one_store_store_each_run_once(tmp_path, uninterrupted):
    output = tmp_path / "sweep.sqlite"
    sweeps = [subprocess.Popen(sweep_command(output, workers=1), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                               text=True) for _ in range(2)]
    for sweep in sweeps:
        _, stderr = sweep.communicate(timeout=600)
        assert sweep.returncode == 0, stderr
    resumed = subprocess.run(sweep_command(output), capture_output=True, text=True, timeout=300)
    assert resumed.returncode == 0 and "skipping 6 done, 0 to run" in resumed.stderr, resumed.stderr
    assert_same_rows(read_sweep(output), uninterrupted)


@pytest.mark.parametrize("to_the_group", [False, True], ids=["to the sweep", "to its process group"])
def test_sigterm_stops_the_workers_and_keeps_the_store(tmp_path, to_the_group, session_alive_after):
    output = tmp_path / "sweep.sqlite"
    # Runs of 20 s (about 6 s of wall time), so that a worker left to finish its run would outlive the
    # check by seconds.
    sweep = subprocess.Popen(sweep_command(output, duration=20.0), stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                             text=True, start_new_session=True)
    try:
        wait_for_rows(sweep, output, 1)
        signalled = time.monotonic()
        if to_the_group:  # as `pkill -f "drake-a1 sweep"` does: the workers get it too
            os.killpg(sweep.pid, signal.SIGTERM)
        else:
            sweep.send_signal(signal.SIGTERM)
        _, stderr = sweep.communicate(timeout=60)
        stopping = time.monotonic() - signalled
        left = session_alive_after(sweep.pid, 1.0)
    finally:
        with contextlib.suppress(ProcessLookupError):
            os.killpg(sweep.pid, signal.SIGKILL)
    assert sweep.returncode == 130 and "interrupted: the finished runs are in" in stderr, stderr
    assert not left, "processes of the sweep are still running"
    assert stopping < 5.0  # the workers stopped, not waited for (a run takes about 6 s)
    rows = read_sweep(output)  # whole rows only, each of a finished run
    assert 1 <= len(rows) < 6
    assert all(row["error"] == "" and row["duration"] == 20.0 and math.isfinite(row[SWEEP_METRIC]) for row in rows)
