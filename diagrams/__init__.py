"""Functions that wire drake_a1's systems into complete Diagrams (drake_a1 never imports this)."""

from diagrams.quadruped import QuadrupedHandles, build_quadruped_diagram, set_standing_state

__all__ = ["QuadrupedHandles", "build_quadruped_diagram", "set_standing_state"]
