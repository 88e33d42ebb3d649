"""The trotting robot's closed loop: the station, the controller blocks, loggers and a visualizer.

`build_quadruped_diagram(scenario)` builds the package's controller; each controller block is made by a
factory given as a keyword argument, so one block of your own replaces one of ours:

    def my_mpc(scenario, station):
        return MyMpc(station.body.mass)   # any System with input/output ports named after SIGNALS

    diagram, handles = build_quadruped_diagram(scenario, mpc=my_mpc)

A factory takes the Scenario and the `QuadrupedStation` (plant, whole-robot parameters, gait, ...)
and returns a System; its ports are connected by name (`drake_a1.diagrams.station.SIGNALS`). The MPC must
output ``forces``, the leg controller ``actuation``; the regressor (in every run) offers the
residual ``sample`` of each MPC interval, which the estimator reads; an estimator's ``disturbance``
output feeds the MPC's ``disturbance`` input (except with ``controller: oracle``, which feeds it the
source's ``wrench_horizon``). An estimator factory may return None (the default one does for
``baseline`` and ``oracle``): the MPC then gets no disturbance.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Callable

import numpy as np
from pydrake.geometry import Meshcat, MeshcatVisualizer, MeshcatVisualizerParams, Role, SceneGraph
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import Context, Diagram, DiagramBuilder, System
from pydrake.systems.primitives import LogVectorOutput, VectorLogSink

from drake_a1.config import MpcConfig, Scenario
from drake_a1.estimator_config import (AdaptiveEstimator, ObserverEstimator, PeriodicEstimator, StaticEstimator,
                                       estimator_config)
from drake_a1.leg_dynamics import LegDynamics
from drake_a1.model import nominal_positions
from drake_a1.systems.adaptive_fit import AdaptiveFit
from drake_a1.systems.convex_mpc import ConvexMpc
from drake_a1.systems.disturbance_estimators import LowPassObserver, PeriodicFit, WindowMean
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor
from drake_a1.systems.force_arrow import ForceArrow
from drake_a1.systems.leg_controller import LegController
from drake_a1.validation import validate_scenario
from drake_a1.diagrams.station import (DisturbanceSourceFactory, QuadrupedStation, add_block, add_quadruped_station,
                              connect_inputs, connect_plant_inputs, input_names, output_names, periodic_force_source)

BlockFactory = Callable[[Scenario, QuadrupedStation], System]


def mpc_config(scenario: Scenario) -> MpcConfig:
    """`scenario.mpc`, with the largest force-rate weight the run's gaits ask for where it leaves the
    weight to the preset and the preset's is smaller (`GaitDefinition.force_rate_weight`)."""
    wanted = [gait.definition().force_rate_weight for gait in scenario.gaits()]
    wanted = [weight for weight in wanted if weight is not None]
    mpc = scenario.mpc
    if mpc.force_rate_weight is not None or not wanted or max(wanted) <= mpc.resolved_force_rate_weight():
        return mpc
    return dataclasses.replace(mpc, force_rate_weight=max(wanted))


def convex_mpc(scenario: Scenario, station: QuadrupedStation) -> ConvexMpc:
    """The default MPC: the paper's convex single-rigid-body MPC, with the gaits' force-rate weight
    (`mpc_config`)."""
    return ConvexMpc(mpc_config(scenario), station.body, station.foot_anchors_B, station.gait.stance_duration(),
                     scenario.leg_control, scenario.random_seed, foot_radius=station.geometry.foot_radius)


def leg_controller(scenario: Scenario, station: QuadrupedStation) -> LegController:
    """The default leg controller: stance torques from the forces, Bézier swings to Raibert footholds
    (and the torques' integral where the regressor reads the legs' forces)."""
    return LegController(scenario.leg_control, station.plant, station.model_instance, station.foot_anchors_B,
                         station.gait.swing_duration(), station.gait.stance_duration(),
                         integrate_torques=scenario.residual.ground_forces == "legs")


def disturbance_regressor(scenario: Scenario, station: QuadrupedStation) -> DisturbanceRegressor:
    """The default regressor: the residual of the MPC's model (paper eq. 10), its ``sample`` read by
    the estimator and its ``residual`` logged."""
    legs = (LegDynamics(station.plant, station.model_instance) if scenario.residual.ground_forces == "legs"
            else None)
    return DisturbanceRegressor(scenario.residual, station.body, scenario.mpc.period, legs)


def _window_mean(config: StaticEstimator, scenario: Scenario, station: QuadrupedStation) -> WindowMean:
    return WindowMean(config, scenario.mpc.period, scenario.mpc.horizon)


def _periodic_fit(config: PeriodicEstimator, scenario: Scenario, station: QuadrupedStation) -> PeriodicFit:
    return PeriodicFit(config, scenario.mpc.period, scenario.mpc.horizon)


def _low_pass_observer(config: ObserverEstimator, scenario: Scenario, station: QuadrupedStation) -> LowPassObserver:
    return LowPassObserver(config, scenario.mpc.period, scenario.mpc.horizon)


