"""ConvexMpc: the paper's single-rigid-body force MPC (eqs. 5–8, 11), solved at the MPC rate."""

from __future__ import annotations

import logging
import time

import numpy as np
from pydrake.systems.framework import LeafSystem

from drake_a1.config import MpcConfig, LegControlConfig
from drake_a1.force_qp import ForceQp, ForceQpSettings
from drake_a1.model import FOOT_RADIUS, LEGS, RigidBodyParameters
from drake_a1.srb_model import STATE_SIZE, condense, discretize
from drake_a1.swing import raibert_footholds, rotation_z

_log = logging.getLogger(__name__)
WRENCH_SIZE = 6
# Layout of the "reference" discrete state: integrated desired x, y (m) and yaw (rad), and a flag.
_REF_X, _REF_Y, _REF_YAW, _REF_INIT = range(4)


class ConvexMpc(LeafSystem):
    """Ground-reaction forces from a convex MPC on the single-rigid-body model.

    .. pydrake_system::

        name: ConvexMpc
        input_ports:
        - body_state
        - foot_positions
        - contact_horizon
        - command
        - disturbance (optional)
        output_ports:
        - forces
        - force_plan

    - ``body_state`` (12): [rpy, p_WCom, w_WB, v_WCom] (see `BodyState`).
    - ``foot_positions`` (12): foot centres in W, FR FL RR RL.
    - ``contact_horizon`` (N × 4): stance flags of the N steps starting now (see `GaitScheduler`).
    - ``command`` (3): [vx, vy, yaw_rate] in the heading frame (see `VelocityCommand`).
    - ``disturbance`` (N × 6): the external wrench [f (N), tau (N·m)] on the CoM in W expected
      during each horizon step. Positive means the force acting on the robot (the paper's
      ``xi`` is its negative). Zeros when the port is not connected.
    - ``forces`` (12): ground-reaction forces on the feet in W for the current step, N (the force
      the ground exerts on each foot); zero for swing feet.
    - ``force_plan`` (N × 12): the whole planned force sequence.

    Every ``period`` s a periodic discrete update builds the condensed QP from the measured state
    and solves it (`mpc.solver`: DAQP, or a persistent OSQP workspace); the solution is held in state, so the outputs have
    no direct feedthrough. The desired x, y and yaw are integrated from the command (and kept within
    ``max_position_error`` / ``max_yaw_error`` of the robot) so that drift is pulled back.
    """

    def __init__(self, config: MpcConfig, body: RigidBodyParameters, foot_anchors_B: np.ndarray,
                 stance_duration: float, leg_config: LegControlConfig | None = None):
        super().__init__()
        if not config.horizon >= 1:
            raise ValueError(f"mpc.horizon = {config.horizon} must be ≥ 1")
        if not config.period > 0:
            raise ValueError(f"mpc.period = {config.period} must be > 0")
        if len(config.state_weights) != STATE_SIZE:
            raise ValueError(f"mpc.state_weights needs {STATE_SIZE} values, got {len(config.state_weights)}")
        self._config = config
        self._body = body
        self._anchors = np.asarray(foot_anchors_B)
        self._stance_duration = stance_duration
        self._raibert_gain = (leg_config or LegControlConfig()).raibert_gain
        n, legs = config.horizon, len(LEGS)
        self._weights = np.tile(np.asarray(config.state_weights, dtype=float), n)
        self._weighted_rows = np.flatnonzero(self._weights)
        self._qp = ForceQp(ForceQpSettings(config.friction, config.fz_min, config.fz_max,
                                           config.solver_tolerance, config.solver_max_iterations),
                           solver=config.solver)
        self._solve_times: list[float] = []

        self._body_port = self.DeclareVectorInputPort("body_state", STATE_SIZE)
        self._feet_port = self.DeclareVectorInputPort("foot_positions", 3 * legs)
        self._contact_port = self.DeclareVectorInputPort("contact_horizon", n * legs)
        self._command_port = self.DeclareVectorInputPort("command", 3)
        self._disturbance_port = self.DeclareVectorInputPort("disturbance", n * WRENCH_SIZE)

        self._forces_index = self.DeclareDiscreteState(3 * legs)
        self._plan_index = self.DeclareDiscreteState(n * 3 * legs)
        self._reference_index = self.DeclareDiscreteState(4)
        self._failures_index = self.DeclareDiscreteState(1)
        self.DeclarePeriodicDiscreteUpdateEvent(config.period, 0.0, self._update)
        # A forced update solves once on demand (CalcForcedDiscreteVariableUpdate), e.g. in tests.
        self.DeclareForcedDiscreteUpdateEvent(self._update)
        self._forces_port = self.DeclareStateOutputPort("forces", self._forces_index)
        self._plan_port = self.DeclareStateOutputPort("force_plan", self._plan_index)

    # Port getters.
    def get_body_state_input_port(self):
        return self._body_port

    def get_foot_positions_input_port(self):
        return self._feet_port

    def get_contact_horizon_input_port(self):
        return self._contact_port

    def get_command_input_port(self):
        return self._command_port

    def get_disturbance_input_port(self):
        return self._disturbance_port

    def get_forces_output_port(self):
        return self._forces_port

    def get_force_plan_output_port(self):
        return self._plan_port

    def solve_times(self) -> np.ndarray:
        """Wall time of every MPC update so far (build + solve), s. A diagnostic, not state."""
        return np.array(self._solve_times)

    def failure_count(self, context) -> int:
        """How many solves failed (the previous plan, shifted, was used instead)."""
        return int(context.get_discrete_state(self._failures_index).GetAtIndex(0))

    def body_parameters(self) -> RigidBodyParameters:
        return self._body

    # The MPC.
    def _advance_reference(self, reference: np.ndarray, x: np.ndarray, command: np.ndarray) -> np.ndarray:
        """The desired x, y, yaw at this tick: integrated from the command, clamped near the robot."""
        cfg, dt = self._config, self._config.period
        if reference[_REF_INIT] == 0.0:
            return np.array([x[3], x[4], x[2], 1.0])
        yaw = reference[_REF_YAW]
        xy = reference[:2] + dt * (rotation_z(yaw) @ np.array([command[0], command[1], 0.0]))[:2]
        yaw = yaw + dt * command[2]
        xy = np.clip(xy, x[3:5] - cfg.max_position_error, x[3:5] + cfg.max_position_error)
        yaw = np.clip(yaw, x[2] - cfg.max_yaw_error, x[2] + cfg.max_yaw_error)
        return np.array([xy[0], xy[1], yaw, 1.0])

    def _reference_trajectory(self, reference: np.ndarray, command: np.ndarray) -> np.ndarray:
        """(N, 12) desired states x_1 .. x_N."""
        n, dt = self._config.horizon, self._config.period
        steps = np.arange(1, n + 1)
        yaws = reference[_REF_YAW] + command[2] * dt * steps
        v_W = rotation_z(yaws) @ np.array([command[0], command[1], 0.0])  # (N, 3)
        x_ref = np.zeros((n, STATE_SIZE))
        x_ref[:, 2] = yaws
        x_ref[:, 3:5] = reference[:2] + np.cumsum(v_W[:, :2] * dt, axis=0)
        x_ref[:, 5] = self._config.body_height
        x_ref[:, 8] = command[2]
        x_ref[:, 9:11] = v_W[:, :2]
        return x_ref

    def _lever_arms(self, x: np.ndarray, feet: np.ndarray, contact: np.ndarray, command: np.ndarray) -> np.ndarray:
        """(N, 4, 3) foot minus CoM at each step: planned CoM, current or planned footholds."""
        n, dt = self._config.horizon, self._config.period
        if not self._config.time_varying_lever_arms:
            return np.broadcast_to(feet - x[3:6], (n, len(LEGS), 3)).copy()
        steps = np.arange(n)
        yaws = x[2] + command[2] * dt * steps
        v_W = rotation_z(yaws) @ np.array([command[0], command[1], 0.0])
        com = np.tile(x[3:6], (n, 1))
        com[1:, :2] += np.cumsum(v_W[:-1, :2] * dt, axis=0)
        # A touchdown at step i ≥ 1: stance at i after swing at i − 1. All footholds in one call.
        touchdown = np.zeros_like(contact)
        touchdown[1:] = contact[1:] & ~contact[:-1]
        planned = np.broadcast_to(feet, (n, len(LEGS), 3)).copy()
        steps, legs = np.nonzero(touchdown)  # ascending steps: a later touchdown overrides an earlier one
        if len(steps):
            footholds = raibert_footholds(x[3:6], x[2], x[9:12], command, steps * dt, self._stance_duration,
                                          self._raibert_gain, self._anchors[legs], FOOT_RADIUS)
            for step, leg, foothold in zip(steps, legs, footholds):
                planned[step:, leg] = foothold
        return planned - com[:, None, :]

    def build_qp(self, reference: np.ndarray, x: np.ndarray, feet: np.ndarray, contact: np.ndarray,
                 command: np.ndarray, wrench: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The condensed force QP of one tick: ``min ½ uᵀHu + gᵀu`` over the stance forces.

        Args:
            reference: the "reference" state [x_des, y_des, yaw_des, initialised] before this tick.
            x, feet (4, 3), contact (N, 4) bool, command (3,), wrench (N, 6): the inputs.
        Returns:
            H, g, the mask of the N·12 force components that are variables, the updated reference.
        """
        cfg = self._config
        x = np.array(x, dtype=float)
        # Measured yaw unwrapped next to the desired one, so a turn can go past ±pi.
        if reference[_REF_INIT] != 0.0:
            x[2] += 2 * np.pi * np.round((reference[_REF_YAW] - x[2]) / (2 * np.pi))
        reference = self._advance_reference(reference, x, command)
        x_ref = self._reference_trajectory(reference, command)
        model = discretize(x_ref[:, 2], self._lever_arms(x, feet, contact, command), wrench, cfg.period,
                           self._body.mass, self._body.inertia)
        prediction = condense(model, contact)
        # Only the weighted rows of the prediction enter the cost.
        rows = self._weighted_rows
        S_u = prediction.S_u[rows]
        weighted_S_u = S_u * self._weights[rows, None]
        hessian = 2.0 * (S_u.T @ weighted_S_u)
        hessian[np.diag_indices_from(hessian)] += 2.0 * cfg.force_weight
        free = prediction.S_x[rows] @ x + prediction.c[rows] - x_ref.ravel()[rows]
        gradient = 2.0 * (weighted_S_u.T @ free)
        return hessian, gradient, np.repeat(contact.ravel(), 3), reference

    def _update(self, context, discrete_state):
        start = time.perf_counter()
        n, legs = self._config.horizon, len(LEGS)
        feet = np.asarray(self._feet_port.Eval(context)).reshape(legs, 3)
        contact = np.asarray(self._contact_port.Eval(context)).reshape(n, legs) > 0.5
        if self._disturbance_port.HasValue(context):
            wrench = np.asarray(self._disturbance_port.Eval(context)).reshape(n, WRENCH_SIZE)
        else:
            wrench = np.zeros((n, WRENCH_SIZE))
        reference = np.array(context.get_discrete_state(self._reference_index).get_value())
        hessian, gradient, mask, reference = self.build_qp(
            reference, self._body_port.Eval(context), feet, contact, np.asarray(self._command_port.Eval(context)),
            wrench)

        previous = np.asarray(context.get_discrete_state(self._plan_index).get_value()).reshape(n, 3 * legs)
        shifted = np.vstack([previous[1:], previous[-1:]]).ravel()
        result = self._qp.solve(hessian, gradient, warm_start=shifted[mask])
        plan = np.zeros(n * 3 * legs)
        if result.solved:
            plan[mask] = result.forces
        else:
            failures = discrete_state.get_mutable_vector(self._failures_index)
            if failures.GetAtIndex(0) == 0:
                _log.warning("MPC QP failed at t = %.3f s (%s); holding the previous plan, shifted",
                             context.get_time(), result.status)
            failures.SetAtIndex(0, failures.GetAtIndex(0) + 1)
            plan[mask] = shifted[mask]
        discrete_state.get_mutable_vector(self._plan_index).SetFromVector(plan)
        discrete_state.get_mutable_vector(self._forces_index).SetFromVector(plan[:3 * legs])
        discrete_state.get_mutable_vector(self._reference_index).SetFromVector(reference)
        self._solve_times.append(time.perf_counter() - start)
