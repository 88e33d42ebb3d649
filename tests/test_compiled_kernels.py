"""The compiled (numba) kernels: their on-disk cache must never go stale."""

import importlib
import pkgutil

from numba.core.registry import CPUDispatcher

import drake_a1


def kernels():
    for info in pkgutil.walk_packages(drake_a1.__path__, "drake_a1."):
        module = importlib.import_module(info.name)
        for name, value in vars(module).items():
            if isinstance(value, CPUDispatcher) and value.py_func.__module__ == module.__name__:
                yield module.__name__, name, value


def test_there_are_kernels():
    assert {name for _, name, _ in kernels()} >= {"leg_torques", "raibert_footholds", "_condensed_cost"}


def test_no_kernel_calls_a_kernel_of_another_module():
    # numba's cache (cache=True) is keyed on the source file of the compiled function alone: a kernel
    # that called into another module would keep running the old code after that module changed.
    offenders = []
    for module, name, kernel in kernels():
        for used in kernel.py_func.__code__.co_names:
            target = kernel.py_func.__globals__.get(used)
            if isinstance(target, CPUDispatcher) and target.py_func.__module__ != module:
                offenders.append(f"{module}.{name} -> {target.py_func.__module__}.{used}")
    assert offenders == []
