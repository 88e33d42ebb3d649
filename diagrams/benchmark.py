"""`drake-a1 bench`: where the time goes, against the obvious alternatives, on the same inputs."""

from __future__ import annotations

import json
import logging
import time
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from pydrake.multibody.tree import JacobianWrtVariable
from pydrake.solvers import MathematicalProgram, OsqpSolver, SolverOptions
from pydrake.systems.analysis import ApplySimulatorConfig, Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial
from threadpoolctl import threadpool_limits

from drake_a1.config import MpcConfig, Scenario
from drake_a1.force_qp import friction_pyramid, ForceQpSettings
from drake_a1.model import A1Indices, nominal_foot_positions_in_trunk, nominal_positions, whole_body_parameters
from drake_a1.systems.convex_mpc import ConvexMpc
from drake_a1.systems.gait_scheduler import GaitScheduler
from drake_a1.leg_kinematics import LegChains, body_states
from diagrams.experiments import PAPER_TABLE1, TABLE1_CONTROLLERS, protocol_scenario, run_table1
from diagrams.quadruped import build_quadruped_diagram
from diagrams.station import add_a1_plant, connect_plant_inputs, output_names, periodic_force_source
from diagrams.simulation import RunResult, run_scenario

_log = logging.getLogger(__name__)


def _stats_ms(seconds) -> dict:
    ms = 1e3 * np.asarray(seconds, dtype=float)
    return {"median_ms": float(np.median(ms)), "p99_ms": float(np.percentile(ms, 99)), "count": int(len(ms))}


@dataclass
class MpcInputs:
    """The MPC's inputs at one tick of a recorded run."""

    time: float
    body_state: np.ndarray
    feet: np.ndarray
    contact: np.ndarray
    command: np.ndarray
    disturbance: np.ndarray


def recorded_mpc_inputs(result: RunResult, horizon: int) -> list[MpcInputs]:
    """Rebuilds the MPC's inputs at every MPC tick of a run from its logged plant states.

    The logger samples the state after the plant's update at each tick (1 ms on from what the MPC
    read at that tick), and the disturbance input is the true wrench (the oracle's), so the replay
    is a faithful workload, not a bit-exact rerun of the closed loop."""
    scenario = result.scenario
    diagram, handles = build_quadruped_diagram(scenario)
    chains = LegChains.from_plant(handles.plant, handles.model_instance).arrays()
    gait = GaitScheduler(scenario.gait, scenario.mpc.period, horizon)
    source = handles.disturbance_source
    states = result.plant_states
    ticks = np.round(np.arange(0.0, result.times[-1], scenario.mpc.period) / (result.times[1] - result.times[0]))
    inputs = []
    for k in ticks.astype(int):
        t = result.times[k]
        body, _, feet = body_states(states[:, k], *chains)
        n, _ = gait.tick(t)
        times = t + (np.arange(horizon) + 0.5) * scenario.mpc.period
        inputs.append(MpcInputs(t, body, feet,
                                gait.contact_at(np.arange(n, n + horizon)).astype(float).ravel(),
                                handles.command.value_at(t), source.wrench_at(times).ravel()))
    return inputs


def project_mpc_path(mpc: ConvexMpc):
    """The project's MPC update (reference, condensing, QP) as a function of one tick's inputs,
    run in sequence over the ticks: returns (wall time of the update, s; the first-step forces)."""
    context = mpc.CreateDefaultContext()
    state = mpc.AllocateDiscreteVariables()

    def tick(inputs: MpcInputs) -> tuple[float, np.ndarray]:
        context.SetTime(inputs.time)
        mpc.get_body_state_input_port().FixValue(context, inputs.body_state)
        mpc.get_foot_positions_input_port().FixValue(context, inputs.feet)
        mpc.get_contact_horizon_input_port().FixValue(context, inputs.contact)
        mpc.get_command_input_port().FixValue(context, inputs.command)
        mpc.get_disturbance_input_port().FixValue(context, inputs.disturbance)
        start = time.perf_counter()
        mpc.CalcForcedDiscreteVariableUpdate(context, state)
        seconds = time.perf_counter() - start
        context.SetDiscreteState(state)
        return seconds, np.array(mpc.get_forces_output_port().Eval(context))

    return tick


