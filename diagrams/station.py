"""The quadruped station: the scenario's robot on the ground and the blocks every controller reads, wired by name.

`add_quadruped_station` adds the plant and scene graph (the robot on the scenario's ground), the
body-state extraction (and the sensor-noise fault when it is on), the gait, the ground-plane
estimate from the footholds, the velocity command and the disturbance source to a `DiagramBuilder`, and returns their handles with `signals`: every output
they offer, by port name. A controller block is then connected by the names of its input ports
(`connect_inputs`): a block of your own needs no wiring code, only ports named after the signals
it reads (`SIGNALS` lists them all).

The disturbance source comes from a `DisturbanceSourceFactory` ``(scenario, plant, model_instance)``.
It returns either a System, which the station adds like any block (its outputs become signals by
name), or a `SourceAdder`: a function ``(builder, name)`` that adds the source itself, with any
systems it needs beside it, and returns the source and its output ports by signal name. The
default factory returns `PeriodicForceSource.AddToBuilder` bound to the scenario's terms, so that
the plant's input comes from the compiled systems that it adds.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Callable

import numpy as np
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.geometry import SceneGraph
from pydrake.systems.framework import DiagramBuilder, OutputPort, PortDataType, System

from drake_a1.config import Scenario
from drake_a1.model import (TRUNK_BODY, ModelGeometry, RigidBodyParameters, add_payload, add_robot,
                            model_geometry, nominal_foot_positions_in_trunk, whole_body_parameters)
from drake_a1.systems.body_state import BodyState
from drake_a1.terrain import add_terrain
from drake_a1.systems.gait_scheduler import GaitScheduler
from drake_a1.systems.ground_plane import GroundPlaneEstimator
from drake_a1.systems.periodic_force_source import PeriodicForceSource
from drake_a1.systems.sensor_noise import SensorNoise
from drake_a1.systems.velocity_command import VelocityCommand

# Every signal a block's input port can be connected to by its name, and where it comes from.
SIGNALS = {
    "state": "the robot's plant state [q, v] (MultibodyPlant; StateEstimator's estimate under kalman)",
    "body_state": "[rpy, p_WCom, w_WB, v_WCom] as the controllers measure it (BodyState, through SensorNoise; "
                  "StateEstimator under kalman)",
    "true_body_state": "the same without sensor noise (BodyState)",
    "true_state": "the plant's state when a state estimator takes over ``state`` (MultibodyPlant; logged)",
    "imu_acceleration": "the IMU's proper acceleration in the trunk frame, with its errors (ImuNoise)",
    "imu_angular_velocity": "the IMU's angular velocity in the trunk frame, with its errors (ImuNoise)",
    "joint_positions": "the joint angles as the encoders count them (JointEncoders)",
    "joint_velocities": "the joint rates from the encoders (JointEncoders)",
    "trunk_state": "[rpy, p_WBo, w_WB, v_WBo] of the trunk origin (BodyState)",
    "foot_positions": "foot centres in W, FR FL RR RL (BodyState)",
    "contact": "stance flags now (GaitScheduler)",
    "ground_plane": "[z0, dz/dx, dz/dy] of the ground plane fitted to the footholds (GroundPlaneEstimator)",
    "ground_roughness": "how far the footholds stray from that plane, m (GroundPlaneEstimator)",
    "contact_horizon": "stance flags of the N MPC steps from now (GaitScheduler)",
    "swing_phase": "elapsed fraction of each swing (GaitScheduler)",
    "swing_windows": "when each current swing began and ends (GaitScheduler)",
    "step_durations": "each leg's current or next swing and the stance after it (GaitScheduler)",
    "command": "[vx, vy, yaw_rate] in the heading frame (VelocityCommand)",
    "wrench": "the applied disturbance [f, tau] in W now (the disturbance source)",
    "wrench_horizon": "the applied disturbance over the N MPC steps (the disturbance source; the oracle)",
    "forces": "the ground-reaction forces the MPC commands now (the MPC)",
    "sample": "the residual wrench w* of the MPC interval that ends now, NaN if none (the regressor)",
    "residual": "the latest finite residual sample w* (the regressor)",
    "disturbance": "the wrench expected over the N MPC steps (the estimator; the source's wrench_horizon "
                   "for the oracle)",
    "actuation": "joint torques, into the plant (the leg controller)",
    "actuation_impulse": "running integral of the joint torques as applied (the leg controller)",
    "applied_generalized_force": "the disturbance as generalized forces, into the plant (the source)",
    "applied_spatial_force": "the disturbance as spatial forces, into the plant (the source)",
}
# Signals that go into the plant's input of the same meaning.
PLANT_INPUTS = ("actuation", "applied_generalized_force", "applied_spatial_force")

# The name of the disturbance source in the diagram.
DISTURBANCE_SOURCE = "disturbance_source"
# Adds a disturbance source to the builder under the name given; returns it and its output ports by name.
SourceAdder = Callable[[DiagramBuilder, str], tuple[System, dict[str, OutputPort]]]
DisturbanceSourceFactory = Callable[[Scenario, MultibodyPlant, ModelInstanceIndex], System | SourceAdder]


def periodic_force_source(scenario: Scenario, plant: MultibodyPlant, model_instance: ModelInstanceIndex
                          ) -> SourceAdder:
    """The default disturbance source: the scenario's terms on the trunk, added by
    `PeriodicForceSource.AddToBuilder` (the source and the compiled path of the plant's input)."""
    trunk = plant.GetBodyByName(TRUNK_BODY, model_instance)
    return lambda builder, name: PeriodicForceSource.AddToBuilder(
        builder, scenario.disturbance, plant, trunk.index(), scenario.mpc.horizon, scenario.mpc.period, name=name)


@dataclass(frozen=True)
class QuadrupedStation:
    """The station's parts, the whole-robot parameters the controllers need, and its signals."""

    plant: MultibodyPlant
    scene_graph: SceneGraph
    model_instance: ModelInstanceIndex
    body: RigidBodyParameters  # whole-robot mass and inertia (for a model-based controller)
    foot_anchors_B: np.ndarray  # (4, 3) nominal foot positions in the trunk frame, m
    geometry: ModelGeometry  # the robot's foot radius and trunk box
    body_state: BodyState
    gait: GaitScheduler
    ground: GroundPlaneEstimator  # the blind ground-plane estimate from the footholds
    command: VelocityCommand
    disturbance_source: System
    sensor_noise: SensorNoise | None  # between body_state and the controllers when the fault is on
    sensing: object | None = None  # the sensors and the estimator (`drake_a1.diagrams.sensing.Sensing`) under kalman
    # Output ports by name (see SIGNALS); controller blocks add theirs.
    signals: dict[str, OutputPort] = field(default_factory=dict)


def add_robot_plant(builder: DiagramBuilder, scenario: Scenario) -> tuple[MultibodyPlant, SceneGraph, ModelInstanceIndex]:
    """Adds the scenario's finalized plant (its robot on the scenario's ground, `drake_a1.terrain`,
    with its payload if any) and scene graph to `builder`."""
    plant, scene_graph = AddMultibodyPlant(scenario.plant_config, builder)
    model_instance = add_robot(plant, scenario.robot, scene_graph)
    if scenario.payload.mass > 0.0:
        add_payload(plant, model_instance, scenario.payload.mass, scenario.payload.position)
    add_terrain(plant, scene_graph, model_instance, scenario.terrain, scenario.ground_friction, scenario.random_seed)
    plant.Finalize()
    return plant, scene_graph, model_instance


def add_quadruped_station(builder: DiagramBuilder, scenario: Scenario,
                          disturbance_source: DisturbanceSourceFactory = periodic_force_source) -> QuadrupedStation:
    """Adds the station of `scenario` to `builder` (the scenario is assumed valid) and returns it.

    `disturbance_source(scenario, plant, model_instance)` makes the source of the external wrench:
    a System with outputs named after the signals it gives (``wrench``, ``wrench_horizon``, and
    ``applied_generalized_force`` or ``applied_spatial_force`` for the plant), or a `SourceAdder`
    that adds it and returns such ports (see the module).
    """
    plant, scene_graph, model_instance = add_robot_plant(builder, scenario)
    signals = {"state": plant.get_state_output_port(model_instance)}
    body_state = add_block(builder, "body_state", BodyState(plant, model_instance), signals)
    signals["true_body_state"] = signals["body_state"]
    sensor_noise = None
    if scenario.sensor_noise.enabled:  # the fault's system is only there when it is on
        sensor_noise = add_block(builder, "sensor_noise", SensorNoise(
            scenario.sensor_noise, scenario.mpc.period, scenario.random_seed), signals, replaces=("body_state",))
    gait = add_block(builder, "gait_scheduler", GaitScheduler(scenario.gait, scenario.mpc.period, scenario.mpc.horizon,
                                                               scenario.command.segments), signals)
    command = add_block(builder, "velocity_command", VelocityCommand(scenario.command), signals)
    sensing = None
    if scenario.state_estimator != "ground_truth":  # the sensors' systems are only there when they are read
        from drake_a1.diagrams.sensing import add_sensing
        sensing = add_sensing(builder, scenario, plant, model_instance, signals)
    # The ground plane from the footholds the controllers read (the estimate's under kalman).
    ground = add_block(builder, "ground_plane_estimator", GroundPlaneEstimator(
        scenario.ground_estimate, scenario.mpc.period, model_geometry(scenario.robot).foot_radius), signals)
    source = add_disturbance_source(builder, disturbance_source(scenario, plant, model_instance), signals)
    return QuadrupedStation(
        plant=plant, scene_graph=scene_graph, model_instance=model_instance,
        body=whole_body_parameters(plant, model_instance),
        foot_anchors_B=nominal_foot_positions_in_trunk(plant, model_instance),
        geometry=model_geometry(scenario.robot), body_state=body_state, gait=gait, ground=ground,
        command=command, disturbance_source=source, sensor_noise=sensor_noise, sensing=sensing, signals=signals)


def input_names(system: System) -> list[str]:
    return [system.get_input_port(i).get_name() for i in range(system.num_input_ports())]


def output_names(system: System) -> list[str]:
    return [system.get_output_port(i).get_name() for i in range(system.num_output_ports())]


def add_block(builder: DiagramBuilder, name: str, system: System, signals: dict[str, OutputPort],
              replaces: tuple[str, ...] = (), connect: bool = True) -> System:
    """Adds `system` under `name`, connects its inputs by name (unless `connect` is False) and adds
    its outputs to `signals`. An output may take over an existing signal only if listed in `replaces`."""
    builder.AddNamedSystem(name, system)
    if connect:
        connect_inputs(builder, system, signals)
    add_signals(name, {port_name: system.GetOutputPort(port_name) for port_name in output_names(system)}, signals,
                replaces)
    return system


def add_signals(name: str, ports: dict[str, OutputPort], signals: dict[str, OutputPort],
                replaces: tuple[str, ...] = ()) -> None:
    """Adds the output `ports` of block `name` to `signals` by name. A port may take over an
    existing signal only if listed in `replaces`."""
    for port_name, port in ports.items():
        if port_name in signals and port_name not in replaces:
            raise ValueError(f"{name}: output port {port_name!r} is already a signal of the diagram (from "
                             f"{signals[port_name].get_system().get_name()}); rename it")
        signals[port_name] = port


def add_disturbance_source(builder: DiagramBuilder, source: System | SourceAdder,
                           signals: dict[str, OutputPort]) -> System:
    """Adds what a `DisturbanceSourceFactory` made under the name DISTURBANCE_SOURCE and its output
    ports to `signals`: a System as any block (its inputs connected by name), a `SourceAdder` by
    calling it. Returns the source System."""
    if isinstance(source, System):
        return add_block(builder, DISTURBANCE_SOURCE, source, signals)
    if not callable(source):
        raise ValueError(f"the disturbance_source factory returned {source!r}, neither a pydrake System nor a "
                         "function that adds one")
    system, ports = source(builder, DISTURBANCE_SOURCE)
    add_signals(DISTURBANCE_SOURCE, ports, signals)
    return system


def connect_inputs(builder: DiagramBuilder, system: System, signals: dict[str, OutputPort]) -> None:
    """Connects each input port of `system` to the signal of the same name.

    A port named after a known signal that this diagram does not have (``disturbance`` without an
    estimator, say) stays unconnected; a name that is not a signal at all is a ValueError listing them.
    """
    for port_name in input_names(system):
        if port_name not in SIGNALS:
            raise ValueError(f"{system.get_name()}: input port {port_name!r} is not a signal of the diagram; "
                             f"the signals are: {', '.join(SIGNALS)}")
        if port_name not in signals:
            continue
        source, sink = signals[port_name], system.GetInputPort(port_name)
        vectors = (source.get_data_type() == PortDataType.kVectorValued
                   and sink.get_data_type() == PortDataType.kVectorValued)
        if vectors and source.size() != sink.size():
            raise ValueError(f"{system.get_name()}: input port {port_name!r} has size {sink.size()}, but the "
                             f"signal from {source.get_system().get_name()} has size {source.size()}")
        builder.Connect(source, sink)


def connect_plant_inputs(builder: DiagramBuilder, plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                         signals: dict[str, OutputPort]) -> None:
    """Connects those of `signals` meant for the plant (PLANT_INPUTS: the torques, the disturbance)
    to its inputs."""
    inputs = {"actuation": plant.get_actuation_input_port(model_instance),
              "applied_generalized_force": plant.get_applied_generalized_force_input_port(),
              "applied_spatial_force": plant.get_applied_spatial_force_input_port()}
    for name in PLANT_INPUTS:
        if name in signals:
            builder.Connect(signals[name], inputs[name])
