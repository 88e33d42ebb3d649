"""The acceptance runs on the full 3-D simulation (plant, gait, MPC, leg controller)."""

import numpy as np
import pytest

from drake_a1.config import CommandSegment, ForceTerm, Scenario, load_scenario, protocol_segments
from drake_a1.metrics import METRIC_START
from drake_a1.diagrams.simulation import run_scenario

from pathlib import Path

SCENARIOS = Path(__file__).resolve().parents[1] / "examples" / "scenarios"


def report(name, result):
    print(f"\n[{name}]\n{result.summary.format()}")


@pytest.fixture(scope="module")
def stand():
    result = run_scenario(load_scenario(SCENARIOS / "stand.yaml"))
    report("stand 10 s", result)
    return result


@pytest.fixture(scope="module")
def protocol():
    result = run_scenario(load_scenario(SCENARIOS / "trot.yaml"))
    report("protocol 0 / 0.3 / 0.7 m/s", result)
    return result


def test_stand_holds_height_position_and_attitude(stand):
    assert stand.summary.duration == pytest.approx(10.0, abs=0.01)
    commanded = stand.scenario.mpc.body_height
    settled = stand.times >= METRIC_START
    height_error = np.abs(stand.body_state[5, settled] - commanded)
    assert np.max(height_error) < 0.01
    assert stand.summary.horizontal_drift < 0.02
    assert np.degrees(np.max(np.abs(stand.trunk_state[0]))) < 2.0
    assert np.degrees(np.max(np.abs(stand.trunk_state[1]))) < 2.0
    assert not stand.summary.fell


def test_protocol_trot_tracks_the_command(protocol):
    summary = protocol.summary
    assert summary.duration == pytest.approx(30.0, abs=0.01)
    assert not summary.fell
    assert np.min(protocol.trunk_state[5]) > 0.15
    assert summary.mse_vx_x1000 <= 2.0
    assert summary.mpc_failures == 0
    # It really went: about 0.3·10 + 0.7·10 m (less the ramps) along x.
    assert protocol.trunk_state[3, -1] == pytest.approx(9.9, abs=0.3)


def test_protocol_trot_holds_the_commanded_height(protocol):
    # The default force reference (the weight's share, not |u|²): the paper's cost settled the
    # CoM 1.25 cm above the command (0.2925 m), this one 0.2809 m (measured).
    assert protocol.summary.mean_com_height == pytest.approx(protocol.scenario.mpc.body_height, abs=0.004)


@pytest.mark.parametrize("name, segment, index", [
    ("forward 1.0 m/s", CommandSegment(duration=10.0, vx=1.0), 9),
    ("lateral 0.3 m/s", CommandSegment(duration=10.0, vy=0.3), 10),
    ("turning 0.5 rad/s", CommandSegment(duration=10.0, yaw_rate=0.5), 8),
])
def test_other_commands_do_not_fall_and_track(name, segment, index):
    scenario = Scenario(duration=10.0)
    scenario.command.segments = [segment]
    result = run_scenario(scenario)
    report(name, result)
    assert not result.summary.fell
    assert np.min(result.trunk_state[5]) > 0.15
    # The mean of the tracked quantity over the last 5 s is within 15 % of its command.
    late = result.times >= 5.0
    commanded = result.command[{9: 0, 10: 1, 8: 2}[index], late]
    if index == 8:
        measured = result.trunk_state[8, late]
    else:  # the heading stays near zero, so the world-frame velocity is the heading-frame one
        assert np.max(np.abs(result.trunk_state[2])) < 0.1
        measured = result.trunk_state[index, late]
    assert np.mean(measured) == pytest.approx(np.mean(commanded), rel=0.15)


def test_protocol_under_a_constant_10N_push_without_compensation():
    scenario = load_scenario(SCENARIOS / "trot.yaml")
    scenario.disturbance.terms = [ForceTerm(offset=10.0, direction=[1.0, 0.0, 0.0])]
    result = run_scenario(scenario)
    report("protocol, 10 N push along x", result)
    assert result.summary.duration == pytest.approx(30.0, abs=0.01)
    assert not result.summary.fell
    # The protocol's bound holds under the push (measured 0.769, as without it: the integrated
    # desired position pulls the robot back) ...
    assert result.summary.mse_vx_x1000 <= 2.0
    # ... because the MPC, knowing nothing of the push, leans on the ground against it: the stance
    # forces along x average −10 N once settled (measured −9.82 N; 0 if the push did not act).
    settled = result.times >= 5.0
    assert np.mean(result.forces[0::3][:, settled].sum(axis=0)) == pytest.approx(-10.0, abs=1.0)


def test_protocol_segments_match_the_yaml():
    assert load_scenario(SCENARIOS / "trot.yaml").command.segments == protocol_segments()


def test_without_the_force_rate_term_the_default_weights_rock_the_stand():
    # Why the default preset has a force-rate weight: without it the stand's roll oscillates at
    # half the MPC rate, growing (measured: to 3.9° by t = 3.5 s); with it the roll stays below
    # 0.02° (the stand test above).
    scenario = load_scenario(SCENARIOS / "stand.yaml", scenario_text="{mpc: {force_rate_weight: 0.0}}")
    result = run_scenario(scenario)
    late = result.times >= 2.0
    roll = result.trunk_state[0, late]
    assert np.degrees(np.max(np.abs(roll))) > 2.0
    spectrum = np.abs(np.fft.rfft(roll - roll.mean()))
    frequencies = np.fft.rfftfreq(len(roll), result.times[1] - result.times[0])
    nyquist = 0.5 / scenario.mpc.period
    assert frequencies[np.argmax(spectrum)] == pytest.approx(nyquist, rel=0.03)


def test_a_stand_commanded_low_is_standing_not_fallen():
    # 0.14 m: half the default height, below the absolute FALL_HEIGHT of a run with no command;
    # the fall test is relative to the commanded height.
    scenario = load_scenario(Path(__file__).resolve().parents[1] / "examples" / "scenarios" / "stand.yaml",
                             scenario_text="{duration: 3, mpc: {body_height: 0.14}}")
    summary = run_scenario(scenario, progress_interval=0).summary
    assert not summary.fell and summary.mse_valid, summary.failure
    assert abs(summary.mean_com_height - 0.14) < 0.01
