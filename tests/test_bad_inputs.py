"""Bad input, as a careless or hostile user gives it: through every subcommand and the Python API,
each is one line naming what is wrong, exit 2 (a ValueError from the API), no traceback, no file
written, and said within seconds, before any simulation or compilation."""

import copy
import time
from pathlib import Path

import numpy as np
import pytest

from drake_a1.diagrams.cli import main
from drake_a1.diagrams.simulation import run_scenario
from drake_a1.config import CommandSegment, ForceTerm, Scenario, load_scenario
from drake_a1.estimator_config import AdaptiveEstimator, PeriodicEstimator
from drake_a1.validation import validate_scenario

from cli_refusal import ROOT, TROT, assert_refused_in_one_line, text

FORCE = "{kind: force, amplitude: 10, direction: [1, 0, 0]"


# (arguments of `drake-a1`, a piece of the one line it must print)
CLI_CASES = [
    # run: YAML and the scenario's values
    (text("{mpc: {horizon: 16"), "YAML syntax"),
    (text("{duration: 5, duration: 6}"), "duration"),
    (text("{mpc: {horizonn: 16}}"), "horizonn"),
    (text("{mpc: {horizon: 0}}"), "mpc.horizon = 0"),
    (text("{mpc: {horizon: 10000}}"), "mpc.horizon = 10000: must be at most"),
    (text("{mpc: {horizon: 1e20}}"), "1e20"),
    (text("{mpc: {solver_max_iterations: 3000000000}}"), "mpc.solver_max_iterations"),
    (text("{mpc: {time_varying_lever_arms: 'no'}}"), "time_varying_lever_arms"),
    (text("{mpc: {preset: magic}}"), "mpc.preset = 'magic'"),
    (text("{mpc: {period: 0.025}}"), "mpc.period = 0.025"),
    (text("{estimator: !PeriodicEstimator {window: 1e7}}"), "estimator.window = 10000000.0: must be at most"),
    (text("{estimator: !PeriodicEstimator {max_frequency: 30}}"),
     "estimator.max_frequency = 30.0: must be below the Nyquist"),
    (text("{estimator: !PeriodicEstimator {compensate_torque: 1}}"), "compensate_torque"),
    (text("{estimator: !SineEstimator {window: 5}}"), "SineEstimator"),
    (text("{controller: static, estimator: !ObserverEstimator {}}"), "contradicts controller = 'static'"),
    (text("{duration: 1e9}"), "duration = 1000000000.0: must be at most"),
    (text("{duration: -1}"), "duration = -1.0"),
    (text("{duration: .nan}"), "duration = nan"),
    (text("{random_seed: -1}"), "random_seed = -1"),
    (text("{controller: magic}"), "controller = 'magic'"),
    (text("{plant_config: {discrete_contact_approximation: bogus}}"), "plant_config.discrete_contact_approximation"),
    (text("{plant_config: {contact_model: bogus}}"), "plant_config.contact_model"),
    (text("{plant_config: {penetration_allowance: -1}}"), "plant_config.penetration_allowance = -1.0"),
    (text("{plant_config: {stiction_tolerance: -1}}"), "plant_config.stiction_tolerance = -1.0"),
    (text("{plant_config: {time_step: 0.0007}}"), "leg_control.period"),
    (text("{disturbance: {terms: [" + FORCE + ", frequency: 1e6}]}}"), "terms[0].frequency = 1000000.0: must be below"),
    (text("{disturbance: {terms: [" + FORCE + ", frequency: 1, frequency_rate: 5}]}}"), "frequency_rate"),
    (text("{duration: 2, disturbance: {terms: [" + FORCE + ", frequency: 1, frequency_rate: -50}]}}"),
     "frequency + frequency_rate · t = 99.0: must be below the Nyquist"),
    (text("{disturbance: {terms: [{kind: force, amplitude: 10, direction: [1e300, 0, 0]}]}}"), "terms[0].direction"),
    (text("{disturbance: {terms: [" + FORCE + ", frequency: -1}]}}"), "terms[0].frequency = -1.0"),
    (text("{disturbance: {terms: [" + FORCE + ", start_time: 5, end_time: 2}]}}"), "terms[0].end_time = 2.0"),
    (text("{disturbance: {terms: [{kind: force, amplitude: 10, direction: [0, 0, 0]}]}}"), "terms[0].direction"),
    (text("{disturbance: {terms: [{kind: push, amplitude: 10, direction: [1, 0, 0]}]}}"), "terms[0].kind = 'push'"),
    (text("{payload: {mass: 500}}"), "payload.mass = 500.0"),
    (text("{gait: {duty: 1.5}}"), "gait.duty = 1.5"),
    (text("{command: {segments: []}}"), "command.segments"),
    (["run", str(ROOT / "missing.yaml")], "missing.yaml"),
    (["run", TROT, "--html", "/nonexistent/run.html"], "directory /nonexistent does not exist"),
    (["run", TROT, "--npz", "."], "is a directory"),
    (["run"], "required: scenario"),
    # table1, cases, bench, graphviz
    (["table1", "--workers", "0"], "--workers: 0 must be ≥ 1"),
    (["table1", "--scenario_text", "{mpc: {horizon: 0}}"], "mpc.horizon = 0"),
    (["table1", "--scenario_text", "{mpc: {horizon: 16"], "YAML syntax"),
    (["table1", "--scenario_text", "{duration: 5}"], "--scenario_text sets duration: Table 1 sets"),
    (["table1", "--scenario_text", "{estimator: !AdaptiveEstimator {window: 1e9}}"], "row f=0.33Hz ds=0N A=15N, adaptive"),
    (["cases", "none", "--scenario_text", "{disturbance: {terms: []}}"], "--scenario_text sets disturbance"),
    (["cases", "nowhere"], "invalid choice: 'nowhere'"),
    (["cases", "none", "--workers", "-2"], "--workers: -2 must be ≥ 1"),
    (["cases", "none", "--out", "/proc/1/none"], "--out /proc/1/none: not a writable directory"),
    (["cases", "none", "--duration", "-1"], "duration = -1.0"),
    (["cases", "none", "--duration", "1e-300"], "duration = 1e-300: a suite's figures are over [1, T] s"),
    (["table1", "--out", "/proc/1/table1"], "table1"),
    (["bench", "--ratio-runs", "0"], "--ratio-runs: 0 must be ≥ 1"),
    (["bench", "--json", "/nonexistent/b.json"], "directory /nonexistent does not exist"),
    (["graphviz", "/nonexistent/d.dot"], "directory /nonexistent does not exist"),
    (["graphviz", "d.dot", "--scenario_text", "{mpc: {horizon: -1}}"], "mpc.horizon = -1"),
    (["graphviz", "d.dot", "--scenario_text", "[1, 2"], "YAML syntax"),
    # sweep
    (["sweep", "-n", "0"], "scenario count = 0"),
    (["sweep", "--workers", "0"], "--workers: 0 must be ≥ 1"),
    (["sweep", "--duration", "-5"], "duration = -5.0"),
    (["sweep", "--output", "sweep.csv"], "a sweep store must end in .sqlite or .db"),
    (["sweep", "--export", "sweep.txt"], "a sweep export must end in .csv or .parquet"),
    (["sweep", "--scenario_text", "{mpc: {horizon: 0}}"], "mpc.horizon = 0"),
    (["sweep", "--summary-only", "nothing.sqlite"], "no such sweep store"),
]


