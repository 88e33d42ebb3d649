"""The estimators' configs in a Scenario: chosen by YAML tag, the one in force per controller, and
the controller set without carrying another estimator's config along."""

import pytest
from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from drake_a1.config import Scenario, load_scenario
from drake_a1.diagrams import build_quadruped_diagram
from drake_a1.estimator_config import (ESTIMATOR_CONFIGS, AdaptiveEstimator, ObserverEstimator, PeriodicEstimator,
                                       StaticEstimator, estimator_config, with_controller)
from drake_a1.systems.adaptive_fit import AdaptiveFit
from drake_a1.systems.disturbance_estimators import LowPassObserver, PeriodicFit, WindowMean
from drake_a1.validation import validate_scenario


def test_the_config_in_force_is_the_controllers():
    for controller in ("baseline", "oracle"):
        assert estimator_config(Scenario(controller=controller)) is None
    for controller, kind in ESTIMATOR_CONFIGS.items():
        assert estimator_config(Scenario(controller=controller)) == kind()
    mine = AdaptiveEstimator(drift=5.0)
    assert estimator_config(Scenario(controller="adaptive", estimator=mine)) is mine
    assert estimator_config(Scenario(controller="observer", estimator=mine)) == ObserverEstimator()


def test_a_tag_chooses_the_estimator_and_its_controller():
    scenario = load_scenario(scenario_text="{estimator: !AdaptiveEstimator {drift: 5}}")
    assert scenario.controller == "adaptive"
    assert scenario.estimator == AdaptiveEstimator(drift=5.0)
    # On top of it, the same tag changes one field and keeps the others; another tag replaces it.
    again = load_scenario(scenario_text="{estimator: !AdaptiveEstimator {preview: 0.1}}", defaults=scenario)
    assert (again.estimator.drift, again.estimator.preview) == (5.0, 0.1)
    other = load_scenario(scenario_text="{estimator: !ObserverEstimator {time_constant: 0.05}}", defaults=scenario)
    assert other.controller == "observer" and other.estimator == ObserverEstimator(time_constant=0.05)
    # A YAML that sets the controller too keeps it, and a contradiction is refused.
    both = load_scenario(scenario_text="{controller: static, estimator: !AdaptiveEstimator {}}")
    assert both.controller == "static"
    with pytest.raises(ValueError, match=r"^estimator = !AdaptiveEstimator: .* contradicts controller = 'static'$"):
        validate_scenario(both)
    # A later YAML that sets only the controller keeps an estimator config of its kind.
    kept = load_scenario(scenario_text="{controller: adaptive}", defaults=scenario)
    assert kept.estimator == AdaptiveEstimator(drift=5.0)


@pytest.mark.parametrize("config", [StaticEstimator(window=4.0), PeriodicEstimator(compensate_torque=True),
                                    ObserverEstimator(time_constant=0.1), AdaptiveEstimator(stride_profile=[0, 0.1, 0])])
def test_the_estimator_survives_a_yaml_round_trip(config):
    scenario = Scenario(estimator=config)
    assert yaml_load_typed(schema=Scenario, data=yaml_dump_typed(scenario)).estimator == config


def test_with_controller_drops_an_estimator_config_of_another_kind():
    observer = load_scenario(scenario_text="{estimator: !ObserverEstimator {time_constant: 0.05}}")
    runs = {name: with_controller(observer, name) for name in ("observer", "adaptive", "baseline")}
    assert runs["observer"].estimator == ObserverEstimator(time_constant=0.05)
    assert runs["adaptive"].estimator is None and estimator_config(runs["adaptive"]) == AdaptiveEstimator()
    assert runs["baseline"].estimator is None
    assert observer.controller == "observer" and observer.estimator is not None  # not modified
    for scenario in runs.values():
        validate_scenario(scenario)


@pytest.mark.parametrize("controller, block", [("baseline", None), ("oracle", None), ("static", WindowMean),
                                               ("periodic", PeriodicFit), ("observer", LowPassObserver),
                                               ("adaptive", AdaptiveFit)])
def test_each_controller_gets_its_block(controller, block):
    diagram, handles = build_quadruped_diagram(Scenario(duration=1.0, controller=controller))
    assert handles.regressor is not None and "residual" in handles.loggers  # in every run
    assert (handles.estimator is None) if block is None else type(handles.estimator) is block
    assert ("parameters" in handles.loggers) == (block is not None)
    assert ("second_term" in handles.loggers) == (block is AdaptiveFit)


def test_the_block_takes_the_config_in_force():
    scenario = load_scenario(scenario_text="{estimator: !ObserverEstimator {time_constant: 1.0}}")
    _, handles = build_quadruped_diagram(scenario)
    assert handles.estimator._gain == pytest.approx(scenario.mpc.period / (1.0 + scenario.mpc.period))
