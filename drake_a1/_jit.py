"""The decorator of the package's nested kernels: those only other kernels call.

numba gives every compiled function a CPython wrapper, to be called from Python; a kernel that only
other kernels call does not need one, and building them is ~0.6 s of a cold start's ~12.5 s of
compilation (the 14 nested kernels, serially in one process, three rounds each way). Without its
wrapper a call from Python would crash the interpreter, so a nested kernel refuses one with a
TypeError instead. The entry kernels (`drake_a1._kernels.KERNELS`) and the public ones keep
`njit(cache=True)`.
"""

from __future__ import annotations

from numba import njit
from numba.core import config
from numba.core.registry import CPUDispatcher

_WITHOUT_WRAPPERS = njit(cache=True, no_cpython_wrapper=True, no_cfunc_wrapper=True)


class NestedKernel(CPUDispatcher):
    """A kernel compiled without its CPython wrapper: callable from other kernels only."""

    def __call__(self, *args, **kwargs):
        raise TypeError(f"{self.py_func.__module__}.{self.py_func.__qualname__} is a nested kernel, compiled "
                        "to be called from other kernels only (drake_a1._jit); call its caller, or its "
                        "`.py_func` for the plain Python function")


def nested_kernel(function):
    """`njit(cache=True)` for a kernel that only other kernels call (see the module's doc)."""
    kernel = _WITHOUT_WRAPPERS(function)
    if config.DISABLE_JIT:  # numba returns the plain function then
        return kernel
    kernel.__class__ = NestedKernel
    return kernel
