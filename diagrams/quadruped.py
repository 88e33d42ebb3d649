"""The trotting A1: plant, gait, command, state extraction, convex MPC and leg controller."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context, Diagram, DiagramBuilder
from pydrake.systems.primitives import LogVectorOutput, MatrixGain, Sine, VectorLogSink

from drake_a1.config import Scenario
from drake_a1.validation import validate_scenario
from drake_a1.model import (TRUNK_BODY, add_a1, add_ground, nominal_foot_positions_in_trunk, nominal_positions,
                            whole_body_parameters)
from drake_a1.systems.body_state import BodyState
from drake_a1.systems.convex_mpc import ConvexMpc
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor
from drake_a1.systems.force_arrow import ForceArrow
from drake_a1.systems.gait_scheduler import GaitScheduler
from drake_a1.systems.leg_controller import LegController
from drake_a1.systems.periodic_force_source import PeriodicForceSource
from drake_a1.systems.sensor_noise import SensorNoise
from drake_a1.systems.velocity_command import VelocityCommand


@dataclass(frozen=True)
class QuadrupedHandles:
    """The parts of a built diagram that a user reads or replaces."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex
    gait: GaitScheduler
    command: VelocityCommand
    body_state: BodyState
    mpc: ConvexMpc
    leg_controller: LegController
    force_source: PeriodicForceSource
    regressor: DisturbanceRegressor  # in mode "none" (estimating, not compensating) unless static/periodic
    # Loggers read only ports computed in C++ (state ports), so logging adds no Python calls; the
    # command, gait flags, applied wrench and trunk/CoM states are functions of these and of time
    # (see diagrams.simulation.run_scenario).
    # A logger samples at its times before the updates due then. Each state port below is logged at
    # the rate it changes; `diagrams.simulation.run_scenario` spreads the forces over the state's
    # samples and the torques over the plant's steps (each sample then holds the torque the plant
    # applied at that step, so that replaying them open loop reproduces the run).
    state_logger: VectorLogSink  # the A1's plant state [q, v], at the leg-control rate
    forces_logger: VectorLogSink  # ConvexMpc.forces, at the MPC rate (its ticks)
    actuation_logger: VectorLogSink  # LegController.actuation (joint torques), at the leg-control rate
    parameters_logger: VectorLogSink  # DisturbanceRegressor.parameters, at the MPC rate
    residual_logger: VectorLogSink  # DisturbanceRegressor.residual (raw w*), at the MPC rate
    visualizer: MeshcatVisualizer | None
    # Between body_state and the MPC and regressor when `Scenario.sensor_noise` is on; else None.
    sensor_noise: SensorNoise | None = None


