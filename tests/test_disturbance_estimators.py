"""The window mean, the periodic fit and the low-pass observer as systems, fed the regressor's
samples of synthetic single-rigid-body motion."""

import numpy as np
import pytest

from drake_a1.estimator_config import AdaptiveEstimator, ObserverEstimator, PeriodicEstimator, StaticEstimator
from drake_a1.systems.adaptive_fit import AdaptiveFit
from drake_a1.systems.disturbance_estimators import LowPassObserver, PeriodicFit, WindowMean, estimates_at_ticks
from srb_drive import DT, H, drive, wrench_at

BLOCKS = [(WindowMean, StaticEstimator), (PeriodicFit, PeriodicEstimator), (LowPassObserver, ObserverEstimator),
          (AdaptiveFit, AdaptiveEstimator)]


@pytest.mark.parametrize("block, config", BLOCKS, ids=lambda item: getattr(item, "__name__", ""))
def test_ports_and_no_feedthrough(block, config):
    estimator = block(config(), DT, H)
    assert [estimator.get_input_port(i).get_name() for i in range(estimator.num_input_ports())] == ["sample"]
    outputs = [estimator.get_output_port(i).get_name() for i in range(estimator.num_output_ports())]
    assert outputs == ["disturbance", "parameters"] + (["second_term"] if block is AdaptiveFit else [])
    assert not estimator.HasAnyDirectFeedthrough()
    # Before any sample every output is zero.
    context = estimator.CreateDefaultContext()
    for i in range(estimator.num_output_ports()):
        np.testing.assert_array_equal(estimator.get_output_port(i).Eval(context), 0.0)


def test_periodic_fit_fits_and_predicts_over_the_horizon(body):
    estimator = PeriodicFit(PeriodicEstimator(), DT, H)
    context, _ = drive(estimator, body, 12.0)
    parameters = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)
    offset, amplitude, frequency, phase = parameters[0]
    assert frequency == pytest.approx(0.33, rel=1e-3)
    assert amplitude == pytest.approx(15.0, rel=1e-2)
    assert offset == pytest.approx(-10.0, abs=0.1)
    assert np.angle(np.exp(1j * (phase - 0.7))) == pytest.approx(0.0, abs=0.02)
    assert parameters[1, 0] == pytest.approx(4.0, abs=1e-6) and parameters[1, 1] == 0.0  # fy: constant
    prediction = estimator.get_disturbance_output_port().Eval(context).reshape(H, 6)
    times = context.get_time() + (np.arange(H) + 0.5) * DT
    np.testing.assert_allclose(prediction[:, 0], [wrench_at(t)[0] for t in times], atol=0.3)
    np.testing.assert_allclose(prediction[:, 1], 4.0, atol=1e-6)
    np.testing.assert_array_equal(prediction[:, 3:], 0.0)  # torques estimated but not compensated
    # The logged parameters evaluated at their ticks give the same estimate.
    now = np.array([context.get_time()])
    np.testing.assert_allclose(estimates_at_ticks(parameters.reshape(24, 1), now)[:, 0],
                               parameters[:, 0] + parameters[:, 1] * np.sin(2 * np.pi * parameters[:, 2] * now
                                                                           + parameters[:, 3]))
    assert np.all(np.isnan(estimates_at_ticks(np.zeros((0, 0)), now)))  # no estimator: no estimate


def test_periodic_fit_compensates_the_torques_when_told(body):
    estimator = PeriodicFit(PeriodicEstimator(window=2.0, compensate_torque=True), DT, H)
    context, _ = drive(estimator, body, 3.0)
    assert estimator.get_disturbance_output_port().Eval(context).reshape(H, 6)[0, 4] == pytest.approx(0.5, abs=1e-6)


def test_window_mean_is_the_mean_of_a_bounded_window(body):
    estimator = WindowMean(StaticEstimator(window=2.0), DT, H)
    context, residuals = drive(estimator, body, 5.0)
    times, samples = estimator.window_samples(context)
    assert len(samples) == round(2.0 / DT)
    np.testing.assert_allclose(samples, residuals[-len(samples):])
    # Each sample stamped at the middle of its interval.
    np.testing.assert_allclose(times, context.get_time() - (np.arange(len(times))[::-1] + 0.5) * DT)
    prediction = estimator.get_disturbance_output_port().Eval(context).reshape(H, 6)
    np.testing.assert_allclose(prediction[:, 0], samples[:, 0].mean())
    # The torque about y is estimated (0.5 N·m), but only the forces are fed to the MPC.
    parameters = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)
    assert parameters[4, 0] == pytest.approx(0.5, abs=1e-6)
    np.testing.assert_array_equal(prediction[:, 3:], 0.0)


