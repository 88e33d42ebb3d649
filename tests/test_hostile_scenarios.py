"""Hostile Scenario input through a YAML file, --scenario_text and the Python API: a value of the
wrong shape or type, Drake's own configs, absurd numbers, values that would hang a run, YAML nested
thousands deep. Each is one line naming the field, exit 2 (a ValueError from the API), no
traceback, nothing written, within seconds; valid YAML that pydrake takes (merge keys, a pipe read
once) runs."""

import dataclasses
import math
import os
import re
import signal
import subprocess
import sys
import threading
import time
import typing
from pathlib import Path

import pytest
from pydrake.common.yaml import yaml_dump_typed
from pydrake.multibody.plant import MultibodyPlantConfig
from pydrake.systems.analysis import SimulatorConfig

from drake_a1.config import CommandSegment, ForceTerm, Scenario, load_scenario
from drake_a1.diagrams.cli import main
from drake_a1.diagrams.simulation import run_scenario
from drake_a1.estimator_config import ESTIMATOR_CONFIGS
from drake_a1.terrain_config import FrictionPatch, RoughGround, TerrainStep
from drake_a1.validation import validate_scenario
from drake_a1.validation_bounds import BOUNDS

from cli_refusal import TROT, assert_refused_in_one_line, text

DEEP = "[" * 3000 + "]" * 3000

