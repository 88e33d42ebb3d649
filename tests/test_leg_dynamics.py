"""The ground forces from the legs' dynamics (`drake_a1.leg_dynamics`), and the regressor that reads them."""

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import ContactResults
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import LogVectorOutput

from drake_a1.config import CommandSegment, ForceTerm, GaitConfig, Scenario, robot_scenario
from drake_a1.diagrams.cases import GAIT_CASES, gait_scenario, protocol_case
from drake_a1.diagrams.simulation import run_scenario
from drake_a1.diagrams.quadruped import build_quadruped_diagram, set_standing_state
from drake_a1.estimator_config import ResidualConfig
from drake_a1.leg_dynamics import LegDynamics
from drake_a1.model import LEGS
from drake_a1.systems.disturbance_regressor import DisturbanceRegressor


def _foot_forces(plant, contact: ContactResults) -> np.ndarray:
    """(4, 3) the contact forces on each foot in W, from the plant's contact results."""
    forces = np.zeros((len(LEGS), 3))
    for i in range(contact.num_point_pair_contacts()):
        info = contact.point_pair_contact_info(i)
        for body, sign in ((info.bodyB_index(), 1.0), (info.bodyA_index(), -1.0)):
            name = plant.get_body(body).name()
            for leg, prefix in enumerate(LEGS):
                if name.startswith(prefix):
                    forces[leg] += sign * info.contact_force()
    return forces


@pytest.mark.parametrize("robot", ["a1", "go2"])
def test_standing_the_legs_forces_are_the_contact_forces(robot):
    # The closed loop standing: over an MPC period, the forces from the legs' rows of the dynamics
    # (with the leg controller's torque integral) against the contact forces the plant computes.
    scenario = robot_scenario(robot)
    scenario.gait = GaitConfig(kind="stand")
    scenario.command.segments = [CommandSegment(duration=3.0)]
    scenario.residual.ground_forces = "legs"  # the leg controller keeps the torques' integral
    diagram, handles = build_quadruped_diagram(scenario)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    set_standing_state(diagram, handles, root)
    simulator.Initialize()
    plant, instance, dt = handles.plant, handles.model_instance, scenario.mpc.period
    context = plant.GetMyContextFromRoot(root)
    impulse = handles.leg_controller.get_actuation_impulse_output_port()
    legs = LegDynamics(plant, instance)
    simulator.AdvanceTo(2.0)
    before = legs.snapshot(plant.GetPositionsAndVelocities(context, instance))
    impulse_before = np.array(impulse.Eval(handles.leg_controller.GetMyContextFromRoot(root)))
    simulator.AdvanceTo(2.0 + dt)
    after = legs.snapshot(plant.GetPositionsAndVelocities(context, instance))
    torque_impulse = np.array(impulse.Eval(handles.leg_controller.GetMyContextFromRoot(root))) - impulse_before
    forces = legs.ground_forces(before, after, torque_impulse, dt).reshape(len(LEGS), 3)
    measured = _foot_forces(plant, plant.get_contact_results_output_port().Eval(context))
    weight = plant.CalcTotalMass(context) * 9.81
    print(f"\nfrom the legs {forces.round(2).tolist()}\ncontact {measured.round(2).tolist()}")
    np.testing.assert_allclose(forces.sum(axis=0), [0.0, 0.0, weight], atol=0.01 * weight)
    np.testing.assert_allclose(forces, measured, atol=0.02 * weight)


class _FootContactForces(LeafSystem):
    """The plant's contact forces on each foot (12, W), at every plant step."""

    def __init__(self, plant):
        super().__init__()
        self._plant = plant
        self._contact = self.DeclareAbstractInputPort("contact_results", AbstractValue.Make(ContactResults()))
        self.DeclareVectorOutputPort("forces", 3 * len(LEGS), self._calc)

    def _calc(self, context, output):
        output.SetFromVector(_foot_forces(self._plant, self._contact.Eval(context)).ravel())


