"""`drake-a1 bench`: where the time goes, against the obvious alternatives, on the same inputs."""

from __future__ import annotations

import json
import logging
import time
from dataclasses import replace
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
from threadpoolctl import threadpool_limits

from drake_a1.config import Scenario
from drake_a1.model import TRUNK_BODY, nominal_positions, standing_torques
from drake_a1.robots import DEFAULT_ROBOT, DISPLAY_NAMES, ROBOTS
from drake_a1.systems.periodic_force_source import PeriodicForceSource
from drake_a1.leg_kinematics import LegChains
from drake_a1.diagrams._pool import pool_size
from drake_a1.diagrams.contact_study import with_plant_settings
from drake_a1.diagrams.experiments import PAPER_TABLE1, TABLE1_CONTROLLERS, protocol_scenario, run_table1, table1_base
from drake_a1.diagrams.report import stamp
from drake_a1.diagrams.mpc_replay import mpc_figures, stats_ms
from drake_a1.diagrams.outputs import write_atomically
from drake_a1.diagrams.station import add_robot_plant, add_disturbance_source, connect_plant_inputs, periodic_force_source
from drake_a1.diagrams.simulation import RunResult, run_scenario

_log = logging.getLogger(__name__)


class _Stepped:
    """A simulator advanced a stretch at a time by the caller, with its wall time."""

    _simulator: Simulator
    simulated: float = 0.0
    wall: float = 0.0

    def step(self, duration: float) -> None:
        """Simulates `duration` more seconds and adds them and their wall time to the totals."""
        start = time.perf_counter()
        with threadpool_limits(limits=1, user_api="blas"):
            self._simulator.AdvanceTo(self.simulated + duration)
        self.wall += time.perf_counter() - start
        self.simulated += duration

    def realtime_factor(self) -> float:
        return self.simulated / self.wall


class PlantAlone(_Stepped):
    """The scenario's plant stepping with its torques held at the standing values (same contact
    settings, no controllers): the reference that the closed loop's real-time factor is set against."""

    def __init__(self, scenario: Scenario):
        builder = DiagramBuilder()
        plant, _, model_instance = add_robot_plant(builder, scenario)
        source = builder.AddSystem(ConstantVectorSource(standing_torques(plant, model_instance)))
        builder.Connect(source.get_output_port(), plant.get_actuation_input_port(model_instance))
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        ApplySimulatorConfig(scenario.simulator_config, self._simulator)
        plant.SetPositions(plant.GetMyMutableContextFromRoot(self._simulator.get_mutable_context()),
                           nominal_positions(plant, model_instance))
        self._simulator.Initialize()


def torque_replay(result: RunResult, plant_settings: dict | None = None) -> tuple[float, float]:
    """The run's plant, under its disturbance, replaying the run's logged torques open loop.

    Returns the real-time factor and the largest difference of the replayed plant states from the
    run's (0 when the replay is exact: the same steps on the same inputs). This is what the plant
    itself costs on the closed loop's trajectory, trotting, without the controllers. With
    `plant_settings` (`plant_config` fields) the plant steps on those settings instead (the replay
    is then not exact: the same torques on other physics).
    """
    scenario = result.scenario if plant_settings is None else with_plant_settings(result.scenario, plant_settings)
    builder = DiagramBuilder()
    plant, _, model_instance = add_robot_plant(builder, scenario)
    signals = {}
    add_disturbance_source(builder, periodic_force_source(scenario, plant, model_instance), signals)
    connect_plant_inputs(builder, plant, model_instance, signals)
    # One sample per plant step, at the step's own time: a zero-order hold through them.
    source = builder.AddSystem(TrajectorySource(PiecewisePolynomial.ZeroOrderHold(result.actuation_times,
                                                                                  result.actuation)))
    builder.Connect(source.get_output_port(), plant.get_actuation_input_port(model_instance))
    logger = LogVectorOutput(plant.get_state_output_port(model_instance), builder,
                             publish_period=scenario.leg_control.period)
    diagram = builder.Build()
    simulator = Simulator(diagram)
    ApplySimulatorConfig(scenario.simulator_config, simulator)
    plant.SetPositions(plant.GetMyMutableContextFromRoot(simulator.get_mutable_context()),
                       nominal_positions(plant, model_instance))
    simulator.Initialize()
    duration = result.summary.duration
    start = time.perf_counter()
    with threadpool_limits(limits=1, user_api="blas"):
        simulator.AdvanceTo(duration)
    wall = time.perf_counter() - start
    states = logger.FindLog(simulator.get_context()).data()
    n = min(states.shape[1], result.plant_states.shape[1])
    return duration / wall, float(np.max(np.abs(states[:, :n] - result.plant_states[:, :n])))