def _adaptive_fit(config: AdaptiveEstimator, scenario: Scenario, station: QuadrupedStation) -> AdaptiveFit:
    # Told the stride when one gait that steps runs throughout (`AdaptiveEstimator.stride_profile`
    # and `stride_notch`); a run that switches gaits has no one stride.
    gaits = scenario.gaits()
    stride = None if len(gaits) > 1 or gaits[0].kind == "stand" else gaits[0].definition().period
    return AdaptiveFit(config, scenario.mpc.period, scenario.mpc.horizon, stride_period=stride)


# The estimator block of each estimator config: a factory (config, scenario, station) -> System.
ESTIMATOR_BLOCKS = {StaticEstimator: _window_mean, PeriodicEstimator: _periodic_fit,
                    ObserverEstimator: _low_pass_observer, AdaptiveEstimator: _adaptive_fit}


def disturbance_estimator(scenario: Scenario, station: QuadrupedStation) -> System | None:
    """The default estimator: the block of the estimator config in force (`estimator_config`: the
    scenario's own, or its controller's defaults); None for ``baseline`` and ``oracle``."""
    config = estimator_config(scenario)
    return None if config is None else ESTIMATOR_BLOCKS[type(config)](config, scenario, station)


@dataclass(frozen=True)
class QuadrupedHandles:
    """The parts of a built diagram that a user reads or replaces."""

    station: QuadrupedStation
    mpc: System
    leg_controller: System
    regressor: System | None
    estimator: System | None
    # Loggers of the signals the blocks expose, by signal name (absent where no block offers it);
    # see LOGGED_SIGNALS. Each samples before the updates due at its times.
    loggers: dict[str, VectorLogSink]
    visualizer: MeshcatVisualizer | None = None

    # The station's parts, for short paths.
    @property
    def plant(self) -> MultibodyPlant:
        return self.station.plant

    @property
    def scene_graph(self) -> SceneGraph:
        return self.station.scene_graph

    @property
    def model_instance(self) -> ModelInstanceIndex:
        return self.station.model_instance

    @property
    def gait(self):
        return self.station.gait

    @property
    def command(self):
        return self.station.command

    @property
    def body_state(self):
        return self.station.body_state

    @property
    def disturbance_source(self) -> System:
        return self.station.disturbance_source

    @property
    def sensor_noise(self):
        return self.station.sensor_noise

    @property
    def state_logger(self) -> VectorLogSink:
        return self.loggers["state"]


# What is logged, if a block offers it, and how often: "plant" at every plant step (the torques: a
# leg-control tick lands a rounding error before or after the plant step it shares, so only a
# sample at every step tells which torque each step applied, and replays the run exactly), "legs"
# at the leg-control rate (the state and what is read against it), "mpc" at the MPC rate (the
# regressor's and the estimator's outputs, which change at their ticks). The command is not logged
# (the station's `VelocityCommand.value_at` is the same signal), nor the wrench of a source that
# offers it as a function of time (`wrench_at`): each logger is one more system the Simulator
# visits at every step.
# Under a state estimator, "state" logs the plant's own (``true_state``) and "estimated_state" the
# estimate the controllers read.
LOGGED_SIGNALS = {"state": "legs", "estimated_state": "legs", "forces": "legs", "wrench": "legs", "actuation": "plant",
                  "parameters": "mpc", "second_term": "mpc", "residual": "mpc"}


def build_quadruped_diagram(scenario: Scenario, meshcat: Meshcat | None = None, *,
                            mpc: BlockFactory = convex_mpc, leg_controller: BlockFactory = leg_controller,
                            regressor: Callable[[Scenario, QuadrupedStation], System | None] = disturbance_regressor,
                            estimator: Callable[[Scenario, QuadrupedStation], System | None] = disturbance_estimator,
                            disturbance_source: DisturbanceSourceFactory = periodic_force_source,
                            prebuild: Callable[[DiagramBuilder, QuadrupedHandles], None] | None = None,
                            ) -> tuple[Diagram, QuadrupedHandles]:
    """Builds the closed-loop diagram of `scenario`; with `meshcat`, adds a visualizer.

    Args:
        mpc, leg_controller, regressor, estimator: factories ``(scenario, station) -> System`` of
            the controller blocks (see the module); the package's blocks by default. A regressor or
            estimator factory may return None (no such block).
        disturbance_source: factory ``(scenario, plant, model_instance) -> System`` of the source, or of a
            function that adds it (`drake_a1.diagrams.station.DisturbanceSourceFactory`).
        prebuild: called with the builder and the handles just before ``Build()`` (to add and
            connect systems of your own; ``handles.station.signals`` has every output by name).
    Returns the Diagram and the handles of its parts. Raises ValueError for an invalid scenario or
    a block whose ports do not fit.
    """
    validate_scenario(scenario)
    factories = {"mpc": mpc, "leg_controller": leg_controller, "regressor": regressor, "estimator": estimator,
                 "disturbance_source": disturbance_source}
    for name, factory in factories.items():
        if not callable(factory):
            raise ValueError(f"{name} = {factory!r}: must be a factory (scenario, station) -> System")
    if prebuild is not None and not callable(prebuild):
        raise ValueError(f"prebuild = {prebuild!r}: must be a function (builder, handles) -> None")
    builder = DiagramBuilder()
    station = add_quadruped_station(builder, scenario, disturbance_source)
    blocks = add_controllers(builder, scenario, station, mpc, leg_controller, estimator, regressor)
    logged = {name: port for name, port in station.signals.items()
              if not (name == "wrench" and hasattr(station.disturbance_source, "wrench_at"))}
    if "true_state" in logged:  # the metrics measure the true robot; the estimate is logged beside it
        logged["estimated_state"], logged["state"] = logged["state"], logged["true_state"]
    handles = QuadrupedHandles(station=station, **blocks, loggers=add_loggers(builder, scenario, logged),
                               visualizer=add_visualizer(builder, station, meshcat))
    if prebuild is not None:
        prebuild(builder, handles)
    diagram = builder.Build()
    diagram.set_name(f"{scenario.robot}_convex_mpc")
    return diagram, handles


