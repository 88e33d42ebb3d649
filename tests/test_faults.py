"""The fault options: sensor noise on the measured body state, and dropped MPC ticks."""

import functools

import numpy as np
import pytest

from drake_a1.config import CommandSegment, MpcConfig, Scenario, SensorNoiseConfig
from drake_a1.model import A1Indices, nominal_positions
from drake_a1.systems.convex_mpc import ConvexMpc
from drake_a1.systems.sensor_noise import SensorNoise
from drake_a1.diagrams import build_quadruped_diagram, set_standing_state
from drake_a1.diagrams.simulation import run_scenario

PERIOD = 0.026
NOISE = SensorNoiseConfig(velocity_std=0.02, angular_velocity_std=0.05, rpy_std=np.radians(0.5))
ROWS = {"rpy": slice(0, 3), "angular velocity": slice(6, 9), "velocity": slice(9, 12)}
STD = {"rpy": NOISE.rpy_std, "angular velocity": NOISE.angular_velocity_std, "velocity": NOISE.velocity_std}
# Bounds at this many standard errors: a correct system fails one with probability < 1e-6.
Z = 5.0


def noisy_outputs(system, times, body_state=np.zeros(12)):
    """(len(times), 12) outputs of `system` at `times`, evaluated in one context in that order."""
    context = system.CreateDefaultContext()
    system.get_body_state_input_port().FixValue(context, body_state)
    outputs = []
    for t in times:
        context.SetTime(t)
        outputs.append(np.array(system.get_body_state_output_port().Eval(context)))
    return np.array(outputs)


# Sensor noise, the system alone.
def test_noise_ports_and_feedthrough():
    system = SensorNoise(NOISE, PERIOD, random_seed=0)
    assert system.get_input_port(0).get_name() == "body_state"
    assert system.get_output_port(0).get_name() == "body_state"
    assert system.HasDirectFeedthrough(0, 0)
    assert system.num_discrete_state_groups() == 0 and system.num_continuous_states() == 0


def test_noise_is_zero_mean_with_the_configured_std_and_white():
    system = SensorNoise(NOISE, PERIOD, random_seed=0)
    ticks = 4000
    body_state = np.arange(12, dtype=float)
    noise = noisy_outputs(system, PERIOD * np.arange(ticks), body_state) - body_state
    np.testing.assert_array_equal(noise[:, 3:6], 0.0)  # the position passes through
    for name, rows in ROWS.items():
        samples = noise[:, rows] / STD[name]  # unit variance if the std is right
        n = samples.size
        assert abs(samples.mean()) < Z / np.sqrt(n), name
        # The sample std of n unit normals has a standard error of 1 / sqrt(2 n).
        assert abs(samples.std() - 1.0) < Z / np.sqrt(2 * n), name
        # A fresh sample every tick: no correlation between consecutive ticks (standard error 1 / sqrt(n)).
        lag_one = np.mean(samples[1:] * samples[:-1])
        assert abs(lag_one) < Z / np.sqrt(n - 3), name


def test_noise_is_held_over_a_tick_and_independent_of_how_often_it_is_read():
    system = SensorNoise(NOISE, PERIOD, random_seed=7)
    ticks = np.arange(50)
    once = noisy_outputs(system, PERIOD * ticks)
    # Another context reads each tick several times, within the tick and out of order.
    rng = np.random.default_rng(1)
    times = PERIOD * (np.repeat(ticks, 4) + rng.uniform(0.0, 0.99, 4 * len(ticks)))
    order = rng.permutation(len(times))
    many = noisy_outputs(system, times[order])
    np.testing.assert_array_equal(many, once[np.repeat(ticks, 4)[order]])
    np.testing.assert_array_equal(once, np.array([system.noise(k) for k in ticks]))


def test_same_seed_same_noise_other_seed_other_noise():
    times = PERIOD * np.arange(20)
    first = noisy_outputs(SensorNoise(NOISE, PERIOD, random_seed=3), times)
    again = noisy_outputs(SensorNoise(NOISE, PERIOD, random_seed=3), times)
    other = noisy_outputs(SensorNoise(NOISE, PERIOD, random_seed=4), times)
    np.testing.assert_array_equal(first, again)
    assert np.all(first[:, ROWS["velocity"]] != other[:, ROWS["velocity"]])


def test_noise_off_adds_no_system_and_on_feeds_the_mpc_and_the_regressor():
    diagram, handles = build_quadruped_diagram(Scenario())
    assert handles.sensor_noise is None
    assert "sensor_noise" not in [system.get_name() for system in diagram.GetSystems()]

    scenario = Scenario(random_seed=5, sensor_noise=NOISE)
    diagram, handles = build_quadruped_diagram(scenario)
    assert handles.sensor_noise is not None
    context = diagram.CreateDefaultContext()
    set_standing_state(diagram, handles, context)
    context.SetTime(3 * PERIOD)
    true = handles.body_state.get_body_state_output_port().Eval(handles.body_state.GetMyContextFromRoot(context))
    for system in (handles.mpc, handles.regressor):
        measured = system.get_body_state_input_port().Eval(system.GetMyContextFromRoot(context))
        np.testing.assert_allclose(measured - true, handles.sensor_noise.noise(3), atol=1e-12)


