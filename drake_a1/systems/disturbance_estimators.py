"""The disturbance estimators: from the regressor's residual samples (paper eq. 10) to the wrench
the MPC expects over its horizon. One block per controller: `WindowMean` ("static"), `PeriodicFit`
("periodic"), `LowPassObserver` ("observer"); `AdaptiveFit` ("adaptive") is in
`drake_a1.systems.adaptive_fit`. The layout of their ``parameters`` and its evaluation are here.
"""

from __future__ import annotations

import time

import numpy as np
from pydrake.systems.framework import BasicVector, DiscreteValues

from drake_a1.estimator_config import ObserverEstimator, PeriodicEstimator, StaticEstimator
from drake_a1.periodic_fit import fit_sinusoids
from drake_a1.srb_model import WRENCH_SIZE
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem
from drake_a1.systems.sample_window import SampleWindow
from drake_a1.validation import check_observer_estimator, check_periodic_estimator, check_static_estimator

PARAMETERS_PER_AXIS = 4  # offset, amplitude, frequency, phase


class DisturbanceEstimator(WitnessFreeLeafSystem):
    """The base of the estimators: the ``sample`` input, the ``parameters`` in discrete state and
    the ``disturbance`` forecast from them, an update at every MPC tick (period ``mpc_period``,
    and as a forced update).

    At each tick the update reads ``sample``, the regressor's sample of the interval that ends
    then (NaN when there is none), and writes new parameters (`_update` of the subclass). Outputs,
    from the parameters in state and the current time:

    - ``disturbance`` (N × 6): ``offset + amplitude sin(2 pi f t + phase)`` of each axis at the
      middle of each of the N MPC steps that start now (steps from ``_preview_steps`` on hold the
      value of the step before), times ``_output_mask`` (1 on the axes fed to the MPC); 0 where
      not finite.
    - ``parameters`` (6 × 4): per axis (fx fy fz tx ty tz) offset, amplitude, frequency (Hz),
      phase (rad at t = 0); amplitude 0 where no sinusoid is kept. Zero before the first sample.
    """

    def __init__(self, mpc_period: float, horizon: int):
        super().__init__()
        self._dt = mpc_period
        self._horizon = horizon
        self._output_mask = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
        self._preview_steps = horizon
        self._update_times: list[float] = []
        self._sample_port = self.DeclareVectorInputPort("sample", WRENCH_SIZE)
        self._parameters_index = self.DeclareDiscreteState(WRENCH_SIZE * PARAMETERS_PER_AXIS)
        self.DeclarePeriodicDiscreteUpdateEvent(mpc_period, 0.0, self._timed_update)
        self.DeclareForcedDiscreteUpdateEvent(self._timed_update)
        self._disturbance_port = self.DeclareVectorOutputPort(
            "disturbance", horizon * WRENCH_SIZE, self._calc_disturbance,
            prerequisites_of_calc={self.xd_ticket(), self.time_ticket()})
        self._parameters_port = self.DeclareStateOutputPort("parameters", self._parameters_index)

    def get_sample_input_port(self):
        return self._sample_port

    def get_disturbance_output_port(self):
        return self._disturbance_port

    def get_parameters_output_port(self):
        return self._parameters_port

    def update_times(self) -> np.ndarray:
        """Wall time of every update so far, s. A diagnostic, not state."""
        return np.array(self._update_times)

    def _timed_update(self, context, discrete_state: DiscreteValues):
        start = time.perf_counter()
        # The discrete state arrives holding the current values: it is updated in place.
        self._update(context, discrete_state, np.asarray(self._sample_port.Eval(context)))
        self._update_times.append(time.perf_counter() - start)

    def _update(self, context, discrete_state: DiscreteValues, sample: np.ndarray) -> None:
        raise NotImplementedError

    def _set_parameters(self, discrete_state: DiscreteValues, parameters: np.ndarray) -> None:
        discrete_state.get_mutable_vector(self._parameters_index).SetFromVector(parameters.ravel())

    def _calc_disturbance(self, context, output: BasicVector):
        parameters = context.get_discrete_state(self._parameters_index).get_value()
        output.SetFromVector(predicted_wrench(parameters, context.get_time(), self._horizon, self._dt,
                                              self._output_mask, self._preview_steps))


class _WindowEstimator(DisturbanceEstimator):
    """An estimator that keeps the last ``window`` s of finite samples (`SampleWindow`)."""

    def __init__(self, window: float, mpc_period: float, horizon: int):
        super().__init__(mpc_period, horizon)
        self._window = SampleWindow(self, window, mpc_period)

    def window_samples(self, context) -> tuple[np.ndarray, np.ndarray]:
        """The window's (times (n,), samples (n, 6)) in time order."""
        return self._window.samples(context.get_discrete_state())


