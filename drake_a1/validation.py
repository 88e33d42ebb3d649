"""Checks of the configs before anything is built: each problem is a ValueError naming the field,
the value, and what is allowed.

One check function per config dataclass. The systems call the check of their own config in their
constructors, and `validate_scenario` calls all of them plus the checks that relate one config to
another (the clock: plant step, leg-control period, MPC period, gait period), so every field has
one rule and one message wherever it is checked.
"""

from __future__ import annotations

import math

import numpy as np

from drake_a1.clock import whole_ticks
from drake_a1.config import (CONTROLLERS, GAIT_KINDS, SOLVERS, TERM_KINDS, WEIGHT_PRESETS, CommandConfig,
                             DisturbanceConfig, GaitConfig, LegControlConfig, MpcConfig, PayloadConfig, RegressorConfig,
                             Scenario, SensorNoiseConfig)
from drake_a1.srb_model import STATE_SIZE
from drake_a1.tick_random import SEED_LIMIT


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


def _whole_at_least(field: str, value, lowest: int) -> None:
    if not (isinstance(value, (int, np.integer)) and not isinstance(value, bool) and value >= lowest):
        _fail(field, value, f"must be a whole number ≥ {lowest}")


def _vector(field: str, values, size: int, check) -> None:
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
    _positive(f"{field}.period", gait.period)
    if not (_is_number(gait.duty) and 0.0 < gait.duty < 1.0):
        _fail(f"{field}.duty", gait.duty, "must be in (0, 1)")
    _vector(f"{field}.phase_offsets", gait.phase_offsets, 4, _finite)
    _non_negative(f"{field}.start_time", gait.start_time)


def check_command(command: CommandConfig, field: str = "command") -> None:
    if not command.segments:
        _fail(f"{field}.segments", [], "needs at least one segment")
    for i, segment in enumerate(command.segments):
        _positive(f"{field}.segments[{i}].duration", segment.duration)
        for name in ("vx", "vy", "yaw_rate"):
            _finite(f"{field}.segments[{i}].{name}", getattr(segment, name))
    _positive(f"{field}.max_acceleration", command.max_acceleration)
    _positive(f"{field}.max_yaw_acceleration", command.max_yaw_acceleration)


def check_mpc(mpc: MpcConfig, field: str = "mpc") -> None:
    _whole_at_least(f"{field}.horizon", mpc.horizon, 1)
    _positive(f"{field}.period", mpc.period)
    _positive(f"{field}.body_height", mpc.body_height)
    check_one_of(f"{field}.preset", mpc.preset, tuple(WEIGHT_PRESETS))
    if len(mpc.state_weights) != 0:
        _vector(f"{field}.state_weights", mpc.state_weights, STATE_SIZE, _non_negative)
    _positive(f"{field}.force_weight", mpc.force_weight)
    if mpc.force_rate_weight is not None:
        _non_negative(f"{field}.force_rate_weight", mpc.force_rate_weight)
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


def check_leg_control(legs: LegControlConfig, field: str = "leg_control") -> None:
    _positive(f"{field}.period", legs.period)
    _positive(f"{field}.swing_height", legs.swing_height)
    _vector(f"{field}.swing_kp", legs.swing_kp, 3, _positive)
    _vector(f"{field}.swing_kd", legs.swing_kd, 3, _non_negative)
    _non_negative(f"{field}.stance_kd", legs.stance_kd)
    _non_negative(f"{field}.raibert_gain", legs.raibert_gain)


def check_regressor(regressor: RegressorConfig, field: str = "regressor") -> None:
    _positive(f"{field}.window", regressor.window)
    _vector(f"{field}.residual_weights", regressor.residual_weights, STATE_SIZE, _non_negative)
    if not any(w > 0 for w in regressor.residual_weights):
        _fail(f"{field}.residual_weights", list(regressor.residual_weights), "needs at least one weight > 0")
    _non_negative(f"{field}.min_fit_duration", regressor.min_fit_duration)
    _non_negative(f"{field}.min_frequency", regressor.min_frequency)
    _positive(f"{field}.max_frequency", regressor.max_frequency)
    if regressor.max_frequency <= regressor.min_frequency:
        _fail(f"{field}.max_frequency", regressor.max_frequency,
              f"must be above {field}.min_frequency = {regressor.min_frequency}")
    _non_negative(f"{field}.min_f_statistic", regressor.min_f_statistic)
    _positive(f"{field}.observer_time_constant", regressor.observer_time_constant)
    _positive(f"{field}.adaptive_drift", regressor.adaptive_drift)
    _positive(f"{field}.adaptive_noise_time_constant", regressor.adaptive_noise_time_constant)
    _non_negative(f"{field}.adaptive_preview", regressor.adaptive_preview)
    _non_negative(f"{field}.adaptive_threshold", regressor.adaptive_threshold)


def check_sensor_noise(noise: SensorNoiseConfig, field: str = "sensor_noise") -> None:
    for name in ("velocity_std", "angular_velocity_std", "rpy_std"):
        _non_negative(f"{field}.{name}", getattr(noise, name))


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
        direction = np.asarray(term.direction, dtype=float) if len(term.direction) == 3 else None
        if direction is None or not np.all(np.isfinite(direction)) or np.linalg.norm(direction) < 1e-9:
            _fail(f"{where}.direction", list(term.direction), "must be a finite 3-vector of non-zero length")


# The heaviest payload accepted, kg (about 1.5 × the robot's own mass): a bound that catches a
# wrong unit, not a claim that the robot carries it.
MAX_PAYLOAD_MASS = 20.0


def check_payload(payload: PayloadConfig, field: str = "payload") -> None:
    _non_negative(f"{field}.mass", payload.mass)
    if payload.mass > MAX_PAYLOAD_MASS:
        _fail(f"{field}.mass", payload.mass, f"must be at most {MAX_PAYLOAD_MASS} kg")
    _vector(f"{field}.position", payload.position, 3, _finite)
    if np.linalg.norm(np.asarray(payload.position, dtype=float)) > 0.5:
        _fail(f"{field}.position", list(payload.position), "must be within 0.5 m of the trunk origin")


def check_clock(scenario: Scenario) -> None:
    """One clock: the leg controller ticks on the plant's steps, the MPC on the leg controller's,
    the gait's switches on the MPC's."""
    legs, mpc, gait = scenario.leg_control, scenario.mpc, scenario.gait
    check_whole_multiple("leg_control.period", legs.period, "plant_config.time_step", scenario.plant_config.time_step)
    check_whole_multiple("mpc.period", mpc.period, "leg_control.period", legs.period)
    check_whole_multiple("gait.period", gait.period, "mpc.period", mpc.period)


def validate_scenario(scenario: Scenario) -> None:
    """Raises ValueError for the first invalid field of `scenario`."""
    _positive("duration", scenario.duration)
    if not (isinstance(scenario.random_seed, (int, np.integer)) and not isinstance(scenario.random_seed, bool)
            and 0 <= scenario.random_seed < SEED_LIMIT):
        _fail("random_seed", scenario.random_seed, "must be a whole number in [0, 2³²)")
    _positive("ground_friction", scenario.ground_friction)
    check_one_of("controller", scenario.controller, CONTROLLERS)
    _positive("plant_config.time_step", scenario.plant_config.time_step)
    check_gait(scenario.gait)
    check_command(scenario.command)
    check_mpc(scenario.mpc)
    check_leg_control(scenario.leg_control)
    check_clock(scenario)
    check_regressor(scenario.regressor)
    check_sensor_noise(scenario.sensor_noise)
    check_disturbance(scenario.disturbance)
    check_payload(scenario.payload)
