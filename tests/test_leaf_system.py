"""WitnessFreeLeafSystem: pydrake stops looking for a Python witness method, and a real one still works."""

import collections
import importlib
import inspect
import pkgutil

import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder, LeafSystem, PublishEvent, WitnessFunctionDirection

import drake_a1.systems
from drake_a1.systems._leaf_system import WitnessFreeLeafSystem

LOOKUPS = collections.Counter()


class _CountsLookups:
    """Counts the lookups of ``DoGetWitnessFunctions`` on the instance (pydrake's trampoline does one)."""

    def __getattribute__(self, name):
        if name == "DoGetWitnessFunctions":
            LOOKUPS[type(self).__name__] += 1
        return object.__getattribute__(self, name)


def _stepping(base):
    class Stepping(_CountsLookups, base):
        """An unrestricted update every 1 ms, as a discrete MultibodyPlant has: each one makes the
        Simulator ask every system for its witness functions again."""

        def __init__(self):
            base.__init__(self)
            self.DeclareDiscreteState(1)
            self.DeclarePeriodicUnrestrictedUpdateEvent(0.001, 0.0, self._step)

        def _step(self, context, state):
            state.get_mutable_discrete_state(0).SetAtIndex(0, context.get_time())

    Stepping.__name__ = f"Stepping{base.__name__}"
    return Stepping


@pytest.mark.parametrize("base, most_lookups", [(WitnessFreeLeafSystem, 1), (LeafSystem, None)])
def test_witness_lookup_happens_once(base, most_lookups):
    builder = DiagramBuilder()
    system = builder.AddSystem(_stepping(base)())
    simulator = Simulator(builder.Build())
    simulator.Initialize()
    LOOKUPS.clear()
    simulator.AdvanceTo(0.1)
    steps = simulator.get_num_unrestricted_updates()
    assert steps >= 100
    lookups = LOOKUPS[type(system).__name__]
    if most_lookups is None:  # the plain LeafSystem: a lookup per step, which is the cost avoided
        assert lookups >= steps - 1
    else:
        assert lookups <= most_lookups
    state = simulator.get_context().get_discrete_state(0).get_value()
    assert state[0] == pytest.approx(0.099)  # the system still ran: its last update, at 0.099 s


class _Clock(WitnessFreeLeafSystem):
    """x' = 1 with a witness at x = 0.05 whose publish event records when it fired."""

    def __init__(self):
        super().__init__()
        self.DeclareContinuousState(1)
        self.fired = []
        self._witness = self.MakeWitnessFunction(
            "x reaches 0.05", WitnessFunctionDirection.kNegativeThenNonNegative,
            lambda context: context.get_continuous_state_vector()[0] - 0.05,
            PublishEvent(lambda context, event: self.fired.append(context.get_time())))

    def DoCalcTimeDerivatives(self, context, derivatives):
        derivatives.get_mutable_vector().SetAtIndex(0, 1.0)

    def DoGetWitnessFunctions(self, context):
        return [self._witness]


def test_a_subclass_with_witness_functions_keeps_them():
    builder = DiagramBuilder()
    clock = builder.AddSystem(_Clock())
    simulator = Simulator(builder.Build())
    simulator.get_mutable_context().SetAccuracy(1e-8)
    simulator.Initialize()
    simulator.AdvanceTo(0.1)
    assert len(clock.fired) == 1
    assert clock.fired[0] == pytest.approx(0.05, abs=1e-3)


def test_every_python_leaf_system_of_the_package_derives_from_it():
    found = []
    for module_info in pkgutil.iter_modules(drake_a1.systems.__path__):
        module = importlib.import_module(f"drake_a1.systems.{module_info.name}")
        for _, cls in inspect.getmembers(module, inspect.isclass):
            if issubclass(cls, LeafSystem) and cls.__module__ == module.__name__ and cls is not WitnessFreeLeafSystem:
                found.append(cls)
                assert issubclass(cls, WitnessFreeLeafSystem), cls.__name__
    # body state, MPC, regressor, the estimators, arrow, gait, leg controller, force source, noise
    assert len(found) >= 11