def mathematical_program_path(mpc: ConvexMpc, config: MpcConfig):
    """The straightforward pydrake path, as a function of one tick's inputs like `project_mpc_path`:
    the same condensed QP (the project's condensing, `ConvexMpc.build_qp`) written as a
    `MathematicalProgram` built afresh every tick and solved by Drake's `OsqpSolver`."""
    solver = OsqpSolver()
    # OSQP's tolerance is the loosest that agrees with the project's exact (active-set) solution
    # within 1e-3 N on these ticks (1e-6 gave 2e-3 N); no polishing (it prints from C at every solve).
    options = SolverOptions()
    for name, value in (("eps_abs", 1e-7), ("eps_rel", 1e-7), ("polishing", 0), ("max_iter", 10000)):
        options.SetOption(OsqpSolver.id(), name, value)
    rows, lower, upper = friction_pyramid(ForceQpSettings(config.friction, config.fz_min, config.fz_max, 1e-6, 4000))
    reference = np.zeros(4)
    previous = np.zeros(12)  # the forces of the previous tick (the force-rate term), as in the MPC's state

    def tick(inputs: MpcInputs) -> tuple[float, np.ndarray]:
        nonlocal reference, previous
        start = time.perf_counter()
        contact = inputs.contact.reshape(config.horizon, 4) > 0.5
        H, g, mask, reference = mpc.build_qp(reference, inputs.body_state, inputs.feet.reshape(4, 3), contact,
                                             inputs.command, inputs.disturbance.reshape(config.horizon, 6), previous)
        scale = 1.0 / np.mean(np.diag(H))  # the same cost scaling as the project's solvers
        prog = MathematicalProgram()
        u = prog.NewContinuousVariables(len(g), "u")
        prog.AddQuadraticCost(H * scale, g * scale, u, is_convex=True)
        for foot in range(len(u) // 3):
            prog.AddLinearConstraint(rows, lower, upper, u[3 * foot:3 * foot + 3])
        result = solver.Solve(prog, None, options)
        solution = np.zeros(len(mask))
        solution[mask] = result.GetSolution(u)
        previous = solution[:12]
        return time.perf_counter() - start, solution[:12]

    return tick


def time_paths(paths: dict, inputs: list[MpcInputs], block: int = 50) -> dict[str, tuple[list[float], np.ndarray]]:
    """Runs every path over the ticks in order, interleaved by blocks: `block` ticks of each path
    in turn (the order rotating from block to block), so that a drift of the machine's speed
    reaches all paths alike while each runs as it would alone (tick after tick; interleaving
    single ticks would let the slow path evict the fast one's data from the caches at every tick).
    Returns, per path, its per-tick wall times and its (n, 12) forces."""
    names = list(paths)
    times = {name: [] for name in names}
    forces = {name: [] for name in names}
    for b, first in enumerate(range(0, len(inputs), block)):
        for name in names[b % len(names):] + names[:b % len(names)]:
            for inputs_k in inputs[first:first + block]:
                seconds, f = paths[name](inputs_k)
                times[name].append(seconds)
                forces[name].append(f)
    return {name: (times[name], np.array(forces[name])) for name in names}


def time_project_mpc(mpc: ConvexMpc, inputs: list[MpcInputs]) -> tuple[list[float], np.ndarray]:
    """Per-tick wall time and forces of the project's MPC update alone (`project_mpc_path`)."""
    return time_paths({"project": project_mpc_path(mpc)}, inputs)["project"]


def time_mathematical_program(mpc: ConvexMpc, config: MpcConfig, inputs: list[MpcInputs]) -> tuple[list[float], np.ndarray]:
    """Per-tick wall time and forces of the `MathematicalProgram` path alone (`mathematical_program_path`)."""
    return time_paths({"program": mathematical_program_path(mpc, config)}, inputs)["program"]


class PlantAlone:
    """The scenario's plant stepping with its torques held at the standing values (same contact
    settings, no controllers): the reference that the closed loop's real-time factor is set against."""

    def __init__(self, scenario: Scenario):
        builder = DiagramBuilder()
        plant, _, model_instance = add_a1_plant(builder, scenario)
        q = nominal_positions(plant, model_instance)
        context = plant.CreateDefaultContext()
        plant.SetPositions(context, q)
        indices = A1Indices.from_plant(plant, model_instance)
        gravity = plant.CalcGravityGeneralizedForces(context)
        weight = whole_body_parameters(plant, model_instance).mass * 9.81 / 4
        tau = np.zeros(plant.num_actuators())
        for leg, frame in enumerate(indices.foot_frames):
            J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, frame, np.zeros(3),
                                                        plant.world_frame(), plant.world_frame())
            tau[indices.actuation_indices[leg]] = (-J[:, indices.velocity_indices[leg]].T @ [0, 0, weight]
                                                   - gravity[indices.velocity_indices[leg]])
        source = builder.AddSystem(ConstantVectorSource(tau))
        builder.Connect(source.get_output_port(), plant.get_actuation_input_port(model_instance))
        self._diagram = builder.Build()
        self._simulator = Simulator(self._diagram)
        ApplySimulatorConfig(scenario.simulator_config, self._simulator)
        plant.SetPositions(plant.GetMyMutableContextFromRoot(self._simulator.get_mutable_context()), q)
        self._simulator.Initialize()
        self.simulated = 0.0
        self.wall = 0.0

    def step(self, duration: float) -> None:
        """Simulates `duration` more seconds and adds them and their wall time to the totals."""
        start = time.perf_counter()
        with threadpool_limits(limits=1, user_api="blas"):
            self._simulator.AdvanceTo(self.simulated + duration)
        self.wall += time.perf_counter() - start
        self.simulated += duration

    def realtime_factor(self) -> float:
        return self.simulated / self.wall


