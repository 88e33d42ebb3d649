"""The benchmark: its MPC paths solve the same QP on the same ticks; its replay and timings mean what they say."""

import subprocess
import sys
import time

import numpy as np
import pytest
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from threadpoolctl import threadpool_limits

from drake_a1.diagrams.benchmark import beside_kalman, interleaved_ratio, run_benchmark, torque_replay
from drake_a1.diagrams.mpc_replay import recorded_mpc_inputs, time_mathematical_program, time_project_mpc
from drake_a1.diagrams.experiments import PAPER_TABLE1, protocol_scenario
from drake_a1.diagrams.quadruped import build_quadruped_diagram, set_standing_state
from drake_a1.diagrams.simulation import run_scenario
from drake_a1.config import GaitConfig, Scenario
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


def test_every_contact_pattern_replays_the_same_forces_on_both_paths():
    from drake_a1.diagrams.mpc_replay import CONTACT_PATTERNS, DenseQpMpc, contact_pattern_figures, pattern_path

    scenario = protocol_scenario(PAPER_TABLE1[4], "oracle")
    scenario.duration = 1.5
    result = run_scenario(scenario, progress_interval=0)
    _, handles = build_quadruped_diagram(scenario)
    body = whole_body_parameters(handles.plant, handles.model_instance)
    anchors = nominal_foot_positions_in_trunk(handles.plant, handles.model_instance)
    inputs = recorded_mpc_inputs(result, scenario.mpc.horizon)

    def mpc_of(config, kind=ConvexMpc):
        return kind(config, body, anchors, handles.gait.stance_duration(), scenario.leg_control)

    figures = contact_pattern_figures(mpc_of, scenario.mpc, scenario.gait, inputs)
    assert list(figures) == ["trot", *(name.replace("_", " ") for name in CONTACT_PATTERNS)]
    for pattern in figures.values():
        assert pattern["stagewise"]["count"] == pattern["dense"]["count"] == len(inputs)
        assert pattern["max_force_difference_N"] < 1e-6
    assert figures["trot"]["ratio_to_trot"] == figures["trot"]["dense_ratio_to_trot"] == 1.0
    # The replayed ticks carry each pattern's contact: the stand's forces on all four feet, the
    # flying trot's on none at some ticks.
    stand_forces = time_paths_forces(pattern_path(mpc_of(scenario.mpc), scenario.mpc, GaitConfig(kind="stand")),
                                     inputs)
    assert np.all(stand_forces.reshape(-1, 4, 3)[:, :, 2] > 1.0)
    flight = time_paths_forces(pattern_path(mpc_of(scenario.mpc, DenseQpMpc), scenario.mpc,
                                            GaitConfig(kind="flying_trot")), inputs)
    assert np.any(np.all(flight == 0.0, axis=1)) and np.any(flight != 0.0)


def time_paths_forces(path, inputs):
    return np.array([path(tick)[1] for tick in inputs])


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


def test_the_logs_hold_what_the_context_held_at_their_times():
    # The forces are logged with the state and the torques at every plant step. Stepping the same
    # diagram to those times, the context must hold exactly the values the run reports (before
    # the updates due then): the run's fields are the blocks' outputs, not something rebuilt.
    scenario = protocol_scenario(PAPER_TABLE1[4], "periodic")
    scenario.duration = 0.7
    result = run_scenario(scenario, progress_interval=0)
    diagram, handles = build_quadruped_diagram(scenario)
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    context = simulator.get_mutable_context()
    set_standing_state(diagram, handles, context)
    simulator.Initialize()
    # (From the first sample after 0: stepping to 0 itself also runs the updates due at 0; and the
    # forces away from the MPC's ticks, where a stop of the Simulator's own is not a clean oracle.)
    ticks = np.arange(0.0, scenario.duration + 1e-9, scenario.mpc.period)
    between_ticks = np.min(np.abs(result.times[:, None] - ticks[None, :]), axis=1) > 1e-4
    checks = sorted([(t, "forces", k) for k, t in enumerate(result.times) if k % 3 == 1 and between_ticks[k]]
                    + [(t, "actuation", i) for i, t in enumerate(result.actuation_times) if i % 5 in (1, 2)])
    with threadpool_limits(limits=1, user_api="blas"):
        for t, what, index in checks:
            simulator.AdvanceTo(t)
            if what == "forces":
                held = handles.mpc.get_forces_output_port().Eval(handles.mpc.GetMyContextFromRoot(context))
                np.testing.assert_array_equal(held, result.forces[:, index])
            else:
                leg = handles.leg_controller
                held = leg.get_actuation_output_port().Eval(leg.GetMyContextFromRoot(context))
                np.testing.assert_array_equal(held, result.actuation[:, index])
    assert np.max(np.abs(result.forces)) > 10.0 and np.max(np.abs(result.actuation)) > 1.0


def test_the_first_run_in_a_process_is_the_same_as_the_next():
    # A fresh process: the first run once loaded scipy's LAPACK (for numba's kernels) inside its
    # BLAS thread limit, which then did not apply to it, and it came out different from a rerun.
    code = (
        "import numpy as np\n"
        "from drake_a1.diagrams.experiments import PAPER_TABLE1, protocol_scenario\n"
        "from drake_a1.diagrams.simulation import run_scenario\n"
        "scenario = protocol_scenario(PAPER_TABLE1[4], 'periodic')\n"
        "scenario.duration = 1.2\n"
        "first, second = (run_scenario(scenario, progress_interval=0).plant_states for _ in range(2))\n"
        "print(float(np.max(np.abs(first - second))))\n")
    output = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert float(output.stdout.split()[-1]) == 0.0


