"""The contact figures measure what they say; the default plant settings hold the physics bounds."""

import numpy as np
import pytest
from pydrake.systems.framework import DiagramBuilder

from drake_a1.diagrams.contact_study import contact_markdown, drop_test, run_contact_study, with_plant
from drake_a1.diagrams.station import add_robot_plant
from drake_a1.config import CommandSegment, Scenario
from drake_a1.contact_metrics import contact_figures
from drake_a1.model import model_geometry, nominal_positions


def _plant():
    builder = DiagramBuilder()
    plant, _, model_instance = add_robot_plant(builder, Scenario())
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
    assert figures.gained_J <= 1e-6
    assert figures.lost_J > 5.0  # of the ~13.5 J of a 10 cm drop
    assert 0.0 < figures.deepest_mm < 50.0
    assert abs(figures.rest_mm) < 5.0


@pytest.mark.slow
def test_the_default_plant_settings_hold_the_physics_bounds_trotting_fast():
    # The bounds of docs/method.md: slip per stance ≤ 2 mm (median) and ≤ 5 mm (p95), penetration
    # median ≤ 1 mm, on the 1.2 m/s trot, where Drake's default settings slide 7 / 16 mm.
    scenario = Scenario(duration=4.0)
    scenario.command.segments = [CommandSegment(duration=4.0, vx=1.2)]
    from drake_a1.diagrams.contact_study import run_setting

    figures = run_setting(scenario)
    assert not figures["fell"]
    assert figures["slip_median_mm"] <= 2.0 and figures["slip_p95_mm"] <= 5.0
    assert figures["penetration_median_mm"] <= 1.0
    lagged = run_setting(with_plant(scenario, "lagged", 0.001, 1.0))
    assert lagged["slip_p95_mm"] > figures["slip_p95_mm"]


def test_the_study_runs_each_setting_and_the_default_and_tabulates_them():
    study = run_contact_study(approximations=("lagged",), time_steps=(0.002,), scenarios=[],
                              progress=lambda line: None)
    settings = [(r["approximation"], r["time_step"], r["default"]) for r in study["settings"]]
    default = Scenario().plant_config
    assert settings == [("lagged", 0.002, False),
                        (default.discrete_contact_approximation, default.time_step, True)]
    assert all(r["drop"]["gained_J"] <= 1e-6 for r in study["settings"])
    assert "(the default)" in contact_markdown(study)


def test_an_unknown_scenario_name_is_refused():
    with pytest.raises(ValueError, match="unknown scenario"):
        run_contact_study(scenarios=["nowhere"], progress=lambda line: None)


def test_the_verdicts_name_each_bound_a_setting_misses():
    from drake_a1.diagrams.contact_study import REFERENCE, verdicts

    good = {"fell": False, "diverged_at": None, "slip_median_mm": 0.5, "slip_p95_mm": 1.0,
            "penetration_median_mm": 0.2, "height_mean_m": 0.30, "roll_rms_deg": 1.0, "pitch_rms_deg": 2.0}
    drop = {"gained_J": 0.0, "lost_J": 13.4, "deepest_mm": 12.4}

    def record(approximation, time_step, near_rigid, **run):
        return {"approximation": approximation, "time_step": time_step, "sap_near_rigid_threshold": near_rigid,
                "runs": {"trot": good | run}, "drop": drop}

    study = {"settings": [record(*REFERENCE), record("lagged", 0.001, 1.0, slip_median_mm=7.0),
                          record("tamsi", 0.002, 1.0, diverged_at=9.49),
                          record("sap", 0.002, 1.0, penetration_median_mm=1.2, pitch_rms_deg=2.7)]}
    found = dict(verdicts(study))
    assert found["similar, 1 ms"] == []
    assert found["lagged, 1 ms"] == ["slides 7.00 / 1.00 mm (trot)"]
    assert found["tamsi, 2 ms"] == ["solver fails at 9.49 s (trot)"]
    assert found["sap, 2 ms"] == ["sinks 1.20 mm (trot)", "attitude off by 0.70° (trot)"]
