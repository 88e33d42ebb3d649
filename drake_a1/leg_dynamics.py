"""The ground forces the legs exert, from the legs' joint-space dynamics and the torques applied.

A foot's force acts on the generalized coordinates through its Jacobian, and of the joints only
on its own leg's: the leg's rows of the equations of motion,

    M(q) v̇ + C(q, v) v − τ_g(q) − B u = Σ J_footᵀ F_foot + (forces on the trunk),

hold ``J_legᵀ F`` alone, where ``J_leg`` is the 3 × 3 block of the foot's contact-point Jacobian
for its leg's joints. A force applied to the trunk (the disturbance) enters only the trunk's rows.
In terms of the generalized momentum p = M v, whose rate is ṗ = M v̇ + Ṁ v, the same rows read

    ṗ = B u + τ_g(q) + (Ṁ − C) v + Σ J_footᵀ F_foot + (forces on the trunk),

whose right-hand side, but for the forces, depends on the state alone (no acceleration). Over an
interval of length dt between two snapshots, with u's integral known:

    J̄_legᵀ F̄ dt = rows_leg(p₁ − p₀ − dt (τ_g + (Ṁ − C) v)‾ − B ∫u dt)

with (·)‾ and J̄ the means of the two ends; F̄ is the mean force over the interval. The momentum's
change is exact, impacts included; what is left out is the curvature of the state-dependent terms
and of J inside the interval. (Ṁ v is the derivative of M along the motion, by a forward
difference of M over 1e-6 s of it.)
"""

from __future__ import annotations

import numpy as np
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex

from drake_a1.model import LEGS, A1Indices, model_geometry, robot_of


# The step along the motion over which Ṁ v is differenced, s.
_MOTION_STEP = 1e-6
_ORIGIN = np.zeros(3)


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
        # Layout of a snapshot: p = M v (n), τ_g + (Ṁ − C) v (n), the legs' Jacobian blocks (4 × 3 × 3).
        sizes = (n, n, legs * 9)
        ends = np.cumsum(sizes)
        self._parts = tuple(slice(end - size, end) for size, end in zip(sizes, ends))
        self.snapshot_size = int(ends[-1])
        self.state_size = plant.num_multibody_states(model_instance)
        self.actuators = plant.num_actuators()

    def snapshot(self, state: np.ndarray) -> np.ndarray:
        """The dynamics at the robot's plant state [q, v] (`state_size`), flat (`snapshot_size`)."""
        plant, context, world = self._plant, self._context, self._plant.world_frame()
        plant.SetPositionsAndVelocities(context, self._model_instance, state)
        out = np.empty(self.snapshot_size)
        momentum, rate, jacobians = (out[part] for part in self._parts)
        v = plant.GetVelocities(context)
        mass = plant.CalcMassMatrix(context)
        momentum[:] = mass @ v
        rate[:] = plant.CalcGravityGeneralizedForces(context) - plant.CalcBiasTerm(context)
        blocks = jacobians.reshape(len(LEGS), 3, 3)
        r = self._foot_radius
        for leg, frame in enumerate(self._foot_frames):
            # The contact point C, the bottom of the foot's sphere (r below its centre O in W), moves
            # with the foot: v_C = v_O + ω × (0, 0, −r) = v_O + r (−ω_y, ω_x, 0).
            J = plant.CalcJacobianSpatialVelocity(context, JacobianWrtVariable.kV, frame, _ORIGIN, world, world)
            J = J[:, self._leg_velocities[leg]]  # rows: ω (3), v_O (3)
            blocks[leg] = J[3:]
            blocks[leg, 0] -= r * J[1]
            blocks[leg, 1] += r * J[0]
        # Ṁ v: M a step of _MOTION_STEP s ahead along q̇, differenced (the context is left moved).
        plant.SetPositions(context, plant.GetPositions(context) + _MOTION_STEP * plant.MapVelocityToQDot(context, v))
        rate += (plant.CalcMassMatrix(context) - mass) @ v / _MOTION_STEP
        return out

    def ground_forces(self, before: np.ndarray, after: np.ndarray, torque_impulse: np.ndarray, dt: float) -> np.ndarray:
        """The mean ground force on each foot (12: FR FL RR RL, W, N) over the `dt` s between the
        snapshots `before` and `after`, under the actuator torques whose integral over the interval
        is `torque_impulse` (actuator order, N·m·s)."""
        momentum, rate, blocks = self._parts
        jacobians = 0.5 * (before[blocks] + after[blocks]).reshape(len(LEGS), 3, 3)
        generalized = ((after[momentum] - before[momentum]) / dt - 0.5 * (before[rate] + after[rate])
                       - self._actuation @ (np.asarray(torque_impulse) / dt))
        forces = np.empty(3 * len(LEGS))
        for leg, rows in enumerate(self._leg_velocities):
            # J_legᵀ F = the leg's rows; a straight knee makes the block singular: least squares then.
            try:
                forces[3 * leg:3 * leg + 3] = np.linalg.solve(jacobians[leg].T, generalized[rows])
            except np.linalg.LinAlgError:
                forces[3 * leg:3 * leg + 3] = np.linalg.lstsq(jacobians[leg].T, generalized[rows], rcond=None)[0]
        return forces
