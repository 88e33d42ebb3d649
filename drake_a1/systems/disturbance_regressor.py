"""DisturbanceRegressor: the external wrench from the MPC model's residual, split into a static
and a periodic part and predicted over the MPC horizon (paper eqs. 9–10)."""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.containers import namedview
from pydrake.systems.framework import BasicVector

from drake_a1.clock import tick_index
from drake_a1.config import RegressorConfig
from drake_a1.model import LEGS, RigidBodyParameters
from drake_a1.periodic_fit import fit_sinusoids
from drake_a1.srb_model import STATE_SIZE, WRENCH_SIZE, residual_wrench
from drake_a1.validation import check_regressor, check_whole_multiple
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem

MODES = ("none", "static", "periodic", "observer", "adaptive")
FITTING_MODES = ("periodic", "adaptive")  # the modes that fit sinusoids (`drake_a1.periodic_fit`)
# The axes the adaptive mode's filter adds to the fit: the forces. Torques (with compensate_torque)
# go through the fit alone, whose sinusoid is kept only where significant: the residual torques
# are mostly the trot's own rocking, and a fast filter on them fed it back (README, "Beyond").
_FORCE_AXES = np.array([1.0, 1.0, 1.0, 0.0, 0.0, 0.0])
PARAMETERS_PER_AXIS = 4  # offset, amplitude, frequency, phase
# The window's ring buffer: how many samples it holds and the slot the next one goes to.
Ring = namedview("Ring", ["count", "head"])


