"""StateEstimator: the robot's state from its IMU and joint encoders, for the controllers."""

from __future__ import annotations

import time

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, ValueProducer

from drake_a1.clock import TICK_TOLERANCE
from drake_a1.leg_kinematics import LegChains, body_states, leg_kinematics_into
from drake_a1.model import LEGS, model_geometry, nominal_positions, robot_of
from drake_a1.sensing_config import KalmanConfig
from drake_a1.srb_model import STATE_SIZE
from drake_a1.state_estimation import (FEET_START, KALMAN_SIZE, LONG_AGO, POSITION, StateLayout, attitude_sample,
                                       correct_sample, legs_sample, parameters, write_outputs)
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem

_TRUNK_POSITIONS, _TRUNK_VELOCITIES = 7, 6


class StateEstimator(WitnessFreeLeafSystem):
    """Attitude from the IMU (Mahony filter), trunk position, velocity and the feet from a linear
    Kalman filter on leg kinematics (`drake_a1.state_estimation`), as the controllers read them.

    .. pydrake_system::

        name: StateEstimator
        input_ports:
        - imu_acceleration
        - imu_angular_velocity
        - joint_positions
        - joint_velocities
        - contact
        - contact_horizon
        output_ports:
        - state
        - body_state
        - trunk_state
        - foot_positions

    - ``imu_acceleration`` (3), ``imu_angular_velocity`` (3): the IMU's readings in the trunk frame
      (`ImuNoise`), m/s² (proper acceleration) and rad/s.
    - ``joint_positions``, ``joint_velocities``: the encoders' (`JointEncoders`), the plant's
      joint order.
    - ``contact`` (4), ``contact_horizon`` (N × 4): the gait's stance flags now and over the MPC's
      steps (`GaitScheduler`): a foot's trust rises over ``trust_ramp`` after its touchdown and
      falls over ``trust_ramp`` before its next lift-off.
    - ``state``: the estimated plant state [q, v] (the trunk's quaternion and position, the joint
      angles; w_WB and v_WB in W, the joint rates), which the leg controller reads.
    - ``body_state``, ``trunk_state``, ``foot_positions``: those of `BodyState`, from the estimated
      state by the same closed-form kinematics (`drake_a1.leg_kinematics`).

    The estimator samples every ``period`` s at ``offset`` (the leg controller's clock). The filters'
    state (quaternion, gyroscope bias, Kalman mean and covariance, each foot's touchdown time and
    latched ground height) and the last estimate are discrete state, one vector (`StateLayout`). At
    a sample time, before the update, the outputs already give the new estimate (a cache entry
    computes one filter step from the state and the inputs, which the update then stores): the leg
    controller ticking at the same time reads the sensors of that instant, as it reads the plant's
    state under ground truth. At any other time they give the stored estimate. Every run starts from
    the nominal standing pose (`drake_a1.model.nominal_positions`), and so does the estimate.

    A stance foot's height is measured at `ground_heights` of its latched height: the foot's height
    at its touchdown (the ground it landed on), from the feet down then and the legs' kinematics
    (`drake_a1.state_estimation`), its noise scaled by the trust. A subclass may override it.
    """

    def __init__(self, config: KalmanConfig, plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                 period: float, offset: float, mpc_period: float, horizon: int):
        super().__init__()
        if not period > 0:
            raise ValueError(f"state estimator period = {period!r}: must be > 0 (s)")
        self._period, self._offset = float(period), float(offset)
        self._horizon = int(horizon)
        chains = LegChains.from_plant(plant, model_instance)
        self._chains = chains.arrays()
        self._gravity = np.asarray(chains.gravity, dtype=float)
        self._foot_radius = model_geometry(robot_of(plant, model_instance)).foot_radius
        self._parameters = parameters(config, period, float(np.linalg.norm(self._gravity)), mpc_period,
                                      self._foot_radius)
        self._nq, self._nv = plant.num_positions(), plant.num_velocities()
        self._layout = StateLayout(self._nq, self._nv)
        self._slices = self._layout.slices()
        self._starts = self._layout.starts()
        legs = len(LEGS)
        self._index = self.DeclareDiscreteState(self.initial_state(plant, model_instance))
        self._ports = {
            "imu_acceleration": self.DeclareVectorInputPort("imu_acceleration", 3),
            "imu_angular_velocity": self.DeclareVectorInputPort("imu_angular_velocity", 3),
            "joint_positions": self.DeclareVectorInputPort("joint_positions", self._nq - _TRUNK_POSITIONS),
            "joint_velocities": self.DeclareVectorInputPort("joint_velocities", self._nv - _TRUNK_VELOCITIES),
            "contact": self.DeclareVectorInputPort("contact", legs),
            "contact_horizon": self.DeclareVectorInputPort("contact_horizon", self._horizon * legs),
        }
        self._step = self.DeclareCacheEntry(
            "the estimate at this sample",
            ValueProducer(allocate=AbstractValue.Make(BasicVector(self._layout.size())).Clone, calc=self._calc_step),
            prerequisites_of_calc={self.all_input_ports_ticket(), self.xd_ticket(), self.time_ticket()})
        self.DeclarePeriodicDiscreteUpdateEvent(period, offset, self._update)
        for name, part, size in (("state", "plant_state", self._nq + self._nv), ("body_state", "body_state", STATE_SIZE),
                                 ("trunk_state", "trunk_state", STATE_SIZE),
                                 ("foot_positions", "foot_positions", 3 * legs)):
            self.DeclareVectorOutputPort(
                name, size, lambda context, output, part=part: output.SetFromVector(
                    self._estimate(context)[self._slices[part]]),
                prerequisites_of_calc={self._step.ticket(), self.xd_ticket(), self.time_ticket()})
        # Scratch buffers of the kernels (rewritten at every sample; not state).
        self._relative, self._velocities = np.empty((legs, 3)), np.empty((legs, 3))
        self._trust, self._acceleration_W, self._rolling = np.empty(legs), np.empty(3), np.empty((legs, 3))
        self._plant_state = np.empty(self._nq + self._nv)
        self._kinematics = (np.empty((3, 3)), np.empty((legs, 3)), np.empty((legs, 3, 3)), np.empty((legs, 3)),
                            np.empty(3), np.empty(3))
        self._chain_arrays = (chains.joint_rotations, chains.axes, chains.child_rotations, chains.position_indices,
                              chains.velocity_indices)
        self._update_times: list[float] = []

    def get_state_output_port(self):
        return self.GetOutputPort("state")

    def get_body_state_output_port(self):
        return self.GetOutputPort("body_state")

    def get_trunk_state_output_port(self):
        return self.GetOutputPort("trunk_state")

    def get_foot_positions_output_port(self):
        return self.GetOutputPort("foot_positions")

    def update_times(self) -> np.ndarray:
        """Wall time of every sample's filter step so far, s. A diagnostic, not state."""
        return np.array(self._update_times)

    def part(self, vector: np.ndarray, name: str) -> np.ndarray:
        """The part `name` of a state vector of this system (`StateLayout.PARTS`)."""
        return np.asarray(vector)[self._slices[name]]

    def initial_state(self, plant: MultibodyPlant, model_instance: ModelInstanceIndex) -> np.ndarray:
        """The state at the nominal standing pose, at rest (`state_at`)."""
        plant_state = np.zeros(self._nq + self._nv)
        plant_state[:self._nq] = nominal_positions(plant, model_instance)
        return self.state_at(plant_state)

    def state_at(self, plant_state: np.ndarray) -> np.ndarray:
        """The state vector of an estimate equal to `plant_state` ([q, v]), every foot down and
        latched at its height there."""
        plant_state = np.asarray(plant_state, dtype=float)
        body, trunk, feet = body_states(plant_state, *self._chains)
        vector = np.zeros(self._layout.size())
        s = self._slices
        vector[s["quaternion"]] = plant_state[:4]
        mean = np.zeros(KALMAN_SIZE)
        mean[POSITION] = plant_state[4:7]
        mean[3:6] = plant_state[self._nq + 3:self._nq + 6]
        mean[FEET_START:] = feet
        vector[s["mean"]] = mean
        vector[s["previous_velocity"]] = mean[3:6]
        vector[s["covariance"]] = np.diag(np.r_[np.full(3, 1e-6), np.full(3, 1e-4),
                                                np.full(KALMAN_SIZE - 6, 1e-6)]).ravel()
        vector[s["touchdown"]] = LONG_AGO
        vector[s["height"]] = feet.reshape(-1, 3)[:, 2]
        vector[s["latched"]] = 1.0
        vector[s["was_stance"]] = 1.0
        vector[s["last"]] = LONG_AGO
        vector[s["plant_state"]] = plant_state
        vector[s["body_state"]], vector[s["trunk_state"]], vector[s["foot_positions"]] = body, trunk, feet
        vector[s["footholds"]] = feet
        vector[s["previous_relative"]] = feet.reshape(-1, 3)[:, 2] - plant_state[6]
        return vector

    def ground_heights(self, latched_heights: np.ndarray) -> np.ndarray:
        """(4,) the height each latched stance foot's centre is measured at, m: its latched height
        (the ground it landed on). Override to model another ground."""
        return latched_heights

    def _is_sample(self, now: float) -> bool:
        ratio = (now - self._offset) / self._period
        return ratio > -TICK_TOLERANCE and abs(ratio - round(ratio)) < TICK_TOLERANCE

    def _estimate(self, context) -> np.ndarray:
        now = context.get_time()
        vector = context.get_discrete_state(self._index).get_value()
        if self._is_sample(now) and now > vector[self._slices["last"]][0] + 0.5 * self._period:
            return self._step.Eval(context).get_value()
        return vector

    def _update(self, context, discrete_state):
        discrete_state.set_value(self._index, self._step.Eval(context).get_value())

    def _calc_step(self, context, value: AbstractValue):
        start = time.perf_counter()
        new = value.get_mutable_value().get_mutable_value()
        self.step(context.get_discrete_state(self._index).get_value(), context.get_time(),
                  *(self._ports[name].Eval(context) for name in self._ports), out=new)
        self._update_times.append(time.perf_counter() - start)

    def step(self, vector: np.ndarray, now: float, acceleration_B, angular_velocity_B, joint_positions,
             joint_velocities, contact, contact_horizon, out: np.ndarray | None = None) -> np.ndarray:
        """The state vector after one sample at time `now` with these readings (into `out` if given)."""
        new = np.empty(self._layout.size()) if out is None else out
        vector = np.asarray(vector, dtype=float)
        acceleration_B = np.asarray(acceleration_B, dtype=float)
        plant_state = self._plant_state
        attitude_sample(vector, new, acceleration_B, np.asarray(angular_velocity_B, dtype=float),
                        np.asarray(joint_positions, dtype=float), np.asarray(joint_velocities, dtype=float),
                        self._parameters, self._starts, plant_state)
        R_WB, feet, jacobians, gravity_torques, com, com_velocity = self._kinematics
        leg_kinematics_into(R_WB, feet, jacobians, gravity_torques, com, com_velocity, plant_state, *self._chains)
        legs_sample(vector, new, float(now), acceleration_B, np.asarray(contact, dtype=float),
                    np.asarray(contact_horizon, dtype=float).reshape(self._horizon, len(LEGS)), self._parameters,
                    self._starts, self._gravity, plant_state, R_WB, feet, jacobians, *self._chain_arrays,
                    self._relative, self._velocities, self._trust, self._acceleration_W, self._rolling)
        heights = np.ascontiguousarray(self.ground_heights(new[self._slices["height"]].copy()), dtype=float)
        correct_sample(new, float(now), self._relative, self._velocities, self._trust, self._acceleration_W,
                       self._rolling, heights, self._parameters, self._starts)
        plant_state[:] = new[self._slices["plant_state"]]
        leg_kinematics_into(R_WB, feet, jacobians, gravity_torques, com, com_velocity, plant_state, *self._chains)
        write_outputs(new, R_WB, feet, com, com_velocity, self._starts)
        return new
