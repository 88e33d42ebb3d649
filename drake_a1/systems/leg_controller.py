"""LegController: joint torques at 500 Hz from MPC forces (stance) and swing trajectories."""

from __future__ import annotations

import math
import time

import numpy as np
from numba import njit
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex

from drake_a1.config import LegControlConfig
from drake_a1.validation import check_leg_control
from drake_a1.leg_kinematics import LegChains, leg_kinematics_into
from drake_a1.model import LEGS, A1Indices, model_geometry, robot_of
from drake_a1.swing import swing_targets
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem


class LegController(WitnessFreeLeafSystem):
    """Stance legs realise the MPC forces, swing legs track a Bézier swing to a Raibert foothold.

    .. pydrake_system::

        name: LegController
        input_ports:
        - state
        - swing_windows
        - forces
        - command
        - step_durations (optional)
        - ground_plane (optional)
        - ground_roughness (optional)
        output_ports:
        - actuation
        - actuation_impulse (with integrate_torques)

    - ``state``: the plant's state [q, v].
    - ``swing_windows`` (4 × 2): per leg, when its current swing began and ends, s, or ``inf`` in
      stance (`GaitScheduler`): at time t a leg swings if ``start <= t``, at phase
      ``(t − start) / (end − start)``.
    - ``forces`` (12): ground-reaction forces on the feet in W, N (from `ConvexMpc`).
    - ``command`` (3): [vx, vy, yaw_rate] in the heading frame (for the footholds).
    - ``step_durations`` (4 × 2): per leg, the length of its current (or next) swing and of the
      stance after it, s (`GaitScheduler`); when not connected, every leg's are the constructor's
      `swing_duration` and `stance_duration`.
    - ``ground_plane`` (3): [z0, dz/dx, dz/dy] of the estimated ground plane in W
      (`GroundPlaneEstimator`): the swing feet land on it. When not connected, level ground at z = 0.
    - ``ground_roughness`` (1): how far the footholds stray from that plane, m (`GroundPlaneEstimator`):
      the swing's apex rises by it above ``swing_height``, to clear the cells of rough ground and
      the edge of a step. When not connected, 0.
    - ``actuation`` (12): joint torques in the plant's actuator order, N·m, held between ticks.
    - ``actuation_impulse`` (12), declared only with ``integrate_torques``: the integral of those
      torques since the start, N·m·s, in the same order: each tick first adds the torques it
      replaces, held for one period. With the plant
      stepping once a period between ticks (the default), it is at every plant step the integral of
      the torques the plant has applied up to that step (what `DisturbanceRegressor` reads with
      ``ground_forces: legs``).

    Stance: ``tau = J_legᵀ(−f)`` with ``J_leg`` the foot-centre Jacobian in W restricted to the leg's
    joints (the torques that make the ground push on the foot with f), plus ``stance_kd`` damping
    of the foot's velocity relative to the trunk about the relative velocity the commanded trunk
    motion gives a foot fixed in the world (so it damps tracking error, not the walking). Swing: a Cartesian PD in the
    trunk frame on the foot's position error and on its velocity relative to the trunk, where the
    trunk is taken to move with the command, so that the trunk's own oscillation does not kick the
    swing foot. With ``gravity_compensation`` every leg also cancels its own weight
    (``− tau_g``), which the MPC's whole-robot mass already counts. Torques are saturated at the actuators' effort
    limits. The update runs every ``period`` s at an offset of half a period, so that it reads an MPC
    solution computed at the same MPC tick; with the plant stepping once a period (the default, 2 ms)
    it also falls between two plant steps, so it reads the state the next step starts from and its
    torques act from that step on (at a plant step of its own, it would read that step's state and
    act a step later).

    Per tick the plant is not called at all: the feet, their Jacobians, the legs' gravity torques
    and the CoM come in closed form from the chain read off the plant at construction
    (`drake_a1.leg_kinematics`), and the arithmetic is compiled (`swing_state`, `leg_torques`, with
    the swing planners of `drake_a1.swing`). Every input is computed in C++ (the gait's windows
    are state), and the compiled calls write into buffers allocated once: the tick is one Python
    call, four reads and four compiled calls.
    """

    def __init__(self, config: LegControlConfig, plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                 foot_anchors_B: np.ndarray, swing_duration: float, stance_duration: float,
                 integrate_torques: bool = False):
        super().__init__()
        check_leg_control(config)
        self._config = config
        self._anchors = np.asarray(foot_anchors_B, dtype=float)
        self._foot_radius = model_geometry(robot_of(plant, model_instance)).foot_radius
        legs = len(LEGS)
        self._state_port = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        self._windows_port = self.DeclareVectorInputPort("swing_windows", 2 * legs)
        self._forces_port = self.DeclareVectorInputPort("forces", 3 * legs)
        self._command_port = self.DeclareVectorInputPort("command", 3)
        self._durations_port = self.DeclareVectorInputPort("step_durations", 2 * legs)
        self._plane_port = self.DeclareVectorInputPort("ground_plane", 3)
        self._roughness_port = self.DeclareVectorInputPort("ground_roughness", 1)
        self._level = np.zeros(3)
        self._chains = LegChains.from_plant(plant, model_instance).arrays()
        indices = A1Indices.from_plant(plant, model_instance)
        self._joint_rates = indices.velocity_indices + plant.num_positions()
        self._actuation_indices = indices.actuation_indices
        self._effort_limits = indices.effort_limits
        self._gains = np.zeros(_GAINS_SIZE)
        self._gains[_KP:_KP + 3], self._gains[_KD:_KD + 3] = config.swing_kp, config.swing_kd
        self._gains[_STANCE_KD] = config.stance_kd
        self._gains[_GRAVITY] = 1.0 if config.gravity_compensation else 0.0
        self._actuation_index = self.DeclareDiscreteState(plant.num_actuators())
        # Per leg: where its swing started (W, m; legs × 3) and whether it was swinging (1.0) last tick.
        self._liftoff_index = self.DeclareDiscreteState(3 * legs)
        self._was_swinging_index = self.DeclareDiscreteState(legs)
        # The torques' integral, kept only when it is read (it is one more step at 500 Hz).
        self._impulse_index = self.DeclareDiscreteState(plant.num_actuators()) if integrate_torques else None
        self.DeclarePeriodicDiscreteUpdateEvent(config.period, 0.5 * config.period, self._update)
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self._actuation_port = self.DeclareStateOutputPort("actuation", self._actuation_index)
        if integrate_torques:
            self._impulse_port = self.DeclareStateOutputPort("actuation_impulse", self._impulse_index)
        self._update_times: list[float] = []
        # Buffers of the compiled calls' results (scratch, rewritten at every tick; not state).
        self._kinematics = (np.empty((3, 3)), np.empty((legs, 3)), np.empty((legs, 3, 3)), np.empty((legs, 3)),
                            np.empty(3), np.empty(3))
        self._liftoff, self._swinging, self._phase = np.empty((legs, 3)), np.empty(legs, dtype=np.bool_), np.empty(legs)
        self._p_des, self._v_des = np.empty((legs, 3)), np.empty((legs, 3))
        self._swing_durations, self._stance_durations = np.full(legs, swing_duration), np.full(legs, stance_duration)

    def get_state_input_port(self):
        return self._state_port

    def get_swing_windows_input_port(self):
        return self._windows_port

    def get_forces_input_port(self):
        return self._forces_port

    def get_command_input_port(self):
        return self._command_port

    def get_step_durations_input_port(self):
        return self._durations_port

    def get_ground_plane_input_port(self):
        return self._plane_port

    def get_ground_roughness_input_port(self):
        return self._roughness_port

    def get_actuation_output_port(self):
        return self._actuation_port

    def get_actuation_impulse_output_port(self):
        if self._impulse_index is None:
            raise ValueError("this LegController keeps no torque integral: construct it with integrate_torques=True")
        return self._impulse_port

    def update_times(self) -> np.ndarray:
        """Wall time of every 500 Hz update so far, s. A diagnostic, not state."""
        return np.array(self._update_times)

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        cfg = self._config
        state = self._state_port.Eval(context)
        command = self._command_port.Eval(context)
        R_WB, feet, jacobians, gravity, p_com, v_com = self._kinematics
        leg_kinematics_into(R_WB, feet, jacobians, gravity, p_com, v_com, state, *self._chains)
        # The discrete state arrives holding the current values; both groups are updated in place.
        swing_state(discrete_state.get_mutable_value(self._liftoff_index),
                    discrete_state.get_mutable_value(self._was_swinging_index), feet, self._windows_port.Eval(context),
                    context.get_time(), self._liftoff, self._swinging, self._phase)
        if self._durations_port.HasValue(context):
            durations = self._durations_port.Eval(context)
            self._swing_durations[:], self._stance_durations[:] = durations[0::2], durations[1::2]
        plane = self._plane_port.Eval(context) if self._plane_port.HasValue(context) else self._level
        apex = cfg.swing_height + (self._roughness_port.Eval(context)[0] if self._roughness_port.HasValue(context)
                                   else 0.0)
        # Swing targets for every leg (a stance leg's rows go unused: cheaper than selecting).
        swing_targets(p_com, R_WB, v_com, command, self._liftoff, self._phase, self._swing_durations,
                      self._stance_durations, cfg.raibert_gain, self._anchors, self._foot_radius, apex,
                      plane, self._p_des, self._v_des)
        actuation = discrete_state.get_mutable_value(self._actuation_index)
        if self._impulse_index is not None:  # the torques held since the last tick, before they are replaced
            impulse = discrete_state.get_mutable_value(self._impulse_index)
            impulse += cfg.period * actuation
        leg_torques(state, R_WB, feet, jacobians, gravity, self._joint_rates, self._swinging, self._p_des,
                    self._v_des, self._forces_port.Eval(context), command, self._gains, self._actuation_indices,
                    self._effort_limits, plane, actuation)
        self._update_times.append(time.perf_counter() - start)


