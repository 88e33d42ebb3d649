"""Closed-loop disturbance estimation and compensation on the full simulation."""

import numpy as np
import pytest

from drake_a1.config import CONTROLLERS, ForceTerm, Scenario, protocol_segments
from diagrams.experiments import PAPER_TABLE1, protocol_scenario
from diagrams.simulation import run_scenario


def estimate_at(result, t):
    """(6, 4) regressor parameters logged at the MPC tick nearest t."""
    k = int(np.argmin(np.abs(result.regressor_times - t)))
    return result.parameters[:, k].reshape(6, 4)


def test_static_estimate_converges_to_a_constant_push():
    # The estimate is the wrench acting on the robot: a 10 N push along +x reads +10 N.
    scenario = Scenario(duration=15.0, controller="static")
    scenario.command.segments = protocol_segments()
    scenario.disturbance.terms = [ForceTerm(offset=10.0, direction=[1.0, 0.0, 0.0])]
    result = run_scenario(scenario)
    offsets = [estimate_at(result, t)[0, 0] for t in np.arange(11.0, 15.01, 0.5)]
    print(f"\nstatic fx estimate over [11, 15] s: {np.round(offsets, 2)}")
    assert not result.summary.fell
    np.testing.assert_allclose(offsets, 10.0, atol=1.5)


def test_periodic_fit_finds_the_disturbance_by_15_s():
    row = next(r for r in PAPER_TABLE1 if (r.frequency, r.offset, r.amplitude) == (0.33, -10.0, 15.0))
    scenario = protocol_scenario(row, "periodic")
    scenario.duration = 15.0
    result = run_scenario(scenario)
    offset, amplitude, frequency, phase = estimate_at(result, 15.0)[0]
    print(f"\nperiodic fx fit at 15 s: offset {offset:.2f} N, amplitude {amplitude:.2f} N, "
          f"frequency {frequency:.4f} Hz, phase {phase:.3f} rad")
    assert not result.summary.fell
    assert frequency == pytest.approx(0.33, rel=0.03)
    assert amplitude == pytest.approx(15.0, rel=0.15)


@pytest.mark.parametrize("controller", CONTROLLERS)
def test_each_controller_runs_a_short_disturbed_scenario(controller):
    scenario = Scenario(duration=4.0, controller=controller)
    scenario.regressor.min_fit_duration = 2.0
    scenario.disturbance.terms = [ForceTerm(offset=-5.0, amplitude=10.0, frequency=1.0, direction=[1.0, 0.0, 0.0])]
    result = run_scenario(scenario)
    assert not result.summary.fell
    assert np.all(np.isfinite(result.trunk_state)) and np.all(np.isfinite(result.parameters))
    np.testing.assert_allclose(result.disturbance[0], -5.0 + 10.0 * np.sin(2 * np.pi * result.times), atol=1e-9)
    amplitude_fx = result.parameters[1, -1]
    if controller == "periodic":
        assert amplitude_fx > 5.0  # a 10 N sinusoid at 1 Hz is found within 4 s
    else:
        assert amplitude_fx == 0.0  # only the periodic mode fits sinusoids