# (arguments of `drake-a1`, a piece of the one line it must print)
CLI_CASES = [
    # A scalar where a mapping belongs, a mapping where a list belongs, a list where a scalar belongs.
    (text("{gait: 5}"), "gait: expected a mapping (a GaitConfig), got 5 (line 1)"),
    (text("{command: {segments: [5]}}"), "command.segments[0]: expected a mapping (a CommandSegment), got 5"),
    (text("{plant_config: 5}"), "plant_config: expected a mapping (a MultibodyPlantConfig), got 5"),
    (text("{simulator_config: [1]}"), "simulator_config: expected a mapping (a SimulatorConfig), got a list"),
    (text("{mpc: [1, 2]}"), "mpc: expected a mapping (a MpcConfig), got a list"),
    (text("{command: {segments: {vx: 1}}}"), "command.segments: expected a list, got a mapping"),
    (text("{disturbance: {terms: [5]}}"), "disturbance.terms[0]: expected a mapping (a ForceTerm), got 5"),
    (text("{estimator: 5}"), "estimator: expected a mapping, e.g. !AdaptiveEstimator {...}, got 5"),
    (text("{estimator: !AdaptiveEstimator 5}"), "estimator: expected a mapping"),
    (text("{estimator: !AdaptiveEstimator {drift: [1]}}"), "estimator.drift: expected a number, got a list"),
    (text("{gait: {phase_offsets: abcd}}"), "gait.phase_offsets: expected a list, got abcd"),
    (text("{gait: {phase_offsets: [[0], 0, 0, 0]}}"), "gait.phase_offsets[0]: expected a number, got a list"),
    (text("{mpc: {solver: {name: daqp}}}"), "mpc.solver: expected a string, got a mapping"),
    (text("{mpc: {solver: 5}}"), "mpc.solver: expected a string, got 5"),
    (text("{gait: !Walk {}}"), "gait: a tag (!Walk) where no choice of type belongs"),
    (text("{duration: !Long 5}"), "duration: a tag (!Long)"),
    (text("5"), "the document: expected a mapping of Scenario's fields, got 5"),
    (text("{mpc: {[1]: 2}}"), "mpc: a key must be a name, got a list"),
    (text("{command: {segments: [{<<: 5}]}}"), "expected a mapping or list of mappings for merging"),
    (text("{duration: 5}\n---\n{duration: 6}"), "expected a single document"),
    # A number given as a string or a boolean, a whole number as a fraction.
    (text('{duration: "5"}'), "duration: expected a number, got '5' (a quoted string)"),
    (text("{mpc: {horizon: true}}"), "mpc.horizon: expected a whole number, got true"),
    (text("{mpc: {horizon: 16.5}}"), "mpc.horizon: expected a whole number, got 16.5"),
    (text("{mpc: {period: '0.026'}}"), "mpc.period: expected a number, got '0.026' (a quoted string)"),
    (text("{gait: {period: yes}}"), "gait.period: expected a number, got yes"),
    (text("{command: {segments: [{duration: 1, vx: fast}]}}"), "command.segments[0].vx: expected a number, got fast"),
    (text("{leg_control: {gravity_compensation: 'true'}}"), "leg_control.gravity_compensation: expected true or false"),
    # Drake's own configs.
    (text("{simulator_config: {integration_scheme: bogus}}"), "simulator_config.integration_scheme = 'bogus': must be one of"),
    (text("{simulator_config: {max_step_size: -1}}"), "simulator_config.max_step_size = -1.0: must be at least"),
    (text("{simulator_config: {max_step_size: 1e308}}"), "simulator_config.max_step_size = 1e+308: must be at most"),
    (text("{simulator_config: {accuracy: 0}}"), "simulator_config.accuracy = 0.0: must be at least"),
    (text("{simulator_config: {accuracy: 2}}"), "simulator_config.accuracy = 2.0: must be at most 1"),
    (text("{simulator_config: {target_realtime_rate: -1}}"), "simulator_config.target_realtime_rate = -1.0"),
    (text("{simulator_config: {target_realtime_rate: 1e300}}"), "simulator_config.target_realtime_rate = 1e+300"),
    (text("{simulator_config: {publish_every_time_step: 5}}"), "simulator_config.publish_every_time_step: expected true"),
    (text("{simulator_config: {use_error_control: 'no'}}"), "simulator_config.use_error_control: expected true"),
    (text("{simulator_config: {start_time: 5}}"), "simulator_config.start_time = 5.0: must be 0 s"),
    (text("{plant_config: {sap_near_rigid_threshold: 2}}"), "plant_config.sap_near_rigid_threshold = 2.0: must be at most 1"),
    (text("{plant_config: {penetration_allowance: 1e308}}"), "plant_config.penetration_allowance = 1e+308"),
    (text("{plant_config: {stiction_tolerance: 1e-300}}"), "plant_config.stiction_tolerance = 1e-300"),
    (text("{plant_config: {use_sampled_output_ports: 3}}"), "plant_config.use_sampled_output_ports: expected true"),
    # Absurd numbers: refused by what the A1 and its controllers can do.
    (text("{command: {segments: [{duration: 1, vx: 1e308}]}}"), "command.segments[0].vx = 1e+308: must be at most 5 m/s"),
    (text("{command: {segments: [{duration: 1, vy: -6}]}}"), "command.segments[0].vy = -6.0: must be at least -5 m/s"),
    (text("{command: {segments: [{duration: 1, yaw_rate: 1e308}]}}"), "command.segments[0].yaw_rate = 1e+308"),
    (text("{command: {max_acceleration: 1e308}}"), "command.max_acceleration = 1e+308: must be at most 100 m/s²"),
    (text("{gait: {phase_offsets: [1e308, 0, 0, 0]}}"), "gait.phase_offsets[0] = 1e+308: must be at most 1"),
    (text("{gait: {start_time: 1e300}}"), "gait.start_time = 1e+300: must be at most 86400 s"),
    (text("{estimator: !AdaptiveEstimator {drift: 1e300}}"), "estimator.drift = 1e+300: must be at most 10000 N/√s"),
    (text("{estimator: !AdaptiveEstimator {preview: 1e300}}"), "estimator.preview = 1e+300"),
    (text("{duration: 1e400}"), "duration = inf"),
    (text("{disturbance: {terms: [{amplitude: 1e13}]}}"), "disturbance.terms[0].amplitude = 10000000000000.0: must be at most 1e+12 N"),
    (text("{disturbance: {terms: [{amplitude: 1, phase: 90}]}}"), "disturbance.terms[0].phase = 90.0: must be at most"),
    (text("{disturbance: {terms: [{amplitude: 1, direction: [1e308, 1e308, 1e308]}]}}"), "disturbance.terms[0].direction"),
    (text("{disturbance: {point: [1e308, 0, 0]}}"), "disturbance.point[0] = 1e+308: must be at most 0.5 m"),
    (text("{leg_control: {swing_kp: [1e308, 900, 900]}}"), "leg_control.swing_kp[0] = 1e+308"),
    (text("{mpc: {state_weights: [1e308, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]}}"), "mpc.state_weights[0] = 1e+308"),
    (text("{residual: {weights: [1e308, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]}}"), "residual.weights[0] = 1e+308"),
    (text("{sensor_noise: {rpy_std: 1e308}}"), "sensor_noise.rpy_std = 1e+308"),
    (text("{payload: {position: [1e308, 0, 0]}}"), "payload.position"),
    # Values that would hang a run.
    (text("{gait: {period: 999999.988}}"), "gait.period = 999999.988: must be at most 4 s"),
    (text("{gait: {period: 0.026}}"), "gait.duty = 0.5: leaves no stance or no swing tick in the 1 MPC ticks"),
    (text("{plant_config: {time_step: 1e-300}}"), "plant_config.time_step = 1e-300: must be at least 1e-05 s"),
    (text("{simulator_config: {target_realtime_rate: 1e-6}}"),
     "simulator_config.target_realtime_rate = 1e-06: must be 0 (not paced) or at least 0.1"),
    (text("{mpc: {horizon: 1000}}"), "mpc.horizon = 1000: must be at most 200"),
    (text("{mpc: {solver_max_iterations: 1000000000}}"), "mpc.solver_max_iterations = 1000000000: must be at most"),
    # YAML nested thousands deep.
    (text(DEEP), "scenario text: YAML nested deeper than 32 levels"),
    (text("{a: " * 3000 + "}" * 3000), "scenario text: YAML nested deeper than 32 levels"),
    # The other subcommands that read a scenario.
    (["graphviz", "d.dot", "--scenario_text", "{gait: 5}"], "gait: expected a mapping"),
    (["graphviz", "d.dot", "--scenario_text", DEEP], "YAML nested deeper"),
    (["graphviz", "d.dot", "--scenario_text", "{gait: {period: 999999.988}}"], "gait.period = 999999.988"),
    (["table1", "--scenario_text", "{mpc: [1, 2]}"], "mpc: expected a mapping"),
    (["table1", "--scenario_text", "{plant_config: {time_step: 1e-300}}"], "plant_config.time_step = 1e-300"),
    (["cases", "none", "--scenario_text", "{estimator: 5}"], "estimator: expected a mapping"),
    (["cases", "none", "--scenario_text", "{simulator_config: {target_realtime_rate: 1e-6}}"],
     "simulator_config.target_realtime_rate = 1e-06"),
    (["sweep", "--scenario_text", "{command: {segments: {vx: 1}}}"], "command.segments: expected a list"),
    (["sweep", "--scenario_text", "{estimator: !AdaptiveEstimator {drift: 1e300}}"], "estimator.drift = 1e+300"),
]


