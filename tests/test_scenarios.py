"""Scenario files and defaults: they load, reject unknown keys, build and run a little."""

from pathlib import Path

import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_a1.config import Scenario, load_scenario
from drake_a1.diagrams import build_quadruped_diagram, set_standing_state

SCENARIO_FILES = sorted((Path(__file__).resolve().parents[1] / "examples" / "scenarios").glob("*.yaml"))


def advance(scenario, t=0.1):
    diagram, handles = build_quadruped_diagram(scenario)
    simulator = Simulator(diagram)
    set_standing_state(diagram, handles, simulator.get_mutable_context())
    simulator.AdvanceTo(t)
    return handles, simulator.get_context()


def test_there_are_scenario_files():
    assert {p.name for p in SCENARIO_FILES} >= {"stand.yaml", "trot.yaml"}


@pytest.mark.parametrize("path", SCENARIO_FILES, ids=lambda p: p.name)
def test_scenario_file_loads_and_runs(path):
    scenario = load_scenario(path)
    handles, context = advance(scenario)
    states = handles.state_logger.FindLog(context).data()
    assert states.shape == (handles.plant.num_multibody_states(), 51) and np.all(np.isfinite(states))


def test_defaults_work():
    handles, context = advance(Scenario())
    assert handles.state_logger.FindLog(context).data()[6, -1] > 0.25  # trunk z


def test_unknown_keys_are_rejected():
    with pytest.raises(ValueError, match="bogus"):
        load_scenario(scenario_text="{mpc: {bogus: 1}}")


def test_text_override_applies_on_top_of_the_file():
    scenario = load_scenario(SCENARIO_FILES[0], "{mpc: {horizon: 10}, duration: 2.5}")
    assert scenario.mpc.horizon == 10 and scenario.duration == 2.5


def test_mpc_period_must_be_whole_leg_ticks():
    with pytest.raises(ValueError, match="mpc.period"):
        build_quadruped_diagram(load_scenario(scenario_text="{mpc: {period: 0.025}}"))