# The plant settings the closed loop is compared with: Drake's own defaults (MultibodyPlantConfig's
# discrete approximation and time step), with the package's point contact.
REFERENCE_PLANT = {"discrete_contact_approximation": "lagged", "time_step": 0.001, "sap_near_rigid_threshold": 1.0}
# The fastest plant settings there are (for the floor the closed loop is set against): TAMSI, which
# fails to converge on some hard runs where SAP's convex solvers do not (`drake-a1 contact`).
FASTEST_PLANT = {"discrete_contact_approximation": "tamsi", "time_step": 0.002}
# The plant's output ports computed on demand from its state (Drake's sampled outputs off): the
# step is then a discrete update like the controllers', without the copy of the step's results that
# sampled outputs keep (reaction forces, contact results). An MPC tick at the time of a plant step
# then reads the state that step starts from, where with sampled outputs it reads the state after it.
ON_DEMAND_OUTPUTS = {"use_sampled_output_ports": False}
# The plant replaying the closed loop's torques on each of these too, for what each setting costs.
REPLAY_SETTINGS = {"Drake's default": REFERENCE_PLANT,
                   "similar, 2 ms": {"discrete_contact_approximation": "similar", "time_step": 0.002,
                                     "sap_near_rigid_threshold": 1.0},
                   "fastest": FASTEST_PLANT}


def replay_costs(result: RunResult, rounds: int = 3) -> dict:
    """The plant replaying `result`'s torques on its own settings and on each of `REPLAY_SETTINGS`,
    taking turns for `rounds` rounds: per setting, the median real-time factor and the wall time
    of a simulated second, s."""
    settings = {"default": None, **REPLAY_SETTINGS}
    factors = {name: [] for name in settings}
    for _ in range(rounds):
        for name, plant_settings in settings.items():
            factors[name].append(torque_replay(result, plant_settings)[0])
    return {name: {"settings": settings[name], "realtime_factor": float(np.median(values)),
                   "per_simulated_second_s": 1.0 / float(np.median(values))} for name, values in factors.items()}


class SteppedRun(_Stepped):
    """A closed-loop run advanced a simulated second at a time by the caller (to take turns with
    another run); `result()` collects it as `run_scenario` would."""

    def __init__(self, scenario: Scenario, **blocks):
        from drake_a1.diagrams.simulation import _start

        self.scenario = scenario
        self._simulator, self._handles = _start(scenario, None, record=False, **blocks)

    def result(self) -> RunResult:
        from drake_a1.diagrams.simulation import _collect

        chains = LegChains.from_plant(self._handles.plant, self._handles.model_instance).arrays()
        return _collect(self.scenario, self._handles, self._simulator.get_context(), self.wall, chains)


def beside_reference(scenario: Scenario, settings: dict = REFERENCE_PLANT) -> tuple[RunResult, RunResult]:
    """The closed loop of `scenario` and the same on these plant settings (`plant_config` fields;
    `REFERENCE_PLANT` by default), taking turns a simulated second each; returns (run, the run on
    the settings)."""
    reference = SteppedRun(with_plant_settings(scenario, settings))
    run = run_scenario(scenario, progress_interval=0, between_seconds=lambda: reference.step(1.0))
    return run, reference.result()


def leaf_force_source(scenario: Scenario, plant, model_instance) -> PeriodicForceSource:
    """A disturbance-source factory: the `PeriodicForceSource` LeafSystem alone, every port (the
    plant's input among them, read at every plant step) computed in Python."""
    trunk = plant.GetBodyByName(TRUNK_BODY, model_instance)
    return PeriodicForceSource(scenario.disturbance, plant, trunk.index(), scenario.mpc.horizon, scenario.mpc.period)


