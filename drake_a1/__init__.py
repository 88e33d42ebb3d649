"""drake_a1: Unitree quadrupeds (the A1, the Go1, the Go2) in Drake, the convex MPC, the disturbance
regressor and their systems."""

from drake_a1 import _compile_notice  # noqa: F401  (one line when the kernels compile)