def test_the_plant_alone_takes_turns_with_the_closed_loop_second_by_second():
    scenario = protocol_scenario(PAPER_TABLE1[4], "periodic")
    scenario.duration = 2.0
    result, plant = interleaved_ratio(scenario)
    assert result.summary.duration == 2.0 and plant.simulated == 2.0
    assert 0.0 < result.summary.wall_time and 0.0 < plant.wall
    # The plant's turns leave the closed loop's run as it is alone, bit for bit.
    alone = run_scenario(scenario, progress_interval=0)
    np.testing.assert_array_equal(result.plant_states, alone.plant_states)
    # Which of the two is faster is a timing, for `drake-a1 bench` to print (closed loop / plant
    # alone, measured 0.59), not for a test: it failed here once on a machine shared with a sweep.
    with pytest.raises(ValueError, match="ratio_runs"):
        run_benchmark(ratio_runs=0)


@pytest.mark.parametrize("settings", ["REFERENCE_PLANT", "ON_DEMAND_OUTPUTS"])
def test_the_closed_loop_beside_other_plant_settings_runs_both_as_they_run_alone(settings):
    from drake_a1.diagrams import benchmark
    from drake_a1.diagrams.contact_study import with_plant_settings

    settings = getattr(benchmark, settings)  # Drake's default settings; the plant's outputs on demand
    scenario = protocol_scenario(PAPER_TABLE1[4], "periodic")
    scenario.duration = 2.0
    run, other = benchmark.beside_reference(scenario, settings)
    assert run.summary.duration == other.summary.duration == 2.0
    for name, value in settings.items():  # the other run is on these settings, and they are not the default's
        assert getattr(other.scenario.plant_config, name) == value != getattr(scenario.plant_config, name)
    # Taking turns leaves each run as it is alone, bit for bit.
    np.testing.assert_array_equal(run.plant_states, run_scenario(scenario, progress_interval=0).plant_states)
    alone = run_scenario(with_plant_settings(scenario, settings), progress_interval=0)
    np.testing.assert_array_equal(other.plant_states, alone.plant_states)
    # ... and they are two loops (on demand, the MPC at a plant step's time reads the state before it).
    assert np.max(np.abs(other.plant_states - run.plant_states)) > 1e-6
    shares = benchmark.time_shares(run, replay_realtime_factor=10.0)
    parts = shares["parts"]
    assert parts["plant"]["s"] == pytest.approx(0.1)
    assert sum(part["s"] for part in parts.values()) == pytest.approx(shares["per_simulated_second_s"])
    assert parts["leg_controller"]["s"] > 0 and parts["mpc"]["s"] > 0


def test_the_force_source_alone_drives_the_same_loop_as_its_compiled_path():
    from drake_a1.diagrams.benchmark import beside_leaf_source
    from drake_a1.systems.periodic_force_source import PeriodicForceSource

    scenario = protocol_scenario(PAPER_TABLE1[4], "periodic")
    scenario.duration = 2.0
    compiled, leaf = beside_leaf_source(scenario)
    # The default diagram adds Drake's Sine and gains for the plant's input; the other has the
    # LeafSystem alone feeding the plant.
    assert any(type(system).__name__ == "Sine" for system in _systems(compiled.scenario, None))
    assert not any(type(system).__name__ == "Sine" for system in _systems(scenario, leaf_source_factory()))
    assert isinstance(_source(scenario, leaf_source_factory()), PeriodicForceSource)
    np.testing.assert_allclose(leaf.body_state, compiled.body_state, atol=1e-6)
    np.testing.assert_allclose(leaf.disturbance, compiled.disturbance, atol=1e-9)
    # ... and it is the push that moves the robot: undisturbed, the trajectory is another.
    undisturbed = run_scenario(_undisturbed(scenario), progress_interval=0)
    assert np.max(np.abs(undisturbed.body_state - leaf.body_state)) > 1e-3


def leaf_source_factory():
    from drake_a1.diagrams.benchmark import leaf_force_source

    return leaf_force_source


def _systems(scenario, source_factory):
    blocks = {} if source_factory is None else {"disturbance_source": source_factory}
    diagram, _ = build_quadruped_diagram(scenario, **blocks)
    return diagram.GetSystems()


def _source(scenario, source_factory):
    _, handles = build_quadruped_diagram(scenario, disturbance_source=source_factory)
    return handles.disturbance_source


def _undisturbed(scenario):
    from dataclasses import replace

    from drake_a1.config import DisturbanceConfig

    return replace(scenario, disturbance=DisturbanceConfig())


def test_the_state_estimators_cost_is_timed_on_the_estimate_beside_the_plants_state():
    scenario = protocol_scenario(PAPER_TABLE1[0], "periodic")
    scenario.duration = 1.0
    on_estimate, on_truth = beside_kalman(scenario)
    assert on_estimate.scenario.state_estimator == "kalman" and on_truth.scenario.state_estimator == "ground_truth"
    # One update a leg-control tick (500 Hz) on the estimate; none without the estimator.
    assert len(on_estimate.state_estimator_update_times) == pytest.approx(500, abs=2)
    assert len(on_truth.state_estimator_update_times) == 0
    assert on_truth.summary.duration == pytest.approx(1.0) and not on_estimate.summary.fell
