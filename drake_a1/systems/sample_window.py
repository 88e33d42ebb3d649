"""SampleWindow: the last seconds of residual samples, a ring buffer in a system's discrete state.

The window estimators (`WindowMean`, `PeriodicFit`, `AdaptiveFit`) keep their samples here, each
stamped by `sample_time`.
"""

from __future__ import annotations

import numpy as np
from pydrake.common.containers import namedview
from pydrake.systems.framework import DiscreteValues, LeafSystem

from drake_a1.srb_model import WRENCH_SIZE

# The ring buffer's bookkeeping: how many samples it holds and the slot the next one goes to.
Ring = namedview("Ring", ["count", "head"])


def sample_time(now: float, mpc_period: float) -> float:
    """The time a sample read at the MPC tick `now` is stamped with, s: the middle of the interval
    that ends then (the sample is the mean wrench over it)."""
    return now - 0.5 * mpc_period


class SampleWindow:
    """The last ``duration`` s of samples (6,) and their times, in the discrete state of `system`:
    a ring buffer of ``round(duration / mpc_period)`` slots (at least one).

    Declares three discrete-state groups on `system` when made (times, samples, `Ring`); every
    method takes the system's ``DiscreteValues`` (an update's, updated in place, or a context's).
    """

    def __init__(self, system: LeafSystem, duration: float, mpc_period: float):
        self.capacity = max(1, int(round(duration / mpc_period)))
        self._period = mpc_period
        self._times_index = system.DeclareDiscreteState(self.capacity)
        self._samples_index = system.DeclareDiscreteState(self.capacity * WRENCH_SIZE)
        self._ring_index = system.DeclareDiscreteState(len(Ring.get_fields()))

    def push(self, state: DiscreteValues, now: float, sample: np.ndarray) -> float | None:
        """Adds `sample` read at the tick `now`, stamped `sample_time(now)`, over the oldest when
        the window is full; returns its time stamp, or None (and adds nothing) if it is not finite."""
        if not np.all(np.isfinite(sample)):
            return None
        times = state.get_mutable_value(self._times_index)
        samples = state.get_mutable_value(self._samples_index)
        ring = Ring(state.get_mutable_value(self._ring_index))
        head = int(ring.head)
        times[head] = sample_time(now, self._period)
        samples[WRENCH_SIZE * head:WRENCH_SIZE * (head + 1)] = sample
        ring.count, ring.head = min(int(ring.count) + 1, self.capacity), (head + 1) % self.capacity
        return times[head]

    def samples(self, state: DiscreteValues) -> tuple[np.ndarray, np.ndarray]:
        """The window's (times (n,), samples (n, 6)) in time order (copies)."""
        ring = Ring(state.get_value(self._ring_index))
        count, head = int(ring.count), int(ring.head)
        order = (np.arange(head - count, head)) % self.capacity
        return (state.get_value(self._times_index)[order],
                state.get_value(self._samples_index).reshape(self.capacity, WRENCH_SIZE)[order])

    def keep_recent(self, state: DiscreteValues, times: np.ndarray, duration: float) -> None:
        """Drops the samples older than `duration` s before the newest; `times`: the window's times
        (`samples`) now."""
        ring = Ring(state.get_mutable_value(self._ring_index))
        ring.count = int(np.sum(times >= times[-1] - duration))