def torque_replay(result: RunResult) -> tuple[float, float]:
    """The run's plant, under its disturbance, replaying the run's logged torques open loop.

    Returns the real-time factor and the largest difference of the replayed plant states from the
    run's (0 when the replay is exact: the same steps on the same inputs). This is what the plant
    itself costs on the closed loop's trajectory, trotting, without the controllers.
    """
    scenario = result.scenario
    builder = DiagramBuilder()
    plant, _, model_instance = add_a1_plant(builder, scenario)
    disturbance = builder.AddSystem(periodic_force_source(scenario, plant, model_instance))
    connect_plant_inputs(builder, plant, model_instance,
                         {name: disturbance.GetOutputPort(name) for name in output_names(disturbance)})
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
    progress("plant replaying the closed loop's torques (30 s) ...")
    replay_rtf, replay_difference = torque_replay(result)
    figures = {
        "closed_loop": {"realtime_factor": result.summary.realtime_factor, "wall_s": result.summary.wall_time,
                        "mse_vx_x1000": result.summary.mse_vx_x1000},
        "plant_alone": {"realtime_factor": plant.realtime_factor(), "simulated_s": plant.simulated},
        "plant_replaying_the_trot": {"realtime_factor": replay_rtf, "max_state_difference": replay_difference},
        "leg_controller": _stats_ms(result.leg_controller_update_times),
        "regressor_periodic_10s_window": _stats_ms(result.regressor_update_times),
    }
    closed = figures["closed_loop"]
    closed["ratio_to_plant_alone"] = ratios[0]
    closed["ratio_to_plant_replaying_the_trot"] = closed["realtime_factor"] / replay_rtf
    closed["ratio_runs"] = ratios
    closed["ratio_median"] = float(np.median(ratios))
    figures["mpc"] = {f"h{horizon}": _mpc_figures(result, horizon, progress) for horizon in (16, 10)}
    for workers in table1_workers:
        progress(f"table1 with {workers} worker(s) ...")
        start = time.perf_counter()
        run_table1(workers=workers, progress=lambda line: None)
        figures[f"table1_wall_s_{workers}_workers"] = time.perf_counter() - start
    if output is not None:
        Path(output).write_text(json.dumps(figures, indent=2))
    return figures