@pytest.mark.parametrize("arguments, expected", CLI_CASES, ids=[" ".join(a[-2:])[:60] for a, _ in CLI_CASES])
def test_hostile_scenario_text_is_one_line_and_exit_2(arguments, expected, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert_refused_in_one_line(arguments, expected, tmp_path, capsys)


@pytest.mark.parametrize("content, expected, read", [
    (DEEP, "YAML nested deeper than 32 levels", True),
    ("gait: 5\n", "gait: expected a mapping (a GaitConfig), got 5 (line 1)", True),
    ("duration: 5\nmpc:\n  horizon: '16'\n", "mpc.horizon: expected a whole number, got '16' (a quoted string) (line 3)",
     True),
    (b"duration: \xff\n", "not UTF-8 text", True),
    ("# " + "x" * (2**20 + 10), "larger than 1048576 bytes", True),
    ("duration: 5\ncommand:\n  segments:\n  - {duration: 1, vx: 1e308}\n", "command.segments[0].vx = 1e+308", False),
], ids=["deep", "scalar for a mapping", "quoted number", "not UTF-8", "too large", "overflowing speed"])
def test_a_hostile_scenario_file_is_one_line_and_exit_2(content, expected, read, tmp_path_factory, tmp_path,
                                                          monkeypatch, capsys):
    scenario = tmp_path_factory.mktemp("input") / "hostile.yaml"
    scenario.write_bytes(content if isinstance(content, bytes) else content.encode())
    monkeypatch.chdir(tmp_path)
    line = assert_refused_in_one_line(["run", str(scenario)], expected, tmp_path, capsys)
    assert (str(scenario) in line) == read  # what the file cannot be read as names the file; a value, its field


def test_a_directory_as_the_scenario_is_one_line(tmp_path, monkeypatch, capsys):
    (tmp_path / "scenarios").mkdir()
    monkeypatch.chdir(tmp_path / "scenarios")
    assert_refused_in_one_line(["run", str(tmp_path)], "Is a directory", tmp_path / "scenarios", capsys)


# Merge keys and anchors, as pydrake's loader takes them (anchors kept under a private root key,
# which pydrake ignores, or defined where first used).
MERGED = """\
_slow: &slow {duration: 0.2, vx: 0.3}
duration: 0.3
command:
  segments:
  - *slow
  - {<<: *slow, vx: 0.5}
  - <<: *slow
    yaw_rate: 0.2
"""


def test_merge_keys_and_anchors_load_to_their_values():
    scenario = load_scenario(scenario_text=MERGED)
    assert scenario.command.segments == [CommandSegment(duration=0.2, vx=0.3), CommandSegment(duration=0.2, vx=0.5),
                                         CommandSegment(duration=0.2, vx=0.3, yaw_rate=0.2)]
    inline = load_scenario(scenario_text="{command: {segments: [&s {duration: 1, vx: 0.3}, {<<: *s, vx: 0.5}]}}")
    assert [segment.vx for segment in inline.command.segments] == [0.3, 0.5]
    assert all(segment.duration == 1.0 for segment in inline.command.segments)


def test_a_key_given_twice_is_refused_but_a_merged_key_may_be_overridden():
    with pytest.raises(ValueError, match="key 'vx' given twice"):
        load_scenario(scenario_text="{command: {segments: [{vx: 0.3, vx: 0.5}]}}")
    scenario = load_scenario(scenario_text="{command: {segments: [&s {vx: 0.3}, {<<: *s, vx: 0.5}]}}")
    assert scenario.command.segments[1].vx == 0.5


def test_an_empty_document_changes_nothing(tmp_path):
    empty = tmp_path / "empty.yaml"
    empty.write_text("# no fields\n")
    assert yaml_dump_typed(load_scenario(empty, "")) == yaml_dump_typed(Scenario())


def _pipe_holding(directory: Path, content: str) -> tuple[str, threading.Thread]:
    """A named pipe (FIFO) in `directory` that a thread fills with `content` once: it can be read only once."""
    path = directory / "scenario.yaml"
    os.mkfifo(path)

    def write():
        with open(path, "w") as pipe:
            pipe.write(content)

    writer = threading.Thread(target=write, daemon=True)
    writer.start()
    return str(path), writer


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="needs named pipes")
def test_a_scenario_from_a_pipe_is_read_once_and_runs(tmp_path_factory, tmp_path, monkeypatch, capsys):
    path, writer = _pipe_holding(tmp_path_factory.mktemp("pipe"), MERGED)
    assert load_scenario(path).command.segments[1].vx == 0.5
    writer.join(timeout=5)
    path, writer = _pipe_holding(tmp_path_factory.mktemp("pipe"), MERGED)
    monkeypatch.chdir(tmp_path)
    assert main(["run", path, "--quiet"]) == 0
    writer.join(timeout=5)
    out, err = capsys.readouterr()
    assert "Traceback" not in err and f"scenario: {path}" in out


