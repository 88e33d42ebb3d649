"""Every invalid Scenario field is a ValueError naming the field, before anything is simulated;
the CLI prints that one line and exits 2."""

import re
import subprocess
from pathlib import Path
import sys

import numpy as np
import pytest

from drake_a1.config import Scenario, load_scenario
from drake_a1.validation import validate_scenario
from drake_a1.diagrams import build_quadruped_diagram

CASES = [
    ("{duration: 0}", "duration"),
    ("{gait: {period: -0.468}}", "gait.period"),
    ("{gait: {period: .nan}}", "gait.period"),
    ("{gait: {period: 0.5}}", "gait.period"),  # not whole MPC periods
    ("{gait: {duty: 1.0}}", "gait.duty"),
    ("{gait: {duty: 0}}", "gait.duty"),
    ("{gait: {kind: gallop}}", "gait.kind"),
    ("{gait: {kind: walk, period: 0.5}}", "gait.period"),  # not whole MPC periods
    ("{gait: {kind: pronk, phase_offsets: [0, 0]}}", "gait.phase_offsets"),
    ("{command: {segments: [{duration: 5}, {duration: 5, gait: {kind: gallop}}]}}", r"command.segments\[1\].gait.kind"),
    ("{command: {segments: [{duration: 5, gait: {kind: bound, period: 0.5}}]}}", r"command.segments\[0\].gait.period"),
    ("{command: {segments: [{duration: 5, gait: {kind: trot, duty: 0.01}}]}}", r"command.segments\[0\].gait.duty"),
    ("{mpc: {horizon: 0}}", "mpc.horizon"),
    ("{mpc: {period: 0.025}}", "mpc.period"),  # not a whole number of 2 ms leg ticks
    ("{mpc: {period: .nan}}", "mpc.period"),
    ("{mpc: {force_weight: -1e-5}}", "mpc.force_weight"),
    ("{mpc: {state_weights: [1, 1, 1]}}", "mpc.state_weights"),
    ("{mpc: {solver: quadprog}}", "mpc.solver"),
    ("{leg_control: {period: 0}}", "leg_control.period"),
    ("{leg_control: {swing_kp: [900, -1, 900]}}", "leg_control.swing_kp"),
    ("{leg_control: {stance_kd: .nan}}", "leg_control.stance_kd"),
    ("{estimator: !StaticEstimator {window: 0}}", "estimator.window"),
    ("{estimator: !PeriodicEstimator {window: .nan}}", "estimator.window"),
    ("{estimator: !PeriodicEstimator {max_frequency: 0.05}}", "estimator.max_frequency"),
    ("{estimator: !ObserverEstimator {time_constant: 0}}", "estimator.time_constant"),
    ("{estimator: !AdaptiveEstimator {terms: 3}}", "estimator.terms"),
    ("{controller: observer, estimator: !AdaptiveEstimator {}}", "estimator"),
    ("{residual: {weights: [1, 1]}}", "residual.weights"),
    ("{controller: adaptiv}", "controller"),
    ("{mpc: {preset: omni}}", "mpc.preset"),
    ("{mpc: {force_rate_weight: -1e-5}}", "mpc.force_rate_weight"),
    ("{payload: {mass: -1}}", "payload.mass"),
    # A stand does not step: it cannot follow a velocity, from the start or from a segment's switch.
    ("{gait: {kind: stand}, command: {segments: [{vx: 0.3}]}}", r"command.segments\[0\].vx"),
    ("{command: {segments: [{vx: 0.3}, {gait: {kind: stand}, yaw_rate: 0.2}]}}", r"command.segments\[1\].yaw_rate"),
    ("{payload: {mass: 40}}", "payload.mass"),
    ("{payload: {mass: 4, position: [1, 0, 0]}}", "payload.position"),
    ("{payload: {position: [0, 0]}}", "payload.position"),
    ("{disturbance: {terms: [{start_time: 5, end_time: 4}]}}", r"disturbance.terms\[0\].end_time"),
    ("{disturbance: {terms: [{frequency: -0.33}]}}", r"disturbance.terms\[0\].frequency"),
    ("{disturbance: {terms: [{frequency: .nan}]}}", r"disturbance.terms\[0\].frequency"),
    ("{disturbance: {terms: [{direction: [0, 0, 0]}]}}", r"disturbance.terms\[0\].direction"),
    ("{disturbance: {terms: [{kind: moment}]}}", r"disturbance.terms\[0\].kind"),
    ("{command: {segments: []}}", "command.segments"),
    ("{command: {max_acceleration: 0}}", "command.max_acceleration"),
    ("{random_seed: -1}", "random_seed"),
    ("{random_seed: 4294967296}", "random_seed"),
    ("{mpc: {drop_probability: 1.0}}", "mpc.drop_probability"),
    ("{mpc: {drop_probability: -0.1}}", "mpc.drop_probability"),
    ("{mpc: {drop_probability: .nan}}", "mpc.drop_probability"),
    ("{sensor_noise: {velocity_std: -0.01}}", "sensor_noise.velocity_std"),
    ("{sensor_noise: {angular_velocity_std: .nan}}", "sensor_noise.angular_velocity_std"),
    ("{sensor_noise: {rpy_std: -1}}", "sensor_noise.rpy_std"),
]


