"""LegController: joint torques at 500 Hz from MPC forces (stance) and swing trajectories."""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem

from drake_a1.config import LegControlConfig
from drake_a1.model import FOOT_RADIUS, LEGS, A1Indices
from drake_a1.swing import raibert_footholds, swing_reference
from drake_a1.systems.robot_kinematics import declare_kinematics_cache


class LegController(LeafSystem):
    """Stance legs realise the MPC forces, swing legs track a Bézier swing to a Raibert foothold.

    .. pydrake_system::

        name: LegController
        input_ports:
        - state
        - contact
        - swing_phase
        - forces
        - command
        output_ports:
        - actuation

    - ``state``: the plant's state [q, v].
    - ``contact``, ``swing_phase`` (4 each): from `GaitScheduler`.
    - ``forces`` (12): ground-reaction forces on the feet in W, N (from `ConvexMpc`).
    - ``command`` (3): [vx, vy, yaw_rate] in the heading frame (for the footholds).
    - ``actuation`` (12): joint torques in the plant's actuator order, N·m, held between ticks.

    Stance: ``tau = J_legᵀ(−f)`` with ``J_leg`` the foot-centre Jacobian in W restricted to the leg's
    joints (the torques that make the ground push on the foot with f), plus ``stance_kd`` damping
    of the foot's velocity relative to the trunk about the relative velocity the commanded trunk
    motion gives a foot fixed in the world (so it damps tracking error, not the walking). Swing: a Cartesian PD in the
    trunk frame on the foot's position error and on its velocity relative to the trunk, where the
    trunk is taken to move with the command, so that the trunk's own oscillation does not kick the
    swing foot. With ``gravity_compensation`` every leg also cancels its own weight
    (``− tau_g``), which the MPC's whole-robot mass already counts. Torques are saturated at the actuators' effort
    limits. The update runs every ``period`` s at an offset of half a period, so that it reads an MPC
    solution computed at the same MPC tick.

    Per tick the plant is queried once, through a cached scratch context (`RobotKinematics`): the
    four foot Jacobians, the gravity forces and, while a leg swings, the CoM; the arithmetic is one
    compiled kernel (`leg_torques`), with the swing planners of `drake_a1.swing`.
    """

    def __init__(self, config: LegControlConfig, plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                 foot_anchors_B: np.ndarray, swing_duration: float, stance_duration: float):
        super().__init__()
        if not config.period > 0:
            raise ValueError(f"leg_control.period = {config.period} must be > 0")
        self._config = config
        self._anchors = np.asarray(foot_anchors_B)
        self._swing_duration = swing_duration
        self._stance_duration = stance_duration
        legs = len(LEGS)
        self._state_port = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        self._contact_port = self.DeclareVectorInputPort("contact", legs)
        self._swing_port = self.DeclareVectorInputPort("swing_phase", legs)
        self._forces_port = self.DeclareVectorInputPort("forces", 3 * legs)
        self._command_port = self.DeclareVectorInputPort("command", 3)
        self._kinematics = declare_kinematics_cache(self, plant, model_instance, self._state_port)
        indices = A1Indices.from_plant(plant, model_instance)
        self._velocity_indices = indices.velocity_indices
        self._actuation_indices = indices.actuation_indices
        self._effort_limits = indices.effort_limits
        self._num_positions = plant.num_positions()
        self._gains = np.zeros(_GAINS_SIZE)
        self._gains[_KP:_KP + 3], self._gains[_KD:_KD + 3] = config.swing_kp, config.swing_kd
        self._gains[_STANCE_KD] = config.stance_kd
        self._zeros = np.zeros((legs, 3))
        self._zero_gravity = np.zeros(plant.num_velocities())
        self._actuation_index = self.DeclareDiscreteState(plant.num_actuators())
        self._liftoff_index = self.DeclareDiscreteState(3 * legs)
        self._swinging_index = self.DeclareDiscreteState(legs)
        self.DeclarePeriodicDiscreteUpdateEvent(config.period, 0.5 * config.period, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self._actuation_port = self.DeclareStateOutputPort("actuation", self._actuation_index)
        self._update_times: list[float] = []

    def get_state_input_port(self):
        return self._state_port

    def get_contact_input_port(self):
        return self._contact_port

    def get_swing_phase_input_port(self):
        return self._swing_port

    def get_forces_input_port(self):
        return self._forces_port

    def get_command_input_port(self):
        return self._command_port

    def get_actuation_output_port(self):
        return self._actuation_port

    def update_times(self) -> np.ndarray:
        """Wall time of every 500 Hz update so far, s. A diagnostic, not state."""
        return np.array(self._update_times)

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        cfg = self._config
        kinematics = self._kinematics.Eval(context)
        state = self._state_port.Eval(context)
        contact = self._contact_port.Eval(context)
        command = self._command_port.Eval(context)
        swinging = contact < 0.5
        jacobians = kinematics.foot_jacobians()
        liftoff = discrete_state.get_mutable_vector(self._liftoff_index).get_mutable_value().reshape(len(LEGS), 3)
        liftoff[:] = context.get_discrete_state(self._liftoff_index).get_value().reshape(len(LEGS), 3)
        if swinging.any():
            was_swinging = context.get_discrete_state(self._swinging_index).get_value() > 0.5
            starting = swinging & ~was_swinging
            if starting.any():
                liftoff[starting] = foot_positions_from_jacobians(jacobians, state)[starting]
            phase = self._swing_port.Eval(context)
            p_com, v_com = kinematics.com_position_velocity()
            yaw = trunk_yaw(state)
            footholds = raibert_footholds(p_com, yaw, v_com, command, (1.0 - phase) * self._swing_duration,
                                          self._stance_duration, cfg.raibert_gain, self._anchors, FOOT_RADIUS)
            p_des, v_des = swing_reference(liftoff, footholds, phase, self._swing_duration, cfg.swing_height)
        else:
            p_des = v_des = self._zeros
        gravity = kinematics.gravity_generalized_forces() if cfg.gravity_compensation else self._zero_gravity
        actuation = leg_torques(jacobians, state, self._num_positions, self._velocity_indices,
                                self._actuation_indices, swinging, p_des, v_des, self._forces_port.Eval(context),
                                command, gravity, self._gains, self._effort_limits)
        discrete_state.get_mutable_vector(self._actuation_index).SetFromVector(actuation)
        discrete_state.get_mutable_vector(self._swinging_index).SetFromVector(swinging.astype(float))
        self._update_times.append(time.perf_counter() - start)


# Layout of the gains vector handed to `leg_torques`.
_KP, _KD, _STANCE_KD = 0, 3, 6
_GAINS_SIZE = 7


@njit(cache=True)
def _trunk_rotation(state: np.ndarray) -> np.ndarray:
    """R_WB from the trunk's quaternion [qw qx qy qz] at the start of the plant state (normalised)."""
    w, x, y, z = state[0], state[1], state[2], state[3]
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    R = np.empty((3, 3))
    R[0, 0], R[0, 1], R[0, 2] = 1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)
    R[1, 0], R[1, 1], R[1, 2] = 2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)
    R[2, 0], R[2, 1], R[2, 2] = 2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)
    return R