@pytest.mark.parametrize("arguments, expected", CLI_CASES, ids=[" ".join(a[-2:])[:60] for a, _ in CLI_CASES])
def test_a_bad_command_line_is_one_line_and_exit_2(arguments, expected, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert_refused_in_one_line(arguments, expected, tmp_path, capsys)


def _with(change):
    scenario = Scenario()
    change(scenario)
    return scenario


def _set(path: str, value):
    def change(scenario):
        *parents, name = path.split(".")
        target = scenario
        for parent in parents:
            target = getattr(target, parent)
        setattr(target, name, value)
    return change


# (a Scenario changed through the Python API, a piece of the ValueError's message)
API_CASES = [
    (None, "scenario = None"),
    ({"duration": 5}, "scenario = {'duration': 5}"),
    (_with(_set("mpc", None)), "mpc = None: must be a MpcConfig"),
    (_with(_set("residual", {"weights": [1.0]})), "residual = {'weights': [1.0]}: must be a ResidualConfig"),
    (_with(_set("estimator", {"window": 5.0})), "estimator = {'window': 5.0}: must be None or one of"),
    (_with(_set("estimator", AdaptiveEstimator())), "contradicts controller = 'baseline'"),
    (_with(lambda scenario: (_set("controller", "periodic")(scenario),
                             _set("estimator", PeriodicEstimator(compensate_torque=1))(scenario))),
     "estimator.compensate_torque = 1"),
    (_with(_set("plant_config", None)), "plant_config = None"),
    (_with(_set("mpc.horizon", True)), "mpc.horizon = True"),
    (_with(_set("mpc.horizon", 16.5)), "mpc.horizon = 16.5"),
    (_with(_set("mpc.period", "0.026")), "mpc.period = '0.026'"),
    (_with(_set("mpc.time_varying_lever_arms", "no")), "mpc.time_varying_lever_arms = 'no': must be true or false"),
    (_with(_set("leg_control.gravity_compensation", 1)), "leg_control.gravity_compensation = 1"),
    (_with(_set("command.segments", [{"duration": 1.0}])), "command.segments[0]"),
    (_with(_set("command.segments", CommandSegment(duration=1.0))), "command.segments"),
    (_with(_set("disturbance.terms", [None])), "disturbance.terms[0] = None"),
    (_with(_set("disturbance.point", 0.1)), "disturbance.point = 0.1"),
    (_with(_set("disturbance.terms", [ForceTerm(kind="force", amplitude=1.0, direction=[1.0, float("nan"), 0.0])])),
     "disturbance.terms[0].direction"),
    (_with(_set("gait.phase_offsets", [0.0, 0.5, 0.5])), "gait.phase_offsets"),
    (_with(_set("sensor_noise.velocity_std", -0.1)), "sensor_noise.velocity_std = -0.1"),
]


@pytest.mark.parametrize("scenario, expected", API_CASES, ids=[m[:40] for _, m in API_CASES])
def test_a_bad_scenario_through_the_api_is_a_value_error(scenario, expected):
    start = time.perf_counter()
    with pytest.raises(ValueError) as error:
        run_scenario(scenario)
    assert expected in str(error.value) and "\n" not in str(error.value)
    assert time.perf_counter() - start < 5.0


def test_numpy_scalars_pass_where_numbers_belong():
    scenario = Scenario()
    scenario.mpc.horizon = np.int64(12)
    scenario.mpc.period = np.float64(0.026)
    scenario.duration = np.float32(4.0)
    scenario.mpc.time_varying_lever_arms = np.bool_(False)
    validate_scenario(scenario)


def test_the_bounds_are_what_the_defaults_and_the_experiments_need():
    # Not so tight that a real experiment is refused: the protocol, a 10 s window, horizons to 100.
    scenario = load_scenario(TROT)
    scenario.mpc.horizon = 100
    scenario.controller, scenario.estimator = "periodic", PeriodicEstimator(window=60.0)
    scenario.duration = 600.0
    validate_scenario(copy.deepcopy(scenario))


# Runs that go wrong are reported, not crashed ---------------------------------------------------

def _push(offset: float, direction, duration: float) -> Scenario:
    scenario = load_scenario(TROT)
    scenario.duration = duration
    scenario.disturbance.terms = [ForceTerm(kind="force", offset=offset, direction=list(direction))]
    return scenario


@pytest.mark.slow
def test_a_diverging_simulation_ends_the_run_with_invalid_figures(capsys):
    summary = run_scenario(_push(1e12, [1.0, 0.0, 0.0], 2.0), progress_interval=0).summary
    assert summary.diverged_at is not None and summary.diverged_at < 2.0
    assert not summary.mse_valid and "diverged at t = " in summary.failure
    assert "INVALID: the simulation diverged" in summary.format()
    code = main(["run", TROT, "--quiet", "--scenario_text",
                 "{duration: 2, disturbance: {terms: [{kind: force, offset: 1e12, direction: [1, 0, 0]}]}}"])
    err = capsys.readouterr().err
    assert code == 1 and "Traceback" not in err
    assert [line for line in err.splitlines() if line.startswith("error:")][0].startswith(
        "error: the simulation diverged at t = ")


@pytest.mark.slow
def test_a_robot_pushed_off_the_ground_counts_as_a_failure():
    summary = run_scenario(_push(1e4, [0.0, 0.0, 1.0], 3.0), progress_interval=0).summary
    assert summary.fell and summary.fall_kind == "left the ground" and summary.fell_at < 0.5
    assert not summary.mse_valid and "left the ground at t = " in summary.format()


def test_a_run_too_short_for_the_metric_window_says_so():
    for duration in (0.6, 1.2):
        summary = run_scenario(_push(0.0, [1.0, 0.0, 0.0], duration), progress_interval=0).summary
        assert summary.window_too_short and not summary.mse_valid and not summary.fell
        assert summary.format().startswith(f"the run ({duration:g} s) is too short for the metric window, "
                                           "which starts at 1 s and needs 0.5 s")
    assert run_scenario(_push(0.0, [1.0, 0.0, 0.0], 1.6), progress_interval=0).summary.mse_valid


def test_lift_off_is_the_com_far_up_or_every_foot_up_too_long():
    from drake_a1.metrics import FOOT_CONTACT_CLEARANCE, LIFT_HEIGHT, MAX_FLIGHT, lift_off_time
    from drake_a1.model import model_geometry

    times = np.arange(0.0, 2.0, 0.002)
    body = np.zeros((12, len(times)))
    body[5] = 0.28
    down = model_geometry().foot_radius
    feet = np.full((12, len(times)), 0.0)
    feet[2::3] = down
    assert lift_off_time(times, body, 0.28, feet) is None
    up = down + FOOT_CONTACT_CLEARANCE + 0.01
    flight = (times >= 1.0) & (times < 1.0 + 0.8 * MAX_FLIGHT)  # a hop shorter than a flight phase
    feet[2::3, flight] = up
    assert lift_off_time(times, body, 0.28, feet) is None
    feet[2::3, (times >= 1.5) & (times < 1.5 + 1.2 * MAX_FLIGHT)] = up  # one longer
    assert lift_off_time(times, body, 0.28, feet) == pytest.approx(1.5)
    feet[5, :] = down  # one foot stays down: no flight
    assert lift_off_time(times, body, 0.28, feet) is None
    body[5, times >= 0.7] = 0.28 + 1.1 * LIFT_HEIGHT
    assert lift_off_time(times, body, 0.28, feet) == pytest.approx(0.7)


@pytest.mark.parametrize("arguments", [
    ["run", "s.yaml", "--html", "s.yaml"],
    ["run", "s.yaml", "--html", "./sub/../s.yaml"],
    ["graphviz", "s.yaml", "--scenario", "s.yaml"],
], ids=["run --html", "run --html by another path", "graphviz"])
def test_no_output_overwrites_the_scenario_it_reads(arguments, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "sub").mkdir()
    scenario = tmp_path / "s.yaml"
    scenario.write_text(Path(TROT).read_text())
    assert main(arguments) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "would overwrite it" in err[0]
    assert scenario.read_text() == Path(TROT).read_text()


@pytest.mark.parametrize("arguments, expected", [
    (["run", TROT, "--npz", "logs"], "logs.npz is a directory"),
    (["run", TROT, "--html", "/dev/full"], "/dev/full is not a regular file"),
    (["graphviz", "-"], "'-' is not a file name"),
    (["graphviz", "/dev/stdout"], "/dev/stdout is not a regular file"),
], ids=["npz name of a directory", "html to a device", "graphviz -", "graphviz /dev/stdout"])
def test_an_output_that_is_not_a_regular_file_is_refused_before_the_run(arguments, expected, tmp_path, monkeypatch,
                                                                         capsys):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "logs.npz").mkdir()
    with pytest.raises(SystemExit) as exit_:
        main(arguments)
    assert exit_.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and expected in err[0], err
    assert [p.name for p in tmp_path.iterdir()] == ["logs.npz"]
