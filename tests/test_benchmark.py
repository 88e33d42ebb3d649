"""The benchmark: its MPC paths solve the same QP on the same ticks; its replay and timings mean what they say."""

import time

import numpy as np

from diagrams.benchmark import recorded_mpc_inputs, time_mathematical_program, time_project_mpc, torque_replay
from diagrams.experiments import PAPER_TABLE1, protocol_scenario
from diagrams.quadruped import build_quadruped_diagram
from diagrams.simulation import run_scenario
from drake_a1.config import Scenario
from drake_a1.model import nominal_foot_positions_in_trunk, whole_body_parameters
from drake_a1.systems.convex_mpc import ConvexMpc


def test_project_and_mathematical_program_agree_on_recorded_ticks():
    scenario = protocol_scenario(PAPER_TABLE1[4], "oracle")
    scenario.duration = 1.5
    result = run_scenario(scenario, progress_interval=0)
    _, handles = build_quadruped_diagram(scenario)
    body = whole_body_parameters(handles.plant, handles.model_instance)
    anchors = nominal_foot_positions_in_trunk(handles.plant, handles.model_instance)
    inputs = recorded_mpc_inputs(result, scenario.mpc.horizon)
    assert len(inputs) == 58  # ticks 0, 0.026, ... < 1.5 s

    def mpc():
        return ConvexMpc(scenario.mpc, body, anchors, handles.gait.stance_duration(), scenario.leg_control)

    _, project = time_project_mpc(mpc(), inputs)
    _, program = time_mathematical_program(mpc(), scenario.mpc, inputs)
    np.testing.assert_allclose(project, program, atol=1e-3)


def test_the_logged_torques_replay_the_run_exactly():
    # About a third of the leg-control ticks land a rounding error off the plant step they share
    # (Drake computes each system's event times from its own period), so a torque is not always
    # first applied at the same step after its tick; logged at every plant step, the replay still
    # matches step for step.
    scenario = protocol_scenario(PAPER_TABLE1[4], "periodic")
    scenario.duration = 1.5
    result = run_scenario(scenario, progress_interval=0)
    assert result.actuation.shape == (12, len(result.actuation_times))
    assert np.max(np.abs(result.actuation)) > 1.0
    _, difference = torque_replay(result)
    assert difference == 0.0


def test_time_between_seconds_is_left_out_of_the_run():
    # The benchmark times the plant alone in these gaps: they must not count as the closed loop's.
    calls = []

    def pause():
        calls.append(time.perf_counter())
        time.sleep(0.3)

    start = time.perf_counter()
    result = run_scenario(Scenario(duration=2.0), progress_interval=0, between_seconds=pause)
    total = time.perf_counter() - start
    assert len(calls) == 2
    assert result.summary.wall_time < total - 0.6
