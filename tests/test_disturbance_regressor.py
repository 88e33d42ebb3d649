"""The regressor as a system: eq. 10 on synthetic single-rigid-body motion, window, modes, outputs."""

import numpy as np
import pytest

from drake_a1.config import RegressorConfig
from drake_a1.srb_model import discretize
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor

DT = 0.026
H = 16
FEET = np.array([[0.18, -0.13, 0.02], [0.18, 0.13, 0.02], [-0.18, -0.13, 0.02], [-0.18, 0.13, 0.02]])


def wrench_at(t):
    """The true wrench on the robot: fx = -10 + 15 sin(2 pi 0.33 t + 0.7), a constant fy, a torque."""
    return np.array([-10.0 + 15.0 * np.sin(2 * np.pi * 0.33 * t + 0.7), 4.0, 0.0, 0.0, 0.5, 0.0])


def drive(regressor, body, duration, mode_forces=None):
    """Steps the regressor through `duration` s of SRB motion driven by known forces and wrench."""
    context = regressor.CreateDefaultContext()
    state = regressor.AllocateDiscreteVariables()
    rng = np.random.default_rng(0)
    x = np.zeros(12)
    x[3:6] = [0.0, 0.0, 0.28]
    forces = np.tile([0.0, 0.0, body.mass * 9.81 / 4], 4)
    residuals = []
    for k in range(int(round(duration / DT))):
        t = k * DT
        context.SetTime(t)
        regressor.get_body_state_input_port().FixValue(context, x)
        regressor.get_foot_positions_input_port().FixValue(context, (FEET + x[3:6] - [0, 0, 0.28]).ravel())
        regressor.get_forces_input_port().FixValue(context, forces)  # commanded over [t - dt, t]
        regressor.CalcForcedDiscreteVariableUpdate(context, state)
        context.SetDiscreteState(state)
        residuals.append(np.array(regressor.get_residual_output_port().Eval(context)))
        # The next interval: new forces, the true wrench in the middle of the step, exact SRB model.
        forces = np.tile([0.0, 0.0, body.mass * 9.81 / 4], 4) + rng.normal(0, 3.0, 12)
        lever = FEET + x[3:6] - [0, 0, 0.28] - x[3:6]
        model = discretize(np.array([x[2]]), lever[None], wrench_at(t + 0.5 * DT)[None], DT, body.mass,
                           body.inertia)
        x = model.A[0] @ x + model.B[0] @ forces + model.d[0]
    return context, np.array(residuals)


def test_ports_and_no_feedthrough(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "periodic", body, DT, H)
    assert [regressor.get_input_port(i).get_name() for i in range(3)] == ["body_state", "foot_positions", "forces"]
    assert [regressor.get_output_port(i).get_name() for i in range(3)] == ["disturbance", "parameters", "residual"]
    assert not regressor.HasAnyDirectFeedthrough()


def test_residual_recovers_the_wrench_in_newtons(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "static", body, DT, H)
    _, residuals = drive(regressor, body, 2.0)
    truth = np.array([wrench_at((k - 0.5) * DT) for k in range(len(residuals))])
    # From the second tick on (the first has no previous state) eq. 10 is exact on this model.
    np.testing.assert_allclose(residuals[1:], truth[1:], atol=1e-6)
    np.testing.assert_array_equal(residuals[0], 0.0)


def test_periodic_mode_fits_and_predicts_over_the_horizon(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "periodic", body, DT, H)
    context, _ = drive(regressor, body, 12.0)
    parameters = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
    offset, amplitude, frequency, phase = parameters[0]
    assert frequency == pytest.approx(0.33, rel=1e-3)
    assert amplitude == pytest.approx(15.0, rel=1e-2)
    assert offset == pytest.approx(-10.0, abs=0.1)
    assert np.angle(np.exp(1j * (phase - 0.7))) == pytest.approx(0.0, abs=0.02)
    assert parameters[1, 0] == pytest.approx(4.0, abs=1e-6) and parameters[1, 1] == 0.0  # fy: constant
    prediction = regressor.get_disturbance_output_port().Eval(context).reshape(H, 6)
    times = context.get_time() + (np.arange(H) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [wrench_at(t)[0] for t in times], atol=0.3)
    np.testing.assert_allclose(prediction[:, 1], 4.0, atol=1e-6)
    np.testing.assert_array_equal(prediction[:, 3:], 0.0)  # torques estimated but not compensated


