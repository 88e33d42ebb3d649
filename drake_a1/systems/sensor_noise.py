"""SensorNoise: Gaussian noise on the measured body state, a fresh sample at every MPC tick."""

from __future__ import annotations


import numpy as np
from pydrake.systems.framework import BasicVector

from drake_a1.config import SensorNoiseConfig
from drake_a1.validation import check_sensor_noise
from drake_a1.srb_model import STATE_SIZE
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem
from drake_a1.clock import tick_index
from drake_a1.tick_random import SENSOR_NOISE_STREAM, tick_generator

# Rows of the body state [rpy, p_WCom, w_WB, v_WCom] that get noise; the position gets none.
_RPY_ROWS, _ANGULAR_VELOCITY_ROWS, _VELOCITY_ROWS = slice(0, 3), slice(6, 9), slice(9, 12)
_NOISY_ROWS = np.r_[0:3, 6:12]


class SensorNoise(WitnessFreeLeafSystem):
    """The body state as a noisy sensor reports it: the true one plus zero-mean Gaussian noise.

    .. pydrake_system::

        name: SensorNoise
        input_ports:
        - body_state
        output_ports:
        - body_state

    - ``body_state`` input (12): the true [rpy, p_WCom, w_WB, v_WCom] (see `BodyState`).
    - ``body_state`` output (12): the same plus independent noise on each of roll, pitch, yaw
      (``rpy_std``, rad), on each world-frame component of w_WB (``angular_velocity_std``, rad/s)
      and of v_WCom (``velocity_std``, m/s); the position passes through. The same port name as
      `BodyState`'s, so the system goes between it and the MPC and regressor unchanged.

    The noise is held over each MPC period: for ``k·period ≤ t < (k + 1)·period`` it is the sample
    of tick k, a pure function of (``random_seed``, k) (see `drake_a1.tick_random`), and the
    output is ``body_state + noise(seed, k)`` with direct feedthrough. Why not a sample in discrete
    state redrawn by a periodic event: Drake computes every discrete update at a time from the same
    pre-update context, so the MPC and the regressor ticking at ``k·period`` would read the sample
    drawn at the previous tick (and the first tick the initial value), and the draws would depend
    on the event schedule. A function of the tick needs no state, is the same however often and in
    whatever order the port is evaluated, and makes equal seeds give equal runs. The output's
    cache (it depends on the input and the time only) means the MPC and the regressor, which read
    it from the same context at each tick, draw the sample once: one generator (~30 µs) per tick.
    """

    def __init__(self, config: SensorNoiseConfig, period: float, random_seed: int):
        super().__init__()
        check_sensor_noise(config)
        if not period > 0:
            raise ValueError(f"sensor noise period = {period!r}: must be > 0 (s)")
        self._config = config
        self._period = period
        self._seed = random_seed
        std = np.zeros(STATE_SIZE)
        std[_RPY_ROWS] = config.rpy_std
        std[_ANGULAR_VELOCITY_ROWS] = config.angular_velocity_std
        std[_VELOCITY_ROWS] = config.velocity_std
        self._std = std
        self._input_port = self.DeclareVectorInputPort("body_state", STATE_SIZE)
        self._output_port = self.DeclareVectorOutputPort(
            "body_state", STATE_SIZE, self._calc_body_state,
            prerequisites_of_calc={self._input_port.ticket(), self.time_ticket()})

    def get_body_state_input_port(self):
        return self._input_port

    def get_body_state_output_port(self):
        return self._output_port

    def standard_deviations(self) -> np.ndarray:
        """(12,) the noise's standard deviation on each body-state row (0 on the position)."""
        return self._std.copy()

    def noise(self, tick: int) -> np.ndarray:
        """(12,) the noise added over MPC tick `tick` (zero on the position)."""
        noise = np.zeros(STATE_SIZE)
        draws = tick_generator(self._seed, SENSOR_NOISE_STREAM, tick).standard_normal(len(_NOISY_ROWS))
        noise[_NOISY_ROWS] = self._std[_NOISY_ROWS] * draws
        return noise

    def _calc_body_state(self, context, output: BasicVector):
        tick = tick_index(context.get_time(), self._period)
        output.SetFromVector(np.asarray(self._input_port.Eval(context)) + self.noise(tick))
