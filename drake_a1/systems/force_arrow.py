"""ForceArrow: draws the applied external force as an arrow on the trunk in Meshcat."""

from __future__ import annotations

import numpy as np
from pydrake.geometry import Cylinder, Meshcat, MeshcatCone, Rgba
from pydrake.math import RigidTransform, RotationMatrix

from drake_a1.systems._leaf_system import WitnessFreeLeafSystem
from drake_a1.srb_model import STATE_SIZE, WRENCH_SIZE

_ARROW = "/force_arrow"
# Height of the arrow's tail above the trunk origin, m.
ARROW_HEIGHT = 0.12


class ForceArrow(WitnessFreeLeafSystem):
    """Publishes an arrow along the applied force, from just above the trunk, its length ∝ |f|.

    .. pydrake_system::

        name: ForceArrow
        input_ports:
        - trunk_state
        - wrench

    Every ``period`` s it sets the arrow's transform and length in Meshcat; while the Meshcat is
    recording they go into the animation too, so a StaticHtml export shows the force over time.
    """

    def __init__(self, meshcat: Meshcat, period: float = 1 / 32, metres_per_newton: float = 0.02,
                 color: Rgba = Rgba(0.85, 0.1, 0.1, 1.0)):
        super().__init__()
        self._meshcat = meshcat
        self._scale = metres_per_newton
        self._trunk_port = self.DeclareVectorInputPort("trunk_state", STATE_SIZE)
        self._wrench_port = self.DeclareVectorInputPort("wrench", WRENCH_SIZE)
        meshcat.SetObject(f"{_ARROW}/shaft", Cylinder(0.015, 1.0), color)
        meshcat.SetObject(f"{_ARROW}/head", MeshcatCone(0.06, 0.04, 0.04), color)
        self.DeclarePeriodicPublishEvent(period, 0.0, self._publish)

    def get_trunk_state_input_port(self):
        return self._trunk_port

    def get_wrench_input_port(self):
        return self._wrench_port

    def _publish(self, context):
        trunk = self._trunk_port.Eval(context)
        force = np.asarray(self._wrench_port.Eval(context))[:3]
        magnitude = float(np.linalg.norm(force))
        t = context.get_time()
        visible = magnitude > 1e-3
        self._meshcat.SetProperty(_ARROW, "visible", visible, t)
        if not visible:
            return
        length = max(magnitude * self._scale, 0.03)
        # The arrow's z axis along the force, starting above the trunk origin (so it is not hidden
        # inside the trunk).
        R = RotationMatrix.MakeFromOneVector(force / magnitude, 2)
        self._meshcat.SetTransform(_ARROW, RigidTransform(R, trunk[3:6] + [0.0, 0.0, ARROW_HEIGHT]), t)
        self._meshcat.SetTransform(f"{_ARROW}/shaft", RigidTransform([0.0, 0.0, 0.5 * length]), t)
        self._meshcat.SetProperty(f"{_ARROW}/shaft", "scale", [1.0, 1.0, length], t)
        # MeshcatCone's apex is at its origin and it opens along +z: flip it to point along +z.
        self._meshcat.SetTransform(f"{_ARROW}/head", RigidTransform(
            RotationMatrix.MakeXRotation(np.pi), [0.0, 0.0, length + 0.06]), t)