def test_trotting_the_legs_forces_are_the_contact_forces_of_each_interval():
    # Over every MPC interval of a trot at 0.5 m/s (touch-downs and lift-offs among them), the
    # legs' mean forces against the mean of the plant's contact forces over the interval's steps.
    scenario = gait_scenario(GAIT_CASES[1], robot_scenario("a1"))
    scenario.residual.ground_forces = "legs"  # the leg controller keeps the torques' integral
    step, dt = scenario.plant_config.time_step, scenario.mpc.period
    loggers = {}

    def add_contact_log(builder, handles):
        feet = builder.AddSystem(_FootContactForces(handles.plant))
        builder.Connect(handles.plant.get_contact_results_output_port(), feet.get_input_port())
        loggers["contact"] = LogVectorOutput(feet.get_output_port(), builder, publish_period=step)
        loggers["impulse"] = LogVectorOutput(handles.leg_controller.get_actuation_impulse_output_port(), builder,
                                             publish_period=dt)
        loggers["state"] = LogVectorOutput(handles.plant.get_state_output_port(handles.model_instance), builder,
                                           publish_period=dt)

    diagram, handles = build_quadruped_diagram(scenario, prebuild=add_contact_log)
    simulator = Simulator(diagram)
    root = simulator.get_mutable_context()
    set_standing_state(diagram, handles, root)
    simulator.Initialize()
    simulator.AdvanceTo(4.0)
    logs = {name: logger.FindLog(root) for name, logger in loggers.items()}
    legs = LegDynamics(handles.plant, handles.model_instance)
    times, states, impulses = logs["state"].sample_times(), logs["state"].data(), logs["impulse"].data()
    contact_times, contact = logs["contact"].sample_times(), logs["contact"].data()
    errors, scale = [], []
    for k in range(np.searchsorted(times, 2.0), len(times) - 1):
        estimate = legs.ground_forces(legs.snapshot(states[:, k]), legs.snapshot(states[:, k + 1]),
                                      impulses[:, k + 1] - impulses[:, k], dt)
        # The contact force of a step is logged at its start; the interval's steps start in [t_k, t_k+1).
        inside = (contact_times >= times[k] - 1e-9) & (contact_times < times[k + 1] - 1e-9)
        truth = contact[:, inside].mean(axis=1)
        errors.append(np.abs(estimate - truth).reshape(len(LEGS), 3).max(axis=0))
        scale.append(np.abs(truth).reshape(len(LEGS), 3).max(axis=0))
    errors, scale = np.array(errors), np.array(scale)
    print(f"\nper interval, worst foot: error median {np.median(errors, axis=0)}, 95 % {np.percentile(errors, 95, axis=0)};"
          f" force median {np.median(scale, axis=0)}")
    # Within a newton on the median interval on every axis, and a tenth of the typical force at 95 %.
    assert np.all(np.median(errors, axis=0) <= 1.0)
    assert np.all(np.percentile(errors, 95, axis=0) <= 0.1 * np.median(scale, axis=0).max())


def test_the_regressor_needs_the_dynamics_exactly_with_the_legs_forces(body, a1):
    plant, instance = a1
    with pytest.raises(ValueError, match="leg_dynamics"):
        DisturbanceRegressor(ResidualConfig(ground_forces="legs"), body, 0.026)
    with pytest.raises(ValueError, match="leg_dynamics"):
        DisturbanceRegressor(ResidualConfig(ground_forces="commanded"), body, 0.026, LegDynamics(plant, instance))
    with pytest.raises(ValueError, match="ground_forces"):
        DisturbanceRegressor(ResidualConfig(ground_forces="measured"), body, 0.026)
    regressor = DisturbanceRegressor(ResidualConfig(ground_forces="legs"), body, 0.026, LegDynamics(plant, instance))
    names = [regressor.get_input_port(i).get_name() for i in range(regressor.num_input_ports())]
    assert names == ["body_state", "foot_positions", "forces", "state", "actuation_impulse"]


def _force_residual(scenario: Scenario, ground_forces: str, start: float = 3.0) -> np.ndarray:
    scenario.controller = "static"
    scenario.residual.ground_forces = ground_forces
    run = run_scenario(scenario, progress_interval=0)
    assert not run.summary.fell
    return run.residual[:3, run.regressor_times > start]