def add_controllers(builder: DiagramBuilder, scenario: Scenario, station: QuadrupedStation, mpc: BlockFactory,
                    leg_controller: BlockFactory, estimator, regressor=disturbance_regressor
                    ) -> dict[str, System | None]:
    """Adds the MPC, the leg controller, the regressor and the estimator, then connects them all by
    name (each reads the others' outputs: the MPC the estimate, the regressor the MPC's forces, the
    estimator the regressor's samples)."""
    signals = station.signals
    blocks = {}
    for name, factory in (("mpc", mpc), ("leg_controller", leg_controller), ("regressor", regressor),
                          ("estimator", estimator)):
        made = factory(scenario, station)
        if made is None and name in ("regressor", "estimator"):  # no such block
            blocks[name] = None
            continue
        if not isinstance(made, System):
            raise ValueError(f"the {name} factory returned {made!r}, not a pydrake System"
                             + (" (only a regressor or estimator factory may return None)" if made is None else ""))
        blocks[name] = add_block(builder, name, made, signals, connect=False)
    for name, output in (("mpc", "forces"), ("leg_controller", "actuation")):
        if output not in output_names(blocks[name]):
            raise ValueError(f"the {name} block has no output port named {output!r} (its outputs: "
                             f"{', '.join(output_names(blocks[name])) or 'none'})")
    if scenario.controller == "oracle":
        if "wrench_horizon" not in signals:
            raise ValueError("controller = 'oracle' needs a disturbance source with a 'wrench_horizon' output")
        signals["disturbance"] = signals["wrench_horizon"]
    regressor = blocks.get("regressor")
    if regressor is not None and "actuation_impulse" in input_names(regressor) and "actuation_impulse" not in signals:
        raise ValueError("residual.ground_forces = 'legs' (the default) needs the torques' integral: the leg "
                         "controller block has no output port named 'actuation_impulse' (give it one, or read the "
                         "MPC's forces with residual.ground_forces = 'commanded')")
    for block in blocks.values():
        if block is not None:
            connect_inputs(builder, block, signals)
    connect_plant_inputs(builder, station.plant, station.model_instance, signals)
    return blocks


def add_loggers(builder: DiagramBuilder, scenario: Scenario, signals: dict) -> dict[str, VectorLogSink]:
    """A logger for each of LOGGED_SIGNALS that the diagram has, named ``<signal>_logger``."""
    loggers = {}
    periods = {"plant": scenario.plant_config.time_step, "legs": scenario.leg_control.period,
               "mpc": scenario.mpc.period}
    for name, rate in LOGGED_SIGNALS.items():
        if name in signals:
            period = periods[rate]
            logger = LogVectorOutput(signals[name], builder, publish_period=period)
            logger.set_name(f"{name}_logger")
            loggers[name] = logger
    return loggers


def add_visualizer(builder: DiagramBuilder, station: QuadrupedStation,
                   meshcat: Meshcat | None) -> MeshcatVisualizer | None:
    """A Meshcat visualizer of the robot and, when the source offers a ``wrench``, the force as an arrow."""
    if meshcat is None:
        return None
    visualizer = MeshcatVisualizer.AddToBuilder(
        builder, station.scene_graph, meshcat, MeshcatVisualizerParams(role=Role.kIllustration, publish_period=1 / 60))
    source = station.disturbance_source
    if "wrench" in station.signals and getattr(source, "has_terms", lambda: True)():
        add_block(builder, "force_arrow", ForceArrow(meshcat), station.signals)
    return visualizer


def set_standing_state(diagram: Diagram, handles: QuadrupedHandles, context: Context) -> None:
    """Puts the robot in its nominal standing pose, feet on the ground, at rest."""
    plant_context = handles.plant.GetMyMutableContextFromRoot(context)
    handles.plant.SetPositions(plant_context, handles.model_instance,
                               nominal_positions(handles.plant, handles.model_instance))
    handles.plant.SetVelocities(plant_context, handles.model_instance,
                                np.zeros(handles.plant.num_velocities(handles.model_instance)))