def add_a1_plant(builder: DiagramBuilder, scenario: Scenario) -> tuple[MultibodyPlant, SceneGraph, ModelInstanceIndex]:
    """Adds the scenario's finalized plant (the A1 on flat ground) and scene graph to `builder`."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    model_instance = add_a1(plant, scene_graph)
    add_ground(plant, scenario.ground_friction)
    plant.Finalize()
    return plant, scene_graph, model_instance


def connect_disturbance(builder: DiagramBuilder, plant: MultibodyPlant, force_source: PeriodicForceSource) -> None:
    """Applies the force source's disturbance to the plant.

    The plant reads its external forces at every 1 ms step, and an output port computed in Python
    costs it about as much as the rest of a step's overhead (measured: ~60 µs a step for the list of
    spatial forces). When the forces act at the trunk origin — the paper's protocol — they are
    therefore applied through a compiled copy of the source: `Sine` + `MatrixGain` into the
    plant's generalized-force input, where the free trunk's six velocities are [w_WB, v_WBo] in W,
    so the wrench [f, tau] at the trunk origin enters as [tau, f] (`PeriodicForceSource.sinusoids`;
    a test holds it equal to the source's `wrench`).
    Elsewhere on the trunk the moment depends on the attitude, and the source's own
    `spatial_forces` port is connected instead.
    """
    if not force_source.has_terms():
        return
    if np.any(force_source.application_point() != 0.0):
        builder.Connect(force_source.get_spatial_forces_output_port(), plant.get_applied_spatial_force_input_port())
        return
    offsets, amplitudes, omegas, phases, directions = force_source.sinusoids()
    n = len(offsets)
    start = plant.get_body(force_source.body_index()).floating_velocities_start_in_v()
    to_generalized = np.zeros((plant.num_velocities(), n))
    to_generalized[start:start + 3] = directions[3:]  # torques on w_WB
    to_generalized[start + 3:start + 6] = directions[:3]  # forces on v_WBo
    # Each term's offset is one more sine, of frequency 0 and phase pi/2 (sin(pi/2) is exactly 1):
    # two systems instead of four, each costing the simulator a little at every step.
    sines = builder.AddNamedSystem("disturbance_sinusoids", Sine(
        np.concatenate([amplitudes, offsets]), np.concatenate([omegas, np.zeros(n)]),
        np.concatenate([phases, np.full(n, math.pi / 2)])))
    gain = builder.AddNamedSystem("disturbance_generalized_force", MatrixGain(np.hstack([to_generalized,
                                                                                         to_generalized])))
    builder.Connect(sines.get_output_port(0), gain.get_input_port())
    builder.Connect(gain.get_output_port(), plant.get_applied_generalized_force_input_port())


def build_quadruped_diagram(scenario: Scenario, meshcat: Meshcat | None = None) -> tuple[Diagram, QuadrupedHandles]:
    """Builds the closed-loop diagram of `scenario`; with `meshcat`, adds a visualizer.

    Returns the Diagram and the handles of its parts. Raises ValueError for an invalid scenario.
    """
    validate_scenario(scenario)
    builder = DiagramBuilder()
    plant, scene_graph, model_instance = add_a1_plant(builder, scenario)

    body = whole_body_parameters(plant, model_instance)
    anchors = nominal_foot_positions_in_trunk(plant, model_instance)
    gait = builder.AddNamedSystem("gait_scheduler", GaitScheduler(scenario.gait, scenario.mpc.period,
                                                                   scenario.mpc.horizon))
    command = builder.AddNamedSystem("velocity_command", VelocityCommand(scenario.command))
    body_state = builder.AddNamedSystem("body_state", BodyState(plant, model_instance))
    mpc = builder.AddNamedSystem("convex_mpc", ConvexMpc(scenario.mpc, body, anchors, gait.stance_duration(),
                                                         scenario.leg_control, scenario.random_seed))
    leg_controller = builder.AddNamedSystem("leg_controller", LegController(
        scenario.leg_control, plant, model_instance, anchors, gait.swing_duration(), gait.stance_duration()))

    state = plant.get_state_output_port(model_instance)
    builder.Connect(state, body_state.get_state_input_port())
    # What the controllers measure: the body state, through the sensor-noise fault when it is on
    # (when it is off the system is not added at all).
    measured_body_state = body_state.get_body_state_output_port()
    sensor_noise = None
    if scenario.sensor_noise.enabled:
        sensor_noise = builder.AddNamedSystem("sensor_noise", SensorNoise(
            scenario.sensor_noise, scenario.mpc.period, scenario.random_seed))
        builder.Connect(measured_body_state, sensor_noise.get_body_state_input_port())
        measured_body_state = sensor_noise.get_body_state_output_port()
    builder.Connect(measured_body_state, mpc.get_body_state_input_port())
    builder.Connect(body_state.get_foot_positions_output_port(), mpc.get_foot_positions_input_port())
    builder.Connect(gait.get_contact_horizon_output_port(), mpc.get_contact_horizon_input_port())
    builder.Connect(command.get_command_output_port(), mpc.get_command_input_port())
    builder.Connect(state, leg_controller.get_state_input_port())
    builder.Connect(gait.get_swing_windows_output_port(), leg_controller.get_swing_windows_input_port())
    builder.Connect(mpc.get_forces_output_port(), leg_controller.get_forces_input_port())
    builder.Connect(command.get_command_output_port(), leg_controller.get_command_input_port())
    builder.Connect(leg_controller.get_actuation_output_port(), plant.get_actuation_input_port(model_instance))

    trunk = plant.GetBodyByName(TRUNK_BODY, model_instance)
    force_source = builder.AddNamedSystem("periodic_force_source", PeriodicForceSource(
        scenario.disturbance, trunk.index(), scenario.mpc.horizon, scenario.mpc.period))
    connect_disturbance(builder, plant, force_source)

    mode = scenario.controller if scenario.controller in ("static", "periodic") else "none"
    regressor = builder.AddNamedSystem("disturbance_regressor", DisturbanceRegressor(
        scenario.regressor, mode, body, scenario.mpc.period, scenario.mpc.horizon))
    builder.Connect(measured_body_state, regressor.get_body_state_input_port())
    builder.Connect(body_state.get_foot_positions_output_port(), regressor.get_foot_positions_input_port())
    builder.Connect(mpc.get_forces_output_port(), regressor.get_forces_input_port())
    if mode != "none":
        builder.Connect(regressor.get_disturbance_output_port(), mpc.get_disturbance_input_port())
    elif scenario.controller == "oracle":
        builder.Connect(force_source.get_wrench_horizon_output_port(), mpc.get_disturbance_input_port())

    period = scenario.leg_control.period
    # Every logger publishes at the times of its rate, a simulator event each: each state is logged
    # at the rate it changes (the torques once between leg ticks, not at every plant step; the
    # closed loop's speed did not measurably change, 0 ± 3 %, but ~1,000 events a second go).
    loggers = {
        "state_logger": state,
        "actuation_logger": leg_controller.get_actuation_output_port(),
    }
    slow_loggers = {
        "forces_logger": mpc.get_forces_output_port(),
        "parameters_logger": regressor.get_parameters_output_port(),
        "residual_logger": regressor.get_residual_output_port(),
    }
    logger_systems = {}
    for loggers_at, publish_period in ((loggers, period), (slow_loggers, scenario.mpc.period)):
        for name, port in loggers_at.items():
            logger = LogVectorOutput(port, builder, publish_period=publish_period)
            logger.set_name(name)
            logger_systems[name] = logger

    visualizer = None
    if meshcat is not None:
        visualizer = MeshcatVisualizer.AddToBuilder(
            builder, scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1 / 60))
        if scenario.disturbance.terms:
            arrow = builder.AddNamedSystem("force_arrow", ForceArrow(meshcat))
            builder.Connect(body_state.get_trunk_state_output_port(), arrow.get_trunk_state_input_port())
            builder.Connect(force_source.get_wrench_output_port(), arrow.get_wrench_input_port())

    diagram = builder.Build()
    diagram.set_name("a1_convex_mpc")
    handles = QuadrupedHandles(plant=plant, scene_graph=scene_graph, model_instance=model_instance, gait=gait,
                               command=command, body_state=body_state, mpc=mpc, leg_controller=leg_controller,
                               force_source=force_source, regressor=regressor,
                               visualizer=visualizer, sensor_noise=sensor_noise, **logger_systems)
    return diagram, handles


def set_standing_state(diagram: Diagram, handles: QuadrupedHandles, context: Context) -> None:
    """Puts the robot in its nominal standing pose, feet on the ground, at rest."""
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    handles.plant.SetPositions(plant_context, handles.model_instance,
                               nominal_positions(handles.plant, handles.model_instance))
    handles.plant.SetVelocities(plant_context, handles.model_instance,
                                np.zeros(handles.plant.num_velocities(handles.model_instance)))