# The Python API -----------------------------------------------------------------------------------

@pytest.mark.parametrize("options, expected", [
    ({"progress_interval": float("inf")}, "progress_interval = inf"),
    ({"progress_interval": float("nan")}, "progress_interval = nan"),
    ({"progress_interval": -1.0}, "progress_interval = -1.0"),
    ({"html": "DIRECTORY"}, "is not a regular file"),
    ({"html": "/nonexistent/run.html"}, "directory /nonexistent does not exist"),
    ({"mpc": lambda *args, **kwargs: None}, "the mpc factory returned None"),
    ({"leg_controller": lambda *args, **kwargs: None}, "the leg_controller factory returned None"),
    ({"estimator": lambda *args, **kwargs: 5}, "the estimator factory returned 5"),
    ({"mpc": 5}, "mpc = 5: must be a factory"),
    ({"disturbance_source": lambda *args, **kwargs: None}, "the disturbance_source factory returned None"),
    ({"between_seconds": 5}, "between_seconds = 5"),
], ids=["progress inf", "progress nan", "progress < 0", "html directory", "html nowhere", "mpc None",
        "leg controller None", "estimator 5", "mpc not callable", "source None", "between_seconds"])
def test_bad_run_options_are_value_errors_before_the_run(options, expected, tmp_path, monkeypatch):
    from drake_a1.diagrams import simulation

    def the_run_started(*args, **kwargs):
        raise AssertionError("the simulation was advanced")

    monkeypatch.setattr(simulation, "_advance", the_run_started)
    options = {name: str(tmp_path) if value == "DIRECTORY" else value for name, value in options.items()}
    with pytest.raises(ValueError) as error:
        run_scenario(Scenario(duration=0.2), **options)
    assert expected in str(error.value) and "\n" not in str(error.value)
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("scenario_text, expected", [
    ("{gait: 5}", "scenario text: gait: expected a mapping"),
    ("{estimator: 5}", "scenario text: estimator: expected a mapping"),
    (DEEP, "scenario text: YAML nested deeper than 32 levels"),
    ('{duration: "5"}', "scenario text: duration: expected a number"),
])
def test_load_scenario_refuses_hostile_text_with_a_value_error(scenario_text, expected):
    with pytest.raises(ValueError) as error:
        load_scenario(scenario_text=scenario_text)
    assert str(error.value).startswith(expected) and "\n" not in str(error.value)


