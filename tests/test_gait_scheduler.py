import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_a1.config import GaitConfig
from drake_a1.systems.gait_scheduler import GaitScheduler

DT = 0.026
H = 16


def outputs(system, t):
    context = system.CreateDefaultContext()
    context.SetTime(t)
    return (system.get_contact_output_port().Eval(context),
            system.get_contact_horizon_output_port().Eval(context).reshape(H, 4),
            system.get_swing_phase_output_port().Eval(context))


def test_ports_and_durations():
    gait = GaitScheduler(GaitConfig(), DT, H)
    assert [gait.get_output_port(i).get_name() for i in range(gait.num_output_ports())] == [
        "contact", "contact_horizon", "swing_phase", "swing_windows"]
    assert gait.num_input_ports() == 0
    assert gait.swing_duration() == pytest.approx(0.234)
    assert gait.stance_duration() == pytest.approx(0.234)


def test_trot_flags_at_known_times():
    gait = GaitScheduler(GaitConfig(), DT, H)  # starts at tick 10 (0.26 s), 18 ticks per cycle
    contact, _, swing = outputs(gait, 0.1)
    np.testing.assert_array_equal(contact, [1, 1, 1, 1])  # standing before the start
    np.testing.assert_array_equal(swing, 0)
    contact, _, _ = outputs(gait, 10 * DT + 0.001)
    np.testing.assert_array_equal(contact, [1, 0, 0, 1])  # FR + RL down, FL + RR swing
    contact, _, swing = outputs(gait, (10 + 4.5) * DT)
    np.testing.assert_allclose(swing, [0, 0.5, 0.5, 0])  # middle of the first swing
    contact, _, _ = outputs(gait, 19 * DT + 0.001)
    np.testing.assert_array_equal(contact, [0, 1, 1, 0])  # pairs swapped after 9 ticks
    contact, _, _ = outputs(gait, 28 * DT + 0.001)
    np.testing.assert_array_equal(contact, [1, 0, 0, 1])  # a full period later


def test_time_a_hair_before_a_switch_counts_as_the_switch():
    gait = GaitScheduler(GaitConfig(), DT, H)
    t_switch = 19 * DT
    contact, _, _ = outputs(gait, t_switch * (1 - 1e-12))
    np.testing.assert_array_equal(contact, [0, 1, 1, 0])
    contact, _, _ = outputs(gait, t_switch - 0.3 * DT)
    np.testing.assert_array_equal(contact, [1, 0, 0, 1])


def test_horizon_rows_are_the_flags_of_the_following_ticks():
    gait = GaitScheduler(GaitConfig(), DT, H)
    t = 13 * DT
    _, horizon, _ = outputs(gait, t)
    for i in range(H):
        contact, _, _ = outputs(gait, t + i * DT + 1e-4)
        np.testing.assert_array_equal(horizon[i], contact)
    np.testing.assert_array_equal(horizon.sum(axis=1), 2)


def test_stand_is_all_stance():
    gait = GaitScheduler(GaitConfig(kind="stand"), DT, H)
    contact, horizon, swing = outputs(gait, 3.0)
    np.testing.assert_array_equal(contact, 1)
    np.testing.assert_array_equal(horizon, 1)
    np.testing.assert_array_equal(swing, 0)


@pytest.mark.parametrize("changes, field", [
    ({"duty": 1.0}, "gait.duty"), ({"duty": 0.0}, "gait.duty"), ({"period": 0.5}, "gait.period"),
    ({"kind": "gallop"}, "gait.kind"), ({"phase_offsets": [0.0, 0.5]}, "gait.phase_offsets")])
def test_bad_config_is_rejected_with_the_field_named(changes, field):
    with pytest.raises(ValueError, match=field):
        GaitScheduler(GaitConfig(**changes), DT, H)


def test_tabulated_outputs_follow_the_phase_rule_over_two_cycles():
    # The ports read tables of one cycle; the rule is `phase_ticks`. Times from before the start
    # (a horizon straddling it) to two cycles after, at several fractions of a tick.
    gait = GaitScheduler(GaitConfig(duty=0.6, phase_offsets=[0.0, 0.25, 0.5, 0.75]), DT, H)
    period_ticks, stance_ticks = 18, round(0.6 * 18)
    for n in range(0, 10 + 2 * period_ticks):
        for fraction in (0.0, 0.3, 0.9):
            contact, horizon, swing = outputs(gait, (n + fraction) * DT)
            np.testing.assert_array_equal(contact, gait.contact_at([n])[0])
            np.testing.assert_array_equal(horizon, gait.contact_at(np.arange(n, n + H)))
            phase = gait.phase_ticks([n])[0]
            expected = np.where(phase >= stance_ticks, (phase - stance_ticks + fraction) / (period_ticks - stance_ticks), 0.0)
            np.testing.assert_allclose(swing, expected, rtol=0, atol=1e-12)
    assert gait.contact_at([10])[0].sum() == 3  # duty 0.6 over four offsets: the test is not trivially all-stance


def schedule_from_windows(windows, t):
    """(contact, swing phase) at time t by the rule of the windows port."""
    start, end = windows.reshape(4, 2).T
    swinging = start <= t
    begin, finish = np.where(swinging, start, 0.0), np.where(swinging, end, 1.0)
    return (~swinging).astype(float), np.where(swinging, (t - begin) / (finish - begin), 0.0)


@pytest.mark.parametrize("config", [GaitConfig(), GaitConfig(duty=0.6, phase_offsets=[0.0, 0.25, 0.5, 0.7]),
                                    GaitConfig(kind="stand")])
def test_windows_latched_at_the_ticks_give_the_contact_and_phase_of_the_ports(config):
    # The windows are state, latched by the gait's own periodic event at every MPC tick: stepped by
    # a Simulator, they must say what the time-based ports say at every time between the ticks.
    gait = GaitScheduler(config, DT, H)
    simulator = Simulator(gait)
    simulator.Initialize()
    swung = 0
    for n in range(0, 10 + 2 * 18):
        for fraction in (0.05, 0.5, 0.95):
            t = (n + fraction) * DT
            simulator.AdvanceTo(t)
            context = simulator.get_context()
            contact, phase = schedule_from_windows(gait.get_swing_windows_output_port().Eval(context), t)
            np.testing.assert_array_equal(contact, gait.get_contact_output_port().Eval(context))
            np.testing.assert_allclose(phase, gait.get_swing_phase_output_port().Eval(context), rtol=0, atol=1e-12)
            swung += np.sum(contact == 0)
    assert (swung > 0) == (config.kind == "trot")


def test_windows_are_initialised_at_the_start_time():
    gait = GaitScheduler(GaitConfig(), DT, H)
    simulator = Simulator(gait)
    t0 = 14.5 * DT  # mid-swing of the first pair (the gait starts at tick 10)
    simulator.get_mutable_context().SetTime(t0)
    simulator.Initialize()
    windows = gait.get_swing_windows_output_port().Eval(simulator.get_context()).reshape(4, 2)
    np.testing.assert_allclose(windows[[1, 2]], [[10 * DT, 19 * DT]] * 2)
    np.testing.assert_array_equal(windows[[0, 3]], np.inf)
