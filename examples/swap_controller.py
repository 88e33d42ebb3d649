"""Replace the convex MPC by a controller of your own: a LeafSystem whose ports are named after the
diagram's signals (`drake_a1.diagrams.station.SIGNALS`), given to the builder as a factory.

    python examples/swap_controller.py                      # stands 5 s on the even split, prints the summary
    python examples/swap_controller.py --html swap.html     # also writes a Meshcat recording
    python examples/swap_controller.py --scenario_text "{gait: {kind: trot}}"

The controller here splits the robot's weight evenly over the feet in stance, with a PD on the CoM
height and on roll and pitch, and a P on the horizontal velocity: no model, no horizon.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem

from drake_a1.diagrams.cli import add_run_arguments, run_from_args


class EvenSplitController(LeafSystem):
    """Ground-reaction forces (12, W) from the measured body state, the feet and the stance flags."""

    def __init__(self, mass: float, height: float, kp=400.0, kd=40.0, k_attitude=(60.0, 6.0), k_velocity=2.0):
        super().__init__()
        self._mass, self._height, self._gains = mass, height, (kp, kd, *k_attitude, k_velocity)
        self._body = self.DeclareVectorInputPort("body_state", 12)  # [rpy, p_WCom, w_WB, v_WCom]
        self._feet = self.DeclareVectorInputPort("foot_positions", 12)
        self._contact = self.DeclareVectorInputPort("contact", 4)
        self._command = self.DeclareVectorInputPort("command", 3)
        self.DeclareVectorOutputPort("forces", 12, self._calc_forces)

    def _calc_forces(self, context, output: BasicVector):
        kp, kd, k_att, d_att, k_v = self._gains
        x = self._body.Eval(context)
        stance = self._contact.Eval(context) > 0.5
        r = self._feet.Eval(context).reshape(4, 3)[stance] - x[3:6]  # lever arms of the stance feet
        forces = np.zeros((4, 3))
        if len(r):
            fz = (self._mass * 9.81 + kp * (self._height - x[5]) - kd * x[11]) / len(r)
            # Roll and pitch moments from the normal forces, spread in proportion to the lever arms.
            moment = -k_att * x[0:2] - d_att * x[6:8]
            dz = moment[0] * r[:, 1] / max(r[:, 1] @ r[:, 1], 1e-6) - moment[1] * r[:, 0] / max(r[:, 0] @ r[:, 0], 1e-6)
            horizontal = self._mass * k_v * (self._command.Eval(context)[:2] - x[9:11]) / len(r)
            forces[stance] = np.column_stack([np.tile(horizontal, (len(r), 1)), np.maximum(fz + dz, 0.0)])
        output.SetFromVector(forces.ravel())


def even_split(scenario, station):
    """The factory the diagram builder calls in place of its `convex_mpc`."""
    return EvenSplitController(station.body.mass, scenario.mpc.body_height)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_run_arguments(parser, default_scenario=Path(__file__).parent / "scenarios" / "stand.yaml")
    args = parser.parse_args()
    args.scenario_text = "{duration: 5}" if args.scenario_text is None else args.scenario_text
    return run_from_args(args, mpc=even_split)


if __name__ == "__main__":
    sys.exit(main())