# Every numeric field has a range ------------------------------------------------------------------

def _config_classes() -> dict[type, str]:
    """Each config class of a Scenario and where one sits in it."""
    where = {Scenario: "", MultibodyPlantConfig: "plant_config", SimulatorConfig: "simulator_config",
             CommandSegment: "command.segments[0]", ForceTerm: "disturbance.terms[0]",
             TerrainStep: "terrain.steps[0]", RoughGround: "terrain.rough", FrictionPatch: "terrain.friction_patches[0]"}
    for item in dataclasses.fields(Scenario):
        kind = typing.get_type_hints(Scenario)[item.name]
        if dataclasses.is_dataclass(kind):
            where[kind] = item.name
            for inner in dataclasses.fields(kind):  # a group of configs (sensing: imu, encoders, kalman)
                inner_kind = typing.get_type_hints(kind)[inner.name]
                if dataclasses.is_dataclass(inner_kind):
                    where[inner_kind] = f"{item.name}.{inner.name}"
    for kind in ESTIMATOR_CONFIGS.values():
        where[kind] = "estimator"
    return where


def _numeric_fields(kind: type) -> list[str]:
    if dataclasses.is_dataclass(kind):
        hints = typing.get_type_hints(kind)
    else:
        hints = {item.name: item.type for item in kind.__fields__}
    numeric = []
    for name, hint in hints.items():
        arguments = [a for a in typing.get_args(hint) if a is not type(None)]
        if hint in (int, float) or (arguments and all(a in (int, float) for a in arguments)):
            numeric.append(name)
    return numeric


def test_every_numeric_field_of_every_config_has_a_bound():
    classes = _config_classes()
    assert set(classes) == set(BOUNDS)
    for kind in classes:
        assert set(_numeric_fields(kind)) == set(BOUNDS[kind]), kind.__name__


def _scenario_with(kind: type, name: str, value) -> tuple[Scenario, str]:
    """A default Scenario with field `name` of its `kind` config set to `value` (every item of a list)."""
    scenario = Scenario()
    scenario.disturbance.terms = [ForceTerm(amplitude=1.0)]
    scenario.terrain.steps, scenario.terrain.friction_patches = [TerrainStep()], [FrictionPatch()]
    if kind in ESTIMATOR_CONFIGS.values():
        scenario.controller = next(c for c, k in ESTIMATOR_CONFIGS.items() if k is kind)
        scenario.estimator = kind()
    path = _config_classes()[kind]
    target = scenario
    for part in filter(None, path.replace("[0]", "").split(".")):
        target = getattr(target, part)
        target = target[0] if isinstance(target, list) else target
    old = getattr(target, name)
    setattr(target, name, [value] * (len(old) or 12) if isinstance(old, list) else value)  # empty: mpc.state_weights
    return scenario, f"{path}.{name}" if path else name


