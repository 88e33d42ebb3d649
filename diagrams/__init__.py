"""Functions that wire drake_a1's systems into complete Diagrams (drake_a1 never imports this)."""

from drake_a1.diagrams.quadruped import (QuadrupedHandles, build_quadruped_diagram, convex_mpc, disturbance_estimator,
                                         disturbance_regressor, leg_controller, set_standing_state)
from drake_a1.diagrams.station import SIGNALS, QuadrupedStation, add_quadruped_station, periodic_force_source

__all__ = ["QuadrupedHandles", "QuadrupedStation", "SIGNALS", "add_quadruped_station", "build_quadruped_diagram",
           "convex_mpc", "disturbance_estimator", "disturbance_regressor", "leg_controller", "periodic_force_source",
           "set_standing_state"]
