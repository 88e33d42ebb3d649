"""VelocityCommand: piecewise-constant velocity segments joined by a rate limiter."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import Diagram, DiagramBuilder
from pydrake.systems.primitives import TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from drake_a1.config import CommandConfig
from drake_a1.validation import check_command


def rate_limited_knots(times: np.ndarray, targets: np.ndarray, rate: float) -> tuple[np.ndarray, np.ndarray]:
    """Knots of the piecewise-linear signal that chases `targets[i]` from `times[i]` at `rate`.

    Starts at 0 at t = 0. `times` are the segment start times (times[0] = 0). The signal between and
    after the knots is linear interpolation and hold, which is exactly a rate limiter's output.
    """
    knot_t, knot_v = [0.0], [0.0]
    ends = list(times[1:]) + [np.inf]
    value = 0.0
    for start, end, target in zip(times, ends, targets):
        if knot_t[-1] < start:
            knot_t.append(start)
            knot_v.append(value)
        reach = start + abs(target - value) / rate
        if reach <= end:
            value = float(target)
            knot_t.append(reach)
        else:
            value = value + np.sign(target - value) * rate * (end - start)
            knot_t.append(end)
        knot_v.append(value)
    return np.array(knot_t), np.array(knot_v)


class VelocityCommand(Diagram):
    """The rate-limited velocity command; the reference that tracking error is measured against.

    .. pydrake_system::

        name: VelocityCommand
        output_ports:
        - command

    - ``command`` (3): [vx (m/s), vy (m/s), yaw_rate (rad/s)] in the robot's heading frame.

    The signal is piecewise linear, so the port is a `TrajectorySource` of a first-order hold
    through its knots (computed in C++: the leg controller reads it at 500 Hz); it holds the last
    value after the last knot. `value_at` is the same signal by numpy's interpolation.
    """

    def __init__(self, config: CommandConfig):
        super().__init__()
        check_command(config)
        durations = np.array([s.duration for s in config.segments], dtype=float)
        starts = np.concatenate([[0.0], np.cumsum(durations)[:-1]])
        rates = (config.max_acceleration, config.max_acceleration, config.max_yaw_acceleration)
        targets = np.array([[s.vx, s.vy, s.yaw_rate] for s in config.segments], dtype=float)
        self._knots = [rate_limited_knots(starts, targets[:, axis], rates[axis]) for axis in range(3)]
        # One hold through the knots of all three axes (a knot of one axis is a point on the
        # others' lines); a second break after the last keeps a constant command well-formed.
        breaks = np.unique(np.concatenate([t for t, _ in self._knots]))
        breaks = np.append(breaks, breaks[-1] + 1.0)
        hold = PiecewisePolynomial.FirstOrderHold(breaks, self.value_at(breaks).T)
        builder = DiagramBuilder()
        source = builder.AddNamedSystem("command_knots", TrajectorySource(hold))
        builder.ExportOutput(source.get_output_port(), "command")
        builder.BuildInto(self)

    def get_command_output_port(self):
        return self.get_output_port(0)

    def value_at(self, time: float | np.ndarray) -> np.ndarray:
        """The command at `time` (3,), or (len(time), 3) for an array of times."""
        values = [np.interp(time, t, v) for t, v in self._knots]
        return np.stack(values, axis=-1)
