"""The ground forces the legs exert, from the legs' joint-space dynamics and the torques applied.

A foot's force acts on the generalized coordinates through its Jacobian, and of the joints only
on its own leg's: the leg's rows of the equations of motion,

    M(q) v̇ + C(q, v) v − τ_g(q) − B u = Σ J_footᵀ F_foot + (forces on the trunk),

hold ``J_legᵀ F`` alone, where ``J_leg`` is the 3 × 3 block of the foot's contact-point Jacobian
for its leg's joints. A force applied to the trunk (the disturbance) enters only the trunk's rows.
Over an interval of length dt between two snapshots, with u's integral known:

    J̄_legᵀ F̄ dt = rows_leg(M̄ (v₁ − v₀) + dt (C v − τ_g)‾ − B ∫u dt)

with M̄, (C v − τ_g)‾ and J̄ the means of the two ends; F̄ is the mean force over the interval.
Impacts are counted (they are in the velocity change); what is left out is the variation of M
and J inside the interval.
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex

from drake_a1.model import LEGS, A1Indices, model_geometry, robot_of


class LegDynamics:
    """Snapshots of the robot's dynamics (`snapshot`) and the legs' mean ground forces between two
    of them (`ground_forces`), on a context of its own of `plant` (finalized)."""

    def __init__(self, plant: MultibodyPlant, model_instance: ModelInstanceIndex):
        self._plant, self._model_instance = plant, model_instance
        self._context = plant.CreateDefaultContext()
        indices = A1Indices.from_plant(plant, model_instance)
        self._foot_frames = indices.foot_frames
        self._leg_velocities = np.asarray(indices.velocity_indices)  # (4, 3) into v
        self._actuation = plant.MakeActuationMatrix()  # (n, actuators): B
        self._foot_radius = model_geometry(robot_of(plant, model_instance)).foot_radius
        n, legs = plant.num_velocities(), len(LEGS)
        # Layout of a snapshot: M (n × n), C v − τ_g (n), v (n), the legs' Jacobian blocks (4 × 3 × 3).
        sizes = (n * n, n, n, legs * 9)
        ends = np.cumsum(sizes)
        self._parts = tuple(slice(end - size, end) for size, end in zip(sizes, ends))
        self.snapshot_size = int(ends[-1])
        self.state_size = plant.num_multibody_states(model_instance)
        self.actuators = plant.num_actuators()
        self._n = n

    def snapshot(self, state: np.ndarray) -> np.ndarray:
        """The dynamics at the robot's plant state [q, v] (`state_size`), flat (`snapshot_size`)."""
        plant, context = self._plant, self._context
        plant.SetPositionsAndVelocities(context, self._model_instance, state)
        out = np.empty(self.snapshot_size)
        mass, bias, velocity, jacobians = (out[part] for part in self._parts)
        mass[:] = plant.CalcMassMatrix(context).ravel()
        bias[:] = plant.CalcBiasTerm(context) - plant.CalcGravityGeneralizedForces(context)
        velocity[:] = plant.GetVelocities(context)
        world = plant.world_frame()
        blocks = jacobians.reshape(len(LEGS), 3, 3)
        for leg, frame in enumerate(self._foot_frames):
            # The contact point: the bottom of the foot's sphere, fixed in the foot for this instant.
            p_FC = frame.CalcPoseInWorld(context).rotation().inverse().multiply([0.0, 0.0, -self._foot_radius])
            J = plant.CalcJacobianTranslationalVelocity(context, JacobianWrtVariable.kV, frame, p_FC, world, world)
            blocks[leg] = J[:, self._leg_velocities[leg]]
        return out

    def ground_forces(self, before: np.ndarray, after: np.ndarray, torque_impulse: np.ndarray, dt: float) -> np.ndarray:
        """The mean ground force on each foot (12: FR FL RR RL, W, N) over the `dt` s between the
        snapshots `before` and `after`, under the actuator torques whose integral over the interval
        is `torque_impulse` (actuator order, N·m·s)."""
        n = self._n
        M = 0.5 * (before[self._parts[0]] + after[self._parts[0]]).reshape(n, n)
        bias = 0.5 * (before[self._parts[1]] + after[self._parts[1]])
        dv = after[self._parts[2]] - before[self._parts[2]]
        jacobians = 0.5 * (before[self._parts[3]] + after[self._parts[3]]).reshape(len(LEGS), 3, 3)
        generalized = (M @ dv) / dt + bias - self._actuation @ (np.asarray(torque_impulse) / dt)
        forces = np.empty(3 * len(LEGS))
        for leg, rows in enumerate(self._leg_velocities):
            # J_legᵀ F = the leg's rows; a straight knee makes the block singular: least squares then.
            try:
                forces[3 * leg:3 * leg + 3] = np.linalg.solve(jacobians[leg].T, generalized[rows])
            except np.linalg.LinAlgError:
                forces[3 * leg:3 * leg + 3] = np.linalg.lstsq(jacobians[leg].T, generalized[rows], rcond=None)[0]
        return forces