def beside_leaf_source(scenario: Scenario) -> tuple[RunResult, RunResult]:
    """The closed loop of `scenario` (its source added by `PeriodicForceSource.AddToBuilder`, the
    plant's input through Drake's compiled systems) and the same with the source's LeafSystem
    alone (`leaf_force_source`), taking turns a simulated second each; returns both runs."""
    leaf = SteppedRun(scenario, disturbance_source=leaf_force_source)
    run = run_scenario(scenario, progress_interval=0, between_seconds=lambda: leaf.step(1.0))
    return run, leaf.result()


def time_shares(result: RunResult, replay_realtime_factor: float) -> dict:
    """Where a simulated second of the closed loop goes, s: the plant (its replay of the run's
    torques, `torque_replay`), the leg controller, the MPC and the estimator (their updates' own
    timers), and the rest: the Simulator's own work (event times and dispatch, the loggers, the
    ports between the blocks, pydrake's calls into Python). Each with its fraction of the whole."""
    duration = result.summary.duration
    seconds = {"plant": 1.0 / replay_realtime_factor,
               "leg_controller": float(np.sum(result.leg_controller_update_times)) / duration,
               "mpc": float(np.sum(result.mpc_update_times)) / duration,
               "estimator": float(np.sum(result.regressor_update_times)) / duration}
    total = result.summary.wall_time / duration
    seconds["simulator_and_the_rest"] = total - sum(seconds.values())
    return {"per_simulated_second_s": total,
            "parts": {name: {"s": value, "fraction": value / total} for name, value in seconds.items()}}


def beside_kalman(scenario: Scenario) -> tuple[RunResult, RunResult]:
    """The closed loop of `scenario` on the state estimate (``state_estimator: kalman``: the IMU,
    the encoders and the `StateEstimator`) and the same on the plant's state, taking turns a
    simulated second each; returns (the run on the estimate, the run on the plant's state)."""
    truth = SteppedRun(replace(scenario, state_estimator="ground_truth"))
    run = run_scenario(replace(scenario, state_estimator="kalman"), progress_interval=0,
                       between_seconds=lambda: truth.step(1.0))
    return run, truth.result()


def interleaved_ratio(scenario: Scenario) -> tuple[RunResult, PlantAlone]:
    """The closed loop of `scenario` with the plant alone (`PlantAlone`) taking turns with it one
    simulated second each, so that both see the same machine (its speed drifts by up to 2× over
    minutes). Returns the run and the plant alone (its real-time factor)."""
    plant = PlantAlone(scenario)
    return run_scenario(scenario, progress_interval=0, between_seconds=lambda: plant.step(1.0)), plant