def _mpc_figures(result: RunResult, horizon: int, progress) -> dict:
    """The MPC paths replayed over the recorded run's ticks at `horizon`: their timings and agreement."""
    progress(f"MPC replay, horizon {horizon} ...")
    scenario = result.scenario
    _, handles = build_quadruped_diagram(scenario)
    body = whole_body_parameters(handles.plant, handles.model_instance)
    anchors = nominal_foot_positions_in_trunk(handles.plant, handles.model_instance)

    def mpc_of(c: MpcConfig) -> ConvexMpc:
        return ConvexMpc(c, body, anchors, handles.gait.stance_duration(), scenario.leg_control)

    config = MpcConfig(**{**scenario.mpc.__dict__, "horizon": horizon})
    inputs = recorded_mpc_inputs(result, horizon)
    osqp_config = MpcConfig(**{**config.__dict__, "solver": "osqp"})
    with threadpool_limits(limits=1, user_api="blas"):
        timed = time_paths({"project": project_mpc_path(mpc_of(config)),
                            "osqp": project_mpc_path(mpc_of(osqp_config)),
                            "program": mathematical_program_path(mpc_of(config), config)}, inputs)
    (project_times, project_forces), (osqp_times, _), (program_times, program_forces) = (
        timed["project"], timed["osqp"], timed["program"])
    difference = np.abs(project_forces - program_forces)
    return {
        "project_daqp": _stats_ms(project_times), "project_osqp_workspace": _stats_ms(osqp_times),
        "mathematical_program_osqp": _stats_ms(program_times),
        "speedup_median": float(np.median(program_times) / np.median(project_times)),
        "max_force_difference_N": float(np.max(difference)),
        "max_relative_difference": float(np.max(difference) / max(np.max(np.abs(program_forces)), 1e-9)),
    }


def format_benchmark(figures: dict) -> str:
    lines = ["| what | median | p99 | note |", "| --- | --- | --- | --- |"]
    for horizon, mpc in figures["mpc"].items():
        for name, label in (("project_daqp", "MPC tick, project (DAQP)"),
                            ("project_osqp_workspace", "MPC tick, project with OSQP workspace"),
                            ("mathematical_program_osqp", "MPC tick, MathematicalProgram + OsqpSolver")):
            s = mpc[name]
            note = ""
            if name == "project_daqp":
                note = (f"{mpc['speedup_median']:.1f}× faster than MathematicalProgram; forces differ by "
                        f"≤ {mpc['max_force_difference_N']:.1e} N (relative {mpc['max_relative_difference']:.1e})")
            lines.append(f"| {label}, horizon {horizon[1:]} | {s['median_ms']:.3f} ms | {s['p99_ms']:.3f} ms | {note} |")
    reg, leg = figures["regressor_periodic_10s_window"], figures["leg_controller"]
    lines.append(f"| regressor update (periodic, 10 s window) | {reg['median_ms']:.3f} ms | {reg['p99_ms']:.3f} ms | |")
    lines.append(f"| leg controller tick (500 Hz) | {leg['median_ms']:.3f} ms | {leg['p99_ms']:.3f} ms | |")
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
    replay = figures["plant_replaying_the_trot"]
    lines.append(f"| real-time factor, plant replaying the closed loop's torques | {replay['realtime_factor']:.2f} | | "
                 f"the closed loop is {closed['ratio_to_plant_replaying_the_trot']:.2f} × this; states differ by "
                 f"{replay['max_state_difference']:.0e} |")
    for key, value in figures.items():
        if key.startswith("table1_wall_s_"):
            lines.append(f"| `drake-a1 table1`, {key.split('_')[3]} worker(s) | {value:.0f} s | | {len(PAPER_TABLE1) * len(TABLE1_CONTROLLERS)} runs of 30 s |")
    return "\n".join(lines)