def test_a_stand_commanded_still_and_a_gait_from_it_commanded_to_move_are_valid():
    from drake_a1.config import load_scenario

    validate_scenario(load_scenario(scenario_text="{gait: {kind: stand}, command: {segments: [{vx: 0.0}, "
                                                  "{gait: {kind: trot}, vx: 0.3}, {gait: {kind: stand}}]}}"))


def test_defaults_are_valid():
    validate_scenario(Scenario())


@pytest.mark.parametrize("text, field", CASES, ids=[c[1] for c in CASES])
def test_invalid_field_is_named(text, field):
    scenario = load_scenario(scenario_text=text)
    with pytest.raises(ValueError, match=rf"^{field}(\[\d+\])? = .+: "):
        validate_scenario(scenario)
    with pytest.raises(ValueError, match=field):
        build_quadruped_diagram(scenario)


@pytest.mark.parametrize("text, message", [
    ("{mpc: {drop_probability: 1.0}}", "mpc.drop_probability = 1.0: must be in [0, 1)"),
    ("{sensor_noise: {velocity_std: -0.01}}", "sensor_noise.velocity_std = -0.01: must be a finite number ≥ 0"),
    ("{random_seed: -1}", "random_seed = -1: must be a whole number in [0, 2³²)"),
])
def test_fault_options_messages(text, message):
    with pytest.raises(ValueError) as error:
        validate_scenario(load_scenario(scenario_text=text))
    assert str(error.value) == message


@pytest.mark.parametrize("text, key", [("{mpc: {bogus: 1}}", "bogus"), ("{typo_key: 3}", "typo_key"),
                                       ("{mpc: {horizon: ten}}", "mpc.horizon: expected a whole number, got ten")])
def test_unknown_keys_and_bad_types_are_value_errors_naming_them(text, key):
    # An unknown key is named; a value of the wrong type by its field path and the value.
    with pytest.raises(ValueError, match=key):
        load_scenario(scenario_text=text)


