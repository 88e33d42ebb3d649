"""Checks of a Scenario before anything is built: each problem is a ValueError naming the field,
the value, and what is allowed."""

from __future__ import annotations

import math

import numpy as np

from drake_a1.config import CONTROLLERS, Scenario
from drake_a1.force_qp import SOLVERS
from drake_a1.systems.gait_scheduler import GAIT_KINDS
from drake_a1.systems.periodic_force_source import TERM_KINDS
from drake_a1.tick_random import SEED_LIMIT


def _fail(field: str, value, allowed: str):
    raise ValueError(f"{field} = {value!r}: {allowed}")


def _positive(field: str, value) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        _fail(field, value, "must be a finite number > 0")


def _non_negative(field: str, value) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
        _fail(field, value, "must be a finite number ≥ 0")


def _finite(field: str, value) -> None:
    if not (isinstance(value, (int, float)) and math.isfinite(value)):
        _fail(field, value, "must be a finite number")


def _vector(field: str, values, size: int, check) -> None:
    if len(values) != size:
        _fail(field, list(values), f"needs {size} values")
    for i, value in enumerate(values):
        check(f"{field}[{i}]", value)


def _one_of(field: str, value, allowed: tuple) -> None:
    if value not in allowed:
        _fail(field, value, f"must be one of {', '.join(allowed)}")


def _whole_multiple(field: str, value: float, unit_field: str, unit: float) -> None:
    ratio = value / unit
    if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
        _fail(field, value, f"must be a whole number (≥ 1) of {unit_field} = {unit} s")


def validate_scenario(scenario: Scenario) -> None:
    """Raises ValueError for the first invalid field of `scenario`."""
    _positive("duration", scenario.duration)
    if not (isinstance(scenario.random_seed, int) and 0 <= scenario.random_seed < SEED_LIMIT):
        _fail("random_seed", scenario.random_seed, "must be a whole number in [0, 2³²)")
    _positive("ground_friction", scenario.ground_friction)
    _one_of("controller", scenario.controller, CONTROLLERS)
    _positive("plant_config.time_step", scenario.plant_config.time_step)

    gait = scenario.gait
    _one_of("gait.kind", gait.kind, GAIT_KINDS)
    _positive("gait.period", gait.period)
    if not (isinstance(gait.duty, (int, float)) and 0.0 < gait.duty < 1.0):
        _fail("gait.duty", gait.duty, "must be in (0, 1)")
    _vector("gait.phase_offsets", gait.phase_offsets, 4, _finite)
    _non_negative("gait.start_time", gait.start_time)

    command = scenario.command
    if not command.segments:
        _fail("command.segments", [], "needs at least one segment")
    for i, segment in enumerate(command.segments):
        _positive(f"command.segments[{i}].duration", segment.duration)
        for name in ("vx", "vy", "yaw_rate"):
            _finite(f"command.segments[{i}].{name}", getattr(segment, name))
    _positive("command.max_acceleration", command.max_acceleration)
    _positive("command.max_yaw_acceleration", command.max_yaw_acceleration)

    mpc = scenario.mpc
    if not (isinstance(mpc.horizon, int) and mpc.horizon >= 1):
        _fail("mpc.horizon", mpc.horizon, "must be a whole number ≥ 1")
    _positive("mpc.period", mpc.period)
    _positive("mpc.body_height", mpc.body_height)
    _vector("mpc.state_weights", mpc.state_weights, 12, _non_negative)
    _positive("mpc.force_weight", mpc.force_weight)
    _positive("mpc.friction", mpc.friction)
    _non_negative("mpc.fz_min", mpc.fz_min)
    _positive("mpc.fz_max", mpc.fz_max)
    if mpc.fz_max <= mpc.fz_min:
        _fail("mpc.fz_max", mpc.fz_max, f"must be above mpc.fz_min = {mpc.fz_min}")
    _positive("mpc.max_position_error", mpc.max_position_error)
    _positive("mpc.max_yaw_error", mpc.max_yaw_error)
    _one_of("mpc.solver", mpc.solver, SOLVERS)
    _positive("mpc.solver_tolerance", mpc.solver_tolerance)
    if not (isinstance(mpc.solver_max_iterations, int) and mpc.solver_max_iterations >= 1):
        _fail("mpc.solver_max_iterations", mpc.solver_max_iterations, "must be a whole number ≥ 1")
    if not (isinstance(mpc.drop_probability, (int, float)) and 0.0 <= mpc.drop_probability < 1.0):
        _fail("mpc.drop_probability", mpc.drop_probability, "must be in [0, 1)")

    legs = scenario.leg_control
    _positive("leg_control.period", legs.period)
    _positive("leg_control.swing_height", legs.swing_height)
    _vector("leg_control.swing_kp", legs.swing_kp, 3, _positive)
    _vector("leg_control.swing_kd", legs.swing_kd, 3, _non_negative)
    _non_negative("leg_control.stance_kd", legs.stance_kd)
    _non_negative("leg_control.raibert_gain", legs.raibert_gain)
    # One clock: the leg controller ticks on the plant's steps, the MPC on the leg controller's,
    # the gait's switches on the MPC's.
    _whole_multiple("leg_control.period", legs.period, "plant_config.time_step", scenario.plant_config.time_step)
    _whole_multiple("mpc.period", mpc.period, "leg_control.period", legs.period)
    _whole_multiple("gait.period", gait.period, "mpc.period", mpc.period)

    regressor = scenario.regressor
    _positive("regressor.window", regressor.window)
    _vector("regressor.residual_weights", regressor.residual_weights, 12, _non_negative)
    if not any(w > 0 for w in regressor.residual_weights):
        _fail("regressor.residual_weights", regressor.residual_weights, "needs at least one weight > 0")
    _non_negative("regressor.min_fit_duration", regressor.min_fit_duration)
    _non_negative("regressor.min_frequency", regressor.min_frequency)
    _positive("regressor.max_frequency", regressor.max_frequency)
    if regressor.max_frequency <= regressor.min_frequency:
        _fail("regressor.max_frequency", regressor.max_frequency,
              f"must be above regressor.min_frequency = {regressor.min_frequency}")
    _non_negative("regressor.min_f_statistic", regressor.min_f_statistic)

    noise = scenario.sensor_noise
    for name in ("velocity_std", "angular_velocity_std", "rpy_std"):
        _non_negative(f"sensor_noise.{name}", getattr(noise, name))

    disturbance = scenario.disturbance
    _vector("disturbance.point", disturbance.point, 3, _finite)
    for i, term in enumerate(disturbance.terms):
        field = f"disturbance.terms[{i}]"
        _one_of(f"{field}.kind", term.kind, TERM_KINDS)
        _finite(f"{field}.offset", term.offset)
        _finite(f"{field}.amplitude", term.amplitude)
        _non_negative(f"{field}.frequency", term.frequency)
        _finite(f"{field}.phase", term.phase)
        if len(term.direction) != 3 or not np.all(np.isfinite(term.direction)) or np.linalg.norm(term.direction) < 1e-9:
            _fail(f"{field}.direction", list(term.direction), "must be a finite 3-vector of non-zero length")
