"""A flight: no foot on the ground at a step of the MPC's horizon, or over all of it, and the leg
controller with every leg in its swing."""

import numpy as np
import pytest

from drake_a1.config import LegControlConfig, MpcConfig
from drake_a1.systems.convex_mpc import ConvexMpc
from drake_a1.systems.leg_controller import LegController

from test_convex_mpc import G, rest_inputs, solve
from test_leg_controller import SWING, actuation_after_one_tick, controller_and_state


def make_mpc(body, anchors, solver="daqp"):
    config = MpcConfig(solver=solver)
    return config, ConvexMpc(config, body, anchors, stance_duration=0.234)


@pytest.mark.parametrize("solver", ["daqp", "osqp"])
def test_a_horizon_in_the_air_plans_no_force_and_is_no_failure(a1, body, anchors, solver):
    # A QP without variables: solved, nothing planned (OSQP's warm start is empty too).
    config, mpc = make_mpc(body, anchors, solver)
    x, feet = rest_inputs(a1, config)
    context = mpc.CreateDefaultContext()
    for port, value in ((mpc.get_body_state_input_port(), x), (mpc.get_foot_positions_input_port(), feet.ravel()),
                        (mpc.get_contact_horizon_input_port(), np.zeros(4 * config.horizon)),
                        (mpc.get_command_input_port(), np.zeros(3))):
        port.FixValue(context, value)
    state = mpc.AllocateDiscreteVariables()
    mpc.CalcForcedDiscreteVariableUpdate(context, state)
    context.SetDiscreteState(state)
    np.testing.assert_array_equal(mpc.get_force_plan_output_port().Eval(context), 0.0)
    assert mpc.failure_count(context) == 0
    assert len(mpc.solve_times()) == 1  # a tick like any other


def test_a_flight_then_a_landing_plans_forces_from_the_landing_on(a1, body, anchors):
    # Three steps in the air, then all four feet down (a pronk's landing): nothing before the
    # landing, and after it forces that at least carry the weight on average.
    config, mpc = make_mpc(body, anchors)
    x, feet = rest_inputs(a1, config)
    x[11] = -0.5  # falling at 0.5 m/s
    contact = np.ones((config.horizon, 4))
    contact[:3] = 0.0
    forces, plan = solve(mpc, x, feet, contact)
    np.testing.assert_array_equal(forces, 0.0)
    np.testing.assert_array_equal(plan[:3], 0.0)
    assert plan[3:, :, 2].sum(axis=1).mean() > body.mass * G
    assert np.all(plan[3:, :, 2] >= 0.0)


@pytest.mark.parametrize("feet_down", [0, 2])
def test_some_steps_without_feet_and_a_pair_down_solve(a1, body, anchors, feet_down):
    # A flying trot's horizon: pairs down with single steps in the air between them.
    config, mpc = make_mpc(body, anchors)
    x, feet = rest_inputs(a1, config)
    contact = np.zeros((config.horizon, 4))
    for i in range(config.horizon):
        phase = i % 10
        if phase < 4:
            contact[i, [0, 3]] = 1.0
        elif 5 <= phase < 9:
            contact[i, [1, 2]] = 1.0
    contact[0] = 0.0 if feet_down == 0 else [1.0, 0.0, 0.0, 1.0]
    forces, plan = solve(mpc, x, feet, contact)
    np.testing.assert_array_equal(plan[contact == 0.0], 0.0)
    assert forces[:, 2].sum() > (0.0 if feet_down else -1.0)
    assert plan[:, :, 2].sum() > 0.0


def test_in_a_flight_every_leg_swings_and_the_forces_are_not_applied(a1, anchors):
    controller, state = controller_and_state(a1, anchors)
    flight, phase = [0, 0, 0, 0], np.full(4, 0.4)
    pushing = np.tile([5.0, -3.0, 60.0], (4, 1))
    in_the_air = actuation_after_one_tick(controller, state, flight, pushing, phase)
    np.testing.assert_array_equal(in_the_air, actuation_after_one_tick(controller, state, flight, np.zeros((4, 3)), phase))
    # The same legs in stance apply the forces: the flight's torques are the swing's, not those.
    assert np.max(np.abs(actuation_after_one_tick(controller, state, [1, 1, 1, 1], pushing) - in_the_air)) > 1.0


def test_the_swing_targets_use_each_legs_own_durations(a1, anchors):
    # A walk's 0.156 s swing and a trot's 0.234 s one at the same phase aim at different points.
    plant, model_instance = a1
    controller = LegController(LegControlConfig(), plant, model_instance, anchors, SWING, 0.234)
    _, state = controller_and_state(a1, anchors)

    def torques(durations):
        context = controller.CreateDefaultContext()
        context.SetTime(1.0)
        controller.get_state_input_port().FixValue(context, state)
        windows = np.ravel([[1.0 - 0.5 * d, 1.0 + 0.5 * d] for d in durations[0::2]])
        controller.get_swing_windows_input_port().FixValue(context, windows)
        controller.get_forces_input_port().FixValue(context, np.zeros(12))
        controller.get_command_input_port().FixValue(context, [0.5, 0.0, 0.0])
        controller.get_step_durations_input_port().FixValue(context, durations)
        discrete = controller.AllocateDiscreteVariables()
        controller.CalcForcedDiscreteVariableUpdate(context, discrete)
        return discrete.get_vector(0).CopyToVector()

    trot = torques(np.tile([0.234, 0.234], 4))
    walk = torques(np.tile([0.156, 0.468], 4))
    assert np.max(np.abs(trot - walk)) > 0.5
    np.testing.assert_array_equal(trot, torques(np.tile([0.234, 0.234], 4)))
