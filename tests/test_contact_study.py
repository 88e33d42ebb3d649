"""The contact figures measure what they say; the default plant settings hold the physics bounds."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from diagrams.contact_study import contact_markdown, drop_test, run_contact_study, with_plant
from diagrams.station import add_a1_plant
from drake_a1.config import CommandSegment, Scenario
from drake_a1.contact_metrics import contact_figures
from drake_a1.model import model_geometry, nominal_positions


def _plant():
    builder = DiagramBuilder()
    plant, _, model_instance = add_a1_plant(builder, Scenario())
    return plant, model_instance


def test_feet_carried_sideways_in_stance_slip_by_the_distance_carried():
    # The standing pose sunk 0.5 mm, carried along x at 0.1 m/s for 0.5 s, joints still: every
    # foot slides with the trunk, 50 mm per stance, 100 mm/s.
    plant, model_instance = _plant()
    q0 = nominal_positions(plant, model_instance)
    q0[6] -= 0.0005
    times = np.arange(0.0, 1.5, 0.002)
    states = np.zeros((plant.num_multibody_states(), len(times)))
    for k, t in enumerate(times):
        q = q0.copy()
        q[4] = 0.1 * t
        states[:plant.num_positions(), k] = q
        states[plant.num_positions() + 3, k] = 0.1  # the trunk's vx in W
    contact = np.ones((4, len(times)))
    figures = contact_figures(plant, model_instance, times, states, contact, start=1.0)
    assert figures.stances == 4
    assert figures.slip_median_mm == pytest.approx(50.0, rel=0.01)
    assert figures.slip_speed_mm_s == pytest.approx(100.0, rel=1e-6)
    assert figures.penetration_median_mm == pytest.approx(0.5, abs=0.01)
    assert figures.height_mean_m == pytest.approx(q0[6])


def test_a_foot_that_rolls_does_not_slip():
    # The trunk pitching about the feet's lowest points would carry the foot centres along x; a
    # rotation of the whole robot about the contact line of the front feet moves those feet's
    # lowest points not at all (rolling), while their centres move at w · r.
    plant, model_instance = _plant()
    context = plant.CreateDefaultContext()
    q0 = nominal_positions(plant, model_instance)
    plant.SetPositions(context, q0)
    front = plant.GetFrameByName("FR_foot", model_instance).CalcPoseInWorld(context).translation()
    radius = model_geometry().foot_radius
    w_y = 0.5  # rad/s about the world y axis through the front feet's lowest points
    p_pivot = front - [0.0, 0.0, radius]
    v_trunk = np.cross([0.0, w_y, 0.0], q0[4:7] - p_pivot)
    times = np.arange(0.0, 1.1, 0.002)
    states = np.zeros((plant.num_multibody_states(), len(times)))
    states[:plant.num_positions()] = q0[:, None]
    states[plant.num_positions() + 1] = w_y
    states[plant.num_positions() + 3:plant.num_positions() + 6] = v_trunk[:, None]
    states[6] -= 0.0001  # touching
    contact = np.array([1.0, 1.0, 0.0, 0.0])[:, None] * np.ones(len(times))
    figures = contact_figures(plant, model_instance, times, states, contact, start=1.0)
    assert figures.stances == 2
    assert figures.slip_speed_mm_s < 1e-6
    # The same motion counted at the foot centres would be w · r = 10 mm/s.


def test_the_drop_test_gains_no_energy_and_comes_to_rest_near_standing():
    figures = drop_test(Scenario().plant_config)
    assert figures.injected_J < 1e-3
    assert figures.lost_J > 5.0  # of the ~13.5 J of a 10 cm drop
    assert 0.0 < figures.deepest_mm < 50.0
    assert abs(figures.rest_mm) < 5.0


@pytest.mark.slow
def test_the_default_plant_settings_hold_the_physics_bounds_trotting_fast():
    # The bounds of docs/contact.md: slip per stance ≤ 2 mm (median) and ≤ 5 mm (p95), penetration
    # ≤ 2 mm, on the 1.2 m/s trot, where Drake's default settings slip 7 / 16 mm.
    scenario = Scenario(duration=4.0)
    scenario.command.segments = [CommandSegment(duration=4.0, vx=1.2)]
    study = run_contact_study(approximations=(scenario.plant_config.discrete_contact_approximation,),
                              time_steps=(scenario.plant_config.time_step,), scenarios=[],
                              progress=lambda line: None)
    assert study["settings"][0]["runs"] == {}
    from diagrams.contact_study import run_setting

    figures = run_setting(scenario)
    assert not figures["fell"]
    assert figures["slip_median_mm"] <= 2.0 and figures["slip_p95_mm"] <= 5.0
    assert figures["penetration_max_mm"] <= 2.0
    lagged = run_setting(with_plant(scenario, "lagged", 0.001))
    assert lagged["slip_p95_mm"] > figures["slip_p95_mm"]
    assert "| setting |" in contact_markdown(study)


def test_an_unknown_scenario_name_is_refused():
    with pytest.raises(ValueError, match="unknown scenario"):
        run_contact_study(scenarios=["nowhere"], progress=lambda line: None)