class WindowMean(_WindowEstimator):
    """Controller "static": the mean of the window's samples per axis, held over the horizon
    (forces only, unless ``compensate_torque``).

    .. pydrake_system::

        name: WindowMean
        input_ports:
        - sample
        output_ports:
        - disturbance
        - parameters

    Constructor: the `StaticEstimator` config, ``mpc_period`` (s), ``horizon`` (steps).
    """

    def __init__(self, config: StaticEstimator, mpc_period: float, horizon: int):
        check_static_estimator(config)
        super().__init__(config.window, mpc_period, horizon)
        if config.compensate_torque:
            self._output_mask = np.ones(WRENCH_SIZE)

    def _update(self, context, discrete_state, sample):
        self._window.push(discrete_state, context.get_time(), sample)
        _, samples = self._window.samples(discrete_state)
        parameters = np.zeros((WRENCH_SIZE, PARAMETERS_PER_AXIS))
        if len(samples):
            parameters[:, 0] = samples.mean(axis=0)
        self._set_parameters(discrete_state, parameters)


class LowPassObserver(DisturbanceEstimator):
    """Controller "observer": each sample through a first-order low-pass of time constant
    ``time_constant``, ``e += a (w* − e)`` with ``a = dt / (tau + dt)`` (e is 0 before the first
    sample), held over the horizon as the offset of ``parameters`` (forces only, unless
    ``compensate_torque``). No window.

    .. pydrake_system::

        name: LowPassObserver
        input_ports:
        - sample
        output_ports:
        - disturbance
        - parameters

    Constructor: the `ObserverEstimator` config, ``mpc_period`` (s), ``horizon`` (steps).
    """

    def __init__(self, config: ObserverEstimator, mpc_period: float, horizon: int):
        check_observer_estimator(config)
        super().__init__(mpc_period, horizon)
        if config.compensate_torque:
            self._output_mask = np.ones(WRENCH_SIZE)
        self._gain = mpc_period / (config.time_constant + mpc_period)
        self._estimate_index = self.DeclareDiscreteState(WRENCH_SIZE)

    def _update(self, context, discrete_state, sample):
        estimate = discrete_state.get_mutable_value(self._estimate_index)
        if np.all(np.isfinite(sample)):
            estimate += self._gain * (sample - estimate)
        parameters = np.zeros((WRENCH_SIZE, PARAMETERS_PER_AXIS))
        parameters[:, 0] = estimate
        self._set_parameters(discrete_state, parameters)


class PeriodicFit(_WindowEstimator):
    """Controller "periodic": per axis, an offset-plus-sinusoid fit of the window (see
    `drake_a1.periodic_fit`), kept only where its F statistic reaches ``min_f_statistic``,
    otherwise the window mean; forecast over the whole horizon.

    .. pydrake_system::

        name: PeriodicFit
        input_ports:
        - sample
        output_ports:
        - disturbance
        - parameters

    The forces are fitted; the torques too with ``compensate_torque``, which also feeds them to the
    MPC. The frequency is searched in [``min_frequency``, ``max_frequency``]. Until the window holds
    ``min_fit_duration`` s of samples the parameters are the window mean.

    Constructor: the `PeriodicEstimator` config, ``mpc_period`` (s), ``horizon`` (steps).
    """

    def __init__(self, config: PeriodicEstimator, mpc_period: float, horizon: int):
        self._check_config(config)
        super().__init__(config.window, mpc_period, horizon)
        self._config = config
        self._min_fit_samples = int(round(config.min_fit_duration / mpc_period))
        self._fit_axes = range(WRENCH_SIZE if config.compensate_torque else 3)
        # The F statistic each axis's sinusoid must reach.
        self._f_thresholds = np.full(WRENCH_SIZE, config.min_f_statistic)
        # Per axis, samples per block of the F test (`drake_a1.periodic_fit.fit_sinusoids`); 1: the samples.
        self._significance_blocks = np.ones(WRENCH_SIZE, dtype=np.int64)
        self._output_mask = np.array([1.0] * 3 + [1.0 if config.compensate_torque else 0.0] * 3)

    def _check_config(self, config) -> None:
        check_periodic_estimator(config)

    def _update(self, context, discrete_state, sample):
        self._window.push(discrete_state, context.get_time(), sample)
        self._set_parameters(discrete_state, self._fit(*self._window.samples(discrete_state)))

    def _lowest_frequency(self, times: np.ndarray, periods: float) -> float:
        """The low end of the band searched on a window of these `times` (`periods`: see `AdaptiveFit`)."""
        return self._config.min_frequency

    def _fit(self, times: np.ndarray, samples: np.ndarray, periods: float = 0.5, axes=None) -> np.ndarray:
        """The (6, 4) parameters of these samples: the mean, and from ``min_fit_duration`` s of them
        on the sinusoid of each of `axes` (default: the fitted axes) where it is kept."""
        parameters = np.zeros((WRENCH_SIZE, PARAMETERS_PER_AXIS))
        if len(samples) == 0:
            return parameters
        parameters[:, 0] = samples.mean(axis=0)
        if len(samples) < self._min_fit_samples:
            return parameters
        low = self._lowest_frequency(times, periods)
        axes = self._fit_axes if axes is None else axes  # (each axis's fit is of its own column alone)
        fits = fit_sinusoids(times, samples[:, axes], low, self._config.max_frequency, self._f_thresholds[axes],
                             significance_block=self._significance_blocks[axes])
        for axis, fit in zip(axes, fits):
            if fit.amplitude > 0:
                parameters[axis] = fit.as_array()
        return parameters