def run_benchmark(table1_workers: tuple[int, ...] = (), output: Path | None = None, progress=print,
                  ratio_runs: int = 1) -> dict:
    """Measures everything `drake-a1 bench` reports; returns the figures (and writes them as JSON).

    `ratio_runs` > 1 repeats the closed loop against the plant alone that many times in all (their
    ratio is the figure most sensitive to the machine) and reports each and the median."""
    if ratio_runs < 1:
        raise ValueError(f"ratio_runs = {ratio_runs} must be ≥ 1")
    row = next(r for r in PAPER_TABLE1 if (r.frequency, r.offset, r.amplitude) == (0.33, -10.0, 15.0))
    scenario = protocol_scenario(row, "periodic")

    # A first short run loads (or compiles) the kernels so that the timed one does not: 2 s, past
    # the periodic fit's start at 1.5 s (a 1 s warm-up left the fit's kernels to the timed run).
    warm_up = 2.0
    progress(f"warming up ({warm_up:g} s) ...")
    run_scenario(replace(scenario, duration=warm_up), progress_interval=0)
    progress("closed loop: the protocol with the periodic controller (30 s), taking turns second by second "
             "with the plant alone, torques held (30 s) ...")
    result, plant = interleaved_ratio(scenario)
    ratios = [result.summary.realtime_factor / plant.realtime_factor()]
    for k in range(1, ratio_runs):
        progress(f"closed loop against the plant alone again ({k + 1} of {ratio_runs}) ...")
        again, again_plant = interleaved_ratio(scenario)
        ratios.append(again.summary.realtime_factor / again_plant.realtime_factor())
    per_robot = {DEFAULT_ROBOT: {"realtime_factor": result.summary.realtime_factor,
                                 "plant_alone_realtime_factor": plant.realtime_factor(), "ratio": ratios[0]}}
    for robot in ROBOTS:
        if robot != DEFAULT_ROBOT:
            progress(f"the same on the {DISPLAY_NAMES[robot]} (30 s), taking turns with its plant alone ...")
            on_robot, its_plant = interleaved_ratio(protocol_scenario(row, "periodic", table1_base(robot)))
            per_robot[robot] = {"realtime_factor": on_robot.summary.realtime_factor,
                                "plant_alone_realtime_factor": its_plant.realtime_factor(),
                                "ratio": on_robot.summary.realtime_factor / its_plant.realtime_factor(),
                                "fell": on_robot.summary.fell}
    progress("plant replaying the closed loop's torques (30 s), on its settings and on the fastest ...")
    replay_rtf, replay_difference = torque_replay(result)
    costs = replay_costs(result)
    fastest_rtf = costs["fastest"]["realtime_factor"]
    progress("the closed loop beside the same on Drake's default plant settings "
             f"({_settings(REFERENCE_PLANT)}), taking turns second by second ...")
    beside, reference = beside_reference(scenario)
    progress("the closed loop beside the same with the plant's outputs computed on demand "
             "(use_sampled_output_ports false), taking turns second by second ...")
    default_outputs, on_demand = beside_reference(scenario, ON_DEMAND_OUTPUTS)
    progress("the closed loop beside the same with the force source's LeafSystem alone (its ports in Python), "
             "taking turns second by second ...")
    compiled, leaf = beside_leaf_source(scenario)
    progress("the closed loop on the state estimate (kalman) beside the same on the plant's state (30 s), "
             "taking turns second by second ...")
    on_estimate, on_truth = beside_kalman(scenario)
    figures = {
        "closed_loop": {"realtime_factor": result.summary.realtime_factor, "wall_s": result.summary.wall_time,
                        "mse_vx_x1000": result.summary.mse_vx_x1000},
        "plant_alone": {"realtime_factor": plant.realtime_factor(), "simulated_s": plant.simulated},
        "per_robot": per_robot,
        "plant_replaying_the_trot": {"realtime_factor": replay_rtf, "max_state_difference": replay_difference},
        "plant_replaying_the_trot_fastest": {"realtime_factor": fastest_rtf, "settings": FASTEST_PLANT},
        "plant_replay_costs": costs,
        "plant_settings": {"discrete_contact_approximation": scenario.plant_config.discrete_contact_approximation,
                           "time_step": scenario.plant_config.time_step},
        "beside_reference": {"settings": REFERENCE_PLANT,
                             "realtime_factor": beside.summary.realtime_factor,
                             "reference_realtime_factor": reference.summary.realtime_factor,
                             "speedup": beside.summary.realtime_factor / reference.summary.realtime_factor,
                             "mse_vx_x1000": beside.summary.mse_vx_x1000,
                             "reference_mse_vx_x1000": reference.summary.mse_vx_x1000,
                             "fell": beside.summary.fell, "reference_fell": reference.summary.fell},
        "on_demand_outputs": {"settings": ON_DEMAND_OUTPUTS,
                              "realtime_factor": on_demand.summary.realtime_factor,
                              "default_realtime_factor": default_outputs.summary.realtime_factor,
                              "speedup": on_demand.summary.realtime_factor / default_outputs.summary.realtime_factor,
                              "mse_vx_x1000": on_demand.summary.mse_vx_x1000,
                              "default_mse_vx_x1000": default_outputs.summary.mse_vx_x1000,
                              "fell": on_demand.summary.fell},
        "force_source": {"realtime_factor": compiled.summary.realtime_factor,
                         "leaf_system_alone_realtime_factor": leaf.summary.realtime_factor,
                         "speedup": compiled.summary.realtime_factor / leaf.summary.realtime_factor,
                         "max_body_state_difference": float(np.max(np.abs(compiled.body_state - leaf.body_state)))},
        "state_estimator": {"update": stats_ms(on_estimate.state_estimator_update_times),
                            "realtime_factor": on_estimate.summary.realtime_factor,
                            "ground_truth_realtime_factor": on_truth.summary.realtime_factor,
                            "mse_vx_x1000": on_estimate.summary.mse_vx_x1000,
                            "ground_truth_mse_vx_x1000": on_truth.summary.mse_vx_x1000,
                            "fell": on_estimate.summary.fell},
        "time_shares": time_shares(result, replay_rtf),
        "leg_controller": stats_ms(result.leg_controller_update_times),
        "regressor_periodic_10s_window": stats_ms(result.regressor_update_times),
    }
    closed = figures["closed_loop"]
    closed["ratio_to_plant_alone"] = ratios[0]
    closed["ratio_to_plant_replaying_the_trot"] = closed["realtime_factor"] / replay_rtf
    closed["ratio_to_plant_replaying_the_trot_fastest"] = closed["realtime_factor"] / fastest_rtf
    closed["ratio_runs"] = ratios
    closed["ratio_median"] = float(np.median(ratios))
    figures["mpc"] = {f"h{horizon}": mpc_figures(result, horizon, progress) for horizon in (16, 10)}
    for workers in table1_workers:
        progress(f"table1 with {workers} worker(s) ...")
        start = time.perf_counter()
        run_table1(workers=pool_size(workers, len(PAPER_TABLE1) * len(TABLE1_CONTROLLERS)), progress=lambda line: None)
        figures[f"table1_wall_s_{workers}_workers"] = time.perf_counter() - start
    figures["stamp"] = stamp()
    if output is not None:
        write_atomically(output, json.dumps(figures, indent=2))
    return figures


