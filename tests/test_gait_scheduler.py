import numpy as np
import pytest
from pydrake.systems.analysis import Simulator

from drake_a1.config import GAITS, CommandSegment, GaitConfig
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
        "contact", "contact_horizon", "swing_phase", "swing_windows", "step_durations"]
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


def liftoff_and_touchdown(gait, n, leg):
    """The tick leg `leg`'s swing under way at tick n began and the tick it ends, by stepping
    through `contact_at` one tick at a time."""
    begin = n
    while begin > 0 and not gait.contact_at([begin - 1])[0, leg]:
        begin -= 1
    end = n
    while not gait.contact_at([end])[0, leg]:
        end += 1
    return begin, end


def test_tabulated_outputs_follow_the_phase_rule_over_two_cycles():
    # The ports read tables; the rule is `phase_ticks`, and a swing's phase runs from its lift-off
    # tick to its touchdown tick. Times from before the start (a horizon straddling it) to two
    # cycles after, at several fractions of a tick.
    gait = GaitScheduler(GaitConfig(duty=0.6, phase_offsets=[0.0, 0.25, 0.5, 0.75]), DT, H)
    period_ticks, stance_ticks = 18, round(0.6 * 18)
    for n in range(0, 10 + 2 * period_ticks):
        phase = gait.phase_ticks([n])[0]
        np.testing.assert_array_equal(gait.contact_at([n])[0], phase < stance_ticks)
        for fraction in (0.0, 0.3, 0.9):
            contact, horizon, swing = outputs(gait, (n + fraction) * DT)
            np.testing.assert_array_equal(contact, gait.contact_at([n])[0])
            np.testing.assert_array_equal(horizon, gait.contact_at(np.arange(n, n + H)))
            for leg in range(4):
                if contact[leg]:
                    assert swing[leg] == 0.0
                else:
                    begin, end = liftoff_and_touchdown(gait, n, leg)
                    assert swing[leg] == pytest.approx((n - begin + fraction) / (end - begin), abs=1e-12)
    assert gait.contact_at([10])[0].sum() == 3  # duty 0.6 over four offsets: the test is not trivially all-stance
    # The leg that the rule puts 3 ticks into its swing at the start lifts off at the start.
    assert liftoff_and_touchdown(gait, 10, 1) == (10, 14)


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


# Per named gait: which legs move together, and how many feet are down at a tick of its cycle.
PAIRS = {"trot": [(0, 3), (1, 2)], "pace": [(1, 3), (0, 2)], "bound": [(0, 1), (2, 3)], "pronk": [(0, 1, 2, 3)],
         "flying_trot": [(0, 3), (1, 2)], "walk": [(0,), (1,), (2,), (3,)]}
FEET_DOWN = {"trot": {2}, "walk": {3}, "pace": {2, 4}, "bound": {0, 2}, "pronk": {0, 4}, "flying_trot": {0, 2}}


def cycle_of(kind):
    """(gait scheduler, its definition, ticks per cycle, stance flags (P, 4) of its first cycle)."""
    definition = GAITS[kind]
    gait = GaitScheduler(GaitConfig(kind=kind), DT, H)
    period = round(definition.period / DT)
    return gait, definition, period, gait.contact_at(np.arange(10, 10 + period))


@pytest.mark.parametrize("kind", sorted(FEET_DOWN))
def test_each_named_gait_is_its_definition(kind):
    gait, definition, period, flags = cycle_of(kind)
    assert definition.period == pytest.approx(period * DT)  # a whole number of MPC periods
    np.testing.assert_array_equal(flags.sum(axis=0), round(definition.duty * period))  # each leg's duty
    for leg in range(4):
        # Its touchdown: the stance tick after a swing tick, counted from the gait's start.
        touchdown = [k for k in range(period) if flags[k, leg] and not flags[k - 1, leg]]
        assert touchdown == [round(definition.phase_offsets[leg] * period) % period]
    for group in PAIRS[kind]:
        for leg in group[1:]:
            np.testing.assert_array_equal(flags[:, leg], flags[:, group[0]])
    assert set(flags.sum(axis=1)) == FEET_DOWN[kind]
    # Before the start, all four feet are down.
    np.testing.assert_array_equal(gait.contact_at(np.arange(10)), True)