@njit(cache=True)
def trunk_yaw(state: np.ndarray) -> float:
    """The trunk's heading from the plant state, rad."""
    R = _trunk_rotation(state)
    return math.atan2(R[1, 0], R[0, 0])


@njit(cache=True)
def foot_positions_from_jacobians(jacobians: np.ndarray, state: np.ndarray) -> np.ndarray:
    """(4, 3) foot centres in W without another plant call.

    The floating base's angular-velocity columns of a point's translational Jacobian are −[r]×,
    r the point relative to the trunk origin (Drake's floating joint takes w_WB and v_WBo in W).
    """
    feet = np.empty((jacobians.shape[0], 3))
    for leg in range(jacobians.shape[0]):
        feet[leg, 0] = state[4] + jacobians[leg, 1, 2]
        feet[leg, 1] = state[5] + jacobians[leg, 2, 0]
        feet[leg, 2] = state[6] + jacobians[leg, 0, 1]
    return feet


@njit(cache=True)
def leg_torques(jacobians, state, num_positions, velocity_indices, actuation_indices, swinging, p_des, v_des,
                forces, command, gravity, gains, effort_limits):
    """The leg controller's arithmetic for one tick (compiled): the actuation vector.

    Args:
        jacobians: (4, 3, nv) foot-centre translational Jacobians w.r.t. v, in W.
        state: the plant state [q, v]; q starts with the trunk's [qw qx qy qz x y z].
        velocity_indices, actuation_indices: (4, 3) each leg's joints in v and in the actuation.
        swinging: (4,) bool. p_des, v_des: (4, 3) swing targets in W (rows of stance legs unused).
        forces (12,), command (3,): the inputs (see the class).
        gravity: the plant's gravity generalized forces (nv,), or zeros.
        gains: [kp (3), kd (3), stance_kd]. effort_limits: (4, 3).
    """
    legs = velocity_indices.shape[0]
    R = _trunk_rotation(state)
    yaw = math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    feet = foot_positions_from_jacobians(jacobians, state)

    J = np.empty((legs, 3, 3))  # each leg's Jacobian restricted to its own joints
    v_rel = np.zeros((legs, 3))  # foot velocity from the leg's own joints (foot − trunk), W
    v_rel_fixed = np.zeros((legs, 3))
    foot_force = np.empty((legs, 3))
    for leg in range(legs):
        for row in range(3):
            for joint in range(3):
                J[leg, row, joint] = jacobians[leg, row, velocity_indices[leg, joint]]
                v_rel[leg, row] += J[leg, row, joint] * state[num_positions + velocity_indices[leg, joint]]
        # The trunk is expected to move with the command (velocity and yaw rate); a point fixed in
        # the world then moves relative to the trunk with −(v_cmd + w_cmd × r).
        r_x, r_y = feet[leg, 0] - state[4], feet[leg, 1] - state[5]
        v_rel_fixed[leg, 0] = -(c * command[0] - s * command[1]) + command[2] * r_y
        v_rel_fixed[leg, 1] = -(s * command[0] + c * command[1]) - command[2] * r_x
        if swinging[leg]:
            # PD in the trunk frame B on the position error and on the velocity error relative to
            # the trunk (taken to move with the command).
            force_B = np.empty(3)
            for axis in range(3):
                error, error_rate = 0.0, 0.0
                for row in range(3):
                    error += R[row, axis] * (p_des[leg, row] - feet[leg, row])
                    error_rate += R[row, axis] * (v_des[leg, row] + v_rel_fixed[leg, row] - v_rel[leg, row])
                force_B[axis] = gains[_KP + axis] * error + gains[_KD + axis] * error_rate
            for row in range(3):
                foot_force[leg, row] = R[row, 0] * force_B[0] + R[row, 1] * force_B[1] + R[row, 2] * force_B[2]
        else:
            # The Cartesian force the leg applies at its foot (the ground then pushes back with its
            # negative): −f, plus the damping of the deviation from the commanded motion.
            for row in range(3):
                foot_force[leg, row] = (-forces[3 * leg + row]
                                        - gains[_STANCE_KD] * (v_rel[leg, row] - v_rel_fixed[leg, row]))

    actuation = np.zeros(legs * 3)
    for leg in range(legs):
        for joint in range(3):
            tau = -gravity[velocity_indices[leg, joint]]
            for row in range(3):
                tau += J[leg, row, joint] * foot_force[leg, row]
            limit = effort_limits[leg, joint]
            actuation[actuation_indices[leg, joint]] = min(max(tau, -limit), limit)
    return actuation