def format_benchmark(figures: dict) -> str:
    lines = ["| what | median | p99 | note |", "| --- | --- | --- | --- |"]
    for horizon, mpc in figures["mpc"].items():
        for name, label in (("project_daqp", "MPC tick, project (stage-wise QP, `mpc.solver: daqp`)"),
                            ("project_osqp_workspace", "MPC tick, project with OSQP workspace"),
                            ("mathematical_program_osqp", "MPC tick, MathematicalProgram + OsqpSolver")):
            s = mpc[name]
            note = ""
            if name == "project_daqp":
                note = (f"{mpc['speedup_median']:.1f}× faster than MathematicalProgram; forces differ by "
                        f"≤ {mpc['max_force_difference_N']:.1e} N (relative {mpc['max_relative_difference']:.1e})")
            lines.append(f"| {label}, horizon {horizon[1:]} | {s['median_ms']:.3f} ms | {s['p99_ms']:.3f} ms | {note} |")
        for pattern in mpc.get("contact_patterns", {}).values():
            s, dense = pattern["stagewise"], pattern["dense"]
            lines.append(f"| MPC tick, project (stage-wise QP), {pattern['label']}, horizon {horizon[1:]} | "
                         f"{s['median_ms']:.3f} ms | {s['p99_ms']:.3f} ms | **{pattern['ratio_to_trot']:.2f} × the "
                         f"trot's**; the dense condensed QP {dense['median_ms']:.3f} ms (p99 {dense['p99_ms']:.3f}), "
                         f"{pattern['dense_ratio_to_trot']:.2f} × its trot's; forces differ by "
                         f"≤ {pattern['max_force_difference_N']:.1e} N |")
    reg, leg = figures["regressor_periodic_10s_window"], figures["leg_controller"]
    lines.append(f"| regressor update (periodic, 10 s window) | {reg['median_ms']:.3f} ms | {reg['p99_ms']:.3f} ms | |")
    lines.append(f"| leg controller tick (500 Hz) | {leg['median_ms']:.3f} ms | {leg['p99_ms']:.3f} ms | |")
    if "state_estimator" in figures:
        kalman = figures["state_estimator"]
        lines.append(f"| state estimator tick (`kalman`, 500 Hz) | {kalman['update']['median_ms']:.3f} ms | "
                     f"{kalman['update']['p99_ms']:.3f} ms | the closed loop on the estimate at real-time factor "
                     f"{kalman['realtime_factor']:.2f}, {kalman['realtime_factor'] / kalman['ground_truth_realtime_factor']:.2f} "
                     f"× the same on the plant's state ({kalman['ground_truth_realtime_factor']:.2f}), second by second |")
    closed, alone = figures["closed_loop"], figures["plant_alone"]
    repeated = ""
    if len(closed.get("ratio_runs", [])) > 1:
        runs = closed["ratio_runs"]
        repeated = (f"; median of {len(runs)} runs {closed['ratio_median']:.2f} "
                    f"({', '.join(f'{r:.3f}' for r in sorted(runs))})")
    lines.append(f"| real-time factor, closed loop (protocol, periodic) | {closed['realtime_factor']:.2f} | | "
                 f"{closed['ratio_to_plant_alone']:.2f} × the plant alone{repeated} |")
    lines.append(f"| real-time factor, plant alone (torques held) | {alone['realtime_factor']:.2f} | | "
                 f"{alone['simulated_s']:.0f} s, taking turns with the closed loop second by second |")
    for robot, figure in figures.get("per_robot", {}).items():
        lines.append(f"| real-time factor, closed loop on the {DISPLAY_NAMES[robot]} (protocol, periodic) | "
                     f"{figure['realtime_factor']:.2f} | | {figure['ratio']:.2f} × its plant alone "
                     f"({figure['plant_alone_realtime_factor']:.2f}), second by second |")
    replay = figures["plant_replaying_the_trot"]
    lines.append(f"| real-time factor, plant replaying the closed loop's torques | {replay['realtime_factor']:.2f} | | "
                 f"the closed loop is {closed['ratio_to_plant_replaying_the_trot']:.2f} × this; states differ by "
                 f"{replay['max_state_difference']:.0e} |")
    fastest = figures["plant_replaying_the_trot_fastest"]
    lines.append(f"| real-time factor, plant replaying those torques on the fastest settings "
                 f"({_settings(fastest['settings'])}) | {fastest['realtime_factor']:.2f} | | the closed loop is "
                 f"{closed['ratio_to_plant_replaying_the_trot_fastest']:.2f} × this |")
    costs = ", ".join(f"{name} {1e3 * c['per_simulated_second_s']:.0f} ms"
                      for name, c in figures["plant_replay_costs"].items())
    lines.append(f"| a simulated second of the plant replaying those torques (median of 3) | | | {costs} |")
    beside = figures["beside_reference"]
    replays = figures["plant_replay_costs"]
    # The plants alone on the same torques bound what the loop can gain: the controllers cost the same on both.
    ceiling = replays["Drake's default"]["per_simulated_second_s"] / replays["default"]["per_simulated_second_s"]
    lines.append(f"| real-time factor, closed loop on {_settings(figures['plant_settings'])} beside "
                 f"{_settings(beside['settings'])} (Drake's default), second by second "
                 f"| {beside['realtime_factor']:.2f} against {beside['reference_realtime_factor']:.2f} | | "
                 f"**{beside['speedup']:.2f} ×**; 1000 × MSE vx {beside['mse_vx_x1000']:.3f} against "
                 f"{beside['reference_mse_vx_x1000']:.3f}; the plants alone on the loop's torques "
                 f"{ceiling:.2f} ×, the most the loop can gain while its controllers cost the same on both |")
    if "on_demand_outputs" in figures:
        demand = figures["on_demand_outputs"]
        lines.append(f"| real-time factor, closed loop with the plant's outputs computed on demand "
                     f"(`plant_config: {{use_sampled_output_ports: false}}`) beside the default, second by second | "
                     f"{demand['realtime_factor']:.2f} against {demand['default_realtime_factor']:.2f} | | "
                     f"{demand['speedup']:.2f} ×; 1000 × MSE vx {demand['mse_vx_x1000']:.3f} against "
                     f"{demand['default_mse_vx_x1000']:.3f} (the MPC reads the state before the step at its tick)"
                     f"{'; it fell' if demand['fell'] else ''} |")
    source = figures["force_source"]
    lines.append(f"| real-time factor, closed loop with the force source's compiled path beside its LeafSystem "
                 f"alone, second by second | {source['realtime_factor']:.2f} against "
                 f"{source['leaf_system_alone_realtime_factor']:.2f} | | {source['speedup']:.2f} ×; body states differ by "
                 f"{source['max_body_state_difference']:.0e} |")
    shares = figures["time_shares"]
    parts = ", ".join(f"{name.replace('_', ' ')} {100 * part['fraction']:.0f} %"
                      for name, part in shares["parts"].items())
    lines.append(f"| a simulated second of the closed loop | {1e3 * shares['per_simulated_second_s']:.0f} ms | | "
                 f"{parts} |")
    for key, value in figures.items():
        if key.startswith("table1_wall_s_"):
            lines.append(f"| `drake-a1 table1`, {key.split('_')[3]} worker(s) | {value:.0f} s | | {len(PAPER_TABLE1) * len(TABLE1_CONTROLLERS)} runs of 30 s |")
    return "\n".join(lines)


def _settings(settings: dict) -> str:
    return f"{settings['discrete_contact_approximation']}, {1e3 * settings['time_step']:g} ms"