class DisturbanceRegressor(WitnessFreeLeafSystem):
    """Estimates the wrench on the robot from consecutive MPC ticks and predicts it.

    .. pydrake_system::

        name: DisturbanceRegressor
        input_ports:
        - body_state
        - foot_positions
        - forces
        output_ports:
        - disturbance
        - parameters
        - residual
        - second_term

    At every MPC tick (period ``mpc_period``):

    1. The residual estimate ``w*`` (N, N·m, W) of paper eq. 10: the weighted least squares
       ``min ||x_k − A x_{k−1} − B u_{k−1} − G − Q_d w||²_S`` with A, B of the MPC's discrete model
       at the previous tick's state and lever arms, and ``u_{k−1}`` the forces the MPC commanded
       for the interval (read from its ``forces`` output, which holds them until its update at
       this same tick). ``w`` is the wrench acting on the robot; the paper's ``xi`` is ``−w``.
       With the default S (the w and v rows) the force part is exactly
       ``m (v_k − v_{k−1}) / dt − m g − sum u``.
    2. The sample enters a window of the last ``window`` s (a ring buffer in discrete state).
       Non-finite samples are dropped.
    3. The window is summarised per axis: ``static`` its mean; ``periodic`` an offset-plus-sinusoid
       fit (see `drake_a1.periodic_fit`), kept only where significant, otherwise the mean;
       ``observer`` no window at all: each sample through a first-order low-pass of time constant
       ``observer_time_constant`` (``e += a (w* − e)``, ``a = dt / (tau + dt)``), its offset;
       ``adaptive`` the periodic fit plus an observer of what the fit does not explain (below).

    The adaptive mode. The fit predicts the slow, periodic part; the rest of ``w*`` (the trot's own
    model mismatch, a change the 10 s window has not caught up with, the fit's error) is tracked per
    axis by a scalar Kalman filter that models it as a random walk of rate ``adaptive_drift``
    (N/√s) seen through white noise. The noise is not assumed: its gain is set from the measured
    variance ``S`` of the filter's innovation ``ν = w* − fit(t) − e`` (an exponential average of
    ``ν²`` over ``adaptive_noise_time_constant``), as ``K = min(1, sqrt(q / S))`` with
    ``q = drift² dt`` — the steady-state gain of that filter. A quiet axis is followed within a
    tick or two, a noisy one (sensor noise, the lateral sway of the trot) slowly. ``e`` of the
    three forces is added to the fit's offset in ``parameters`` (shrunk towards 0 by ``adaptive_threshold`` times its
    spread under noise alone, if that is set) and held over the horizon, except on an axis whose fit
    keeps a sinusoid of ``adaptive_filter_max_frequency`` or above: there the fit alone is fed (the
    filter runs on, unfed). Against a sinusoid that fast, a term held over the 0.4 s horizon and
    lagging what it follows feeds back more error than it removes. Where that sinusoid is of
    ``adaptive_filter_min_amplitude`` or more, the term is withheld from all three forces: a force
    has one direction, and its weaker components, below the F test, carry the same frequency. (A
    smaller one may be the trot's own sideways sway at the stride frequency, which a short window
    fits at the band's edge; it should not switch the other axes' filters off.) The term added is kept in
    state, so that the next tick's innovation subtracts exactly what was added. The fit's sinusoid is
    forecast over the first ``adaptive_preview`` s of the horizon only (rounded to whole steps, at
    least one), the later steps holding its last value.

    The stride profile (``adaptive_stride_profile``, per force axis, off by default; only given
    ``stride_period``, the gait cycle, a whole number of MPC periods). Much of what the fit leaves
    in a trot is the trot's own mismatch locked to the stride: the same at the same tick of every
    cycle. The filter would chase it and feed it back a tick late. So per MPC tick k of the stride
    the mean of the filter's input ``u = w* − fit(t)`` is learned, ``p_k += g (u − p_k)`` once a
    stride, and ``p_k − mean(p)`` is taken out of the filter's input at that tick: the filter is
    left the stride-locked pattern's mean (a static mismatch) and everything not locked to the
    stride (a push at a multiple of the stride's frequency, 2.14 Hz for the trot, would be taken
    for it). The profile is in state and is not fed forward.

    The adaptive mode's fit differs from the periodic mode's (each measured, README):

    - Two sinusoids (``adaptive_terms`` 2): a second one is fitted to what the first leaves on each
      axis where the first is kept, and kept where it is significant in its turn (``second_term``);
      the fit's prediction is the sum.
    - Abrupt changes: where the fit's residual over the window's last ``change_recent`` s is
      ``change_ratio`` times (in mean square, the rest floored at ``change_floor``²) what it is
      over the rest of the window, on a force axis, the window drops all but its last
      ``change_keep`` s and is summarised again, so that the fit after a push starts, stops or
      changes frequency is of the samples after it.
    - Drift: a force axis whose whole-window fit leaves ``drift_ratio`` times the residual of a fit
      of the window's recent half (over that half) takes the recent half's fit.
    - Only frequencies of which half a period fits in the window are searched (a whole one once
      the window has started over after a change), and so the fit may start sooner: after
      ``adaptive_min_fit_duration`` s of samples, not ``min_fit_duration`` (the change and drift
      checks, which wait for as many samples and twice as many, start sooner with it).
    - Torques (``adaptive_torque``): fitted, and fed to the MPC where their sinusoid is kept, which
      for a torque takes an F statistic of ``adaptive_torque_f_statistic`` (15) rather than 25.

    Outputs, computed from the fitted parameters in state and the current time:

    - ``disturbance`` (N × 6): the predicted wrench at the middle of each of the N MPC steps that
      start now, for `ConvexMpc`'s ``disturbance`` input (torque columns zero unless
      ``compensate_torque``, or in the adaptive mode with ``adaptive_torque`` where the torque's
      sinusoid is kept); zeros in mode ``none``.
    - ``parameters`` (6 × 4): per axis (fx fy fz tx ty tz) offset, amplitude, frequency (Hz),
      phase (rad at t = 0); amplitude 0 where no sinusoid is kept.
    - ``residual`` (6): the latest raw sample ``w*``.
    - ``second_term`` (6 × 4): the adaptive mode's second sinusoid per axis, laid out as
      ``parameters`` with offset 0; zeros where none is kept and in the other modes.

    Constructor: ``config``, ``mode`` (one of `MODES`), the body whose model the residual is of,
    ``mpc_period`` (s), ``horizon`` (steps), ``stride_period`` (s; None: no stride profile).

    Warm-up: with no sample yet every output is zero; until the window holds
    ``min_fit_duration`` s of samples the periodic mode outputs the window mean (the static
    estimate; the adaptive mode for ``adaptive_min_fit_duration`` s, the mean plus its filter's
    term). Outputs are always finite.
    """

    def __init__(self, config: RegressorConfig, mode: str, body: RigidBodyParameters, mpc_period: float,
                 horizon: int, stride_period: float | None = None):
        super().__init__()
        if mode not in MODES:
            raise ValueError(f"regressor mode {mode!r} is not one of {MODES}")
        check_regressor(config)
        # The stride profile's bins: one per MPC tick of the gait cycle (a whole number of them).
        self._stride_ticks = (1 if stride_period is None
                              else check_whole_multiple("stride_period", stride_period, "mpc_period", mpc_period))
        self._stride_gains = np.asarray(config.adaptive_stride_profile, dtype=float)
        self._stride_profiled = (mode == "adaptive" and stride_period is not None
                                 and bool(np.any(self._stride_gains > 0)))
        self._config = config
        self._mode = mode
        self._body = body
        self._dt = mpc_period
        self._horizon = horizon
        self._capacity = max(1, int(round(config.window / mpc_period)))
        min_fit = config.adaptive_min_fit_duration if mode == "adaptive" else config.min_fit_duration
        self._min_fit_samples = int(round(min_fit / mpc_period))
        self._weights = np.asarray(config.residual_weights, dtype=float)
        self._inertia = np.ascontiguousarray(body.inertia, dtype=float)
        # The adaptive mode's torques where significant (`adaptive_torque`): fitted, masked per tick.
        self._significant_torques = mode == "adaptive" and config.adaptive_torque and not config.compensate_torque
        self._fit_axes = range(WRENCH_SIZE if config.compensate_torque or self._significant_torques else 3)
        # The F statistic each axis's sinusoid must reach: the adaptive mode's torques their own.
        self._f_thresholds = np.full(WRENCH_SIZE, config.min_f_statistic)
        if mode == "adaptive":
            self._f_thresholds[3:] = config.adaptive_torque_f_statistic
        self._output_mask = np.array([1.0] * 3 + [1.0 if config.compensate_torque else 0.0] * 3)
        # The steps whose middles the disturbance output forecasts (the rest hold the last one).
        self._preview_steps = (max(1, int(round(config.adaptive_preview / mpc_period))) if mode == "adaptive"
                               else horizon)
        self._update_times: list[float] = []

        legs = len(LEGS)
        self._body_port = self.DeclareVectorInputPort("body_state", STATE_SIZE)
        self._feet_port = self.DeclareVectorInputPort("foot_positions", 3 * legs)
        self._forces_port = self.DeclareVectorInputPort("forces", 3 * legs)
        # What the previous tick measured (for the next residual), and whether it was finite (1.0).
        self._previous_state_index = self.DeclareDiscreteState(STATE_SIZE)
        self._previous_feet_index = self.DeclareDiscreteState(3 * legs)
        self._previous_valid_index = self.DeclareDiscreteState(1)
        # The window: a ring buffer of sample times and samples (capacity × 6), and its `Ring`.
        self._window_times_index = self.DeclareDiscreteState(self._capacity)
        self._window_samples_index = self.DeclareDiscreteState(self._capacity * WRENCH_SIZE)
        self._ring_index = self.DeclareDiscreteState(len(Ring.get_fields()))
        # The observer's low-passed estimate (6; zero before the first sample); in the adaptive
        # mode the estimate of what the fit does not explain, and (below) its innovation variance.
        self._observer_index = self.DeclareDiscreteState(WRENCH_SIZE)
        self._innovation_variance_index = self.DeclareDiscreteState(WRENCH_SIZE)
        self._added_index = self.DeclareDiscreteState(WRENCH_SIZE)  # the filter term in `parameters`
        # The adaptive mode's stride profile: per MPC tick of the stride, the mean filter input of the forces.
        self._stride_profile_index = self.DeclareDiscreteState(self._stride_ticks * 3)
        self._drift_variance = config.adaptive_drift ** 2 * mpc_period
        self._variance_gain = mpc_period / (config.adaptive_noise_time_constant + mpc_period)
        self._observer_gain = mpc_period / (config.observer_time_constant + mpc_period)
        self._parameters_index = self.DeclareDiscreteState(WRENCH_SIZE * PARAMETERS_PER_AXIS)
        self._second_index = self.DeclareDiscreteState(WRENCH_SIZE * PARAMETERS_PER_AXIS)
        self._last_change_index = self.DeclareDiscreteState(np.array([-np.inf]))  # when one was last declared, s
        self._recent_samples = max(1, int(round(config.change_recent / mpc_period)))
        self._residual_index = self.DeclareDiscreteState(WRENCH_SIZE)
        self.DeclarePeriodicDiscreteUpdateEvent(mpc_period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        state_only = {self.discrete_state_ticket(self._parameters_index),
                      self.discrete_state_ticket(self._second_index), self.time_ticket()}
        self._disturbance_port = self.DeclareVectorOutputPort(
            "disturbance", horizon * WRENCH_SIZE, self._calc_disturbance, prerequisites_of_calc=state_only)
        self._parameters_port = self.DeclareStateOutputPort("parameters", self._parameters_index)
        self._residual_port = self.DeclareStateOutputPort("residual", self._residual_index)
        self._second_port = self.DeclareStateOutputPort("second_term", self._second_index)

    def get_body_state_input_port(self):
        return self._body_port

    def get_foot_positions_input_port(self):
        return self._feet_port

    def get_forces_input_port(self):
        return self._forces_port

    def get_disturbance_output_port(self):
        return self._disturbance_port

    def get_parameters_output_port(self):
        return self._parameters_port

    def get_residual_output_port(self):
        return self._residual_port

    def get_second_term_output_port(self):
        return self._second_port

    def mode(self) -> str:
        return self._mode

    def update_times(self) -> np.ndarray:
        """Wall time of every update so far (residual, window, fit), s. A diagnostic, not state."""
        return np.array(self._update_times)

    def window_samples(self, context) -> tuple[np.ndarray, np.ndarray]:
        """The window's (times (n,), samples (n, 6)) in time order."""
        state = context.get_discrete_state()
        return self._unpack_window(state.get_value(self._window_times_index),
                                   state.get_value(self._window_samples_index), state.get_value(self._ring_index))

    # The estimate.
    def residual_estimate(self, x_prev: np.ndarray, feet_prev: np.ndarray, forces: np.ndarray,
                          x_now: np.ndarray) -> np.ndarray:
        """w* (6,) of paper eq. 10 for one interval (wrench on the robot, W; `drake_a1.srb_model.residual_wrench`)."""
        body = self._body
        return residual_wrench(np.ascontiguousarray(x_prev, dtype=float),
                               np.ascontiguousarray(feet_prev - x_prev[3:6], dtype=float),
                               np.ascontiguousarray(forces, dtype=float), np.ascontiguousarray(x_now, dtype=float),
                               self._dt, body.mass, self._inertia, self._weights)

    def _unpack_window(self, times: np.ndarray, samples: np.ndarray, ring: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        ring = Ring(ring)
        count, head = int(ring.count), int(ring.head)
        order = (np.arange(head - count, head)) % self._capacity
        return times[order], samples.reshape(self._capacity, WRENCH_SIZE)[order]

    def _summarise(self, times: np.ndarray, samples: np.ndarray, restarted: bool = False
                   ) -> tuple[np.ndarray, np.ndarray]:
        """The (6, 4) parameters of the window and the (6, 4) second sinusoid (adaptive mode), each
        force axis whose frequency drifted (adaptive mode, `drift_ratio`) from the recent half.
        `restarted`: the window has been started over after a change (adaptive mode)."""
        periods = 1.0 if restarted else 0.5
        parameters, second = self._fit_window(times, samples, periods)
        ratio = self._config.drift_ratio
        n = len(samples)
        if self._mode != "adaptive" or ratio <= 0 or n < 2 * self._min_fit_samples or not np.any(parameters[:3, 1] > 0):
            return parameters, second
        half = n // 2
        recent_parameters, recent_second = self._fit_window(times[half:], samples[half:], periods, range(3))
        whole_left = np.sum(_unexplained(parameters, second, times[half:], samples[half:]) ** 2, axis=0)
        recent_left = np.sum(_unexplained(recent_parameters, recent_second, times[half:], samples[half:]) ** 2, axis=0)
        floor = (n - half) * self._config.change_floor ** 2  # below it the whole fit is good enough
        for axis in range(3):
            if parameters[axis, 1] > 0 and whole_left[axis] > ratio * max(recent_left[axis], floor):
                parameters[axis], second[axis] = recent_parameters[axis], recent_second[axis]
        return parameters, second

    def _fit_window(self, times: np.ndarray, samples: np.ndarray, periods: float, axes=None
                    ) -> tuple[np.ndarray, np.ndarray]:
        """`_summarise` of these samples, without the recent-half check; in the adaptive mode only
        frequencies of which `periods` periods fit in the window are searched."""
        parameters = np.zeros((WRENCH_SIZE, PARAMETERS_PER_AXIS))
        second = np.zeros((WRENCH_SIZE, PARAMETERS_PER_AXIS))
        if len(samples) == 0:
            return parameters, second
        parameters[:, 0] = samples.mean(axis=0)
        if self._mode not in FITTING_MODES or len(samples) < self._min_fit_samples:
            return parameters, second
        cfg = self._config
        low = cfg.min_frequency
        if self._mode == "adaptive":
            # Half a period within the window at least, a whole one after a change: on a window
            # shorter than that a slow sinusoid can match a stretch of anything (after a change,
            # the step the window still holds), and its forecast is then far off.
            low = min(max(low, periods / max(times[-1] - times[0], 1e-9)), cfg.max_frequency)
        axes = self._fit_axes if axes is None else axes  # (each axis's fit is of its own column alone)
        fits = fit_sinusoids(times, samples[:, axes], low, cfg.max_frequency, self._f_thresholds[axes])
        for axis, fit in zip(axes, fits):
            if fit.amplitude > 0:
                parameters[axis] = fit.as_array()
        kept = [axis for axis in axes if parameters[axis, 1] > 0]
        if self._mode == "adaptive" and cfg.adaptive_terms > 1 and kept:
            left = samples[:, kept] - _wrench_at(parameters, times)[:, kept]
            for axis, fit in zip(kept, fit_sinusoids(times, left, low, cfg.max_frequency, self._f_thresholds[kept])):
                if fit.amplitude > 0:
                    second[axis] = fit.as_array()
                    second[axis, 0] = 0.0  # the offset is the first term's
        return parameters, second

    def _changed(self, times: np.ndarray, samples: np.ndarray, parameters: np.ndarray, second: np.ndarray) -> bool:
        """Whether the window's last `change_recent` s show an abrupt change on a force axis (see
        the class docstring)."""
        cfg = self._config
        recent = self._recent_samples
        if cfg.change_ratio <= 0 or len(samples) < max(self._min_fit_samples, 2 * recent):
            return False
        left = _unexplained(parameters, second, times, samples)[:, :3] ** 2
        before = np.maximum(left[:-recent].mean(axis=0), cfg.change_floor ** 2)
        return bool(np.any(left[-recent:].mean(axis=0) > cfg.change_ratio * before))

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        x = np.asarray(self._body_port.Eval(context))
        feet = np.asarray(self._feet_port.Eval(context))
        forces = np.asarray(self._forces_port.Eval(context))
        # The discrete state arrives holding the current values: the window is updated in place.
        times = discrete_state.get_mutable_value(self._window_times_index)
        samples = discrete_state.get_mutable_value(self._window_samples_index)
        ring = Ring(discrete_state.get_mutable_value(self._ring_index))
        if discrete_state.get_value(self._previous_valid_index)[0] > 0.5:
            sample = self.residual_estimate(np.array(discrete_state.get_value(self._previous_state_index)),
                                            np.array(discrete_state.get_value(self._previous_feet_index)).reshape(-1, 3),
                                            forces, x)
            if np.all(np.isfinite(sample)):
                head = int(ring.head)
                # The sample is the mean wrench over the interval: time-stamp its middle.
                times[head] = context.get_time() - 0.5 * self._dt
                samples[WRENCH_SIZE * head:WRENCH_SIZE * (head + 1)] = sample
                ring.count, ring.head = min(int(ring.count) + 1, self._capacity), (head + 1) % self._capacity
                discrete_state.get_mutable_vector(self._residual_index).SetFromVector(sample)
                if self._mode == "adaptive":
                    self._track_unexplained(discrete_state, times[head], sample,
                                            tick_index(times[head], self._dt))
                else:
                    # The observer: a first-order low-pass of the samples (time constant
                    # observer_time_constant, discretised at the MPC period).
                    estimate = discrete_state.get_mutable_value(self._observer_index)
                    estimate += self._observer_gain * (sample - estimate)
        # The forces read now were commanded at the previous tick for the interval that ends now;
        # the ones the MPC commands at this tick are read at the next one.
        valid = 1.0 if np.all(np.isfinite(x)) and np.all(np.isfinite(feet)) else 0.0
        discrete_state.get_mutable_vector(self._previous_state_index).SetFromVector(x)
        discrete_state.get_mutable_vector(self._previous_feet_index).SetFromVector(feet)
        discrete_state.get_mutable_vector(self._previous_valid_index).SetAtIndex(0, valid)
        if self._mode == "observer":
            parameters = np.zeros((WRENCH_SIZE, PARAMETERS_PER_AXIS))
            parameters[:, 0] = discrete_state.get_value(self._observer_index)
        else:
            window = self._unpack_window(times, samples, ring[:])
            last_change = discrete_state.get_mutable_value(self._last_change_index)
            parameters, second = self._summarise(*window, restarted=bool(np.isfinite(last_change[0])))
            if (self._mode == "adaptive" and context.get_time() - last_change[0] >= self._config.change_hold
                    and self._changed(*window, parameters, second)):
                # The window starts over from its last change_keep s (the oldest slots are dropped).
                ring.count = int(np.sum(window[0] >= window[0][-1] - self._config.change_keep))
                last_change[0] = context.get_time()
                parameters, second = self._summarise(*self._unpack_window(times, samples, ring[:]), restarted=True)
            discrete_state.get_mutable_vector(self._second_index).SetFromVector(second.ravel())
            if self._mode == "adaptive":
                added = _FORCE_AXES * self._shrunk(discrete_state.get_value(self._observer_index),
                                                   discrete_state.get_value(self._innovation_variance_index))
                added[:3] = np.where(self._withheld(parameters), 0.0, added[:3])
                parameters[:, 0] += added
                discrete_state.get_mutable_vector(self._added_index).SetFromVector(added)
        discrete_state.get_mutable_vector(self._parameters_index).SetFromVector(parameters.ravel())
        self._update_times.append(time.perf_counter() - start)

    def _withheld(self, parameters: np.ndarray) -> np.ndarray:
        """(3,) the force axes from which the adaptive mode withholds its filter's term: each whose
        fit keeps a sinusoid of ``adaptive_filter_max_frequency`` or above, and all three where one
        such sinusoid is of ``adaptive_filter_min_amplitude`` or more."""
        cfg = self._config
        forces = parameters[:3]
        fast = (forces[:, 1] > 0) & (forces[:, 2] >= cfg.adaptive_filter_max_frequency)
        if np.any(fast & (forces[:, 1] >= cfg.adaptive_filter_min_amplitude)):
            fast[:] = True
        return fast

    def _gain(self, variance: np.ndarray) -> np.ndarray:
        return np.minimum(1.0, np.sqrt(self._drift_variance / np.maximum(variance, 1e-12)))

    def _shrunk(self, estimate: np.ndarray, variance: np.ndarray) -> np.ndarray:
        """The estimate shrunk towards 0 by ``adaptive_threshold`` times its spread under noise alone,
        ``sqrt(K S / (2 − K))`` (a first-order filter of gain K on white noise of variance S)."""
        k = self._config.adaptive_threshold
        if k <= 0.0:
            return np.asarray(estimate)
        gain = self._gain(variance)
        spread = np.sqrt(gain * np.maximum(variance, 0.0) / (2.0 - gain))
        return np.sign(estimate) * np.maximum(0.0, np.abs(estimate) - k * spread)

    def _track_unexplained(self, discrete_state, sample_time: float, sample: np.ndarray, tick: int) -> None:
        """The adaptive mode's Kalman step on ``w* − fit(t)`` less the stride profile (see the class
        docstring); `tick`: the MPC tick the sample's interval starts at."""
        estimate = discrete_state.get_mutable_value(self._observer_index)
        variance = discrete_state.get_mutable_value(self._innovation_variance_index)
        # The parameters hold the fit + the filter term the last tick added.
        fit = np.array(discrete_state.get_value(self._parameters_index)).reshape(WRENCH_SIZE, PARAMETERS_PER_AXIS)
        fit[:, 0] -= discrete_state.get_value(self._added_index)
        unexplained = _unexplained(fit, discrete_state.get_value(self._second_index), np.array([sample_time]),
                                   sample[None])[0]
        if self._stride_profiled:
            profile = discrete_state.get_mutable_value(self._stride_profile_index).reshape(self._stride_ticks, 3)
            here = profile[tick % self._stride_ticks]  # a view: updated in place
            seen = unexplained[:3].copy()
            unexplained[:3] -= here - profile.mean(axis=0)
            here += self._stride_gains * (seen - here)
        innovation = unexplained - estimate
        first = variance <= 0.0
        variance += np.where(first, innovation ** 2, self._variance_gain * (innovation ** 2 - variance))
        estimate += self._gain(variance) * innovation

    def _calc_disturbance(self, context, output: BasicVector):
        if self._mode == "none":
            output.SetFromVector(np.zeros(self._horizon * WRENCH_SIZE))
            return
        now = context.get_time()
        parameters = context.get_discrete_state(self._parameters_index).get_value()
        mask = self._output_mask
        if self._significant_torques:
            mask = np.concatenate([mask[:3], (parameters.reshape(WRENCH_SIZE, PARAMETERS_PER_AXIS)[3:, 1] > 0)])
        wrench = _predicted_wrench(parameters, now, self._horizon, self._dt, mask, self._preview_steps)
        if self._mode == "adaptive":
            wrench += _predicted_wrench(context.get_discrete_state(self._second_index).get_value(), now,
                                        self._horizon, self._dt, mask, self._preview_steps)
        output.SetFromVector(wrench)


def _unexplained(parameters: np.ndarray, second: np.ndarray, times: np.ndarray, samples: np.ndarray) -> np.ndarray:
    """(n, 6) what the fit's two terms leave of `samples` (n, 6) at `times` (n,)."""
    return samples - _wrench_at(parameters, times) - _wrench_at(second, times)


def _predicted_wrench(parameters: np.ndarray, time: float, horizon: int, dt: float, mask: np.ndarray,
                      preview_steps: int | None = None) -> np.ndarray:
    """(horizon · 6,) the fitted ``offset + amplitude sin(2 pi f t + phase)`` of each axis at the
    middles of the horizon's steps from `time`, times `mask`, row-major by step; 0 where not finite.
    Steps from `preview_steps` on (default: none) hold the value of the step before."""
    steps = np.arange(horizon) if preview_steps is None else np.minimum(np.arange(horizon), preview_steps - 1)
    wrench = _wrench_at(parameters, time + (steps + 0.5) * dt) * mask
    return np.where(np.isfinite(wrench), wrench, 0.0).ravel()


def estimates_at_ticks(parameters: np.ndarray, times: np.ndarray, second_term: np.ndarray | None = None
                       ) -> np.ndarray:
    """(6, m) the estimate of each axis at each of `times` (m,), from the ``parameters`` logged at
    those ticks ((24, m), as `parameters` is laid out): ``offset + amplitude sin(2 pi f t + phase)``,
    plus the ``second_term`` logged at the same ticks (the adaptive mode's second sinusoid) when it
    is given and of the same shape (an estimator without one logs none)."""
    def at(logged):
        offset, amplitude, frequency, phase = np.asarray(logged).reshape(WRENCH_SIZE, PARAMETERS_PER_AXIS, -1
                                                                         ).transpose(1, 0, 2)
        return offset + amplitude * np.sin(2 * np.pi * frequency * np.asarray(times) + phase)
    estimate = at(parameters)
    if second_term is not None and np.shape(second_term) == np.shape(parameters):
        estimate = estimate + at(second_term)
    return estimate


def _wrench_at(parameters: np.ndarray, times: np.ndarray) -> np.ndarray:
    """(len(times), 6) the fitted ``offset + amplitude sin(2 pi f t + phase)`` of each axis at `times`."""
    offset, amplitude, frequency, phase = np.asarray(parameters).reshape(WRENCH_SIZE, PARAMETERS_PER_AXIS).T
    t = np.asarray(times, dtype=float)[:, None]
    with np.errstate(invalid="ignore", over="ignore"):
        return offset + amplitude * np.sin(2 * np.pi * (t * frequency) + phase)
