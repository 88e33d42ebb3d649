"""Closed loop, the suite "payload": a load the MPC's model does not know, welded 5 cm ahead of the
trunk origin, carried at the commanded height by every estimator (the anchor: an L1-adaptive MPC
on the A1 walks with 6 kg, half its mass, and stands with 11 kg)."""

import numpy as np
import pytest

from drake_a1.diagrams.cases import suite_cases
from drake_a1.diagrams.simulation import run_scenario

# The anchor's bar on the CoM height, tightened: within 2 cm of the command.
HEIGHT_TOLERANCE = 0.02


@pytest.mark.parametrize("case, duration", [("trot 0.3 m/s, 6 kg 5 cm ahead", 12.0), ("stand, 11 kg 5 cm ahead", 8.0)])
def test_an_estimator_carries_the_payload_at_the_commanded_height(case, duration):
    scenario = next(c for c in suite_cases("payload") if c.name == case).scenario
    scenario.duration = duration
    heights = {}
    for controller in ("baseline", "adaptive"):
        scenario.controller = controller
        result = run_scenario(scenario, progress_interval=0)
        assert not result.summary.fell, controller
        heights[controller] = float(np.mean(result.body_state[5, result.times >= 4.0]))
    print(f"\n{case}: mean CoM height over [4, {duration:g}] s {heights}")
    assert abs(heights["adaptive"] - scenario.mpc.body_height) <= HEIGHT_TOLERANCE
    # Without an estimator the weight the model lacks takes the trunk down, past the bar.
    assert scenario.mpc.body_height - heights["baseline"] > HEIGHT_TOLERANCE
