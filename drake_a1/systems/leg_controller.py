"""LegController: joint torques at 500 Hz from MPC forces (stance) and swing trajectories."""

from __future__ import annotations

import time

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import LeafSystem

from drake_a1.config import LegControlConfig
from drake_a1.model import FOOT_RADIUS, LEGS, A1Indices
from drake_a1.swing import raibert_footholds, rotation_z, swing_reference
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

    def stance_torques(self, jacobians: np.ndarray, forces: np.ndarray) -> np.ndarray:
        """(4, 3) joint torques −J_legᵀ f for each leg, given (4, 3, nv) Jacobians and (4, 3) forces."""
        legs = np.arange(len(LEGS))[:, None]
        J_leg = jacobians[legs, :, self._velocity_indices].transpose(0, 2, 1)  # (4, 3 rows, 3 joints)
        return -np.einsum("lij,li->lj", J_leg, forces)

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        cfg = self._config
        kinematics = self._kinematics.Eval(context)
        contact = np.asarray(self._contact_port.Eval(context)) > 0.5
        phase = np.asarray(self._swing_port.Eval(context))
        forces = np.asarray(self._forces_port.Eval(context)).reshape(len(LEGS), 3)
        command = np.asarray(self._command_port.Eval(context))

        jacobians = kinematics.foot_jacobians()
        torques = self.stance_torques(jacobians, np.where(contact[:, None], forces, 0.0))
        swinging = ~contact
        liftoff = np.array(context.get_discrete_state(self._liftoff_index).get_value()).reshape(len(LEGS), 3)
        was_swinging = np.asarray(context.get_discrete_state(self._swinging_index).get_value()) > 0.5

        feet = kinematics.foot_positions()
        body = kinematics.body_state()
        X_WB = kinematics.trunk_pose()
        legs = np.arange(len(LEGS))[:, None]
        J_leg = jacobians[legs, :, self._velocity_indices].transpose(0, 2, 1)  # (4, 3 rows, 3 joints)
        v_rel = np.einsum("lij,lj->li", J_leg, kinematics.velocities()[self._velocity_indices])  # foot − trunk, W
        # The trunk is expected to move with the command (velocity and yaw rate); a point fixed in
        # the world then moves relative to the trunk with −(v_cmd + w_cmd × r).
        v_cmd_W = rotation_z(body[2]) @ np.array([command[0], command[1], 0.0])
        r_W = feet - X_WB.translation()
        v_rel_fixed = -v_cmd_W - command[2] * np.column_stack([-r_W[:, 1], r_W[:, 0], np.zeros(len(LEGS))])
        if cfg.stance_kd > 0:
            # Damps the deviation from the commanded motion, not the motion itself.
            damping = -cfg.stance_kd * (v_rel - v_rel_fixed)
            torques += np.where(contact[:, None], np.einsum("lij,li->lj", J_leg, damping), 0.0)
        if np.any(swinging):
            starting = swinging & ~was_swinging
            liftoff[starting] = feet[starting]
            R_WB = X_WB.rotation().matrix()
            footholds = raibert_footholds(body[3:6], body[2], body[9:12], command,
                                          (1.0 - phase) * self._swing_duration, self._stance_duration,
                                          cfg.raibert_gain, self._anchors, FOOT_RADIUS)
            p_des, v_des = swing_reference(liftoff, footholds, phase, self._swing_duration, cfg.swing_height)
            error_B = (p_des - feet) @ R_WB
            error_rate_B = (v_des + v_rel_fixed - v_rel) @ R_WB
            force_W = (self._kp * error_B + self._kd * error_rate_B) @ R_WB.T
            swing_torques = np.einsum("lij,li->lj", J_leg, force_W)
            torques = np.where(swinging[:, None], swing_torques, torques)
        if cfg.gravity_compensation:
            torques -= kinematics.gravity_generalized_forces()[self._velocity_indices]
        torques = np.clip(torques, -self._effort_limits, self._effort_limits)
        actuation = np.zeros(discrete_state.get_vector(self._actuation_index).size())
        actuation[self._actuation_indices.ravel()] = torques.ravel()
        discrete_state.get_mutable_vector(self._actuation_index).SetFromVector(actuation)
        discrete_state.get_mutable_vector(self._liftoff_index).SetFromVector(liftoff.ravel())
        discrete_state.get_mutable_vector(self._swinging_index).SetFromVector(swinging.astype(float))
        self._update_times.append(time.perf_counter() - start)