def test_static_mode_is_the_window_mean_and_the_window_is_bounded(body):
    config = RegressorConfig(window=2.0)
    regressor = DisturbanceRegressor(config, "static", body, DT, H)
    context, residuals = drive(regressor, body, 5.0)
    times, samples = regressor.window_samples(context)
    assert len(samples) == round(2.0 / DT)
    np.testing.assert_allclose(samples, residuals[-len(samples):])
    prediction = regressor.get_disturbance_output_port().Eval(context).reshape(H, 6)
    np.testing.assert_allclose(prediction[:, 0], samples[:, 0].mean())
    torque = DisturbanceRegressor(RegressorConfig(window=2.0, compensate_torque=True), "static", body, DT, H)
    context, _ = drive(torque, body, 3.0)
    assert torque.get_disturbance_output_port().Eval(context).reshape(H, 6)[0, 4] == pytest.approx(0.5, abs=1e-6)


def test_warm_up_outputs_are_zero_then_the_mean(body):
    regressor = DisturbanceRegressor(RegressorConfig(min_fit_duration=3.0), "periodic", body, DT, H)
    context = regressor.CreateDefaultContext()
    np.testing.assert_array_equal(regressor.get_disturbance_output_port().Eval(context), 0.0)
    context, _ = drive(regressor, body, 1.0)
    parameters = regressor.get_parameters_output_port().Eval(context).reshape(6, 4)
    assert parameters[0, 1] == 0.0  # no sinusoid before 3 s of samples
    _, samples = regressor.window_samples(context)
    assert parameters[0, 0] == pytest.approx(samples[:, 0].mean())


def test_mode_none_outputs_zeros_and_non_finite_samples_are_dropped(body):
    regressor = DisturbanceRegressor(RegressorConfig(), "none", body, DT, H)
    context, _ = drive(regressor, body, 1.0)
    np.testing.assert_array_equal(regressor.get_disturbance_output_port().Eval(context), 0.0)
    _, before = regressor.window_samples(context)
    state = regressor.AllocateDiscreteVariables()
    context.SetTime(1.1)
    regressor.get_forces_input_port().FixValue(context, np.full(12, np.nan))
    regressor.CalcForcedDiscreteVariableUpdate(context, state)
    context.SetDiscreteState(state)
    _, after = regressor.window_samples(context)
    assert len(after) == len(before) and np.all(np.isfinite(after))


@pytest.mark.parametrize("changes, match", [({"window": 0.0}, "regressor.window"), ({"window": float("nan")}, "regressor.window"),
                                            ({"residual_weights": [1.0] * 6}, "regressor.residual_weights"),
                                            ({"min_frequency": 3.0}, "regressor.max_frequency")])
def test_bad_config_is_rejected(body, changes, match):
    with pytest.raises(ValueError, match=match):
        DisturbanceRegressor(RegressorConfig(**changes), "periodic", body, DT, H)
    with pytest.raises(ValueError, match="mode"):
        DisturbanceRegressor(RegressorConfig(), "sinusoidal", body, DT, H)


def test_observer_is_a_first_order_low_pass_of_the_residual_held_over_the_horizon(body):
    config = RegressorConfig(observer_time_constant=0.05)
    regressor = DisturbanceRegressor(config, "observer", body, DT, H)
    context, residuals = drive(regressor, body, 2.0)
    # The recursion e_k = e_{k−1} + a (w*_k − e_{k−1}), a = dt / (tau + dt), from 0 at the first sample.
    gain = DT / (0.05 + DT)
    expected = np.zeros(6)
    for sample in residuals[1:]:
        expected = expected + gain * (sample - expected)
    parameters = np.array(regressor.get_parameters_output_port().Eval(context)).reshape(6, 4)
    np.testing.assert_allclose(parameters[:, 0], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(parameters[:, 1:], 0.0)  # no sinusoid
    # Held over the horizon, forces only (compensate_torque is off): every step the same estimate.
    horizon = np.array(regressor.get_disturbance_output_port().Eval(context)).reshape(H, 6)
    np.testing.assert_allclose(horizon, np.tile(np.concatenate([expected[:3], np.zeros(3)]), (H, 1)), atol=1e-12)
    # It lags the wrench it follows by about tau, but is close to it: within 1.5 N of the truth here.
    assert abs(expected[0] - wrench_at(2.0 - 0.5 * DT - 0.05)[0]) < 1.5
