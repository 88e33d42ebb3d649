"""Synthetic single-rigid-body motion under known forces and a known wrench, fed tick by tick to
the regressor and an estimator as the closed loop does (the estimator reads the regressor's
``sample`` before either updates)."""

import numpy as np

from drake_a1.estimator_config import ResidualConfig
from drake_a1.srb_model import discretize
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor

DT = 0.026
H = 16
FEET = np.array([[0.18, -0.13, 0.02], [0.18, 0.13, 0.02], [-0.18, -0.13, 0.02], [-0.18, 0.13, 0.02]])


def wrench_at(t):
    """The true wrench on the robot: fx = -10 + 15 sin(2 pi 0.33 t + 0.7), a constant fy, a torque."""
    return np.array([-10.0 + 15.0 * np.sin(2 * np.pi * 0.33 * t + 0.7), 4.0, 0.0, 0.0, 0.5, 0.0])


def drive(estimator, body, duration, wrench=wrench_at, force_noise=0.0, trace=None, regressor=None):
    """Steps a `DisturbanceRegressor` (`regressor`, default: one on the forces it is told,
    ``ground_forces="commanded"``) and `estimator` (None: the regressor alone) through `duration`
    s of SRB motion driven by known forces and `wrench(t)`; the forces the regressor is told carry
    Gaussian noise of `force_noise` N (a noisy residual). Appends each tick's estimator parameters
    (6, 4) to `trace` if given. Returns the estimator's context (the regressor's without one) and
    the regressor's ``residual`` after each tick."""
    regressor = regressor or DisturbanceRegressor(ResidualConfig(ground_forces="commanded"), body, DT)
    regressor_context = regressor.CreateDefaultContext()
    regressor_state = regressor.AllocateDiscreteVariables()
    if estimator is not None:
        context = estimator.CreateDefaultContext()
        state = estimator.AllocateDiscreteVariables()
    rng = np.random.default_rng(0)
    x = np.zeros(12)
    x[3:6] = [0.0, 0.0, 0.28]
    forces = np.tile([0.0, 0.0, body.mass * 9.81 / 4], 4)
    residuals = []
    for k in range(int(round(duration / DT))):
        t = k * DT
        regressor_context.SetTime(t)
        regressor.get_body_state_input_port().FixValue(regressor_context, x)
        regressor.get_foot_positions_input_port().FixValue(regressor_context, (FEET + x[3:6] - [0, 0, 0.28]).ravel())
        told = forces + (rng.normal(0, force_noise, 12) if force_noise else 0.0)
        regressor.get_forces_input_port().FixValue(regressor_context, told)  # commanded over [t - dt, t]
        if estimator is not None:
            # Both updates read the state before either: the estimator the sample of this tick.
            context.SetTime(t)
            estimator.get_sample_input_port().FixValue(
                context, regressor.get_sample_output_port().Eval(regressor_context))
            estimator.CalcForcedDiscreteVariableUpdate(context, state)
        regressor.CalcForcedDiscreteVariableUpdate(regressor_context, regressor_state)
        regressor_context.SetDiscreteState(regressor_state)
        residuals.append(np.array(regressor.get_residual_output_port().Eval(regressor_context)))
        if estimator is not None:
            context.SetDiscreteState(state)
            if trace is not None:
                trace.append(np.array(estimator.get_parameters_output_port().Eval(context)).reshape(6, 4))
        # The next interval: new forces, the true wrench in the middle of the step, exact SRB model.
        forces = np.tile([0.0, 0.0, body.mass * 9.81 / 4], 4) + rng.normal(0, 3.0, 12)
        lever = FEET + x[3:6] - [0, 0, 0.28] - x[3:6]
        model = discretize(np.array([x[2]]), lever[None], wrench(t + 0.5 * DT)[None], DT, body.mass,
                           body.inertia)
        x = model.A[0] @ x + model.B[0] @ forces + model.d[0]
    return (regressor_context if estimator is None else context), np.array(residuals)