@pytest.mark.slow
def test_with_the_legs_forces_the_residual_is_the_push_alone():
    # Undisturbed, the MPC's forces leave the stride's own mismatch in the residual; the legs'
    # forces take it out (at least halving its spread on the three force axes). Under a constant
    # push the residual's mean is the push.
    trot = gait_scenario(GAIT_CASES[0], robot_scenario("a1"))
    trot.duration = 8.0
    spread = {forces: _force_residual(trot, forces).std(axis=1) for forces in ("commanded", "legs")}
    print(f"\nundisturbed residual std, N: {spread}")
    assert np.all(spread["legs"] <= 0.5 * spread["commanded"])
    pushed = protocol_case([ForceTerm(offset=-10.0, frequency=0.33)])
    pushed.duration = 10.0
    mean = _force_residual(pushed, "legs").mean(axis=1)
    print(f"constant −10 N x push: residual mean {mean}")
    np.testing.assert_allclose(mean, [-10.0, 0.0, 0.0], atol=1.0)


@pytest.mark.slow
@pytest.mark.parametrize("case", [1, 2, 4, 5], ids=["trot-turning", "walk", "bound", "pronk-in-place"])
def test_undisturbed_the_adaptive_estimator_does_no_harm(case):
    # The undisturbed bar of the gaits at the defaults (the legs' forces, the stride notch): the
    # adaptive estimator within 1.02 × the baseline's error on vx and on the planar error (on the
    # MPC's forces with the notch the walk's vx is 1.03 ×, the bound 1.06 ×).
    figures = {}
    for controller in ("baseline", "adaptive"):
        scenario = gait_scenario(GAIT_CASES[case], robot_scenario("a1"))
        scenario.controller = controller
        figures[controller] = run_scenario(scenario, progress_interval=0).summary
        assert not figures[controller].fell
    adaptive, baseline = figures["adaptive"], figures["baseline"]
    print(f"\n{GAIT_CASES[case].name}: adaptive vx {adaptive.mse_vx_x1000:.3f} planar {adaptive.mse_planar_x1000:.3f}, "
          f"baseline {baseline.mse_vx_x1000:.3f} / {baseline.mse_planar_x1000:.3f}")
    assert adaptive.mse_vx_x1000 <= 1.02 * baseline.mse_vx_x1000
    assert adaptive.mse_planar_x1000 <= 1.02 * baseline.mse_planar_x1000


def test_the_legs_forces_without_the_torques_integral_is_a_clear_error():
    # A leg controller of the user's that offers no `actuation_impulse`: refused when the diagram is built.
    from drake_a1.diagrams import build_quadruped_diagram
    from drake_a1.diagrams.quadruped import leg_controller

    class WithoutImpulse(LeafSystem):
        def __init__(self, inner):
            super().__init__()
            self.DeclareVectorInputPort("forces", 12)
            self.DeclareVectorOutputPort("actuation", inner.get_actuation_output_port().size(),
                                         lambda context, output: output.SetFromVector(np.zeros(output.size())))

    scenario = Scenario(controller="adaptive")  # on the legs' forces, the default
    with pytest.raises(ValueError, match="actuation_impulse"):
        build_quadruped_diagram(scenario, leg_controller=lambda s, station: WithoutImpulse(leg_controller(s, station)))


def test_the_leg_controller_keeps_the_torques_integral_only_when_it_is_read():
    # On the MPC's forces nothing reads the integral: the 500 Hz tick does not keep it.
    from drake_a1.diagrams import build_quadruped_diagram

    scenario = Scenario(controller="adaptive")
    scenario.residual.ground_forces = "commanded"
    _, handles = build_quadruped_diagram(scenario)
    outputs = [handles.leg_controller.get_output_port(i).get_name()
               for i in range(handles.leg_controller.num_output_ports())]
    assert outputs == ["actuation"]
    with pytest.raises(ValueError, match="integrate_torques"):
        handles.leg_controller.get_actuation_impulse_output_port()
