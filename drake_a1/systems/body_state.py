"""BodyState: the MPC's view of the robot, extracted from the plant state."""

from __future__ import annotations

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import ModelInstanceIndex
from pydrake.systems.framework import BasicVector, ValueProducer

from drake_a1.leg_kinematics import LegChains, body_states
from drake_a1.model import LEGS
from drake_a1.srb_model import STATE_SIZE
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem

class BodyState(WitnessFreeLeafSystem):
    """Single-rigid-body state and foot positions from the MultibodyPlant state.

    .. pydrake_system::

        name: BodyState
        input_ports:
        - state
        output_ports:
        - body_state
        - trunk_state
        - foot_positions

    - ``state``: the plant's state [q, v].
    - ``body_state`` (12): [roll, pitch, yaw, p_WCom, w_WB, v_WCom]: trunk attitude (rad), whole-robot
      CoM position (m), trunk angular velocity in W (rad/s), CoM velocity in W (m/s). The CoM obeys
      Newton's law exactly, so the MPC's translational model has no error from the legs' motion.
    - ``trunk_state`` (12): the same with the trunk origin's position and velocity; the tracking
      metric uses its velocity.
    - ``foot_positions`` (12): world positions of the foot centres, FR FL RR RL.

    Computed in closed form from the legs' chains read off the plant (`drake_a1.leg_kinematics`,
    held equal to the plant's own kinematics by the tests), once per state for the three outputs
    (a cache entry).
    """

    def __init__(self, plant: MultibodyPlant, model_instance: ModelInstanceIndex):
        super().__init__()
        self._state_port = self.DeclareVectorInputPort("state", plant.num_multibody_states())
        self._chains = LegChains.from_plant(plant, model_instance).arrays()
        # body_state, trunk_state and foot_positions, back to back: one evaluation per state.
        sizes = (STATE_SIZE, STATE_SIZE, 3 * len(LEGS))
        ends = np.cumsum(sizes)
        self._parts = tuple(slice(end - size, end) for size, end in zip(sizes, ends))
        self._states = self.DeclareCacheEntry(
            "body, trunk and foot states",
            ValueProducer(allocate=AbstractValue.Make(BasicVector(int(ends[-1]))).Clone, calc=self._calc_states),
            prerequisites_of_calc={self._state_port.ticket()})
        prerequisites = {self._states.ticket()}
        self._body_port = self.DeclareVectorOutputPort(
            "body_state", STATE_SIZE, self._calc_body_state, prerequisites_of_calc=prerequisites)
        self._trunk_port = self.DeclareVectorOutputPort(
            "trunk_state", STATE_SIZE, self._calc_trunk_state, prerequisites_of_calc=prerequisites)
        self._feet_port = self.DeclareVectorOutputPort(
            "foot_positions", 3 * len(LEGS), self._calc_foot_positions, prerequisites_of_calc=prerequisites)

    def get_state_input_port(self):
        return self._state_port

    def get_body_state_output_port(self):
        return self._body_port

    def get_trunk_state_output_port(self):
        return self._trunk_port

    def get_foot_positions_output_port(self):
        return self._feet_port

    def _calc_states(self, context, value: AbstractValue):
        states = value.get_mutable_value().get_mutable_value()
        for part, computed in zip(self._parts, body_states(self._state_port.Eval(context), *self._chains)):
            states[part] = computed

    def _states_part(self, context, part: int) -> np.ndarray:
        return self._states.Eval(context).get_value()[self._parts[part]]

    def _calc_body_state(self, context, output: BasicVector):
        output.SetFromVector(self._states_part(context, 0))

    def _calc_trunk_state(self, context, output: BasicVector):
        output.SetFromVector(self._states_part(context, 1))

    def _calc_foot_positions(self, context, output: BasicVector):
        output.SetFromVector(self._states_part(context, 2))
