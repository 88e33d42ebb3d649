import numpy as np
import pytest

from drake_a1.config import CommandConfig, CommandSegment, protocol_segments
from drake_a1.systems.velocity_command import VelocityCommand


def command_at(system, t):
    context = system.CreateDefaultContext()
    context.SetTime(t)
    return system.get_command_output_port().Eval(context)


def test_protocol_ramps_at_the_rate_limit():
    system = VelocityCommand(CommandConfig(segments=protocol_segments()))
    assert system.get_output_port(0).get_name() == "command"
    np.testing.assert_allclose(command_at(system, 5.0), [0, 0, 0])
    np.testing.assert_allclose(command_at(system, 10.15)[0], 0.15)  # 1 m/s² from 0 at t = 10
    np.testing.assert_allclose(command_at(system, 10.3)[0], 0.3)
    np.testing.assert_allclose(command_at(system, 20.2)[0], 0.5)
    np.testing.assert_allclose(command_at(system, 20.4)[0], 0.7)
    np.testing.assert_allclose(command_at(system, 40.0)[0], 0.7)  # the last segment holds


def test_a_short_segment_interrupts_the_ramp():
    config = CommandConfig(segments=[CommandSegment(duration=0.2, vx=1.0), CommandSegment(duration=5, vx=0.0)],
                           max_acceleration=2.0)
    system = VelocityCommand(config)
    np.testing.assert_allclose(command_at(system, 0.2)[0], 0.4)  # reached 0.4 of 1.0 by t = 0.2
    np.testing.assert_allclose(command_at(system, 0.3)[0], 0.2)  # then ramps back down at 2 m/s²
    np.testing.assert_allclose(command_at(system, 0.5)[0], 0.0)


def test_yaw_rate_has_its_own_limit():
    config = CommandConfig(segments=[CommandSegment(duration=5, vy=-0.3, yaw_rate=0.5)], max_yaw_acceleration=0.5)
    system = VelocityCommand(config)
    np.testing.assert_allclose(command_at(system, 0.5), [0, -0.3, 0.25])


@pytest.mark.parametrize("config, field", [
    (CommandConfig(segments=[]), "command.segments"),
    (CommandConfig(max_acceleration=0.0), "command.max_acceleration"),
    (CommandConfig(segments=[CommandSegment(duration=-1)]), "command.segments")])
def test_bad_config_is_rejected(config, field):
    with pytest.raises(ValueError, match=field):
        VelocityCommand(config)


def test_port_agrees_with_value_at():
    # The port is Drake's first-order hold through the knots; `value_at` is numpy's interpolation.
    config = CommandConfig(segments=[CommandSegment(duration=0.3, vx=1.0, yaw_rate=0.4),
                                     CommandSegment(duration=2.0, vx=-0.2, vy=0.3), CommandSegment(duration=1.0)])
    system = VelocityCommand(config)
    times = np.concatenate([np.linspace(0.0, 4.0, 397), [0.3, 2.3, 3.3, 10.0]])
    np.testing.assert_allclose([command_at(system, t) for t in times], system.value_at(times), atol=1e-12)