def test_cli_prints_one_line_and_exits_2(tmp_path):
    scenario = tmp_path / "bad.yaml"
    scenario.write_text("gait: {duty: 1.5}\n")
    result = subprocess.run([sys.executable, "-m", "drake_a1.diagrams.cli", "run", str(scenario), "--quiet"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2
    errors = [line for line in result.stderr.splitlines() if line.strip()]
    assert errors == ["error: gait.duty = 1.5: must be in (0, 1)"]
    assert "Traceback" not in result.stderr + result.stdout
    unknown = tmp_path / "unknown.yaml"
    unknown.write_text("mpc: {horizn: 10}\n")
    result = subprocess.run([sys.executable, "-m", "drake_a1.diagrams.cli", "run", str(unknown), "--quiet"],
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 2 and "horizn" in result.stderr and "Traceback" not in result.stderr


@pytest.mark.parametrize("arguments", [
    ["table1", "--workers", "0"], ["cases", "none", "--workers", "0"], ["sweep", "--workers", "-1"],
    ["bench", "--table1", "1", "0"], ["bench", "--ratio-runs", "0"], ["sweep", "--workers", "two"]])
def test_counts_below_one_are_a_usage_error_in_every_subcommand(arguments):
    # 0 workers once meant "all cores" in some subcommands; now it is an error before any work.
    result = subprocess.run([sys.executable, "-m", "drake_a1.diagrams.cli", *arguments], capture_output=True, text=True,
                            timeout=60)
    assert result.returncode == 2
    assert "must be ≥ 1" in result.stderr or "is not a whole number" in result.stderr
    assert "Traceback" not in result.stderr


@pytest.mark.parametrize("flag", ["--html", "--npz"])
def test_an_output_into_a_missing_directory_is_refused_before_the_run(tmp_path, flag):
    # Checked when the arguments are read: the run never starts (it would be lost at its end).
    stand = Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "stand.yaml"
    for target, message in ((tmp_path / "missing" / "out", "does not exist"), (tmp_path, "is a directory")):
        result = subprocess.run([sys.executable, "-m", "drake_a1.diagrams.cli", "run", str(stand), flag, str(target)],
                                capture_output=True, text=True, timeout=60)
        assert result.returncode == 2 and message in result.stderr and "Traceback" not in result.stderr
        assert "1000 x MSE" not in result.stdout  # no simulation ran


@pytest.mark.parametrize("text, message", [
    ("{duration: 5, duration: 7}", "key 'duration' given twice (line 1)"),
    ("{mpc: {horizon: 10, horizon: 12}}", "key 'horizon' given twice"),
    ("{duration: 5", "YAML syntax: expected ',' or '}'"),
    ("{command: {segments: [{vx: 1}}}", "YAML syntax"),
])
def test_yaml_syntax_and_duplicate_keys_are_one_line_errors(tmp_path, text, message):
    # YAML itself keeps the last of two equal keys: a typo would silently win.
    with pytest.raises(ValueError, match=re.escape(message)):
        load_scenario(scenario_text=text)
    scenario = tmp_path / "bad.yaml"
    scenario.write_text(text)
    with pytest.raises(ValueError, match=re.escape(str(scenario))):
        load_scenario(scenario)
    result = subprocess.run([sys.executable, "-m", "drake_a1.diagrams.cli", "run", str(scenario), "--quiet"],
                            capture_output=True, text=True, timeout=60)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert len(result.stderr.strip().splitlines()) == 1 and message.split(":")[0] in result.stderr


def test_the_logs_file_printed_is_the_one_written(tmp_path):
    from drake_a1.diagrams.simulation import run_scenario

    result = run_scenario(Scenario(duration=0.1), progress_interval=0)
    written = result.save_npz(tmp_path / "logs")
    assert written == tmp_path / "logs.npz" and written.is_file() and not (tmp_path / "logs").exists()
    assert result.save_npz(tmp_path / "run.npz") == tmp_path / "run.npz"


def test_a_fall_stops_the_run_early_and_invalidates_its_figures():
    from drake_a1.diagrams.simulation import run_scenario
    from drake_a1.config import ForceTerm

    scenario = Scenario(duration=6.0)
    scenario.disturbance.terms = [ForceTerm(offset=400.0, direction=[0.0, 1.0, 0.0])]  # shoved sideways
    result = run_scenario(scenario)
    assert result.summary.fell and 0.0 < result.summary.fell_at < 3.0
    assert result.summary.duration < 4.0  # stopped within a second of the fall
    assert not result.summary.mse_valid and "INVALID" in result.summary.format()


def test_the_same_scenario_twice_gives_identical_logs():
    from drake_a1.diagrams.experiments import PAPER_TABLE1, protocol_scenario
    from drake_a1.diagrams.simulation import run_scenario

    scenario = protocol_scenario(PAPER_TABLE1[5], "periodic")
    scenario.duration = 3.0
    first, second = run_scenario(scenario, progress_interval=0), run_scenario(scenario, progress_interval=0)
    for name in ("plant_states", "forces", "parameters", "residual"):
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name), err_msg=name)


def test_weight_presets_resolve_and_explicit_weights_win():
    from drake_a1.config import WEIGHT_PRESETS
    from drake_a1.diagrams.experiments import PAPER_TABLE1, protocol_scenario

    default = load_scenario().mpc
    assert default.preset == "all_directions"
    assert default.resolved_state_weights() == list(WEIGHT_PRESETS["all_directions"].state_weights)
    assert default.resolved_force_rate_weight() == WEIGHT_PRESETS["all_directions"].force_rate_weight > 0
    paper = load_scenario(scenario_text="{mpc: {preset: paper}}").mpc
    assert paper.resolved_state_weights() == list(WEIGHT_PRESETS["paper"].state_weights)
    assert paper.resolved_force_rate_weight() == 0.0  # the paper's code has no such term
    assert WEIGHT_PRESETS["all_directions"] != WEIGHT_PRESETS["paper"]
    mine = load_scenario(scenario_text="{mpc: {preset: paper, state_weights: [1,1,1,1,1,1,1,1,1,1,1,1], "
                                       "force_rate_weight: 3e-5}}")
    assert mine.mpc.resolved_state_weights() == [1.0] * 12
    assert mine.mpc.resolved_force_rate_weight() == 3e-5
    # Table 1 is measured with the paper's set whatever the Scenario's default.
    assert protocol_scenario(PAPER_TABLE1[0], "baseline").mpc.preset == "paper"