# Layout of the gains vector handed to `leg_torques` (the last scales the gravity compensation).
_KP, _KD, _STANCE_KD, _GRAVITY = 0, 3, 6, 7
_GAINS_SIZE = 8


@njit(cache=True)
def swing_state(liftoff_memory: np.ndarray, was_swinging: np.ndarray, feet: np.ndarray, windows: np.ndarray,
                time: float, liftoff: np.ndarray, swinging: np.ndarray, phase: np.ndarray) -> None:
    """This tick's swing flags and phases from the gait's windows; updates the state in place.

    A leg swings when its window has begun (``start <= time``); one that starts its swing now
    records where its foot is (`liftoff_memory`, legs × 3, and `was_swinging`, legs, are the state).
    Writes the (4, 3) liftoff points, the (4,) swinging flags (bool) and the (4,) phases in [0, 1]
    (0 in stance).
    """
    legs = feet.shape[0]
    for leg in range(legs):
        begin, end = windows[2 * leg], windows[2 * leg + 1]
        swinging[leg] = begin <= time
        phase[leg] = min(max((time - begin) / (end - begin), 0.0), 1.0) if swinging[leg] else 0.0
        if swinging[leg] and was_swinging[leg] < 0.5:
            for axis in range(3):
                liftoff_memory[3 * leg + axis] = feet[leg, axis]
        was_swinging[leg] = 1.0 if swinging[leg] else 0.0
        for axis in range(3):
            liftoff[leg, axis] = liftoff_memory[3 * leg + axis]


