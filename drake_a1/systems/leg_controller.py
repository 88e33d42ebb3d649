"""LegController: joint torques at 500 Hz from MPC forces (stance) and swing trajectories."""

from __future__ import annotations

import time

import numpy as np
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
        self._kp = np.asarray(config.swing_kp, dtype=float)
        self._kd = np.asarray(config.swing_kd, dtype=float)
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
        self._leg_rows = np.arange(len(LEGS))[:, None]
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

    def _leg_transpose(self, jacobians: np.ndarray) -> np.ndarray:
        """(4, 3 joints, 3 rows) J_legᵀ: each leg's foot Jacobian restricted to its own joints."""
        return jacobians[self._leg_rows, :, self._velocity_indices]

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        cfg = self._config
        kinematics = self._kinematics.Eval(context)
        contact = np.asarray(self._contact_port.Eval(context)) > 0.5
        forces = np.asarray(self._forces_port.Eval(context)).reshape(len(LEGS), 3)
        command = np.asarray(self._command_port.Eval(context))
        swinging = ~contact

        J_leg_T = self._leg_transpose(kinematics.foot_jacobians())  # (4, 3 joints, 3 rows)
        feet = kinematics.foot_positions()
        X_WB = kinematics.trunk_pose()
        R_WB = X_WB.rotation().matrix()
        yaw = np.arctan2(R_WB[1, 0], R_WB[0, 0])
        v_rel = (kinematics.velocities()[self._velocity_indices][:, None, :] @ J_leg_T)[:, 0]  # foot − trunk, W
        # The trunk is expected to move with the command (velocity and yaw rate); a point fixed in
        # the world then moves relative to the trunk with −(v_cmd + w_cmd × r).
        c, s_ = np.cos(yaw), np.sin(yaw)
        r_W = feet - X_WB.translation()
        v_rel_fixed = np.empty((len(LEGS), 3))
        v_rel_fixed[:, 0] = -(c * command[0] - s_ * command[1]) + command[2] * r_W[:, 1]
        v_rel_fixed[:, 1] = -(s_ * command[0] + c * command[1]) - command[2] * r_W[:, 0]
        v_rel_fixed[:, 2] = 0.0
        # The Cartesian force each leg applies at its foot (the ground then pushes back with its
        # negative): stance −f plus the damping of the deviation from the commanded motion.
        foot_force = -forces - cfg.stance_kd * (v_rel - v_rel_fixed)
        liftoff_state = context.get_discrete_state(self._liftoff_index).get_value()
        liftoff = np.array(liftoff_state).reshape(len(LEGS), 3)
        if swinging.any():
            was_swinging = np.asarray(context.get_discrete_state(self._swinging_index).get_value()) > 0.5
            starting = swinging & ~was_swinging
            liftoff[starting] = feet[starting]
            phase = np.asarray(self._swing_port.Eval(context))
            p_com, v_com = kinematics.com_position_velocity()
            footholds = raibert_footholds(p_com, yaw, v_com, command, (1.0 - phase) * self._swing_duration,
                                          self._stance_duration, cfg.raibert_gain, self._anchors, FOOT_RADIUS)
            p_des, v_des = swing_reference(liftoff, footholds, phase, self._swing_duration, cfg.swing_height)
            error_B = (p_des - feet) @ R_WB
            error_rate_B = (v_des + v_rel_fixed - v_rel) @ R_WB
            swing_force = (self._kp * error_B + self._kd * error_rate_B) @ R_WB.T
            foot_force[swinging] = swing_force[swinging]
        torques = (J_leg_T @ foot_force[:, :, None])[:, :, 0]
        if cfg.gravity_compensation:
            torques -= kinematics.gravity_generalized_forces()[self._velocity_indices]
        torques = np.clip(torques, -self._effort_limits, self._effort_limits)
        actuation = np.zeros(discrete_state.get_vector(self._actuation_index).size())
        actuation[self._actuation_indices.ravel()] = torques.ravel()
        discrete_state.get_mutable_vector(self._actuation_index).SetFromVector(actuation)
        discrete_state.get_mutable_vector(self._liftoff_index).SetFromVector(liftoff.ravel())
        discrete_state.get_mutable_vector(self._swinging_index).SetFromVector(swinging.astype(float))
        self._update_times.append(time.perf_counter() - start)