def test_warm_up_outputs_are_zero_then_the_mean(body):
    estimator = PeriodicFit(PeriodicEstimator(min_fit_duration=3.0), DT, H)
    np.testing.assert_array_equal(estimator.get_disturbance_output_port().Eval(estimator.CreateDefaultContext()), 0.0)
    context, _ = drive(estimator, body, 1.0)
    parameters = estimator.get_parameters_output_port().Eval(context).reshape(6, 4)
    assert parameters[0, 1] == 0.0  # no sinusoid before 3 s of samples
    _, samples = estimator.window_samples(context)
    assert parameters[0, 0] == pytest.approx(samples[:, 0].mean())


@pytest.mark.parametrize("block, config", BLOCKS[:3], ids=lambda item: getattr(item, "__name__", ""))
def test_a_missing_sample_changes_no_estimate(body, block, config):
    estimator = block(config(), DT, H)
    context, _ = drive(estimator, body, 1.0)
    before = np.array(estimator.get_parameters_output_port().Eval(context))
    state = estimator.AllocateDiscreteVariables()
    context.SetTime(1.1)
    estimator.get_sample_input_port().FixValue(context, np.full(6, np.nan))
    estimator.CalcForcedDiscreteVariableUpdate(context, state)
    context.SetDiscreteState(state)
    np.testing.assert_array_equal(estimator.get_parameters_output_port().Eval(context), before)
    if hasattr(estimator, "window_samples"):
        assert len(estimator.window_samples(context)[1]) == round(1.0 / DT) - 1  # the first tick has none


@pytest.mark.parametrize("block, config, match", [
    (WindowMean, StaticEstimator(window=0.0), "estimator.window"),
    (WindowMean, StaticEstimator(window=float("nan")), "estimator.window"),
    (PeriodicFit, PeriodicEstimator(min_frequency=3.0), "estimator.max_frequency"),
    (PeriodicFit, PeriodicEstimator(min_fit_duration=-1.0), "estimator.min_fit_duration"),
    (LowPassObserver, ObserverEstimator(time_constant=0.0), "estimator.time_constant"),
])
def test_bad_config_is_rejected(block, config, match):
    with pytest.raises(ValueError, match=match):
        block(config, DT, H)


def test_observer_is_a_first_order_low_pass_of_the_residual_held_over_the_horizon(body):
    estimator = LowPassObserver(ObserverEstimator(time_constant=0.05), DT, H)
    context, residuals = drive(estimator, body, 2.0)
    # The recursion e_k = e_{k−1} + a (w*_k − e_{k−1}), a = dt / (tau + dt), from 0 at the first sample.
    gain = DT / (0.05 + DT)
    expected = np.zeros(6)
    for sample in residuals[1:]:
        expected = expected + gain * (sample - expected)
    parameters = np.array(estimator.get_parameters_output_port().Eval(context)).reshape(6, 4)
    np.testing.assert_allclose(parameters[:, 0], expected, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(parameters[:, 1:], 0.0)  # no sinusoid
    # Held over the horizon, forces only: every step the same estimate.
    horizon = np.array(estimator.get_disturbance_output_port().Eval(context)).reshape(H, 6)
    np.testing.assert_allclose(horizon, np.tile(np.concatenate([expected[:3], np.zeros(3)]), (H, 1)), atol=1e-12)
    # It lags the wrench it follows by about tau, but is close to it: within 1.5 N of the truth here.
    assert abs(expected[0] - wrench_at(2.0 - 0.5 * DT - 0.05)[0]) < 1.5


@pytest.mark.parametrize("block, config", BLOCKS[:3:2], ids=lambda item: getattr(item, "__name__", ""))
def test_the_mean_and_the_observer_feed_the_torques_when_told(body, block, config):
    for compensate in (False, True):
        estimator = block(config(compensate_torque=compensate), DT, H)
        context, _ = drive(estimator, body, 3.0)
        ty = estimator.get_disturbance_output_port().Eval(context).reshape(H, 6)[:, 4]
        np.testing.assert_allclose(ty, 0.5 if compensate else 0.0, atol=1e-3)
