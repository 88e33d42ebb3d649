"""drake_a1: a Unitree A1 in Drake, its convex MPC, the disturbance regressor and their systems."""

from drake_a1 import _compile_notice  # noqa: F401  (one line when the kernels compile)
