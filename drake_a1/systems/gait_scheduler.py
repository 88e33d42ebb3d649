"""GaitScheduler: which feet are on the ground, now and over the MPC horizon."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.systems.framework import BasicVector

from drake_a1.clock import tick_and_fraction, whole_ticks
from drake_a1.config import CommandSegment, GaitConfig
from drake_a1.validation import check_gait, check_gait_clock
from drake_a1.model import LEGS
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem


@dataclass(frozen=True)
class GaitEpoch:
    """One gait of the schedule, from its first MPC tick on, in ticks."""

    start: int  # its first tick (a stride boundary of the gait before it)
    period: int  # ticks per cycle (1 for a stand, which has no stride)
    stance: int  # stance ticks per cycle (`period` for a stand)
    offsets: tuple[int, ...]  # each leg's touchdown tick in the cycle, FR FL RR RL
    kind: str

    @property
    def standing(self) -> bool:
        return self.kind == "stand"


def gait_epoch(config: GaitConfig, start: int, mpc_period: float, field: str = "gait") -> GaitEpoch:
    """The `GaitEpoch` of `config` beginning at tick `start` (ValueError for a gait off the clock)."""
    check_gait(config, field)
    if config.kind == "stand":
        return GaitEpoch(start, 1, 1, (0,) * len(LEGS), "stand")
    definition = config.definition()
    period = check_gait_clock(config, mpc_period, field)
    offsets = tuple(round(offset * period) for offset in definition.phase_offsets)
    return GaitEpoch(start, period, round(definition.duty * period), offsets, config.kind)


def gait_epochs(config: GaitConfig, mpc_period: float, segments: Sequence[CommandSegment] = ()) -> list[GaitEpoch]:
    """The gaits of a run in order: `config` from its start tick, then each segment's gait from the
    first stride boundary of the gait running then at or after the segment's start (a stand's:
    the segment's first tick). A gait due before the previous one has begun replaces it."""
    epochs = [gait_epoch(config, round(config.start_time / mpc_period), mpc_period)]
    segment_start = 0.0
    for i, segment in enumerate(segments):
        if segment.gait is not None:
            tick = whole_ticks(segment_start, mpc_period) if segment_start > 0.0 else 0
            if tick is None:  # a start between ticks: the next tick
                tick = int(np.ceil(segment_start / mpc_period))
            last = epochs[-1]
            tick = max(tick, last.start)
            boundary = last.start + -(-(tick - last.start) // last.period) * last.period
            epoch = gait_epoch(segment.gait, boundary, mpc_period, f"command.segments[{i}].gait")
            if boundary == last.start:
                epochs[-1] = epoch
            else:
                epochs.append(epoch)
        segment_start += segment.duration
    return epochs


class GaitScheduler(WitnessFreeLeafSystem):
    """A contact schedule on the MPC's clock: a gait, or a gait per command segment.

    .. pydrake_system::

        name: GaitScheduler
        output_ports:
        - contact
        - contact_horizon
        - swing_phase
        - swing_windows
        - step_durations

    - ``contact`` (4): 1.0 for a foot in stance now, 0.0 in swing (FR FL RR RL).
    - ``contact_horizon`` (N × 4, row-major by step): the flags of the MPC step that contains now and
      the N − 1 steps after it; a gait switch within the horizon shows in it.
    - ``swing_phase`` (4): for a swing foot the elapsed fraction of its swing in [0, 1); 0 in stance.
    - ``swing_windows`` (4 × 2, leg after leg): for a foot in swing during the current MPC step,
      when its swing began and when it ends, s; ``[inf, inf]`` for a foot in stance. A foot swings
      at time t of the step when ``start <= t``, at phase ``(t − start) / (end − start)``: the same
      schedule as ``contact`` and ``swing_phase`` (to rounding). It is state, latched at every MPC
      tick (and at initialization), so reading it costs the 500 Hz leg controller no Python call.
    - ``step_durations`` (4 × 2, leg after leg): the length of each leg's current (or next) swing
      and of the stance that follows it, s (latched with ``swing_windows``): the leg controller's
      and the MPC's footholds. A stance in a stand counts 0 (no stride: the foot lands under its
      hip); a leg that never swings again has the first stepping gait's swing length.

    In the cycle of P ticks of a gait that begins at tick n₀, leg i is in stance while
    ``(n − n₀ − offset_i·P) mod P < duty·P`` for the integer MPC tick n, so every switch falls
    on an MPC tick. Before ``start_time`` and in a stand all feet are down. A segment's gait
    begins at the end of the running cycle at or after the segment's start (`gait_epochs`), and a
    swing lasts from the tick its foot lifts off to the tick it touches down, across a switch too.
    """

    def __init__(self, config: GaitConfig, mpc_period: float, horizon: int,
                 segments: Sequence[CommandSegment] = ()):
        super().__init__()
        self._config = config
        self._mpc_period = mpc_period
        self._horizon = horizon
        self._epochs = gait_epochs(config, mpc_period, segments)
        self._epoch_starts = np.array([epoch.start for epoch in self._epochs])
        # The first gait's swing and stance (in a schedule of stands only, a swing of one tick that
        # no leg makes).
        stepping = [epoch for epoch in self._epochs if not epoch.standing] or [GaitEpoch(0, 2, 1, (0,) * 4, "")]
        self._swing_ticks = stepping[0].period - stepping[0].stance
        self._stance_ticks = 0 if self._epochs[0].standing else self._epochs[0].stance
        # The schedule tabulated up to two cycles of the last gait past its start; later ticks fold
        # back by whole cycles of it into the second one (`_fold`).
        last = self._epochs[-1]
        self._fold_from = last.start + last.period
        table = np.arange(last.start + 3 * last.period + horizon + 1)
        self._contact = self.contact_at(table)
        self._swing_start, self._swing_end, self._next_liftoff = _swing_runs(self._contact)
        # Per tick of the table: each leg's swing [start, end] in ticks and whether it swings (for
        # `swing_windows_at`), and its ``step_durations`` (`_step_durations_table`): the latch at
        # every MPC tick is then a look-up.
        self._swing_runs = np.stack([self._swing_start, self._swing_end], axis=-1)
        self._swinging = ~self._contact[:, :, None]
        self._step_durations = self._step_durations_table()
        n = len(LEGS)
        time_only = {self.time_ticket()}
        self._contact_port = self.DeclareVectorOutputPort(
            "contact", n, self._calc_contact, prerequisites_of_calc=time_only)
        self._horizon_port = self.DeclareVectorOutputPort(
            "contact_horizon", horizon * n, self._calc_contact_horizon, prerequisites_of_calc=time_only)
        self._swing_port = self.DeclareVectorOutputPort(
            "swing_phase", n, self._calc_swing_phase, prerequisites_of_calc=time_only)
        self._windows_index = self.DeclareDiscreteState(self.swing_windows_at(0))
        self._durations_index = self.DeclareDiscreteState(self.step_durations_at(0))
        self.DeclarePeriodicDiscreteUpdateEvent(mpc_period, 0.0, self._latch_windows)
        self.DeclareInitializationDiscreteUpdateEvent(self._latch_windows)
        self._windows_port = self.DeclareStateOutputPort("swing_windows", self._windows_index)
        self._durations_port = self.DeclareStateOutputPort("step_durations", self._durations_index)

    def get_contact_output_port(self):
        return self._contact_port

    def get_contact_horizon_output_port(self):
        return self._horizon_port

    def get_swing_phase_output_port(self):
        return self._swing_port

    def get_swing_windows_output_port(self):
        return self._windows_port

    def get_step_durations_output_port(self):
        return self._durations_port

    def epochs(self) -> list[GaitEpoch]:
        """The gaits of the schedule, in order, with the tick each begins at."""
        return list(self._epochs)

    def swing_duration(self) -> float:
        """Length of one swing of the first gait that steps, s."""
        return self._swing_ticks * self._mpc_period

    def stance_duration(self) -> float:
        """Length of one stance of the first gait, s (0 for a stand)."""
        return self._stance_ticks * self._mpc_period

    def tick(self, time: float) -> tuple[int, float]:
        """The MPC tick containing `time` and the elapsed fraction of it (`drake_a1.clock`)."""
        return tick_and_fraction(time, self._mpc_period)

    def phase_ticks(self, ticks: np.ndarray) -> np.ndarray:
        """(len(ticks), 4) position of each leg in its gait's cycle, in ticks; −1 while all feet are down."""
        ticks = np.asarray(ticks, dtype=np.int64).reshape(-1)
        phase = np.full((ticks.size, len(LEGS)), -1, dtype=np.int64)
        which = np.searchsorted(self._epoch_starts, ticks, side="right") - 1
        for index, epoch in enumerate(self._epochs):
            rows = which == index
            if epoch.standing or not np.any(rows):
                continue
            offsets = np.asarray(epoch.offsets).reshape(1, -1)
            phase[rows] = np.mod(ticks[rows].reshape(-1, 1) - epoch.start - offsets, epoch.period)
        return phase

    def contact_at(self, ticks: np.ndarray) -> np.ndarray:
        """(len(ticks), 4) stance flags (bool) at the given integer ticks."""
        ticks = np.asarray(ticks, dtype=np.int64).reshape(-1)
        phase = self.phase_ticks(ticks)
        which = np.searchsorted(self._epoch_starts, ticks, side="right") - 1
        stance = np.array([epoch.stance for epoch in self._epochs])[np.maximum(which, 0)].reshape(-1, 1)
        return (phase < 0) | (phase < stance)

    def _fold(self, n: int) -> tuple[int, int]:
        """(a tick of the table with the same schedule around it as tick n, n minus it)."""
        if n < self._fold_from:
            return n, 0
        period = self._epochs[-1].period
        folded = self._fold_from + (n - self._fold_from) % period
        return folded, n - folded

    def swing_windows_at(self, n: int) -> np.ndarray:
        """(8,) the ``swing_windows`` of MPC tick n (see the class): per leg [start, end], s."""
        k, shift = self._fold(n)
        return np.where(self._swinging[k], (self._swing_runs[k] + shift) * self._mpc_period, np.inf).ravel()

    def step_durations_at(self, n: int) -> np.ndarray:
        """(8,) the ``step_durations`` of MPC tick n (see the class): per leg [swing, stance], s."""
        return self._step_durations[self._fold(n)[0]].copy()

    def _step_durations_table(self) -> np.ndarray:
        """(table ticks, 8) the ``step_durations`` of each tick of the table: per leg, the swing under
        way or the next one, from its liftoff to its touchdown, and the stance of the gait it lands
        in (0 in a stand); a leg with no swing ahead has the first stepping gait's swing and 0."""
        legs = np.arange(len(LEGS))
        liftoff = np.where(self._contact, self._next_liftoff, self._swing_start)
        ahead = liftoff >= 0
        touchdown = self._swing_end[np.maximum(liftoff, 0), legs]
        landing = np.maximum(np.searchsorted(self._epoch_starts, touchdown, side="right") - 1, 0)
        stances = np.array([0 if epoch.standing else epoch.stance for epoch in self._epochs])[landing]
        durations = np.stack([np.where(ahead, touchdown - liftoff, self._swing_ticks), np.where(ahead, stances, 0)],
                             axis=-1)
        return durations.reshape(len(durations), 2 * len(LEGS)) * self._mpc_period

    def _latch_windows(self, context, discrete_state):
        n, _ = self.tick(context.get_time())
        discrete_state.get_mutable_value(self._windows_index)[:] = self.swing_windows_at(n)
        discrete_state.get_mutable_value(self._durations_index)[:] = self.step_durations_at(n)

    def _calc_contact(self, context, output: BasicVector):
        k, _ = self._fold(self.tick(context.get_time())[0])
        output.SetFromVector(self._contact[k])

    def _calc_contact_horizon(self, context, output: BasicVector):
        k, _ = self._fold(self.tick(context.get_time())[0])
        output.SetFromVector(self._contact[k:k + self._horizon].ravel())

    def _calc_swing_phase(self, context, output: BasicVector):
        n, fraction = self.tick(context.get_time())
        k, _ = self._fold(n)
        swing = ~self._contact[k]
        length = np.where(swing, self._swing_end[k] - self._swing_start[k], 1)
        output.SetFromVector(np.where(swing, (k - self._swing_start[k]) / length + fraction * (1.0 / length), 0.0))


def _swing_runs(contact: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per tick and leg of a (T, 4) stance table: the first tick of the swing under way and the tick
    it ends (its touchdown; T if not in the table), for a swinging tick; the first swinging tick
    at or after it (−1 if none in the table)."""
    ticks = contact.shape[0]
    index = np.arange(ticks).reshape(-1, 1)
    swing = ~contact
    lifts_off = swing & np.vstack([np.ones((1, contact.shape[1]), dtype=bool), contact[:-1]])
    start = np.maximum.accumulate(np.where(lifts_off, index, 0), axis=0)
    end = np.minimum.accumulate(np.where(contact, index, ticks)[::-1], axis=0)[::-1]
    next_liftoff = np.minimum.accumulate(np.where(swing, index, ticks)[::-1], axis=0)[::-1]
    return start, end, np.where(next_liftoff == ticks, -1, next_liftoff)
