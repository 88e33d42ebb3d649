"""WitnessFreeLeafSystem: the base of this package's Python LeafSystems."""

from __future__ import annotations

from pydrake.systems.framework import LeafSystem


class WitnessFreeLeafSystem(LeafSystem):
    """A `LeafSystem` written in Python that declares no witness functions.

    The Simulator asks every system for its witness functions after each unrestricted update, and a
    MultibodyPlant in discrete mode steps by one: at 1 kHz here. For a Python system pydrake's
    trampoline then looks for a Python method ``DoGetWitnessFunctions``; when the class has none,
    the failed attribute lookup raises and clears an ``AttributeError`` each time (4 % of a
    closed-loop run with five such systems, measured with ``perf``). pybind11 remembers a method
    as not overridden, and stops looking, once the lookup finds a compiled (C) function under its
    name; this class puts one there, so the lookup happens once per system.

    The function placed there is never called: pybind11 calls the C++ base method, which returns
    no witness functions. A subclass that has witness functions defines
    ``DoGetWitnessFunctions(self, context)`` returning them, as pydrake documents, and that
    definition takes precedence. Your own block in a diagram of this package may derive from this
    class, or from `LeafSystem` (slower, otherwise the same).
    """

    # Any builtin function marks the method as not overridden; `len` would raise if ever called
    # with a Context, so a change in pydrake that started calling it would fail loudly.
    DoGetWitnessFunctions = len