def predicted_wrench(parameters: np.ndarray, time: float, horizon: int, dt: float, mask: np.ndarray,
                     preview_steps: int | None = None) -> np.ndarray:
    """(horizon · 6,) the fitted ``offset + amplitude sin(2 pi f t + phase)`` of each axis at the
    middles of the horizon's steps from `time`, times `mask`, row-major by step; 0 where not finite.
    Steps from `preview_steps` on (default: none) hold the value of the step before."""
    steps = np.arange(horizon) if preview_steps is None else np.minimum(np.arange(horizon), preview_steps - 1)
    wrench = wrench_at(parameters, time + (steps + 0.5) * dt) * mask
    return np.where(np.isfinite(wrench), wrench, 0.0).ravel()


# From this many times on, `wrench_at` skips the sines of the axes that keep no sinusoid (below, the
# checks cost more than those sines).
_SINES_WORTH_SKIPPING = 64


def wrench_at(parameters: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(len(times), 6) the fitted ``offset + amplitude sin(2 pi f t + phase)`` of each axis at `times`.

    An axis of frequency 0 and phase +0 (one that keeps no sinusoid: most of them) has the sine's
    argument +0 at every finite time, so its value is ``offset + amplitude · 0`` exactly: on a
    window of samples, where the sines are most of the cost, it is computed so, without them.
    """
    offset, amplitude, frequency, phase = np.asarray(parameters).reshape(WRENCH_SIZE, PARAMETERS_PER_AXIS).T
    t = np.asarray(times, dtype=float)
    with np.errstate(invalid="ignore", over="ignore"):
        if len(t) < _SINES_WORTH_SKIPPING:
            return offset + amplitude * np.sin(2 * np.pi * (t[:, None] * frequency) + phase)
        moving = (frequency != 0.0) | (phase != 0.0) | np.signbit(phase)
        if moving.all() or not np.isfinite(t).all():
            return offset + amplitude * np.sin(2 * np.pi * (t[:, None] * frequency) + phase)
        wrench = np.empty((len(t), WRENCH_SIZE))
        wrench[:] = offset + amplitude * 0.0
        for axis in np.flatnonzero(moving):
            wrench[:, axis] = offset[axis] + amplitude[axis] * np.sin(2 * np.pi * (t * frequency[axis]) + phase[axis])
        return wrench


def estimates_at_ticks(parameters: np.ndarray, times: np.ndarray, second_term: np.ndarray | None = None
                       ) -> np.ndarray:
    """(6, m) the estimate of each axis at each of `times` (m,), from the ``parameters`` logged at
    those ticks ((24, m), as `parameters` is laid out): ``offset + amplitude sin(2 pi f t + phase)``,
    plus the ``second_term`` logged at the same ticks (`AdaptiveFit`'s second sinusoid) when it is
    given and of the same shape (an estimator without one logs none). NaN where no parameters
    are given (a run without an estimator logs none)."""
    def at(logged):
        offset, amplitude, frequency, phase = np.asarray(logged).reshape(WRENCH_SIZE, PARAMETERS_PER_AXIS, -1
                                                                         ).transpose(1, 0, 2)
        return offset + amplitude * np.sin(2 * np.pi * frequency * np.asarray(times) + phase)
    if np.size(parameters) == 0:
        return np.full((WRENCH_SIZE, len(times)), np.nan)
    estimate = at(parameters)
    if second_term is not None and np.shape(second_term) == np.shape(parameters):
        estimate = estimate + at(second_term)
    return estimate
