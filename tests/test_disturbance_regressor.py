"""The regressor as a system: eq. 10 on synthetic single-rigid-body motion, its ports and samples."""

import numpy as np
import pytest

from drake_a1.estimator_config import ResidualConfig
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor
from srb_drive import DT, drive, wrench_at


def test_ports_and_feedthrough(body):
    regressor = DisturbanceRegressor(ResidualConfig(ground_forces="commanded"), body, DT)
    assert [regressor.get_input_port(i).get_name() for i in range(3)] == ["body_state", "foot_positions", "forces"]
    assert [regressor.get_output_port(i).get_name() for i in range(2)] == ["residual", "sample"]
    sample, residual = regressor.get_sample_output_port(), regressor.get_residual_output_port()
    # The sample is of the interval that ends now: from the inputs now; the residual is state.
    for i in range(3):
        assert regressor.HasDirectFeedthrough(i, sample.get_index())
        assert not regressor.HasDirectFeedthrough(i, residual.get_index())


def test_residual_recovers_the_wrench_in_newtons(body):
    _, residuals = drive(None, body, 2.0)
    truth = np.array([wrench_at((k - 0.5) * DT) for k in range(len(residuals))])
    # From the second tick on (the first has no previous state) eq. 10 is exact on this model.
    np.testing.assert_allclose(residuals[1:], truth[1:], atol=1e-6)
    np.testing.assert_array_equal(residuals[0], 0.0)


def test_the_sample_is_the_residual_the_update_stores(body):
    regressor = DisturbanceRegressor(ResidualConfig(ground_forces="commanded"), body, DT)
    context, residuals = drive(None, body, 1.0, regressor=regressor)
    # Before any tick: no previous state, no sample.
    assert np.all(np.isnan(regressor.get_sample_output_port().Eval(regressor.CreateDefaultContext())))
    # The inputs of the last tick again, a tick later: the sample of that interval (the body has not
    # moved, so another wrench than the last one), which the update stores.
    context.SetTime(context.get_time() + DT)
    sample = np.array(regressor.get_sample_output_port().Eval(context))
    assert np.all(np.isfinite(sample)) and not np.array_equal(sample, residuals[-1])
    state = regressor.AllocateDiscreteVariables()
    regressor.CalcForcedDiscreteVariableUpdate(context, state)
    context.SetDiscreteState(state)
    np.testing.assert_array_equal(regressor.get_residual_output_port().Eval(context), sample)


def test_non_finite_samples_are_nan_and_not_stored(body):
    regressor = DisturbanceRegressor(ResidualConfig(ground_forces="commanded"), body, DT)
    context, residuals = drive(None, body, 1.0, regressor=regressor)
    context.SetTime(1.1)
    regressor.get_forces_input_port().FixValue(context, np.full(12, np.nan))
    assert np.all(np.isnan(regressor.get_sample_output_port().Eval(context)))
    state = regressor.AllocateDiscreteVariables()
    regressor.CalcForcedDiscreteVariableUpdate(context, state)
    context.SetDiscreteState(state)
    np.testing.assert_array_equal(regressor.get_residual_output_port().Eval(context), residuals[-1])
    assert len(regressor.update_times()) == round(1.0 / DT) + 1


@pytest.mark.parametrize("weights, match", [([1.0] * 6, r"residual.weights"), ([0.0] * 12, "at least one weight"),
                                            ([-1.0] + [1.0] * 11, r"residual.weights\[0\]")])
def test_bad_config_is_rejected(body, weights, match):
    with pytest.raises(ValueError, match=match):
        DisturbanceRegressor(ResidualConfig(weights=weights, ground_forces="commanded"), body, DT)