def _outside(bound) -> list:
    values = []
    if bound.high is not None:
        values.append(bound.high + max(1, abs(bound.high)))
    if bound.low is not None:
        values.append(bound.low - max(1, abs(bound.low)))
    return values


@pytest.mark.parametrize("kind, name", [(kind, name) for kind in BOUNDS for name in BOUNDS[kind]],
                         ids=[f"{kind.__name__}.{name}" for kind in BOUNDS for name in BOUNDS[kind]])
def test_an_absurd_or_out_of_range_value_is_refused_naming_its_field(kind, name):
    for value in (1e308, -1e308, math.nan, *_outside(BOUNDS[kind][name])):
        scenario, field = _scenario_with(kind, name, value)
        with pytest.raises(ValueError) as error:
            validate_scenario(scenario)
        message = str(error.value)
        # The field by its path; one bounded by a relation (frequency + frequency_rate · t) by its name in it.
        assert field in message or (field.rsplit(".", 1)[0] in message and name in message), (value, message)
        assert "\n" not in message


def test_the_defaults_and_the_scenario_files_are_within_the_bounds():
    validate_scenario(Scenario())
    for path in sorted((Path(TROT).parent).rglob("*.yaml")):
        validate_scenario(load_scenario(path))


@pytest.mark.slow
@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="POSIX signals")
def test_a_paced_run_stops_on_ctrl_c(tmp_path):
    process = subprocess.Popen([sys.executable, "-m", "drake_a1.diagrams.cli", "run", TROT, "--scenario_text",
                                "{simulator_config: {target_realtime_rate: 0.1}}"], cwd=tmp_path,
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                               # Ctrl+C's default action in the child, whatever the test process's: a
                               # child inherits an ignored SIGINT, and Python then raises no
                               # KeyboardInterrupt for it.
                               preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    try:
        time.sleep(8.0)  # into the paced run (each simulated 2 ms takes 20 ms)
        assert process.poll() is None
        signalled = time.monotonic()
        process.send_signal(signal.SIGINT)
        _, err = process.communicate(timeout=30)
    finally:
        if process.poll() is None:
            process.kill()
    assert process.returncode == 130 and "interrupted" in err, err
    assert time.monotonic() - signalled < 3.0


def _set_raw(scenario: Scenario, kind: type, name: str, value) -> None:
    target = scenario
    for part in filter(None, _config_classes()[kind].replace("[0]", "").split(".")):
        target = getattr(target, part)
        target = target[0] if isinstance(target, list) else target
    setattr(target, name, value)


_WRONG_VALUES = (None, "x", 5, True, math.nan, math.inf, 1e308, -1e308, {}, [1], [None] * 3, ["a"] * 12)


@pytest.mark.parametrize("kind", list(BOUNDS), ids=[kind.__name__ for kind in BOUNDS])
def test_any_wrong_value_of_any_field_through_the_api_is_a_value_error_or_valid(kind):
    names = [item.name for item in (dataclasses.fields(kind) if dataclasses.is_dataclass(kind) else kind.__fields__)]
    for name in names:
        for value in _WRONG_VALUES:
            for as_given in (True, False):  # the value itself, and a list of it where a list belongs
                try:
                    scenario, _ = _scenario_with(kind, name, value)
                    if as_given:
                        _set_raw(scenario, kind, name, value)
                except (TypeError, ValueError):  # a pydrake config refuses the assignment itself
                    continue
                try:
                    validate_scenario(scenario)
                except ValueError as error:
                    assert "\n" not in str(error)


@pytest.mark.parametrize("arguments, expected", [
    ({"defaults": 5}, "defaults = 5: must be a Scenario or None"),
    ({"scenario_text": 5}, "scenario text = 5: must be a string of YAML"),
    ({"filename": 5}, "filename = 5: must be a path"),  # not file descriptor 5
])
def test_load_scenario_refuses_arguments_of_the_wrong_kind(arguments, expected):
    with pytest.raises(ValueError, match=re.escape(expected)):
        load_scenario(**arguments)