@njit(cache=True)
def leg_torques(state, R, feet, jacobians, gravity_torques, joint_rates, swinging, p_des, v_des, forces, command, gains,
                actuation_indices, effort_limits, plane, actuation):
    """The leg controller's arithmetic for one tick (compiled): writes the `actuation` vector.

    Args:
        state: the plant state [q, v]; q starts with the trunk's [qw qx qy qz x y z].
        R (3, 3) = R_WB, feet (4, 3), jacobians (4, 3, 3), gravity_torques (4, 3): from `leg_kinematics`.
        joint_rates: (4, 3) where each leg joint's rate is in the state.
        swinging: (4,) bool. p_des, v_des: (4, 3) swing targets in W (rows of stance legs unused).
        forces (12,), command (3,): the inputs (see the class).
        gains: [kp (3), kd (3), stance_kd, gravity compensation (0 or 1)].
        actuation_indices, effort_limits: (4, 3) each leg joint's actuator and its limit, N·m.
        plane: the ground plane [z0, dz/dx, dz/dy]: the trunk is taken to move along it.
    """
    legs = joint_rates.shape[0]
    yaw = math.atan2(R[1, 0], R[0, 0])
    c, s = math.cos(yaw), math.sin(yaw)
    v_rel = np.zeros(3)  # foot velocity from the leg's own joints (foot − trunk), W
    v_rel_fixed = np.empty(3)
    foot_force = np.empty(3)
    force_B = np.empty(3)
    for leg in range(legs):
        J = jacobians[leg]
        for row in range(3):
            v_rel[row] = 0.0
            for joint in range(3):
                v_rel[row] += J[row, joint] * state[joint_rates[leg, joint]]
        # The trunk is expected to move with the command (velocity and yaw rate) along the ground
        # plane; a point fixed in the world then moves relative to the trunk with −(v_cmd + w_cmd × r).
        r_x, r_y = feet[leg, 0] - state[4], feet[leg, 1] - state[5]
        v_rel_fixed[0] = -(c * command[0] - s * command[1]) + command[2] * r_y
        v_rel_fixed[1] = -(s * command[0] + c * command[1]) - command[2] * r_x
        v_rel_fixed[2] = -(plane[1] * (c * command[0] - s * command[1]) + plane[2] * (s * command[0] + c * command[1]))
        if swinging[leg]:
            # PD in the trunk frame B on the position error and on the velocity error relative to
            # the trunk (taken to move with the command).
            for axis in range(3):
                error, error_rate = 0.0, 0.0
                for row in range(3):
                    error += R[row, axis] * (p_des[leg, row] - feet[leg, row])
                    error_rate += R[row, axis] * (v_des[leg, row] + v_rel_fixed[row] - v_rel[row])
                force_B[axis] = gains[_KP + axis] * error + gains[_KD + axis] * error_rate
            for row in range(3):
                foot_force[row] = R[row, 0] * force_B[0] + R[row, 1] * force_B[1] + R[row, 2] * force_B[2]
        else:
            # The Cartesian force the leg applies at its foot (the ground then pushes back with its
            # negative): −f, plus the damping of the deviation from the commanded motion.
            for row in range(3):
                foot_force[row] = -forces[3 * leg + row] - gains[_STANCE_KD] * (v_rel[row] - v_rel_fixed[row])
        for joint in range(3):
            tau = -gains[_GRAVITY] * gravity_torques[leg, joint]
            for row in range(3):
                tau += J[row, joint] * foot_force[row]
            limit = effort_limits[leg, joint]
            actuation[actuation_indices[leg, joint]] = min(max(tau, -limit), limit)