# Dropped MPC ticks.
def test_the_drop_stream_drops_the_configured_fraction_and_depends_on_the_seed(body, anchors):
    p, ticks = 0.1, 20000
    mpc = ConvexMpc(MpcConfig(drop_probability=p), body, anchors, 0.234, random_seed=0)
    dropped = np.array([mpc.tick_dropped(k) for k in range(ticks)])
    assert abs(dropped.sum() - p * ticks) < Z * np.sqrt(ticks * p * (1 - p))  # binomial
    other = ConvexMpc(MpcConfig(drop_probability=p), body, anchors, 0.234, random_seed=1)
    assert not np.array_equal(dropped[:200], [other.tick_dropped(k) for k in range(200)])
    never = ConvexMpc(MpcConfig(), body, anchors, 0.234, random_seed=0)
    assert not any(never.tick_dropped(k) for k in range(200))


def test_a_dropped_tick_holds_the_shifted_plan_and_advances_the_reference(a1, body, anchors):
    config = MpcConfig(drop_probability=0.5)
    mpc = ConvexMpc(config, body, anchors, 0.234, random_seed=0)
    tick = next(k for k in range(1, 100) if mpc.tick_dropped(k))
    plant, model_instance = a1
    plant_context = plant.CreateDefaultContext()
    plant.SetPositions(plant_context, nominal_positions(plant, model_instance))
    feet = np.array([frame.CalcPoseInWorld(plant_context).translation()
                     for frame in A1Indices.from_plant(plant, model_instance).foot_frames])
    x = np.zeros(12)
    x[3:6] = plant.CalcCenterOfMassPositionInWorld(plant_context) + [0.0, 0.0, 0.02]
    context = mpc.CreateDefaultContext()
    mpc.get_body_state_input_port().FixValue(context, x)
    mpc.get_foot_positions_input_port().FixValue(context, feet.ravel())
    mpc.get_command_input_port().FixValue(context, [0.3, 0.0, 0.0])

    def update(t, contact):
        mpc.get_contact_horizon_input_port().FixValue(context, np.tile(contact, config.horizon).astype(float))
        context.SetTime(t)
        state = mpc.AllocateDiscreteVariables()
        mpc.CalcForcedDiscreteVariableUpdate(context, state)
        context.SetDiscreteState(state)
        return mpc.get_force_plan_output_port().Eval(context).reshape(config.horizon, 4, 3)

    # The first update solves (the first tick is never dropped: there is no plan to hold).
    solved = update(PERIOD * (tick - 1), [1, 1, 1, 1])
    assert mpc.dropped_count(context) == 0 and solved[0, :, 2].sum() > 100.0
    # A dropped tick, with FL and RR lifted: the plan of the solve, one step on, on FR and RL.
    held = update(PERIOD * tick, [1, 0, 0, 1])
    expected = np.concatenate([solved[1:], solved[-1:]])
    expected[:, [1, 2]] = 0.0
    np.testing.assert_array_equal(held, expected)
    np.testing.assert_array_equal(mpc.get_forces_output_port().Eval(context).reshape(4, 3), expected[0])
    assert mpc.dropped_count(context) == 1 and mpc.failure_count(context) == 0
    assert len(mpc.solve_times()) == 1
    # The desired position still moves with the command (0.3 m/s for one period).
    np.testing.assert_allclose(mpc.desired_pose(context), [x[3] + 0.3 * PERIOD, x[4], 0.0], atol=1e-12)


@functools.lru_cache(maxsize=None)
def trot(drop_probability: float = 0.0, noise: bool = False, seed: int = 0):
    """3 s of trotting at 0.3 m/s with the given faults (each combination run once)."""
    scenario = Scenario(duration=3.0, random_seed=seed)
    scenario.command.segments = [CommandSegment(duration=3.0, vx=0.3)]
    scenario.mpc.drop_probability = drop_probability
    if noise:
        scenario.sensor_noise = NOISE
    return run_scenario(scenario, progress_interval=0)


LOGS = ("plant_states", "forces", "parameters", "residual")


def test_closed_loop_with_dropped_ticks_counts_them_and_does_not_fall(body, anchors):
    p = 0.1
    result = trot(drop_probability=p)
    summary = result.summary
    assert not summary.fell and summary.mpc_failures == 0
    ticks = int(round(3.0 / PERIOD)) + 1  # ticks at 0, T, ..., 3 s
    # The count is the one the seed's draws give (the first tick never drops) ...
    mpc = ConvexMpc(MpcConfig(drop_probability=p), body, anchors, 0.234, random_seed=0)
    assert summary.mpc_dropped == sum(mpc.tick_dropped(k) for k in range(1, ticks))
    assert len(result.mpc_update_times) == ticks - summary.mpc_dropped
    # ... and about p of the ticks (binomial).
    assert abs(summary.mpc_dropped - p * ticks) < Z * np.sqrt(ticks * p * (1 - p))
    assert f"dropped MPC ticks: {summary.mpc_dropped}" in summary.format()
    assert np.mean(result.trunk_state[9, result.times >= 1.5]) == pytest.approx(0.3, rel=0.15)

    clean = trot()
    assert clean.summary.mpc_dropped == 0 and not clean.summary.fell
    assert not np.array_equal(clean.forces, result.forces)


def test_closed_loop_faults_are_deterministic_given_the_seed():
    first = trot(drop_probability=0.1, noise=True, seed=0)
    trot.cache_clear()  # run the same scenario again
    second = trot(drop_probability=0.1, noise=True, seed=0)
    for name in LOGS:
        np.testing.assert_array_equal(getattr(first, name), getattr(second, name), err_msg=name)
    assert not first.summary.fell
    other = trot(drop_probability=0.1, noise=True, seed=1)
    assert not np.array_equal(first.residual, other.residual)
    assert first.summary.mpc_dropped != other.summary.mpc_dropped or not np.array_equal(first.forces, other.forces)
