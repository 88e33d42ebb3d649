"""Closed-loop disturbance estimation and compensation on the full simulation."""

import numpy as np
import pytest

from drake_a1.config import CONTROLLERS, ForceTerm, Scenario, protocol_segments
from drake_a1.estimator_config import AdaptiveEstimator, PeriodicEstimator
from drake_a1.diagrams.cases import suite_cases
from drake_a1.diagrams.experiments import PAPER_TABLE1, protocol_scenario
from drake_a1.diagrams.simulation import run_scenario
from drake_a1.diagrams.sweep import sweep_run_scenario, sweep_scenario


def estimate_at(result, t):
    """(6, 4) estimator parameters logged at the MPC tick nearest t."""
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


def test_each_controller_on_a_short_disturbed_scenario():
    # −5 + 10 sin(2 pi t) N along x, 4 s standing in place, the fit allowed from 2 s.
    results = {}
    for controller in CONTROLLERS:
        scenario = Scenario(duration=4.0, controller=controller)
        if controller == "periodic":
            scenario.estimator = PeriodicEstimator(min_fit_duration=2.0)
        scenario.disturbance.terms = [ForceTerm(offset=-5.0, amplitude=10.0, frequency=1.0, direction=[1.0, 0.0, 0.0])]
        results[controller] = result = run_scenario(scenario)
        assert not result.summary.fell, controller
        assert np.all(np.isfinite(result.trunk_state)) and np.all(np.isfinite(result.parameters))
        assert result.residual.shape == (6, len(result.regressor_times))  # in every run
        if controller in ("baseline", "oracle"):
            assert result.parameters.size == 0  # no estimator
        elif controller in ("periodic", "adaptive"):
            assert result.parameters[1, -1] > 5.0  # a 10 N sinusoid at 1 Hz is found within 4 s
        else:
            assert result.parameters[1, -1] == 0.0  # only the periodic and adaptive estimators fit sinusoids
    # Once the fit may start: 1000 × MSE of vx over [2, 4] s, measured 8.82 baseline, 9.21 static,
    # 2.30 periodic, 2.20 oracle, 2.40 observer. Compensation that did not reach the MPC would leave
    # every controller at the baseline's figure.
    mse = {c: 1000 * np.mean((r.command[0, r.times >= 2.0] - r.trunk_state[9, r.times >= 2.0]) ** 2)
           for c, r in results.items()}
    print(f"\n1000 x MSE vx over [2, 4] s: {mse}")
    assert mse["periodic"] < 0.5 * mse["baseline"] and mse["oracle"] < 0.5 * mse["baseline"]
    assert mse["observer"] < 0.5 * mse["baseline"]
    assert mse["static"] > 0.8 * mse["baseline"]  # a window mean does not follow a 1 Hz sinusoid


def run_case(suite, name, controllers, metric):
    case = next(c for c in suite_cases(suite) if c.name == name)
    return run_controllers(name, case.scenario, controllers, metric)


def run_controllers(name, scenario, controllers, metric):
    figures = {}
    for controller in controllers:
        scenario.controller = controller
        summary = run_scenario(scenario, progress_interval=0).summary
        assert not summary.fell, controller
        figures[controller] = getattr(summary, metric)
    print(f"\n{name}: 1000 x {metric}: {figures}")
    return figures


@pytest.mark.parametrize("suite, name", [("frequency", "x 1.2 Hz, -5 N + 15 N"), ("none", "no disturbance")])
def test_adaptive_is_at_least_as_good_as_the_better_simple_estimator(suite, name):
    # Where each simple estimator is weak: at 1.2 Hz the observer lags; with nothing to fit the
    # periodic model misses the trot's own mismatch, which the observer absorbs. The bar is issue
    # 13's: ≤ 1.05 × the better of the two (30 s, default settings and weights).
    mse = run_case(suite, name, ("periodic", "observer", "adaptive"), "mse_vx_x1000")
    assert mse["adaptive"] <= 1.05 * min(mse["periodic"], mse["observer"])


def test_adaptive_holds_its_own_on_table_1s_fastest_row():
    # Table 1's 0.5 Hz row with the paper's weights, where the observer, holding its estimate over
    # the horizon, was ahead on vx of the adaptive estimator forecasting the fit over all of it.
    row = next(r for r in PAPER_TABLE1 if r.frequency == 0.5)
    mse = run_controllers(row.label, protocol_scenario(row, "baseline"), ("periodic", "observer", "adaptive"),
                          "mse_vx_x1000")
    assert mse["adaptive"] <= 1.05 * min(mse["periodic"], mse["observer"])


def test_the_lateral_push_is_rejected_with_the_default_weights():
    # With the default weight set (tuned for every direction) the oracle's planar error
    # on the y push is ≤ 3 (16.7 with the paper's set), the adaptive estimator within 1.3 × it and
    # within 1.05 × the better of the observer and the periodic fit.
    planar = run_case("lateral", "y 0.6 Hz, -8 N + 10 N, 0.5 m/s", ("oracle", "periodic", "observer", "adaptive"),
                      "mse_planar_x1000")
    assert planar["oracle"] <= 3.0
    assert planar["adaptive"] <= 1.3 * planar["oracle"]
    assert planar["adaptive"] <= 1.05 * min(planar["periodic"], planar["observer"])


def test_adaptive_leads_on_the_planar_error_of_a_fast_sweep_push():
    # Scenario 8 of the sweep (seed 0): 19 N at 1.6 Hz, nearly along −x, 15 s at 0.3 m/s: one of
    # the scenarios the adaptive estimator lost before it started its fit sooner and withheld its
    # filter against a fast sinusoid (planar 5.219 against the periodic fit's 2.674).
    planar = run_controllers("sweep scenario 8", sweep_run_scenario(sweep_scenario(0, 8), "baseline"),
                             ("periodic", "observer", "adaptive"), "mse_planar_x1000")
    assert planar["adaptive"] <= 1.05 * min(planar["periodic"], planar["observer"])


def test_the_stride_profile_takes_the_sway_off_the_undisturbed_lateral_error():
    # The option `AdaptiveEstimator.stride_profile` on fy (off by default): the filter no longer chases the
    # trot's stride-locked sideways sway, so undisturbed the lateral error is lower (measured on
    # `lagged` at 1 ms: vy 0.422 against 0.553); its price, vx 0.574 against 0.554, is why it is
    # an option.
    # On the residual of the MPC's forces, without the stride notch: there the filter's input
    # holds the sway.
    case = next(c for c in suite_cases("none") if c.name == "no disturbance")
    scenario = case.scenario
    scenario.controller = "adaptive"
    scenario.residual.ground_forces = "commanded"
    figures = {}
    for name, gains in (("default", [0.0, 0.0, 0.0]), ("profile", [0.0, 0.1, 0.0])):
        scenario.estimator = AdaptiveEstimator(stride_profile=gains, stride_notch=False)
        summary = run_scenario(scenario, progress_interval=0).summary
        assert not summary.fell, name
        figures[name] = (summary.mse_vy_x1000, summary.mse_planar_x1000, summary.mse_vx_x1000)
    print(f"\nundisturbed, 1000 x MSE (vy, planar, vx): {figures}")
    assert figures["profile"][0] < 0.9 * figures["default"][0]
    assert figures["profile"][1] < figures["default"][1]
