"""Kinematics of the A1 from a plant state, shared by the systems that read the plant's state.

`RobotKinematics` holds one scratch plant context. A system declares it as a cache entry (see
`declare_kinematics_cache`) so that it is set once per state and every output or update that
needs trunk pose, CoM or foot Jacobians reads the same evaluated plant context.
"""

from __future__ import annotations

import numpy as np
from pydrake.math import RollPitchYaw
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, ModelInstanceIndex
from pydrake.common.value import AbstractValue
from pydrake.systems.framework import LeafSystem, ValueProducer

from drake_a1.model import A1Indices


class RobotKinematics:
    """Trunk, CoM and foot quantities of one plant state, all in the world frame W."""

    def __init__(self, plant: MultibodyPlant, model_instance: ModelInstanceIndex):
        self.plant = plant
        self.model_instance = model_instance
        self.indices = A1Indices.from_plant(plant, model_instance)
        self.context = plant.CreateDefaultContext()
        self._trunk = plant.get_body(self.indices.trunk_body_index)
        self._world = plant.world_frame()
        self._model_instances = [model_instance]

    def __deepcopy__(self, memo):
        # Contexts of the owning system may be cloned; the copy gets a scratch context of its own.
        copy = RobotKinematics(self.plant, self.model_instance)
        copy.context.SetTimeStateAndParametersFrom(self.context)
        return copy

    def set_state(self, state: np.ndarray) -> None:
        self.plant.SetPositionsAndVelocities(self.context, state)

    def trunk_pose(self):
        """X_WB of the trunk."""
        return self._trunk.EvalPoseInWorld(self.context)

    def trunk_state(self) -> np.ndarray:
        """[rpy, p_WB, w_WB, v_WB] of the trunk (12)."""
        X_WB = self.trunk_pose()
        V_WB = self._trunk.EvalSpatialVelocityInWorld(self.context)
        rpy = RollPitchYaw(X_WB.rotation()).vector()
        return np.concatenate([rpy, X_WB.translation(), V_WB.rotational(), V_WB.translational()])

    def body_state(self) -> np.ndarray:
        """The MPC state [rpy, p_WCom, w_WB, v_WCom] (12): trunk attitude, whole-robot CoM."""
        trunk = self.trunk_state()
        p_com, v_com = self.com_position_velocity()
        return np.concatenate([trunk[:3], p_com, trunk[6:9], v_com])

    def com_position_velocity(self) -> tuple[np.ndarray, np.ndarray]:
        """Whole-robot CoM position and velocity in W."""
        return (self.plant.CalcCenterOfMassPositionInWorld(self.context, self._model_instances),
                self.plant.CalcCenterOfMassTranslationalVelocityInWorld(self.context, self._model_instances))

    def foot_positions(self) -> np.ndarray:
        """(4, 3) world positions of the foot sphere centres, in LEGS order."""
        return np.array([frame.CalcPoseInWorld(self.context).translation() for frame in self.indices.foot_frames])

    def foot_jacobians(self) -> np.ndarray:
        """(4, 3, nv) translational Jacobians of the foot centres w.r.t. v, in W."""
        return np.array([
            self.plant.CalcJacobianTranslationalVelocity(
                self.context, JacobianWrtVariable.kV, frame, np.zeros(3), self._world, self._world)
            for frame in self.indices.foot_frames
        ])

    def gravity_generalized_forces(self) -> np.ndarray:
        return self.plant.CalcGravityGeneralizedForces(self.context)


def declare_kinematics_cache(system: LeafSystem, plant: MultibodyPlant, model_instance: ModelInstanceIndex,
                             state_port):
    """Declares on `system` a cache entry holding a `RobotKinematics` set from `state_port`."""

    def allocate():
        return AbstractValue.Make(RobotKinematics(plant, model_instance))

    def calc(context, value):
        value.get_mutable_value().set_state(state_port.Eval(context))

    return system.DeclareCacheEntry(
        description="robot kinematics", value_producer=ValueProducer(allocate=allocate, calc=calc),
        prerequisites_of_calc={state_port.ticket()})