def test_the_walk_is_a_four_beat_lateral_sequence():
    _, definition, period, flags = cycle_of("walk")
    assert definition.duty >= 0.75
    touchdowns = {leg: next(k for k in range(period) if flags[k, leg] and not flags[k - 1, leg]) for leg in range(4)}
    # Four beats, a quarter cycle apart: RL, FL, RR, FR (LEGS: FR FL RR RL).
    assert sorted(touchdowns, key=touchdowns.get) == [3, 1, 2, 0]
    assert sorted(touchdowns.values()) == [0, period // 4, period // 2, 3 * period // 4]


def test_stand_has_all_four_feet_down_and_the_flights_none():
    assert GaitScheduler(GaitConfig(kind="stand"), DT, H).contact_at(np.arange(100)).all()
    for kind in ("pronk", "flying_trot", "bound"):
        _, _, _, flags = cycle_of(kind)
        assert np.any(flags.sum(axis=1) == 0)  # a flight


def switching_gait(segments, config=GaitConfig()):
    return GaitScheduler(config, DT, H, [CommandSegment(duration=d, gait=None if kind is None else GaitConfig(kind=kind))
                                         for d, kind in segments])


def test_a_segment_gait_starts_at_the_next_stride_boundary_and_the_horizon_shows_it():
    # The trot starts at tick 10, 18 ticks a cycle; the walk's segment at 1.0 s (tick 38.5) begins
    # at the end of the cycle under way then: tick 10 + 2·18 = 46.
    gait = switching_gait([(1.0, None), (5.0, "walk")])
    assert [(epoch.kind, epoch.start) for epoch in gait.epochs()] == [("trot", 10), ("walk", 46)]
    trot = GaitScheduler(GaitConfig(), DT, H)
    walk = GaitScheduler(GaitConfig(kind="walk", start_time=46 * DT), DT, H)
    np.testing.assert_array_equal(gait.contact_at(np.arange(46)), trot.contact_at(np.arange(46)))
    np.testing.assert_array_equal(gait.contact_at(np.arange(46, 200)), walk.contact_at(np.arange(46, 200)))
    # At tick 40 the horizon (ticks 40 .. 55) holds the last six trot ticks, then the walk's.
    _, horizon, _ = outputs(gait, 40 * DT + 0.001)
    np.testing.assert_array_equal(horizon, gait.contact_at(np.arange(40, 40 + H)))
    np.testing.assert_array_equal(horizon[:6].sum(axis=1), 2)
    np.testing.assert_array_equal(horizon[6:].sum(axis=1), 3)


def test_switches_at_a_boundary_into_a_stand_and_out_of_it():
    # A segment starting on a boundary switches there (tick 10 + 18 = 28 = 0.728 s); a stand ends at
    # the next segment's first tick; a segment gait due before the start replaces the first gait.
    gait = switching_gait([(0.728, None), (1.3, "stand"), (2.0, "bound"), (2.0, None)])
    assert [(epoch.kind, epoch.start) for epoch in gait.epochs()] == [("trot", 10), ("stand", 28), ("bound", 78)]
    assert gait.contact_at(np.arange(28, 78)).all()
    assert [(e.kind, e.start) for e in switching_gait([(2.0, "pronk")]).epochs()] == [("pronk", 10)]


def test_a_swing_across_a_switch_lasts_from_its_liftoff_to_its_touchdown():
    gait = switching_gait([(1.0, None), (5.0, "walk"), (2.0, "stand")])
    for n in range(0, 320):
        windows = gait.swing_windows_at(n).reshape(4, 2)
        durations = gait.step_durations_at(n).reshape(4, 2)
        for leg in range(4):
            if gait.contact_at([n])[0, leg]:
                assert np.isinf(windows[leg]).all()
                continue
            begin, end = liftoff_and_touchdown(gait, n, leg)
            np.testing.assert_allclose(windows[leg], [begin * DT, end * DT], rtol=0, atol=1e-12)
            assert durations[leg, 0] == pytest.approx((end - begin) * DT)
            epoch = [e for e in gait.epochs() if e.start <= end][-1]
            assert durations[leg, 1] == pytest.approx(0.0 if epoch.kind == "stand" else epoch.stance * DT)
    # In the walk, a swing of 5 ticks and a stance of 15.
    np.testing.assert_allclose(gait.step_durations_at(60), np.tile([5 * DT, 15 * DT], 4))


def test_a_flight_tick_has_every_leg_in_its_swing_window():
    gait = GaitScheduler(GaitConfig(kind="pronk"), DT, H)  # 10 ticks: 4 down, 6 in the air
    windows = gait.swing_windows_at(10 + 6).reshape(4, 2)
    np.testing.assert_allclose(windows, [[14 * DT, 20 * DT]] * 4)
    contact, horizon, swing = outputs(gait, 16.5 * DT)
    np.testing.assert_array_equal(contact, 0)
    np.testing.assert_allclose(swing, 2.5 / 6)
    np.testing.assert_array_equal(horizon.sum(axis=1)[:5], [0, 0, 0, 0, 4])  # the rest of the flight, the landing


def test_the_mpc_takes_the_force_rate_weight_its_gaits_ask_for():
    from drake_a1.config import Scenario
    from drake_a1.diagrams.quadruped import mpc_config

    trot = Scenario()
    assert mpc_config(trot) is trot.mpc  # the default run is the preset's, untouched
    pronk = Scenario(gait=GaitConfig(kind="pronk"))
    assert mpc_config(pronk).resolved_force_rate_weight() == GAITS["pronk"].force_rate_weight == 1e-4
    switching = Scenario()
    switching.command.segments = [CommandSegment(duration=2.0), CommandSegment(duration=2.0, gait=GaitConfig(kind="pace"))]
    assert mpc_config(switching).resolved_force_rate_weight() == 1e-4
    pronk.mpc.force_rate_weight = 2e-6  # given: used as it is
    assert mpc_config(pronk).resolved_force_rate_weight() == 2e-6
