"""GaitScheduler: which feet are on the ground, now and over the MPC horizon."""

from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector

from drake_a1.clock import tick_and_fraction
from drake_a1.config import GaitConfig
from drake_a1.validation import check_gait, check_whole_multiple
from drake_a1.model import LEGS
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem



class GaitScheduler(WitnessFreeLeafSystem):
    """A periodic contact schedule on the MPC's clock.

    .. pydrake_system::

        name: GaitScheduler
        output_ports:
        - contact
        - contact_horizon
        - swing_phase
        - swing_windows

    - ``contact`` (4): 1.0 for a foot in stance now, 0.0 in swing (FR FL RR RL).
    - ``contact_horizon`` (N × 4, row-major by step): the flags of the MPC step that contains now and
      the N − 1 steps after it.
    - ``swing_phase`` (4): for a swing foot the elapsed fraction of its swing in [0, 1); 0 in stance.
    - ``swing_windows`` (4 × 2, leg after leg): for a foot in swing during the current MPC step,
      when its swing began and when it ends, s; ``[inf, inf]`` for a foot in stance. A foot swings
      at time t of the step when ``start <= t``, at phase ``(t − start) / (end − start)``: the same
      schedule as ``contact`` and ``swing_phase`` (to rounding). It is state, latched at every MPC
      tick (and at initialization), so reading it costs the 500 Hz leg controller no Python call.

    In the cycle of P = period / mpc_period ticks, leg i is in stance while
    ``(n − n_start − offset_i·P) mod P < duty·P`` for the integer MPC tick n, so every switch falls
    on an MPC tick. Before ``start_time`` (and always for ``stand``) all feet are down. (A swing
    under way at the start, possible with some phase offsets, has the window it would have had.)
    """

    def __init__(self, config: GaitConfig, mpc_period: float, horizon: int):
        super().__init__()
        check_gait(config)
        self._config = config
        self._mpc_period = mpc_period
        self._horizon = horizon
        self._period_ticks = check_whole_multiple("gait.period", config.period, "mpc.period", mpc_period)
        self._stance_ticks = round(config.duty * self._period_ticks)
        if not 0 < self._stance_ticks < self._period_ticks:
            raise ValueError(f"gait.duty = {config.duty} leaves no stance or no swing tick in "
                             f"{self._period_ticks} ticks")
        self._offset_ticks = np.array([round(o * self._period_ticks) for o in config.phase_offsets])
        self._start_tick = round(config.start_time / mpc_period)
        # `phase_ticks` over one cycle once the gait runs, tabulated for the outputs: the swing phase
        # at tick k of the cycle is start[k] + rate[k] · (fraction of the tick), and the contact
        # horizon from tick k is a row (its first four flags are the contact now).
        cycle_phase = self.phase_ticks(self._start_tick + np.arange(self._period_ticks))
        swing_ticks = self._period_ticks - self._stance_ticks
        in_swing = cycle_phase >= self._stance_ticks
        self._cycle_swing_start = np.where(in_swing, (cycle_phase - self._stance_ticks) / swing_ticks, 0.0)
        self._cycle_swing_rate = np.where(in_swing, 1.0 / swing_ticks, 0.0)
        self._cycle_horizon = np.array([self.contact_at(self._start_tick + k + np.arange(horizon)).ravel()
                                        for k in range(self._period_ticks)], dtype=float)
        self._all_stance = np.ones(len(LEGS))
        self._no_swing = np.zeros(len(LEGS))
        n = len(LEGS)
        time_only = {self.time_ticket()}
        self._contact_port = self.DeclareVectorOutputPort(
            "contact", n, self._calc_contact, prerequisites_of_calc=time_only)
        self._horizon_port = self.DeclareVectorOutputPort(
            "contact_horizon", horizon * n, self._calc_contact_horizon, prerequisites_of_calc=time_only)
        self._swing_port = self.DeclareVectorOutputPort(
            "swing_phase", n, self._calc_swing_phase, prerequisites_of_calc=time_only)
        self._windows_index = self.DeclareDiscreteState(self.swing_windows_at(0))
        self.DeclarePeriodicDiscreteUpdateEvent(mpc_period, 0.0, self._latch_windows)
        self.DeclareInitializationDiscreteUpdateEvent(self._latch_windows)
        self._windows_port = self.DeclareStateOutputPort("swing_windows", self._windows_index)

    def get_contact_output_port(self):
        return self._contact_port

    def get_contact_horizon_output_port(self):
        return self._horizon_port

    def get_swing_phase_output_port(self):
        return self._swing_port

    def get_swing_windows_output_port(self):
        return self._windows_port

    def swing_duration(self) -> float:
        """Length of one swing, s."""
        return (self._period_ticks - self._stance_ticks) * self._mpc_period

    def stance_duration(self) -> float:
        """Length of one stance, s."""
        return self._stance_ticks * self._mpc_period

    def tick(self, time: float) -> tuple[int, float]:
        """The MPC tick containing `time` and the elapsed fraction of it (`drake_a1.clock`)."""
        return tick_and_fraction(time, self._mpc_period)

    def phase_ticks(self, ticks: np.ndarray) -> np.ndarray:
        """(len(ticks), 4) position of each leg in its cycle, in ticks; −1 while all feet are down."""
        ticks = np.asarray(ticks).reshape(-1, 1)
        phase = np.mod(ticks - self._start_tick - self._offset_ticks.reshape(1, -1), self._period_ticks)
        if self._config.kind == "stand":
            return np.full(phase.shape, -1)
        return np.where(ticks < self._start_tick, -1, phase)

    def contact_at(self, ticks: np.ndarray) -> np.ndarray:
        """(len(ticks), 4) stance flags (bool) at the given integer ticks."""
        phase = self.phase_ticks(ticks)
        return phase < self._stance_ticks

    def swing_windows_at(self, n: int) -> np.ndarray:
        """(8,) the ``swing_windows`` of MPC tick n (see the class): per leg [start, end], s."""
        windows = np.full((len(LEGS), 2), np.inf)
        if self._gait_running(n):
            phase = self.phase_ticks([n])[0]
            start = n - (phase - self._stance_ticks)  # the tick its swing began, for a leg in swing
            swing = phase >= self._stance_ticks
            windows[swing, 0] = start[swing] * self._mpc_period
            windows[swing, 1] = (start[swing] + self._period_ticks - self._stance_ticks) * self._mpc_period
        return windows.ravel()

    def _latch_windows(self, context, discrete_state):
        n, _ = self.tick(context.get_time())
        discrete_state.get_mutable_value(self._windows_index)[:] = self.swing_windows_at(n)

    def _calc_contact(self, context, output: BasicVector):
        n, _ = self.tick(context.get_time())
        if self._gait_running(n):
            output.SetFromVector(self._cycle_horizon[(n - self._start_tick) % self._period_ticks, :len(LEGS)])
        else:
            output.SetFromVector(self._all_stance)

    def _gait_running(self, n: int) -> bool:
        return self._config.kind != "stand" and n >= self._start_tick

    def _calc_contact_horizon(self, context, output: BasicVector):
        n, _ = self.tick(context.get_time())
        if self._gait_running(n):
            output.SetFromVector(self._cycle_horizon[(n - self._start_tick) % self._period_ticks])
        else:
            output.SetFromVector(self.contact_at(np.arange(n, n + self._horizon)).astype(float).ravel())

    def _calc_swing_phase(self, context, output: BasicVector):
        n, fraction = self.tick(context.get_time())
        if self._gait_running(n):
            k = (n - self._start_tick) % self._period_ticks
            output.SetFromVector(self._cycle_swing_start[k] + fraction * self._cycle_swing_rate[k])
        else:
            output.SetFromVector(self._no_swing)
