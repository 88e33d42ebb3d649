"""Checks of the configs before anything is built: each problem is a ValueError naming the field,
the value, and what is allowed.

One check function per config dataclass. The systems call the check of their own config in their
constructors, and `validate_scenario` calls all of them plus the checks that relate one config to
another (the clock: plant step, leg-control period, MPC period, gait period), so every field has
one rule and one message wherever it is checked.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.analysis import GetIntegrationSchemes, SimulatorConfig
from pydrake.systems.framework import DiagramBuilder

from drake_a1.clock import whole_ticks
from drake_a1.config import (CONTROLLERS, FORCE_REFERENCES, GAIT_KINDS, SOLVERS, TERM_KINDS, WEIGHT_PRESETS, CommandConfig,
                             CommandSegment, DisturbanceConfig, ForceTerm, GaitConfig, LegControlConfig, MpcConfig,
                             PayloadConfig, Scenario, SensorNoiseConfig)
from drake_a1.estimator_config import (ESTIMATOR_CONFIGS, GROUND_FORCES, AdaptiveEstimator, ObserverEstimator, PeriodicEstimator,
                                       ResidualConfig, StaticEstimator, controller_of, estimator_config)
from drake_a1.robots import check_robot
from drake_a1.srb_model import STATE_SIZE
from drake_a1.tick_random import SEED_LIMIT
from drake_a1.terrain import check_ground_estimate, check_terrain
from drake_a1.validation_sensing import check_sensing
from drake_a1.validation_bounds import check_bounds, check_memory, check_realtime_rate, check_stand_is_still


def _fail(field: str, value, allowed: str):
    raise ValueError(f"{field} = {value!r}: {allowed}")


def _is_number(value) -> bool:
    return isinstance(value, (int, float, np.integer, np.floating)) and not isinstance(value, bool)


def _positive(field: str, value) -> None:
    if not (_is_number(value) and math.isfinite(value) and value > 0):
        _fail(field, value, "must be a finite number > 0")


def _non_negative(field: str, value) -> None:
    if not (_is_number(value) and math.isfinite(value) and value >= 0):
        _fail(field, value, "must be a finite number ≥ 0")


def _finite(field: str, value) -> None:
    if not (_is_number(value) and math.isfinite(value)):
        _fail(field, value, "must be a finite number")


def _unit_interval(field: str, value) -> None:
    if not (_is_number(value) and 0.0 <= value <= 1.0):
        _fail(field, value, "must be a number in [0, 1]")


def _whole_at_least(field: str, value, lowest: int) -> None:
    if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= lowest):
        _fail(field, value, f"must be a whole number ≥ {lowest}")


def _vector(field: str, values, size: int, check) -> None:
    if isinstance(values, (str, bytes)) or not hasattr(values, "__len__"):
        _fail(field, values, f"must be a list of {size} values")
    if len(values) != size:
        _fail(field, list(values), f"needs {size} values")
    for i, value in enumerate(values):
        check(f"{field}[{i}]", value)


def check_one_of(field: str, value, allowed: tuple) -> None:
    """ValueError unless `value` is one of `allowed` (the rule of every string choice of a config)."""
    if value not in allowed:
        _fail(field, value, f"must be one of {', '.join(allowed)}")


def check_whole_multiple(field: str, value: float, unit_field: str, unit: float) -> int:
    """`value / unit` as an int, or ValueError if it is not a whole number ≥ 1 (the clock's rule)."""
    count = whole_ticks(value, unit)
    if count is None:
        _fail(field, value, f"must be a whole number (≥ 1) of {unit_field} = {unit} s")
    return count


def check_gait(gait: GaitConfig, field: str = "gait") -> None:
    check_one_of(f"{field}.kind", gait.kind, GAIT_KINDS)
    if gait.period is not None:
        _positive(f"{field}.period", gait.period)
    if gait.duty is not None and not (_is_number(gait.duty) and 0.0 < gait.duty < 1.0):
        _fail(f"{field}.duty", gait.duty, "must be in (0, 1)")
    if not (isinstance(gait.phase_offsets, (list, tuple, np.ndarray)) and len(gait.phase_offsets) == 0):  # empty: the kind's
        _vector(f"{field}.phase_offsets", gait.phase_offsets, 4, _finite)
    _non_negative(f"{field}.start_time", gait.start_time)
    check_bounds(gait, field)


def check_gait_clock(gait: GaitConfig, mpc_period: float, field: str = "gait") -> int:
    """The gait's cycle in MPC ticks; ValueError unless it is a whole number of them with a stance
    tick and a swing tick at least (the gait scheduler's rule; a stand's duty is not used)."""
    definition = gait.definition()
    ticks = check_whole_multiple(f"{field}.period", definition.period, "mpc.period", mpc_period)
    if gait.kind != "stand" and not 0 < round(definition.duty * ticks) < ticks:
        _fail(f"{field}.duty", definition.duty,
              f"leaves no stance or no swing tick in the {ticks} MPC ticks of {field}.period")
    return ticks


def check_command(command: CommandConfig, field: str = "command") -> None:
    if not command.segments:
        _fail(f"{field}.segments", [], "needs at least one segment")
    for i, segment in enumerate(command.segments):
        _positive(f"{field}.segments[{i}].duration", segment.duration)
        for name in ("vx", "vy", "yaw_rate"):
            _finite(f"{field}.segments[{i}].{name}", getattr(segment, name))
    _positive(f"{field}.max_acceleration", command.max_acceleration)
    _positive(f"{field}.max_yaw_acceleration", command.max_yaw_acceleration)
    check_bounds(command, field)
    for i, segment in enumerate(command.segments):
        check_bounds(segment, f"{field}.segments[{i}]")
        if segment.gait is not None:
            if not isinstance(segment.gait, GaitConfig):
                _fail(f"{field}.segments[{i}].gait", segment.gait, "must be a gait ({kind: walk, ...}) or None")
            check_gait(segment.gait, f"{field}.segments[{i}].gait")


def check_mpc(mpc: MpcConfig, field: str = "mpc") -> None:
    _whole_at_least(f"{field}.horizon", mpc.horizon, 1)
    _positive(f"{field}.period", mpc.period)
    _positive(f"{field}.body_height", mpc.body_height)
    check_one_of(f"{field}.preset", mpc.preset, tuple(WEIGHT_PRESETS))
    if not (isinstance(mpc.state_weights, (list, tuple, np.ndarray)) and len(mpc.state_weights) == 0):  # empty: the preset's
        _vector(f"{field}.state_weights", mpc.state_weights, STATE_SIZE, _non_negative)
    _positive(f"{field}.force_weight", mpc.force_weight)
    if mpc.force_rate_weight is not None:
        _non_negative(f"{field}.force_rate_weight", mpc.force_rate_weight)
    if mpc.force_reference is not None:
        check_one_of(f"{field}.force_reference", mpc.force_reference, FORCE_REFERENCES)
    _positive(f"{field}.friction", mpc.friction)
    _non_negative(f"{field}.fz_min", mpc.fz_min)
    _positive(f"{field}.fz_max", mpc.fz_max)
    if mpc.fz_max <= mpc.fz_min:
        _fail(f"{field}.fz_max", mpc.fz_max, f"must be above {field}.fz_min = {mpc.fz_min}")
    _positive(f"{field}.max_position_error", mpc.max_position_error)
    _positive(f"{field}.max_yaw_error", mpc.max_yaw_error)
    check_one_of(f"{field}.solver", mpc.solver, SOLVERS)
    _positive(f"{field}.solver_tolerance", mpc.solver_tolerance)
    _whole_at_least(f"{field}.solver_max_iterations", mpc.solver_max_iterations, 1)
    if not (_is_number(mpc.drop_probability) and 0.0 <= mpc.drop_probability < 1.0):
        _fail(f"{field}.drop_probability", mpc.drop_probability, "must be in [0, 1)")
    check_bounds(mpc, field)


def check_leg_control(legs: LegControlConfig, field: str = "leg_control") -> None:
    _positive(f"{field}.period", legs.period)
    _positive(f"{field}.swing_height", legs.swing_height)
    _vector(f"{field}.swing_kp", legs.swing_kp, 3, _positive)
    _vector(f"{field}.swing_kd", legs.swing_kd, 3, _non_negative)
    _non_negative(f"{field}.stance_kd", legs.stance_kd)
    _non_negative(f"{field}.raibert_gain", legs.raibert_gain)
    check_bounds(legs, field)


def check_residual(residual: ResidualConfig, field: str = "residual") -> None:
    _vector(f"{field}.weights", residual.weights, STATE_SIZE, _non_negative)
    if not any(w > 0 for w in residual.weights):
        _fail(f"{field}.weights", list(residual.weights), "needs at least one weight > 0")
    if residual.ground_forces not in GROUND_FORCES:
        _fail(f"{field}.ground_forces", residual.ground_forces, f"must be one of {', '.join(GROUND_FORCES)}")
    check_bounds(residual, field)


def check_static_estimator(config: StaticEstimator, field: str = "estimator") -> None:
    _positive(f"{field}.window", config.window)
    check_bounds(config, field)


def check_periodic_estimator(config: PeriodicEstimator, field: str = "estimator") -> None:
    _check_fit(config, field)
    check_bounds(config, field)


def _check_fit(config: "PeriodicEstimator | AdaptiveEstimator", field: str) -> None:
    _positive(f"{field}.window", config.window)
    for name in ("min_fit_duration", "min_frequency", "min_f_statistic"):
        _non_negative(f"{field}.{name}", getattr(config, name))
    _positive(f"{field}.max_frequency", config.max_frequency)
    if config.max_frequency <= config.min_frequency:
        _fail(f"{field}.max_frequency", config.max_frequency, f"must be above {field}.min_frequency = {config.min_frequency}")


def check_observer_estimator(config: ObserverEstimator, field: str = "estimator") -> None:
    _positive(f"{field}.time_constant", config.time_constant)
    check_bounds(config, field)


def check_adaptive_estimator(config: AdaptiveEstimator, field: str = "estimator") -> None:
    _check_fit(config, field)
    for name in ("torque_f_statistic", "preview", "threshold", "filter_max_frequency", "filter_min_amplitude",
                 "change_ratio", "change_hold", "drift_ratio"):
        _non_negative(f"{field}.{name}", getattr(config, name))
    for name in ("drift", "noise_time_constant", "change_recent", "change_floor", "change_keep"):
        _positive(f"{field}.{name}", getattr(config, name))
    _vector(f"{field}.stride_profile", config.stride_profile, 3, _unit_interval)
    if config.terms not in (1, 2):
        _fail(f"{field}.terms", config.terms, "must be 1 or 2")
    if config.change_ratio > 0 and config.change_recent >= config.window:
        _fail(f"{field}.change_recent", config.change_recent,
              f"must be below {field}.window = {config.window} (the rest of the window is its reference)")
    check_bounds(config, field)


def check_estimator(scenario: Scenario) -> None:
    """The estimator config in force (`estimator_config`); an explicit one must be of the controller's kind."""
    given, kind = scenario.estimator, controller_of(scenario.estimator)
    if given is not None and kind is None:
        _fail("estimator", given, "must be None or one of " + ", ".join(c.__name__ for c in ESTIMATOR_CONFIGS.values()))
    if given is not None and kind != scenario.controller:
        raise ValueError(f"estimator = !{type(given).__name__}: the config of controller {kind!r} contradicts "
                         f"controller = {scenario.controller!r}")
    checks = {StaticEstimator: check_static_estimator, PeriodicEstimator: check_periodic_estimator,
              ObserverEstimator: check_observer_estimator, AdaptiveEstimator: check_adaptive_estimator}
    config = estimator_config(scenario)
    if config is not None:
        _check_bools(config, "estimator")
        checks[type(config)](config)


def check_sensor_noise(noise: SensorNoiseConfig, field: str = "sensor_noise") -> None:
    for name in ("velocity_std", "angular_velocity_std", "rpy_std"):
        _non_negative(f"{field}.{name}", getattr(noise, name))
    check_bounds(noise, field)


def check_disturbance(disturbance: DisturbanceConfig, field: str = "disturbance") -> None:
    _vector(f"{field}.point", disturbance.point, 3, _finite)
    for i, term in enumerate(disturbance.terms):
        where = f"{field}.terms[{i}]"
        check_one_of(f"{where}.kind", term.kind, TERM_KINDS)
        _finite(f"{where}.offset", term.offset)
        _finite(f"{where}.amplitude", term.amplitude)
        _non_negative(f"{where}.frequency", term.frequency)
        _finite(f"{where}.phase", term.phase)
        _non_negative(f"{where}.start_time", term.start_time)
        if term.end_time is not None:
            _finite(f"{where}.end_time", term.end_time)
            if not term.end_time > term.start_time:
                _fail(f"{where}.end_time", term.end_time, f"must be after start_time = {term.start_time}")
        _non_negative(f"{where}.ramp_time", term.ramp_time)
        _finite(f"{where}.frequency_rate", term.frequency_rate)
        _vector(f"{where}.direction", term.direction, 3, _finite)
        if not 1e-9 <= math.hypot(*term.direction) < 1e150:
            _fail(f"{where}.direction", list(term.direction), "must be a 3-vector of length in [1e-9, 1e150)")
        check_bounds(term, where)
    check_bounds(disturbance, field)


# The heaviest payload accepted, kg (about 1.5 × the robot's own mass): a bound that catches a
# wrong unit, not a claim that the robot carries it.
MAX_PAYLOAD_MASS = 20.0


def check_payload(payload: PayloadConfig, field: str = "payload") -> None:
    _non_negative(f"{field}.mass", payload.mass)
    if payload.mass > MAX_PAYLOAD_MASS:
        _fail(f"{field}.mass", payload.mass, f"must be at most {MAX_PAYLOAD_MASS} kg")
    _vector(f"{field}.position", payload.position, 3, _finite)
    if math.hypot(*payload.position) > 0.5:
        _fail(f"{field}.position", list(payload.position), "must be within 0.5 m of the trunk origin")
    check_bounds(payload, field)


def check_frequencies(scenario: Scenario) -> None:
    """Every frequency below the Nyquist rate of the sampling that sees it: the MPC and the estimators
    sample the robot once per mpc.period (and the plant steps far faster), so a disturbance above
    half that rate aliases into a slower one for every controller."""
    nyquist = 0.5 / scenario.mpc.period
    allowed = f"must be below the Nyquist rate 1 / (2 mpc.period) = {nyquist:.2f} Hz"
    if getattr(estimator_config(scenario), "max_frequency", 0.0) >= nyquist:
        _fail("estimator.max_frequency", estimator_config(scenario).max_frequency, allowed)
    for i, term in enumerate(scenario.disturbance.terms):
        stop = scenario.duration if term.end_time is None else min(term.end_time, scenario.duration)
        highest = max(abs(term.frequency + term.frequency_rate * max(term.start_time, 0.0)),  # |f + r t|: linear,
                      abs(term.frequency + term.frequency_rate * stop))  # so largest at an end; below 0 it aliases too
        if highest >= nyquist:
            name = "frequency" if term.frequency_rate == 0 else "frequency + frequency_rate · t"
            _fail(f"disturbance.terms[{i}].{name}", highest, allowed + " over the run")


def check_plant_config(config: MultibodyPlantConfig, field: str = "plant_config") -> None:
    """Drake's plant settings: the numbers here (Drake aborts the process on some), the names by
    building a plant once and naming the field Drake's message is about."""
    if not isinstance(config, MultibodyPlantConfig):
        _fail(field, config, "must be a pydrake MultibodyPlantConfig")
    _positive(f"{field}.time_step", config.time_step)
    _positive(f"{field}.penetration_allowance", config.penetration_allowance)
    _positive(f"{field}.stiction_tolerance", config.stiction_tolerance)
    _non_negative(f"{field}.sap_near_rigid_threshold", config.sap_near_rigid_threshold)
    check_bounds(config, field)
    try:
        AddMultibodyPlant(config, DiagramBuilder())
    except RuntimeError as error:
        message = " ".join(str(error).split())
        named = [name for name in ("discrete_contact_approximation", "contact_surface_representation",
                                   "contact_model", "penetration_allowance", "stiction_tolerance")
                 if name in message]
        where = f"{field}.{named[0]}" if named else field
        if config.discrete_contact_approximation == "tamsi" and "tamsi" in message.lower():
            message += (" (this Drake has no TAMSI solver, which Drake's releases after 1.51 drop: choose "
                        "another, e.g. --scenario_text \"{plant_config: {discrete_contact_approximation: sap}}\")")
        raise ValueError(f"{where}: {message}") from None


# The sub-configs of a Scenario and the dataclass each must be (a None or a dict in their place, from
# the Python API, would otherwise fail deep inside a check with a TypeError).
def check_types(scenario: Scenario) -> None:
    """Each sub-config of its dataclass, the list items of theirs, and the booleans booleans."""
    if not isinstance(scenario, Scenario):
        _fail("scenario", scenario, "must be a drake_a1.config.Scenario")
    defaults = Scenario()
    for item in dataclasses.fields(Scenario):
        value, default = getattr(scenario, item.name), getattr(defaults, item.name)
        if dataclasses.is_dataclass(default) or isinstance(default, (MultibodyPlantConfig, SimulatorConfig)):
            if not isinstance(value, type(default)):
                _fail(item.name, value, f"must be a {type(default).__name__}")
            if dataclasses.is_dataclass(value):
                _check_bools(value, item.name)
    for i, segment in enumerate(_items("command.segments", scenario.command.segments)):
        if not isinstance(segment, CommandSegment):
            _fail(f"command.segments[{i}]", segment, "must be a CommandSegment")
    for i, term in enumerate(_items("disturbance.terms", scenario.disturbance.terms)):
        if not isinstance(term, ForceTerm):
            _fail(f"disturbance.terms[{i}]", term, "must be a ForceTerm")


def _items(field: str, values) -> list:
    if not isinstance(values, (list, tuple)):
        _fail(field, values, "must be a list")
    return list(values)


def _check_bools(config, field: str) -> None:
    for item in dataclasses.fields(config):
        if item.type in ("bool", bool):
            value = getattr(config, item.name)
            if not isinstance(value, (bool, np.bool_)):
                _fail(f"{field}.{item.name}", value, "must be true or false")


def check_clock(scenario: Scenario) -> None:
    """One clock: the leg controller ticks on the plant's steps, the MPC on the leg controller's,
    the gait's switches on the MPC's."""
    legs, mpc, gait = scenario.leg_control, scenario.mpc, scenario.gait
    check_whole_multiple("leg_control.period", legs.period, "plant_config.time_step", scenario.plant_config.time_step)
    check_whole_multiple("mpc.period", mpc.period, "leg_control.period", legs.period)
    check_gait_clock(gait, mpc.period)
    for i, segment in enumerate(scenario.command.segments):
        if segment.gait is not None:
            check_gait_clock(segment.gait, mpc.period, f"command.segments[{i}].gait")


def check_simulator_config(config: SimulatorConfig, field: str = "simulator_config") -> None:
    """Drake's simulator settings: a scheme Drake has, the numbers in their ranges, a pace Ctrl-C can stop."""
    check_one_of(f"{field}.integration_scheme", config.integration_scheme, tuple(GetIntegrationSchemes()))
    check_bounds(config, field)
    check_realtime_rate(config, field)


def validate_scenario(scenario: Scenario) -> None:
    """Raises ValueError for the first invalid field of `scenario`."""
    check_types(scenario)
    check_robot(scenario.robot)
    _positive("duration", scenario.duration)
    if not (isinstance(scenario.random_seed, (int, np.integer)) and not isinstance(scenario.random_seed, bool)
            and 0 <= scenario.random_seed < SEED_LIMIT):
        _fail("random_seed", scenario.random_seed, "must be a whole number in [0, 2³²)")
    _positive("ground_friction", scenario.ground_friction)
    check_bounds(scenario, "")
    check_one_of("controller", scenario.controller, CONTROLLERS)
    check_plant_config(scenario.plant_config)
    check_simulator_config(scenario.simulator_config)
    check_gait(scenario.gait)
    check_command(scenario.command)
    check_mpc(scenario.mpc)
    check_leg_control(scenario.leg_control)
    check_clock(scenario)
    check_stand_is_still(scenario)
    check_residual(scenario.residual)
    check_estimator(scenario)
    check_sensor_noise(scenario.sensor_noise)
    check_sensing(scenario)
    check_disturbance(scenario.disturbance)
    check_payload(scenario.payload)
    check_terrain(scenario.terrain)
    check_ground_estimate(scenario.ground_estimate)
    check_memory(scenario)
    check_frequencies(scenario)
