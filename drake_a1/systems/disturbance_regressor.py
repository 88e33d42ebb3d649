"""DisturbanceRegressor: the external wrench on the robot from consecutive MPC ticks, as the
residual of the MPC's model (paper eq. 10)."""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import BasicVector, ValueProducer

from drake_a1.estimator_config import ResidualConfig
from drake_a1.leg_dynamics import LegDynamics
from drake_a1.model import LEGS, RigidBodyParameters
from drake_a1.srb_model import STATE_SIZE, WRENCH_SIZE, residual_wrench
from drake_a1.validation import check_residual
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem


class DisturbanceRegressor(WitnessFreeLeafSystem):
    """Samples the wrench on the robot once per MPC tick, as what the MPC's model does not explain.

    .. pydrake_system::

        name: DisturbanceRegressor
        input_ports:
        - body_state
        - foot_positions
        - forces
        - state (with ground_forces legs)
        - actuation_impulse (with ground_forces legs)
        output_ports:
        - residual
        - sample

    The sample of the interval that ends at an MPC tick (period ``mpc_period``) is the residual
    estimate ``w*`` (N, N·m, W) of paper eq. 10: the weighted least squares
    ``min ||x_k − A x_{k−1} − B u_{k−1} − G − Q_d w||²_S`` with A, B of the MPC's discrete model at
    the previous tick's state and lever arms, and ``u_{k−1}`` the ground forces of the interval.
    ``w`` is the wrench acting on the robot; the paper's ``xi`` is ``−w``. S is the diagonal
    ``weights`` of `ResidualConfig`; with the default (the w and v rows) the force part is exactly
    ``m (v_k − v_{k−1}) / dt − m g − sum u`` of the whole-robot CoM.

    The ground forces (``ground_forces`` of `ResidualConfig`):

    - ``legs`` (the default): the mean of the forces the feet exerted over the interval, from the
      legs' joint-space dynamics between the two ticks' plant states (``state``) and the torques
      applied in between (the difference of the leg controller's ``actuation_impulse``),
      `drake_a1.leg_dynamics.LegDynamics`, which the constructor then needs. The residual is the
      wrench from outside the robot, without what the legs realise differently from the MPC's plan.
    - ``commanded`` (the paper's): the forces the MPC commanded for the interval, read from its
      ``forces`` output, which holds them until its update at this same tick.

    The discrete state holds the previous tick's body state and feet and whether they were finite,
    and the latest finite sample (with ground forces from the legs, also the previous tick's
    dynamics and torque integral); the update at each tick (and a forced update) stores them.

    Outputs:

    - ``sample`` (6): the sample of the interval that ends now, from the stored previous tick and
      the current inputs (direct feedthrough: an estimator's update at the tick reads it); NaN when
      there is no previous tick or the sample is not finite.
    - ``residual`` (6): the latest finite sample (state; zero before the first).

    Constructor: ``config``, the body whose model the residual is of, ``mpc_period`` (s), and with
    ``ground_forces: legs`` the robot's `LegDynamics` (None with ``commanded``).
    """

    def __init__(self, config: ResidualConfig, body: RigidBodyParameters, mpc_period: float,
                 leg_dynamics: LegDynamics | None = None):
        super().__init__()
        check_residual(config)
        if (config.ground_forces == "legs") != (leg_dynamics is not None):
            raise ValueError(f"residual.ground_forces = {config.ground_forces!r}: the regressor needs leg_dynamics "
                             "exactly when the ground forces come from the legs")
        self._legs = leg_dynamics
        self._body = body
        self._dt = mpc_period
        self._weights = np.asarray(config.weights, dtype=float)
        self._inertia = np.ascontiguousarray(body.inertia, dtype=float)
        self._update_times: list[float] = []

        legs = len(LEGS)
        self._body_port = self.DeclareVectorInputPort("body_state", STATE_SIZE)
        self._feet_port = self.DeclareVectorInputPort("foot_positions", 3 * legs)
        self._forces_port = self.DeclareVectorInputPort("forces", 3 * legs)
        # What the previous tick measured (for the next sample), and whether it was finite (1.0).
        self._previous_state_index = self.DeclareDiscreteState(STATE_SIZE)
        self._previous_feet_index = self.DeclareDiscreteState(3 * legs)
        self._previous_valid_index = self.DeclareDiscreteState(1)
        self._residual_index = self.DeclareDiscreteState(WRENCH_SIZE)
        previous = {self.discrete_state_ticket(index) for index in
                    (self._previous_state_index, self._previous_feet_index, self._previous_valid_index)}
        if leg_dynamics is not None:
            self._state_port = self.DeclareVectorInputPort("state", leg_dynamics.state_size)
            self._impulse_port = self.DeclareVectorInputPort("actuation_impulse", leg_dynamics.actuators)
            self._previous_dynamics_index = self.DeclareDiscreteState(leg_dynamics.snapshot_size)
            self._previous_impulse_index = self.DeclareDiscreteState(leg_dynamics.actuators)
            previous |= {self.discrete_state_ticket(self._previous_dynamics_index),
                         self.discrete_state_ticket(self._previous_impulse_index)}
            # The dynamics at the current state, once per state for the sample and the update.
            self._dynamics = self.DeclareCacheEntry(
                "leg dynamics", ValueProducer(allocate=AbstractValue.Make(np.zeros(leg_dynamics.snapshot_size)).Clone,
                                              calc=self._calc_dynamics),
                prerequisites_of_calc={self._state_port.ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(mpc_period, 0.0, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self._residual_port = self.DeclareStateOutputPort("residual", self._residual_index)
        self._sample_port = self.DeclareVectorOutputPort(
            "sample", WRENCH_SIZE, self._calc_sample, prerequisites_of_calc=previous | {self.all_input_ports_ticket()})

    def get_body_state_input_port(self):
        return self._body_port

    def get_foot_positions_input_port(self):
        return self._feet_port

    def get_forces_input_port(self):
        return self._forces_port

    def get_residual_output_port(self):
        return self._residual_port

    def get_sample_output_port(self):
        return self._sample_port

    def update_times(self) -> np.ndarray:
        """Wall time of every update so far, s. A diagnostic, not state."""
        return np.array(self._update_times)

    def residual_estimate(self, x_prev: np.ndarray, feet_prev: np.ndarray, forces: np.ndarray,
                          x_now: np.ndarray) -> np.ndarray:
        """w* (6,) of paper eq. 10 for one interval (wrench on the robot, W; `drake_a1.srb_model.residual_wrench`)."""
        body = self._body
        return residual_wrench(np.ascontiguousarray(x_prev, dtype=float),
                               np.ascontiguousarray(feet_prev - x_prev[3:6], dtype=float),
                               np.ascontiguousarray(forces, dtype=float), np.ascontiguousarray(x_now, dtype=float),
                               self._dt, body.mass, self._inertia, self._weights)

    def _calc_dynamics(self, context, value: AbstractValue):
        value.set_value(self._legs.snapshot(np.asarray(self._state_port.Eval(context))))

    def _interval_forces(self, context) -> np.ndarray:
        """The ground forces of the interval that ends now: the MPC's, or those the legs exerted."""
        if self._legs is None:
            return np.asarray(self._forces_port.Eval(context))
        state = context.get_discrete_state()
        impulse = np.asarray(self._impulse_port.Eval(context)) - state.get_value(self._previous_impulse_index)
        return self._legs.ground_forces(state.get_value(self._previous_dynamics_index),
                                        self._dynamics.Eval(context), impulse, self._dt)

    def _calc_sample(self, context, output: BasicVector):
        state = context.get_discrete_state()
        if state.get_value(self._previous_valid_index)[0] > 0.5:
            sample = self.residual_estimate(np.array(state.get_value(self._previous_state_index)),
                                            np.array(state.get_value(self._previous_feet_index)).reshape(-1, 3),
                                            self._interval_forces(context),
                                            np.asarray(self._body_port.Eval(context)))
            if np.all(np.isfinite(sample)):
                output.SetFromVector(sample)
                return
        output.SetFromVector(np.full(WRENCH_SIZE, np.nan))

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        sample = np.asarray(self._sample_port.Eval(context))
        if np.all(np.isfinite(sample)):
            discrete_state.get_mutable_vector(self._residual_index).SetFromVector(sample)
        # The forces read now were commanded at the previous tick for the interval that ends now;
        # the ones the MPC commands at this tick are read at the next one.
        x = np.asarray(self._body_port.Eval(context))
        feet = np.asarray(self._feet_port.Eval(context))
        valid = 1.0 if np.all(np.isfinite(x)) and np.all(np.isfinite(feet)) else 0.0
        discrete_state.get_mutable_vector(self._previous_state_index).SetFromVector(x)
        discrete_state.get_mutable_vector(self._previous_feet_index).SetFromVector(feet)
        if self._legs is not None:
            dynamics = self._dynamics.Eval(context)
            valid = valid if np.all(np.isfinite(dynamics)) else 0.0
            discrete_state.get_mutable_vector(self._previous_dynamics_index).SetFromVector(dynamics)
            discrete_state.get_mutable_vector(self._previous_impulse_index).SetFromVector(
                self._impulse_port.Eval(context))
        discrete_state.get_mutable_vector(self._previous_valid_index).SetAtIndex(0, valid)
        self._update_times.append(time.perf_counter() - start)
