"""Closed loop, the suite "beyond": the adaptive estimator's second sinusoid and its
recent-half fit against the plain observer, on the two cases they were built for (30 s each)."""

import numpy as np
import pytest

from drake_a1.systems.disturbance_estimators import estimates_at_ticks
from drake_a1.diagrams.cases import beyond_scenario
from drake_a1.diagrams.simulation import run_scenario


def _run(case: str, controller: str):
    scenario = beyond_scenario(case)
    scenario.controller = controller
    result = run_scenario(scenario, progress_interval=0)
    assert not result.summary.fell
    return result


def _vx(case: str, controller: str) -> float:
    return _run(case, controller).summary.mse_vx_x1000


@pytest.mark.parametrize("case", ["two_freq", "chirp"])
def test_adaptive_beats_the_observer_on_two_frequencies_and_a_chirp(case):
    # The bar: within 1.05 x the better of the observer and the periodic fit (the observer is
    # the better one on both: 1.625 and 1.613, against the periodic fit's 3.846 and 4.777). One
    # sinusoid over the whole window measures 1.804 and 2.107 (lagged, 1 ms) and fails it.
    run = _run(case, "adaptive")
    adaptive, observer = run.summary.mse_vx_x1000, _vx(case, "observer")
    print(f"\n{case}: adaptive {adaptive:.3f}, observer {observer:.3f}")
    assert adaptive <= 1.05 * observer
    if case == "two_freq":
        # The logged estimate is the estimator's: with its second sinusoid (8 N at 1.0 Hz) it
        # follows the applied fx over the last 15 s, without it it misses that sinusoid.
        t = run.regressor_times
        late = t >= 15.0
        applied = np.interp(t, run.times, run.disturbance[0])
        assert run.second_term.shape == run.parameters.shape
        errors = {name: np.sqrt(np.mean((estimates_at_ticks(run.parameters, t, second)[0] - applied)[late] ** 2))
                  for name, second in (("both", run.second_term), ("first", None))}
        print(f"rms error of the fx estimate over [15, 30] s, N: {errors}")
        assert errors["both"] < 0.5 * errors["first"]


# The roll-torque bar at the package's defaults (SAP, 2 ms; the residual on the legs' forces),
# and on the residual of the MPC's forces (the paper's) at Drake's default plant settings (lagged,
# 1 ms), on which it was set, and at the package's (the 2 ms step raises the trot's own roll-rate
# error, the floor under both controllers; without the stride notch that case measured 0.51 x).
_ROLL_SETTINGS = [
    pytest.param({}, "legs", id="default"),
    pytest.param({"discrete_contact_approximation": "lagged", "time_step": 0.001, "sap_near_rigid_threshold": 1.0},
                 "commanded", id="lagged-1ms-commanded-forces"),
    pytest.param({}, "commanded", id="default-plant-commanded-forces"),
]


@pytest.mark.parametrize("plant_settings, ground_forces", _ROLL_SETTINGS)
def test_adaptive_halves_the_roll_rate_error_of_a_roll_torque(plant_settings, ground_forces):
    # The bar: ≤ 0.5 x the baseline's roll-rate error on roll_torque (2 N·m at 0.4 Hz
    # about x). At lagged 1 ms, with the torques' sinusoid held to the forces' F threshold (25) it
    # measures 91.0 against the baseline's 144.3 (0.63 x); with the torques' own threshold (15), 66.5.
    runs = {}
    for controller in ("adaptive", "baseline"):
        scenario = beyond_scenario("roll_torque")
        scenario.controller = controller
        scenario.residual.ground_forces = ground_forces
        for name, value in plant_settings.items():
            setattr(scenario.plant_config, name, value)
        runs[controller] = run_scenario(scenario, progress_interval=0).summary
        assert not runs[controller].fell
    adaptive, baseline = runs["adaptive"].mse_roll_rate_x1000, runs["baseline"].mse_roll_rate_x1000
    print(f"\nroll_torque roll rate: adaptive {adaptive:.1f}, baseline {baseline:.1f}")
    assert adaptive <= 0.5 * baseline
