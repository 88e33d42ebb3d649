"""WitnessFreeLeafSystem: the base of this package's Python LeafSystems (private: a speed detail).

Your own block needs none of this: derive it from pydrake's `LeafSystem`.
"""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem


class WitnessFreeLeafSystem(LeafSystem):
    """A `LeafSystem` written in Python that declares no witness functions.

    The Simulator asks every system for its witness functions after each unrestricted update, and a
    MultibodyPlant in discrete mode steps by one: at every plant step (500 Hz by default). For a Python system pydrake's
    trampoline then looks for a Python method ``DoGetWitnessFunctions``; when the class has none,
    the failed attribute lookup raises and clears an ``AttributeError`` each time (4 % of a
    closed-loop run with five such systems, measured with ``perf``). pybind11 remembers a method
    as not overridden, and stops looking, once the lookup finds a compiled (C) function under its
    name; this class puts one there, so the lookup happens once per system.

    The function placed there is never called: pybind11 calls the C++ base method, which returns
    no witness functions. A subclass that has witness functions defines
    ``DoGetWitnessFunctions(self, context)`` returning them, as pydrake documents, and that
    definition takes precedence.

    Guards against a change of pydrake's bindings: if pydrake ever binds the method itself (so that
    `LeafSystem` has the attribute), the builtin would shadow a real binding, and it is not set; if
    pydrake ever called it, `len(context)` would raise at once; and `tests/test_leaf_system.py`
    counts the lookups, so a binding change that brought them back fails the tests.
    """

    if not hasattr(LeafSystem, "DoGetWitnessFunctions"):
        # Any builtin function marks the method as not overridden; `len` would raise if ever
        # called with a Context, so a change in pydrake that started calling it would fail loudly.
        DoGetWitnessFunctions = len
